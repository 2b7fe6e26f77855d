"""The package's architecture: import-linter's contracts hold and no import cycle exists."""

from __future__ import annotations

import graphlib
from pathlib import Path

import grimp
import pytest
from importlinter.cli import lint_imports

ROOT = Path(__file__).resolve().parents[1]


def test_import_linter_contracts_hold(capsys):
    """Every contract in pyproject.toml ([tool.importlinter]) is kept.

    The layers contract (cli > viz > ride|study|export > analysis > dynamics >
    native|lagrange > model > corner > io > errors, exhaustive over the
    subpackages) fails on any upward import, lazy (inside a function) or not; the
    forbidden contract fails if pinsusp.lagrange reaches Pinocchio or a
    Pinocchio-backed layer, even indirectly; inside pinsusp.corner the file
    formats sit above the geometry, which sits above the one linkage assembly.
    """
    code = lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True, no_logo=True)
    out = capsys.readouterr().out
    assert code == 0, out
    assert "broken" not in out.lower().replace("0 broken", ""), out


def _graph() -> grimp.ImportGraph:
    return grimp.build_graph("pinsusp", include_external_packages=False, cache_dir=None)


def _imports(graph: grimp.ImportGraph) -> dict[str, set[str]]:
    """Module -> the pinsusp modules it imports.

    A compiled extension, which grimp cannot read, counts as its package: that
    self-import is no cycle.
    """
    return {m: graph.find_modules_directly_imported_by(m) - {m} for m in graph.modules}


def test_no_import_cycle_among_pinsusp_modules():
    """The import graph of pinsusp's modules is acyclic.

    Every import statement counts, also one inside a function: a topological
    order exists (graphlib names a cycle if not).
    """
    graph = _graph()
    order = graphlib.TopologicalSorter(_imports(graph))
    try:
        order.prepare()
    except graphlib.CycleError as exc:  # pragma: no cover - the failure message
        pytest.fail(f"import cycle: {' -> '.join(exc.args[1])}")


def test_cycle_check_detects_a_cycle():
    """The cycle check can fail.

    Adding one upward import (corner.params -> model.suspension, which imports
    corner.params back) makes graphlib report a cycle.
    """
    graph = _graph()
    graph.add_import(importer="pinsusp.corner.params", imported="pinsusp.model.suspension")
    order = graphlib.TopologicalSorter(_imports(graph))
    with pytest.raises(graphlib.CycleError):
        order.prepare()
