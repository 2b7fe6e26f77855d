"""The workbench on an axle file (``pinsusp workbench models/macpherson_axle.toml``) in Chromium.

As tests/test_workbench.py: one server in this process, a tab in headless
Chromium (Debian's, ``executable_path``), every request routed and any not to
127.0.0.1 a failure.  The design edited is the axle's left corner file; the right
corner is its mirror image.  The numbers compared are the uPlot charts' data the
page holds (display units; series ``left`` and ``right`` of each chart) against
``pinsusp axle FILE --steps 51 --json``'s columns (``left_camber_rad``, ...; SI,
times the same display scale) for an axle file pointing at the same edited corner
file.  Both run the same code on the same numbers, so they agree to rounding; the
bound 1e-9 (display units) is the issue's.  The tests' names end in ``in_chromium``: CI's
Python-loop pass leaves them out, as it does tests/test_workbench.py (.ci/run).
"""

from __future__ import annotations

import contextlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser")
sync_api = pytest.importorskip("playwright.sync_api")

from pinsusp import cli  # noqa: E402
from pinsusp.analysis.kc_metrics import METRIC_BY_NAME  # noqa: E402
from pinsusp.axle.side_kc import column_name  # noqa: E402
from pinsusp.workbench import probe  # noqa: E402
from pinsusp.workbench.app import Workbench  # noqa: E402
from pinsusp.workbench.axle import AXLE_PLOTS, AxleEngine  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
AXLE_FILE = ROOT / "models" / "macpherson_axle.toml"
CORNER_FILE = ROOT / "models" / "macpherson.toml"
TOL = 1e-9  # display units (the bound; both sides run the same code)
PAGE_TIMEOUT_S = 90.0
UPDATE_TIMEOUT_S = 60.0


@pytest.fixture(scope="module")
def save_dir(tmp_path_factory) -> Path:
    """The workbench's --save-dir."""
    return tmp_path_factory.mktemp("saved")


@pytest.fixture(scope="module")
def bench(save_dir):
    """The workbench on the MacPherson axle, port picked by the OS."""
    wb = Workbench(str(AXLE_FILE), port=0, save_dir=save_dir)
    yield wb
    wb.close()


@pytest.fixture(scope="module")
def blocked() -> list[str]:
    """Requests not to 127.0.0.1 (each test checks it stays empty)."""
    return []


@pytest.fixture(scope="module")
def page(chromium, bench, blocked):
    """One tab on the axle workbench, for the module."""
    with sync_api.sync_playwright() as pw:
        browser = probe.launch(pw, chromium)
        ctx = browser.new_context(viewport={"width": 1200, "height": 800}, accept_downloads=True)
        tab = ctx.new_page()
        probe.local_only(tab, blocked)
        tab.goto(bench.url)
        probe.wait_revision(tab, 0, PAGE_TIMEOUT_S)
        yield tab
        browser.close()


@pytest.fixture
def tab(page, blocked):
    """The module's tab; the test fails on any request not to 127.0.0.1."""
    yield page
    assert not blocked, f"requests not to 127.0.0.1: {blocked[:5]}"


def axle_json(path: Path, capsys) -> dict:
    """``pinsusp axle PATH --steps 51 --json`` in this process."""
    capsys.readouterr()
    code = cli.main(["axle", str(path), "--steps", "51", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def edited_axle(tmp_path: Path, z: float) -> Path:
    """The axle file pointing at models/macpherson.toml with tie_rod_inner's z replaced."""
    text = re.sub(r"(?m)^report_model\s*=.*$", "", CORNER_FILE.read_text(encoding="utf-8"))
    line = re.compile(r"(?m)^tie_rod_inner = \[(.*), (.*), (.*)\]")
    text, n = line.subn(lambda m: f"tie_rod_inner = [{m.group(1)}, {m.group(2)}, {z!r}]", text)
    assert n == 1
    (tmp_path / "edited.toml").write_text(text, encoding="utf-8")
    axle, n = re.subn(r'(?m)^corner = "macpherson.toml"', 'corner = "edited.toml"',
                      AXLE_FILE.read_text(encoding="utf-8"))  # fmt: skip
    assert n == 1
    (tmp_path / "axle.toml").write_text(axle, encoding="utf-8")
    return tmp_path / "axle.toml"


def assert_sides_equal(fig: dict, ref: dict) -> None:
    """Both sides' curves of every chart equal ``pinsusp axle``'s columns (to :data:`TOL`)."""
    cols = ref["columns"]
    x = np.array(cols["y_left_m"], dtype=float) * 1e3
    for sweep, metric in AXLE_PLOTS:
        for side in ("left", "right"):
            t = probe.trace(fig, metric, sweep=sweep, role=side)
            want = np.array(cols[column_name(side, metric)], dtype=float)
            want = want * METRIC_BY_NAME[metric].scale
            got = np.array(t["y"], dtype=float)
            assert got.shape == want.shape == (51,)
            assert np.max(np.abs(np.array(t["x"]) - x)) <= TOL
            err = float(np.max(np.abs(got - want)))
            assert err <= TOL, f"{metric} {side}: page and pinsusp axle differ by {err:.3g}"


def test_page_loads_with_the_axles_curves_in_chromium(tab, capsys):
    """The first page shows both sides' curves of ``pinsusp axle models/macpherson_axle.toml``."""
    fig = probe.figure(tab)
    assert fig["meta"]["status"] == "ok"
    assert_sides_equal(fig, axle_json(AXLE_FILE, capsys))
    assert "the axle assembles" in tab.inner_text("body")


def test_a_left_edit_moves_both_sides_as_pinsusp_axle_in_chromium(tab, capsys, tmp_path):
    """tie_rod_inner z = 95 mm on the left corner: both sides' curves are ``pinsusp axle``'s.

    The right corner is the left's mirror image, so its bump steer moves with the left's;
    the previous design stays as the ghost lines.
    """
    before = probe.figure(tab)
    res = probe.timed_number_edit(tab, "z (mm)", 95)
    assert res["status"] == "ok"
    fig = probe.figure(tab)
    assert_sides_equal(fig, axle_json(edited_axle(tmp_path, 0.095), capsys))
    for side in ("left", "right"):
        old = probe.trace(before, "bump_steer", role=side)["y"]
        new = probe.trace(fig, "bump_steer", role=side)["y"]
        assert max(abs(a - b) for a, b in zip(new, old, strict=True)) > 1.0  # deg/m: it moved
        assert probe.trace(fig, "bump_steer", role=f"ghost_{side}")["y"] == old
    assert "tie_rod_inner.z" in tab.inner_text("body")  # the changes table


def test_save_writes_the_edited_corner_file_in_chromium(tab, save_dir, capsys, tmp_path):
    """Save writes the edited corner file; the axle pointing at it gives the page's curves."""
    fig = probe.figure(tab)
    target = save_dir / "macpherson-workbench.toml"
    with contextlib.suppress(FileNotFoundError):
        target.unlink()
    tab.get_by_text("File", exact=True).click()
    with tab.expect_download(timeout=UPDATE_TIMEOUT_S * 1e3) as dl:
        tab.get_by_role("button", name="Save").click()
    saved = target.read_text(encoding="utf-8")
    assert Path(dl.value.path()).read_text(encoding="utf-8") == saved
    assert re.search(r"(?m)^tie_rod_inner = \[-0\.108, -0\.078, 0\.095\]", saved)
    axle = re.sub(r'(?m)^corner = "macpherson.toml"', f"corner = {json.dumps(str(target))}",
                  AXLE_FILE.read_text(encoding="utf-8"))  # fmt: skip
    (tmp_path / "axle.toml").write_text(axle, encoding="utf-8")
    assert_sides_equal(fig, axle_json(tmp_path / "axle.toml", capsys))


PITMAN_FILE = ROOT / "models" / "double_wishbone_pitman_axle.toml"


def test_pitman_axle_page_loads_with_its_curves_and_angle_slider_in_chromium(
    page, tmp_path, capsys
):
    """The Pitman-idler axle's page: both sides' curves are ``pinsusp axle``'s (to 1e-9).

    Its steering slider is the Pitman arm angle in deg over the description's
    -0.35..0.35 rad (+-20.05 deg), and its value is turned into rad for the pose
    (:meth:`AxleEngine.steering`: 10 deg on the slider -> 10 pi/180 rad).  A second
    tab in the module's browser (one Playwright per process).
    """
    wb = Workbench(str(PITMAN_FILE), port=0, save_dir=tmp_path)
    blocked: list[str] = []
    try:
        ctx = page.context.browser.new_context(viewport={"width": 1200, "height": 800})
        tab = ctx.new_page()
        probe.local_only(tab, blocked)
        tab.goto(wb.url)
        probe.wait_revision(tab, 0, PAGE_TIMEOUT_S)
        fig = probe.figure(tab)
        body = tab.inner_text("body")
        ctx.close()
        assert fig["meta"]["status"] == "ok"
        assert_sides_equal(fig, axle_json(PITMAN_FILE, capsys))
        assert "Pitman arm angle (deg)" in body and "rack (mm)" not in body
        engine = AxleEngine(str(PITMAN_FILE), wb.state.text, wb.state.loaded)  # a tab's
        engine.close()
        lo, hi = (1e3 * v for v in engine.ranges["rack"])
        assert abs(hi - 0.35 * 180 / np.pi) <= 1e-12 and abs(lo + hi) <= 1e-12
        assert abs(engine.steering(10e-3) - np.radians(10.0)) <= 1e-15  # a few ulps of 0.17
    finally:
        wb.close()
    assert not blocked, f"requests not to 127.0.0.1: {blocked[:5]}"
