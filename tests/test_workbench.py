"""The design workbench (``pinsusp workbench``) in a real browser: headless Chromium via Playwright.

One workbench server runs in this process (a thread) for the module; every test
opens its own tab(s), which the server keeps apart (one session per tab).  Every
request of every page is routed (:func:`pinsusp.workbench.probe.local_only`); a
request to any host but 127.0.0.1 fails the test.  The browser is Debian's
Chromium (``executable_path``), never one downloaded by ``playwright install``;
missing Chromium skips these tests, or fails them when CI=true.

The numbers compared are those the page holds: the uPlot charts' data
(display units: deg, deg/m, mm, N/mm; viser registers every chart in
``window.__viserTestpoints.uplots``), read in the page, against
``pinsusp kc FILE --steps 51 --json`` (SI, times the same display scale).  Both
run the same code on the same numbers, so they agree to rounding (1e-13 seen);
the bound 1e-9 (in display units) is the issue's.

The drag test drags the gizmo with the mouse (Playwright), aimed by projecting
the arrow through the tab's camera (:func:`pinsusp.workbench.probe.drag`).
Timing bounds are loose (a busy 2-core machine with
software WebGL); scripts/benchmark_workbench.py measures the latency.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser")
sync_api = pytest.importorskip("playwright.sync_api")

from pinsusp import cli  # noqa: E402
from pinsusp.analysis.kc_metrics import METRIC_BY_NAME  # noqa: E402
from pinsusp.workbench import probe  # noqa: E402
from pinsusp.workbench.app import Workbench  # noqa: E402
from pinsusp.workbench.session import PLOTS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MODEL_FILE = ROOT / "models" / "macpherson.toml"
TOL = 1e-9  # display units (the bound; both sides run the same code: ~1e-13)
PAGE_TIMEOUT_S = 90.0  # first page load on a busy machine
UPDATE_TIMEOUT_S = 60.0  # one edit -> redrawn curves, loose (software WebGL, busy CPU)
_RUN_CLI = "import sys\nimport pinsusp.cli as cli\nsys.exit(cli.main(sys.argv[1:]))\n"


# ------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def save_dir(tmp_path_factory) -> Path:
    """The workbench's --save-dir."""
    return tmp_path_factory.mktemp("saved")


@pytest.fixture(scope="module")
def bench(save_dir):
    """The workbench on a port the OS picks as viser binds it (port 0), in this process."""
    wb = Workbench("macpherson", port=0, save_dir=save_dir)
    yield wb
    wb.close()


@pytest.fixture(scope="module")
def browser(chromium):
    """Headless Chromium (Playwright), for the module."""
    with sync_api.sync_playwright() as pw:
        b = probe.launch(pw, chromium)
        yield b
        b.close()


@pytest.fixture(scope="module")
def blocked() -> list[str]:
    """Requests not to 127.0.0.1 of every page (each test checks it stays empty)."""
    return []


def _open(browser, bench, blocked: list[str]):
    ctx = browser.new_context(viewport={"width": 1200, "height": 800}, accept_downloads=True)
    page = ctx.new_page()
    probe.local_only(page, blocked)
    probe.frame_clock(page)
    page.goto(bench.url)
    probe.wait_revision(page, 0, PAGE_TIMEOUT_S)
    return ctx, page


@pytest.fixture(scope="module")
def shared_tab(browser, bench, blocked):
    """One tab that the tests below edit in turn (a page load costs ~10 s here)."""
    ctx, page = _open(browser, bench, blocked)
    yield page
    ctx.close()


@pytest.fixture
def tab(shared_tab, blocked):
    """The shared tab; the test fails on any request not to 127.0.0.1."""
    yield shared_tab
    assert not blocked, f"requests not to 127.0.0.1: {blocked[:5]}"


@pytest.fixture
def second_tab(browser, bench, blocked):
    """Another tab on the same server."""
    ctx, page = _open(browser, bench, blocked)
    yield page
    ctx.close()
    assert not blocked, f"requests not to 127.0.0.1: {blocked[:5]}"


def session_of(bench, page):
    """The server-side session of the tab ``page`` (``layout.meta.token`` is its client id)."""
    token = probe.figure(page)["meta"]["token"]
    return next(s for s in list(bench.sessions.values()) if str(s.client.client_id) == token)


def edit(page, label: str, value: float) -> dict:
    """Type ``value`` into the input ``label`` and return the redrawn figure."""
    res = probe.timed_number_edit(page, label, value)
    return {"timing": res, "figure": probe.figure(page)}


def kc_json(path: Path, capsys) -> dict:
    """``pinsusp kc PATH --steps 51 --json`` in this process."""
    capsys.readouterr()
    code = cli.main(["kc", str(path), "--steps", "51", "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


def edited_file(tmp_path: Path, z: float) -> Path:
    """models/macpherson.toml with tie_rod_inner's z replaced and report_model removed."""
    text = MODEL_FILE.read_text(encoding="utf-8")
    text = re.sub(r"(?m)^report_model\s*=.*$", "", text)
    line = re.compile(r"(?m)^tie_rod_inner = \[(.*), (.*), (.*)\]")
    text, n = line.subn(lambda m: f"tie_rod_inner = [{m.group(1)}, {m.group(2)}, {z!r}]", text)
    assert n == 1
    p = tmp_path / "edited.toml"
    p.write_text(text, encoding="utf-8")
    return p


def assert_curves_equal(fig: dict, kc: dict, *, role: str = "current") -> None:
    """Every curve of the page equals the kc JSON's (display units, to :data:`TOL`)."""
    for sweep, metric in PLOTS:
        page_y = np.array(probe.trace(fig, metric, sweep=sweep, role=role)["y"], dtype=float)
        si = np.array(kc[f"{sweep}_sweep"][metric], dtype=float)
        want = si * METRIC_BY_NAME[metric].scale
        assert page_y.shape == want.shape == (51,)
        err = float(np.max(np.abs(page_y - want)))
        assert err <= TOL, f"{sweep}/{metric}: page and pinsusp kc differ by {err:.3g}"


# ------------------------------------------------------------------ tests
def test_page_loads_with_the_models_curves(tab, capsys):
    """The first page shows the 12 curves of ``pinsusp kc models/macpherson.toml --steps 51``."""
    page = tab
    fig = probe.figure(page)
    assert fig["meta"]["status"] == "ok"
    assert_curves_equal(fig, kc_json(MODEL_FILE, capsys))
    assert "pinsusp workbench" in page.inner_text("body")


def test_typed_z_gives_the_curves_of_pinsusp_kc(tab, capsys, tmp_path):
    """Typing z = 110 mm for tie_rod_inner gives the curves of kc on the same edited file.

    The previous design stays as the ghost line.
    """
    page = tab
    before = probe.figure(page)
    res = edit(page, "z (mm)", 110)
    fig = res["figure"]
    assert fig["meta"]["status"] == "ok"
    assert_curves_equal(fig, kc_json(edited_file(tmp_path, 0.11), capsys))
    old = probe.trace(before, "bump_steer")["y"]
    assert probe.trace(fig, "bump_steer", role="ghost")["y"] == old
    new = probe.trace(fig, "bump_steer")["y"]
    assert max(abs(a - b) for a, b in zip(new, old, strict=True)) > 1.0  # deg/m: it moved
    assert "tie_rod_inner.z" in page.inner_text("body")  # the changes table
    t = res["timing"]  # the frame clock saw the charts redrawn and the 3D view render the pose
    assert t["curves_ms"] is not None and t["pose_ms"] is not None
    assert 0 < t["ms"] < UPDATE_TIMEOUT_S * 1e3


def test_an_edit_that_breaks_the_assembly_says_so_and_undo_recovers(tab):
    """An edit that folds the linkage within the travel range is shown in words.

    z = 400 mm: the page says which sweep fails and where, keeps working; Undo brings the
    curves before it back.
    """
    page = tab
    first = probe.figure(page)
    fig = edit(page, "z (mm)", 400)["figure"]
    status = fig["meta"]["status"]
    assert "does not assemble over the travel sweep" in status
    assert "unreachable at" in status
    page.wait_for_function(
        "() => document.body.innerText.includes('does not assemble over the travel sweep')"
    )
    rev = fig["meta"]["revision"]
    page.get_by_role("button", name="Undo").click()
    fig = probe.wait_revision(page, rev, UPDATE_TIMEOUT_S)
    assert fig["meta"]["status"] == "ok"
    assert probe.trace(fig, "bump_steer")["y"] == probe.trace(first, "bump_steer")["y"]


def test_save_writes_a_file_that_kc_reads_with_the_same_curves(tab, save_dir, capsys):
    """Save: a browser download and --save-dir's file, equal; kc on it gives the page's curves."""
    page = tab
    fig = edit(page, "y (mm)", -70)["figure"]
    assert fig["meta"]["status"] == "ok"
    target = save_dir / "macpherson-workbench.toml"
    with contextlib.suppress(FileNotFoundError):
        target.unlink()
    page.get_by_text("File", exact=True).click()
    with page.expect_download(timeout=UPDATE_TIMEOUT_S * 1e3) as dl:
        page.get_by_role("button", name="Save").click()
    downloaded = Path(dl.value.path()).read_text(encoding="utf-8")
    assert target.read_text(encoding="utf-8") == downloaded
    assert re.search(r"(?m)^tie_rod_inner = \[-0\.108, -0\.07, ", downloaded)
    assert_curves_equal(fig, kc_json(target, capsys))


def test_a_drag_moves_the_handle_and_updates_the_curves(bench, tab):
    """A drag moves the handle and updates the curves.

    tie_rod_inner's gizmo dragged 20 mm up with the mouse (40 pointer moves over ~2 s): the
    page is redrawn during the drag (the latest edit only), the drag is one undoable edit,
    and the page ends with the curves of the design at the release point.  The pointer's
    pixels make the move 20 mm to within 2 mm (about 0.5 mm a pixel at the default view).
    """
    from pinsusp.workbench.curves import evaluate

    page = tab
    session = session_of(bench, page)
    rev0 = probe.figure(page)["meta"]["revision"]
    undo0 = len(session.state.undo_stack)
    z0 = session.state.point("tie_rod_inner")[2]
    probe.count_redraws(page)
    probe.drag(page, session, (0.0, 0.0, 0.02), steps=40, pause_s=0.05)
    page.wait_for_timeout(300)  # the release reaches the server
    assert session.worker.idle(UPDATE_TIMEOUT_S)
    fig = probe.wait_revision(page, max(rev0, session.revision - 1), UPDATE_TIMEOUT_S)
    z = session.state.point("tie_rod_inner")[2]
    assert z - z0 == pytest.approx(0.02, abs=2e-3)
    assert len(session.state.undo_stack) == undo0 + 1  # the drag is one undoable edit
    want = evaluate(session.state.doc, session.state.path).result.travel.columns["bump_steer"]
    got = np.array(probe.trace(fig, "bump_steer")["y"])
    assert np.max(np.abs(got - want * METRIC_BY_NAME["bump_steer"].scale)) <= TOL
    handle = np.array(session.scene.handles["tie_rod_inner"].position)
    origin = np.asarray(session.state.doc["hardpoints"]["lower_arm_pivot"], dtype=float)
    assert handle[2] == pytest.approx(z - origin[2], abs=1e-9)  # world: origin at the pivot
    seen = probe.redraws(page)
    assert len(seen) >= 3, f"the page was redrawn {len(seen)} times for the drag"


def test_two_tabs_keep_their_own_designs(tab, second_tab):
    """Tab A's edit does not change tab B's curves, nor B's A's."""
    a, b = tab, second_tab
    original = probe.trace(probe.figure(b), "bump_steer")["y"]
    fa = edit(a, "z (mm)", 90)["figure"]
    time.sleep(1.0)
    assert probe.trace(probe.figure(b), "bump_steer")["y"] == original
    fb = edit(b, "z (mm)", 95)["figure"]
    ya, yb = probe.trace(fa, "bump_steer")["y"], probe.trace(fb, "bump_steer")["y"]
    assert ya != yb and yb != original
    time.sleep(1.0)
    assert probe.trace(probe.figure(a), "bump_steer")["y"] == ya


def _start_cli(*argv) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", _RUN_CLI, *map(str, argv)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip


def test_ctrl_c_stops_the_server_cleanly():
    """``pinsusp workbench --json``: one JSON object, the page served; SIGINT: exit 0, one line."""
    proc = _start_cli("workbench", "macpherson", "--no-browser", "--port", 0, "--json")
    try:
        line = proc.stdout.readline()
        info = json.loads(line)
        port = info["port"]  # the OS picked it as the server bound it
        assert 0 < port < 65536 and info["url"] == f"http://127.0.0.1:{port}/"
        with urllib.request.urlopen(info["url"], timeout=30) as r:
            assert r.status == 200 and b"<html" in r.read()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, err
    assert out == ""
    assert err == "pinsusp: workbench stopped\n"


def test_a_port_in_use_is_a_one_line_error(capsys):
    """A port something listens on: exit 2, one line naming the port, nothing started."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        code = cli.main(["workbench", "macpherson", "--no-browser", "--port", str(port)])
    out = capsys.readouterr()
    assert code == 2
    assert out.out == ""
    assert out.err == (
        f"pinsusp: error: port {port} on 127.0.0.1 is in use; give another with --port\n"
    )


def test_the_sensitivity_panel_shows_the_numbers_of_pinsusp_sensitivity(second_tab, capsys):
    """The panel's derivatives for tie_rod_inner are ``pinsusp sensitivity``'s (per mm)."""
    page = second_tab
    page.wait_for_function(
        "() => document.body.innerText.includes('per mm of x, y, z')", timeout=120_000
    )
    capsys.readouterr()
    coords = [f"tie_rod_inner.{a}" for a in "xyz"]
    code = cli.main(["sensitivity", "macpherson", "--coordinates", *coords, "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    per_mm = json.loads(out.out)["display_per_mm"]
    text = page.inner_text("body")
    for metric in ("bump_steer", "camber_gain", "roll_centre_height"):
        cells = "\t".join(f"{per_mm[metric][c]:+.2g}" for c in coords)
        unit = per_mm[metric]["unit"].removesuffix("/mm")
        assert f"{metric} ({unit})\t{cells}" in text, f"{metric}: {cells} not on the page"


def test_the_optimiser_shows_progress_and_can_be_cancelled(bench, tab, monkeypatch):
    """Optimise with a bump-steer target: progress is shown; Cancel leaves the design as it was.

    Once the page shows an evaluation, the optimiser's next evaluation waits for the
    Cancel click, so it cannot converge before the click arrives however slow the machine
    (a fixed 0.2 s per evaluation made that a race with the browser).
    """
    from pinsusp.study.evaluate import CornerEvaluator

    kc, held = CornerEvaluator.kc, {}

    def kc_held_until_cancel(self, offsets):
        s = held.get("session")
        if (s is not None and threading.current_thread() is s._optimiser
                and s.panel.optimiser.content.startswith("evaluation")):  # fmt: skip
            assert s._cancel.wait(120), "the Cancel click never reached the session"
            held["waited"] = True
        return kc(self, offsets)

    monkeypatch.setattr(CornerEvaluator, "kc", kc_held_until_cancel)
    page = tab
    session = held["session"] = session_of(bench, page)
    doc = session.state.doc
    page.get_by_text("Targets and optimiser", exact=True).click()
    probe.set_text(page, "targets", "bump_steer=0@-50:50")
    page.get_by_role("button", name="Optimise").click()
    page.wait_for_function(
        "() => /evaluation \\d+ \\(at most 200\\)/.test(document.body.innerText)", timeout=120_000
    )
    page.get_by_role("button", name="Cancel").click()
    page.wait_for_function(
        "() => document.body.innerText.includes('cancelled: the design is unchanged')",
        timeout=60_000,
    )
    assert session.state.doc is doc and held.get("waited")  # cancelled mid-run
    fig = probe.figure(page)
    assert any(t["role"] == "target" and t["metric"] == "bump_steer" for t in fig["traces"])


def test_the_travel_slider_moves_the_pose_and_the_cursor(bench, second_tab):
    """Travel 32 mm: the cursor of every travel curve at 32 mm, the handles read-only there.

    The slider moves along the sweep's points (3.2 mm apart); the cursor is a marker on each
    travel curve at that point, on the curve's value there.  The handles sit at the points'
    frames of that pose (wheel travel 32 mm from ride height, rack centred), solved by the
    engine: the lower ball joint is away from its design place.
    """
    from pinsusp.workbench import curves

    page = second_tab
    session = session_of(bench, page)
    z0 = float(session.scene.handles["lower_ball_joint"].position[2])
    rev = probe.figure(page)["meta"]["revision"]
    probe.set_text(page, "travel (mm)", "32")
    fig = probe.wait_revision(page, rev, UPDATE_TIMEOUT_S)
    page.wait_for_function(
        "() => document.body.innerText.includes('handles read-only away from the design pose')"
    )
    fig = probe.figure(page)
    for sweep, metric in PLOTS:
        cursor = probe.trace(fig, metric, sweep=sweep, role="cursor")
        k = [i for i, v in enumerate(cursor["y"]) if v == v]  # the one non-NaN point
        assert len(k) == 1, f"{sweep}/{metric}: cursor points {k}"
        want_x = 32.0 if sweep == "travel" else 0.0
        assert abs(cursor["x"][k[0]] - want_x) <= 1e-9, f"{sweep}/{metric}: {cursor['x'][k[0]]}"
        assert cursor["y"][k[0]] == probe.trace(fig, metric, sweep=sweep)["y"][k[0]]
    assert fig["meta"]["status"] == "ok"
    assert session.scene.gizmo is None or not session.scene.gizmo.visible
    q = curves.pose(session.good, 0.032, 0.0, design=False)
    want = curves.frame_points(session.good.susp, q, ["lower_ball_joint"])["lower_ball_joint"]
    got = np.array(session.scene.handles["lower_ball_joint"].position, dtype=float)
    assert np.max(np.abs(got - want)) <= 1e-9  # m; viser keeps the numbers sent
    assert abs(got[2] - z0) > 1e-3


def test_open_loads_another_hardpoint_file(bench, second_tab, capsys):
    """File > Open a server-side path: the tab's design becomes that file's (kc's curves)."""
    page = second_tab
    other = ROOT / "models" / "macpherson_bushed.toml"
    rev = probe.figure(page)["meta"]["revision"]
    page.get_by_text("File", exact=True).click()
    probe.set_text(page, "hardpoint file", str(other))
    page.get_by_role("button", name="Open").click()
    page.wait_for_function("() => document.body.innerText.includes('opened ')")
    fig = probe.wait_revision(page, rev, UPDATE_TIMEOUT_S)
    session = session_of(bench, page)
    assert session.worker.idle(UPDATE_TIMEOUT_S)
    fig = probe.wait_revision(page, session.revision - 1, UPDATE_TIMEOUT_S)
    assert fig["meta"]["status"] == "ok"
    assert session.state.path == str(other)
    assert_curves_equal(fig, kc_json(other, capsys))


@pytest.mark.parametrize(
    ("argv", "names"),
    [
        (["nosuch"], "unknown model 'nosuch'"),
        (["macpherson", "--save-dir", "/nonexistent-dir"], "--save-dir '/nonexistent-dir'"),
        (["macpherson", "--save-dir", ""], "argument --save-dir: empty path ''"),
        (["macpherson", "--port", "65536"], "--port"),  # 0 is valid: a port the OS picks
    ],
)
def test_bad_input_is_one_line_exit_2(capsys, argv, names):
    """A bad model, --save-dir or --port: exit 2, one stderr line naming the value."""
    code = cli.main(["workbench", *argv, "--no-browser"])
    out = capsys.readouterr()
    assert code == 2
    assert out.out == ""
    assert out.err.count("\n") == 1 and names in out.err and out.err.startswith("pinsusp: error:")
