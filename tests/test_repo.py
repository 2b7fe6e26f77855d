"""What the repository holds: no stray top-level scripts, no private names used across modules."""

import ast
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# The files allowed at the top level (everything else lives in a folder: pinsusp/, scripts/, ...).
TOP_LEVEL_FILES = {".gitignore", "README.md", "pyproject.toml", "setup.py"}


def _tracked() -> list[str]:
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout (e.g. an unpacked sdist)")
    r = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    return r.stdout.splitlines()


def test_no_stray_top_level_files():
    """Every tracked file at the top level is one of TOP_LEVEL_FILES (a script goes to scripts/)."""
    tracked = _tracked()
    assert "pyproject.toml" in tracked  # the listing is the repository's
    stray = sorted(f for f in tracked if "/" not in f and f not in TOP_LEVEL_FILES)
    assert not stray, f"stray top-level files (move them to scripts/ or delete them): {stray}"


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _private_uses(path: Path) -> list[str]:
    """``from pinsusp.x import _name`` and ``module._name`` of another pinsusp module, in path.

    A private submodule (``from pinsusp.native import _native``, the compiled extension) is
    allowed: it is a module, not a private name of one.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    found, modules = [], {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pinsusp"):
            for alias in node.names:
                submodule = (ROOT / node.module.replace(".", "/") / alias.name).exists() or (
                    any((ROOT / node.module.replace(".", "/")).glob(f"{alias.name}.*"))
                )
                if _private(alias.name) and not submodule:
                    found.append(f"{path}:{node.lineno}: from {node.module} import {alias.name}")
                elif not alias.name[:1].isupper():  # possibly a module: remember its local name
                    modules[alias.asname or alias.name] = f"{node.module}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("pinsusp"):
                    modules[alias.asname or alias.name] = alias.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            base = node.value
            while isinstance(base, ast.Attribute):
                base = base.value
            if isinstance(base, ast.Name) and base.id in modules:
                found.append(f"{path}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_scan_finds_a_private_import(tmp_path):
    """The scan below can fail: it reports both forms of a cross-module private use."""
    f = tmp_path / "m.py"
    f.write_text(
        "from pinsusp.analysis.kc_metrics import _hidden\n"
        "from pinsusp.native import _native\n"
        "from pinsusp.viz import viewer as vw\n"
        "vw._ROOT\n"
    )
    found = _private_uses(f)
    assert len(found) == 2, found
    assert "import _hidden" in found[0] and "vw._ROOT" in found[1]


def test_no_private_names_used_across_pinsusp_modules():
    """No module of pinsusp/ uses another module's underscore-private name.

    What another module needs is that module's public API (no underscore, in ``__all__``).
    """
    found = [u for p in sorted((ROOT / "pinsusp").rglob("*.py")) for u in _private_uses(p)]
    assert not found, "\n".join(found)
