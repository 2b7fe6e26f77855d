"""The lint the project configures is enforced: ruff (rules and format) and vulture (dead code).

The versions are pinned in pyproject.toml's ``test`` extra, the configuration is there too;
docs/development.md says what each check covers.
"""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Python code blocks of the Markdown pages, fenced ```python (possibly indented in a list).
_BLOCK = re.compile(r"^(?P<indent> *)```python\n(?P<code>.*?)^(?P=indent)```", re.S | re.M)


def _run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", *args], cwd=ROOT, input=stdin, capture_output=True, text=True
    )


def _python_blocks() -> list[tuple[str, str]]:
    """(``page:line``, dedented code) of every ```python block of README.md and docs/*.md."""
    blocks = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = page.read_text()
        for m in _BLOCK.finditer(text):
            n = len(m["indent"])
            lines = m["code"].splitlines(keepends=True)
            code = "".join(line[n:] if line.strip() else "\n" for line in lines)
            line_no = text[: m.start()].count("\n") + 1
            blocks.append((f"{page.relative_to(ROOT)}:{line_no}", code))
    return blocks


def test_ruff_check_is_clean():
    """``ruff check .`` finds nothing (rules: pyproject.toml's [tool.ruff.lint])."""
    r = _run("ruff", "check", ".", "--output-format", "concise")
    assert r.returncode == 0, r.stdout + r.stderr


def test_ruff_format_is_clean():
    """``ruff format --check .`` reformats nothing: .py files and the Markdown code blocks."""
    r = _run("ruff", "format", "--check", ".", "--output-format", "concise")
    assert r.returncode == 0, r.stdout + r.stderr


def test_markdown_pages_are_formatted_by_ruff():
    """The pinned ruff formats Markdown code blocks: README.md is among the files it checks.

    If a ruff version stopped formatting Markdown, the format check above would silently skip
    the pages' code; this test fails then.
    """
    r = _run("ruff", "format", "--check", "README.md", "--output-format", "concise")
    assert "No Python files found" not in r.stderr, r.stderr
    assert r.returncode == 0, r.stdout + r.stderr


def test_markdown_python_blocks_pass_ruff_check():
    """Every ```python block of README.md and docs/*.md passes ``ruff check`` (as a file).

    ruff lints no Markdown, so each block goes through stdin.  Ignored for snippets: docstrings
    (D: a snippet is not a module of the package) and E402 (a snippet may set an environment
    variable, e.g. PINSUSP_NATIVE, before its imports).
    """
    blocks = _python_blocks()
    assert len(blocks) >= 5, blocks  # the extraction must find the pages' blocks
    failures = []
    for where, code in blocks:
        r = _run(
            "ruff", "check", "--extend-ignore", "D,E402", "--output-format", "concise",
            "--stdin-filename", where.replace(":", "_line") + ".py", "-", stdin=code,
        )  # fmt: skip
        if r.returncode != 0:
            failures.append(f"{where}:\n{r.stdout}{r.stderr}")
    assert not failures, "\n".join(failures)


def test_vulture_finds_no_dead_code():
    """``vulture`` (configuration and whitelist: pyproject.toml's [tool.vulture]) finds nothing."""
    r = _run("vulture")
    assert r.returncode == 0, r.stdout + r.stderr
