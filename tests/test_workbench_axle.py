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
import threading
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
from pinsusp.workbench.session import SENSITIVITY_ID  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
AXLE_FILE = ROOT / "models" / "macpherson_axle.toml"
CORNER_FILE = ROOT / "models" / "macpherson.toml"
PITMAN_FILE = ROOT / "models" / "double_wishbone_pitman_axle.toml"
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


def session_of(bench, page):
    """The server-side session of the tab ``page`` (the meta's token is its client id)."""
    token = probe.figure(page)["meta"]["token"]
    return next(s for s in list(bench.sessions.values()) if str(s.client.client_id) == token)


def page_sensitivity(page, z_mm: float) -> dict:
    """The sensitivity panel's unrounded numbers once they are of the design with ``z_mm``."""
    js = f"""(z) => {{
      const el = document.getElementById('{SENSITIVITY_ID}');
      if (!el) return null;
      const d = JSON.parse(el.dataset.sensitivity);
      return Math.abs(d.xyz_mm[2] - z) < 1e-9 ? d : null;
    }}"""
    handle = page.wait_for_function(js, arg=z_mm, timeout=UPDATE_TIMEOUT_S * 1e3)
    return handle.json_value()


def test_targets_sensitivity_and_optimiser_on_the_axle_in_chromium(
    bench, tab, monkeypatch, capsys, tmp_path
):
    """The axle page's sensitivity, targets and optimiser, in the tab edited above (z = 95 mm).

    Sensitivity: every derivative the page holds for tie_rod_inner equals
    ``pinsusp sensitivity CORNER --at design --travel -0.05 0.05`` of the edited corner
    file to 1e-9 (display units per mm; the same code on the same numbers).  Targets
    (``pinsusp optimise``'s syntax) are drawn on the charts of their metric: the curve
    target over its range only, the value target at 0 mm.  The optimiser shows its
    progress; Cancel (its evaluations held until the click: no race) leaves the design;
    a second run ends, moves tie_rod_inner.z, and the left bump steer over -40..40 mm is
    flatter than before (the optimiser fits the left corner, whose curves are the axle's
    left columns).
    """
    from pinsusp.study.evaluate import CornerEvaluator

    page = tab
    session = session_of(bench, page)
    coords = [f"tie_rod_inner.{a}" for a in "xyz"]
    got = page_sensitivity(page, 95.0)
    edited_axle(tmp_path, 0.095)
    capsys.readouterr()
    code = cli.main(["sensitivity", str(tmp_path / "edited.toml"), "--at", "design",
                     "--travel", "-0.05", "0.05", "--coordinates", *coords, "--json"])  # fmt: skip
    out = capsys.readouterr()
    assert code == 0, out.err
    want = json.loads(out.out)["display_per_mm"]
    assert got["point"] == "tie_rod_inner" and got["coordinates"] == coords
    assert {"bump_steer", "camber_gain", "toe"} <= set(got["metrics"])
    for metric, row in got["metrics"].items():
        for c, v in zip(coords, row["per_mm"], strict=True):
            ref = want[metric][c]
            assert (v is None) == (ref is None or not np.isfinite(ref)), metric
            if v is not None:
                assert abs(v - ref) <= TOL, f"{metric} d/d{c}: page {v!r}, cli {ref!r}"
    assert "of the left corner alone" in page.inner_text("body")

    rev = probe.figure(page)["meta"]["revision"]
    page.get_by_text("Targets and optimiser", exact=True).click()
    probe.set_text(page, "targets", "bump_steer=0@-40:40 camber=-1")
    fig = probe.wait_revision(page, rev, UPDATE_TIMEOUT_S)
    target = probe.trace(fig, "bump_steer", role="target")
    x, y = np.array(target["x"], dtype=float), np.array(target["y"], dtype=float)
    inside = np.abs(x) <= 40 + 1e-9
    assert np.all(y[inside] == 0.0) and np.all(np.isnan(y[~inside])) and inside.sum() == 41
    value = probe.trace(fig, "camber", role="target_value")
    marks = [(a, b) for a, b in zip(value["x"], value["y"], strict=True) if b == b]
    assert len(marks) == 1 and abs(marks[0][0]) <= 1e-9 and marks[0][1] == -1.0  # at 0 mm
    before = np.array(probe.trace(fig, "bump_steer", role="left")["y"], dtype=float)

    kc, held = CornerEvaluator.kc, {}

    def kc_held_until_cancel(self, offsets):
        s = held.get("session")
        if (s is not None and threading.current_thread() is s._optimiser
                and s.panel.optimiser.content.startswith("evaluation")):  # fmt: skip
            assert s._cancel.wait(120), "the Cancel click never reached the session"
            held["waited"] = True
        return kc(self, offsets)

    monkeypatch.setattr(CornerEvaluator, "kc", kc_held_until_cancel)
    held["session"] = session
    doc = session.state.doc
    page.get_by_role("button", name="Optimise").click()
    page.wait_for_function(
        "() => /evaluation \\d+ \\(at most 200\\)/.test(document.body.innerText)",
        timeout=UPDATE_TIMEOUT_S * 1e3,
    )
    page.get_by_role("button", name="Cancel").click()
    page.wait_for_function(
        "() => document.body.innerText.includes('cancelled: the design is unchanged')",
        timeout=UPDATE_TIMEOUT_S * 1e3,
    )
    assert session.state.doc is doc and held.get("waited")
    held["session"] = None
    rev = probe.figure(page)["meta"]["revision"]
    page.get_by_role("button", name="Optimise").click()
    page.wait_for_function(
        "() => document.body.innerText.includes('done: cost')", timeout=UPDATE_TIMEOUT_S * 1e3
    )
    assert session.worker.idle(UPDATE_TIMEOUT_S)
    fig = probe.wait_revision(page, max(rev, session.revision - 1), UPDATE_TIMEOUT_S)
    assert session.state.doc is not doc and session.state.undo_stack[-1] is doc
    z = session.state.point("tie_rod_inner")[2]
    assert abs(z - 0.095) > 1e-4  # m: the optimiser moved it
    after = np.array(probe.trace(fig, "bump_steer", role="left")["y"], dtype=float)
    assert np.max(np.abs(after[inside])) < 0.5 * np.max(np.abs(before[inside]))


def test_open_a_hardpoint_file_and_an_axle_file_in_chromium(bench, tab, capsys, tmp_path):
    """File > Open on an axle: a hardpoint file becomes its corner, an axle file is that axle.

    After each the page's curves are ``pinsusp axle``'s for that design (to 1e-9); an axle
    whose steering slider is another (the Pitman arm's angle) is refused in one line.
    """
    page = tab
    session = session_of(bench, page)
    edited = edited_axle(tmp_path, 0.09)  # its corner: models/macpherson.toml, z = 90 mm
    other = tmp_path / "edited.toml"
    if not page.get_by_role("button", name="Open").is_visible():  # Save's test opened it
        page.get_by_text("File", exact=True).click()
    for path, ref, corner in (
        (other, edited, other),
        (AXLE_FILE, AXLE_FILE, CORNER_FILE),
    ):
        rev = probe.figure(page)["meta"]["revision"]
        probe.set_text(page, "hardpoint file", str(path))
        page.get_by_role("button", name="Open").click()
        page.wait_for_function(
            "(p) => document.body.innerText.includes('opened ' + p)", arg=str(path)
        )
        probe.wait_revision(page, rev, UPDATE_TIMEOUT_S)
        assert session.worker.idle(UPDATE_TIMEOUT_S)
        fig = probe.wait_revision(page, session.revision - 1, UPDATE_TIMEOUT_S)
        assert fig["meta"]["status"] == "ok"
        assert Path(session.state.path) == corner
        assert_sides_equal(fig, axle_json(ref, capsys))
    assert not session.state.changes()
    probe.set_text(page, "hardpoint file", str(PITMAN_FILE))
    page.get_by_role("button", name="Open").click()
    page.wait_for_function("() => document.body.innerText.includes('is not this axle')")
    assert Path(session.state.path) == CORNER_FILE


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


def test_every_tab_reuses_the_axles_steering(monkeypatch, tmp_path):
    """A tab's engine builds no axle to learn its steering: one build per file version.

    Two engines of one axle file build it once (:func:`pinsusp.workbench.axle.steering_of`);
    a changed file (another size and modification time) is built again.
    """
    from pinsusp.workbench import axle as wa

    built = []

    def counted(path):
        built.append(path)
        return load(path)

    load = wa.load_axle
    monkeypatch.setattr(wa, "load_axle", counted)
    wa._steering.cache_clear()
    for name in ("macpherson.toml", "macpherson_axle.toml"):
        (tmp_path / name).write_bytes((ROOT / "models" / name).read_bytes())
    path = tmp_path / "macpherson_axle.toml"
    text, loaded = CORNER_FILE.read_text(encoding="utf-8"), {"kind": "macpherson"}
    engines = [AxleEngine(str(path), text, loaded) for _ in range(2)]
    assert len(built) == 1 and engines[0].steering_info == engines[1].steering_info
    assert engines[0].steering_info.unit == "m" and engines[0].rack_label == "rack (mm)"
    path.write_text(path.read_text(encoding="utf-8") + "\n# changed\n", encoding="utf-8")
    engines.append(AxleEngine(str(path), text, loaded))
    assert len(built) == 2
    for e in engines:
        e.close()


def test_a_corner_workbench_refuses_an_axle_file_in_open():
    """Open of an axle file in a corner's workbench: an InputError naming the file, no design."""
    from pinsusp.errors import InputError
    from pinsusp.workbench.engine import CornerEngine

    with pytest.raises(InputError, match=re.escape(f"{AXLE_FILE} is an axle file")):
        CornerEngine().reopen(str(AXLE_FILE))
