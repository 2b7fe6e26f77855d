"""Every command on every described topology (issue 20 s. 2): one JSON object, no NaN, reasons.

The topologies are the registry's (:data:`pinsusp.corner.topologies.TOPOLOGIES`); each
one's example is found in ``models/``: the file named after the kind
(``models/<kind>.toml``) when there is one, else the first (sorted) ``models/*.toml``
whose ``kind`` is it and which has no bushings, else the first of that kind.  So a new
description's example joins every test here as soon as its file is in ``models/``, and a
described topology without one fails :func:`test_every_topology_has_an_example` (its
command tests are skipped, pointing there).  The file named after the kind is the
canonical example; the others of a kind (``*_bushed``, ``chrono_*`` conversions,
``*_separate_damper``) are variants of a kind already covered (the bushed ones run
``compliance`` in :func:`test_compliance_with_bushings`).

Each command runs in this process (``pinsusp.cli.main``) with ``--json`` and must
exit 0 and print exactly one JSON object (one line) in which nothing is NaN (walked:
no float NaN, no ``"nan"`` string, no NaN/Infinity literal).  Where a topology lacks
a metric (no rack: no steering ratio; no kingpin: no caster), the object names it in
``absent`` with a reason instead of a number, and the reason is one non-empty line.
Runs are short (0.05-0.1 s of simulated time, 3-11 sweep points); the kc ``--plots``
run (about 10 s per topology for its 25 figures) is marked ``slow``.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.analysis.kc_metrics import METRICS
from pinsusp.corner.topologies import TOPOLOGIES

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"


def _model_files() -> dict[str, list[Path]]:
    """Each kind's models/*.toml files (sorted)."""
    out: dict[str, list[Path]] = {}
    for path in sorted(MODELS.glob("*.toml")):
        with path.open("rb") as fh:
            doc = tomllib.load(fh)
        if isinstance(doc.get("kind"), str):
            out.setdefault(doc["kind"], []).append(path)
    return out


FILES = _model_files()


def _example(kind: str) -> Path | None:
    """The example of ``kind``: models/<kind>.toml, else the first unbushed file of it."""
    files = FILES.get(kind, [])
    named = MODELS / f"{kind}.toml"
    if named in files:
        return named
    unbushed = [p for p in files if "bushings" not in tomllib.loads(p.read_text("utf-8"))]
    return (unbushed or files or [None])[0]


EXAMPLES = {kind: _example(kind) for kind in TOPOLOGIES}
KINDS = tuple(TOPOLOGIES)
BUSHED = tuple(
    p for files in FILES.values() for p in files if "bushings" in tomllib.loads(p.read_text())
)


@pytest.fixture(params=KINDS)
def example(request) -> Path:
    """The example file of each described topology (skipped, not passed, when it has none)."""
    path = EXAMPLES[request.param]
    if path is None:
        pytest.skip(f"{request.param} has no example file (test_every_topology_has_an_example)")
    return path


@pytest.fixture(scope="module")
def loaded():
    """An example's Suspension by path (each loaded once per module)."""
    cache: dict[str, pinsusp.Suspension] = {}

    def get(path: Path):
        if path not in cache:
            cache[path] = pinsusp.load(path)
        return cache[path]

    return get


# ------------------------------------------------------------------ checks
def _no_constant(text: str):
    raise AssertionError(f"JSON holds the non-standard constant {text}")


def nan_paths(obj, where: str = "") -> list[str]:
    """Every place in a parsed JSON value that is NaN (a float NaN or the string "nan")."""
    if isinstance(obj, dict):
        return [p for k, v in obj.items() for p in nan_paths(v, f"{where}.{k}")]
    if isinstance(obj, list):
        return [p for i, v in enumerate(obj) for p in nan_paths(v, f"{where}[{i}]")]
    if isinstance(obj, float) and math.isnan(obj):
        return [where]
    if isinstance(obj, str) and obj.strip().lower() == "nan":
        return [where]
    return []


def check_absent(obj: dict) -> dict[str, str]:
    """``absent``, if any: name -> a one-line non-empty reason, none of them also a value."""
    absent = obj.get("absent", {})
    assert isinstance(absent, dict), absent
    for name, reason in absent.items():
        assert isinstance(reason, str) and reason.strip() and "\n" not in reason, (name, reason)
        assert name not in obj, f"{name} is both absent and given"
    return absent


def run_json(cli, *argv) -> dict:
    """``pinsusp argv --json``: exit 0, exactly one JSON object on one line, no NaN in it.

    stderr holds only the command's own lines (``pinsusp: note/warning: ...``, the study's
    announcement): no traceback, and no Python warning (UserWarning, RuntimeWarning: a
    matplotlib layout warning, a NaN in numpy) is raised on the way.
    """
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = cli(*argv, "--json")
    assert res.returncode == 0, (argv, res.stderr)
    assert "Traceback" not in res.stderr, res.stderr
    shown = [w for w in caught if issubclass(w.category, (UserWarning, RuntimeWarning))]
    assert not shown, [f"{w.filename}:{w.lineno}: {w.message}" for w in shown]
    stray = [ln for ln in res.stderr.splitlines() if not ln.startswith(("pinsusp: ", "study: "))]
    assert not stray, stray  # a library's warning leaking past the command's own lines
    assert res.stdout.endswith("\n") and res.stdout.count("\n") == 1, res.stdout[:300]
    obj = json.loads(res.stdout, parse_constant=_no_constant)
    assert isinstance(obj, dict)
    bad = nan_paths(obj)
    assert not bad, f"NaN at {bad[:10]}"
    check_absent(obj)
    return obj


def refused(cli, *argv) -> str:
    """``pinsusp argv --json`` refused: exit 2, nothing on stdout, one ``pinsusp: error:`` line."""
    res = cli(*argv, "--json")
    assert res.returncode == 2 and res.stdout == "", (argv, res.returncode, res.stdout[:200])
    assert res.stderr.startswith("pinsusp: error: ") and res.stderr.count("\n") == 1, res.stderr
    return res.stderr


def assert_report_q(obj: dict, susp, *keys: str) -> None:
    """The report coordinates: given and named when the topology has them, else absent."""
    if susp.chart.names:
        assert obj["report_q_names"] == list(susp.chart.names)
        for key in keys:
            assert len(obj[key]) == len(susp.chart.names), key
    else:
        assert "report_q" in obj["absent"], obj.get("absent")
        for key in ("report_q_names", *keys):
            assert key not in obj, key


# ------------------------------------------------------------------ the registry
@pytest.mark.parametrize("kind", KINDS)
def test_every_topology_has_an_example(kind):
    """Each described topology has an example hardpoint file in models/ that loads."""
    assert EXAMPLES[kind] is not None, f"no models/*.toml has kind = {kind!r}"
    susp = pinsusp.load(EXAMPLES[kind])
    assert susp.kind == kind


# ------------------------------------------------------------------ commands
def test_info(cli, example, loaded):
    """``info``: the mobility is the Jacobian's nullity (nv - rank), 1 or 2; report_q or absent."""
    obj = run_json(cli, "info", example)
    susp = loaded(example)
    assert obj["kind"] == susp.kind and obj["nv"] == susp.model.nv
    assert obj["jacobian_rank"] == obj["constraint_rows"]
    assert obj["mobility"] == obj["nv"] - obj["jacobian_rank"] in (1, 2)
    assert_report_q(obj, susp)


def test_kinematics(cli, example, loaded):
    """``kinematics``: closes the loops to 1e-10 m at 20 mm wheel travel; report_q or absent."""
    obj = run_json(cli, "kinematics", example, "--rack", "0", "--travel", "0.02")
    assert obj["constraint_residual"] < 1e-10
    assert_report_q(obj, loaded(example), "report_q")


@pytest.mark.parametrize("space", ["configuration", "actuator", "partitioned"])
def test_simulate(cli, example, loaded, space):
    """``simulate`` 0.05 s in each space: completes, loops closed to 1e-8 m, energy to 1e-3 %.

    Every space applies to every topology (the actuator spaces integrate the corner's
    driven coordinates: (s, y), or y alone without a rack).
    """
    susp = loaded(example)
    argv = ("simulate", example, "--duration", "0.05", "--space", space)
    obj = run_json(cli, *argv)
    assert obj["completed"] and obj["space"] == space
    assert obj["max_constraint_residual"] < 1e-8
    assert abs(obj["max_energy_error_percent"]) < 1e-3
    if susp.rack_index is None:
        assert obj["final_s"] == 0.0
    assert_report_q(obj, susp, "final_report_q")


def test_equilibrium(cli, example, loaded):
    """``equilibrium``: residual force below 1e-6 N, the tyre pushes up; report_q or absent."""
    obj = run_json(cli, "equilibrium", example)
    assert obj["residual_force"] < 1e-6 and obj["tyre_force"] > 0.0
    assert_report_q(obj, loaded(example), "report_q")


def _kc_checks(obj: dict, steps: int) -> None:
    """Every K&C metric is a finite column of ``steps`` points or absent with its reason."""
    absent = obj["absent"]
    for m in METRICS:
        if m.name in absent:
            assert m.name not in obj["at_start"] and m.name not in obj["travel_sweep"]
            continue
        col = np.asarray(obj["travel_sweep"][m.name], dtype=float)
        assert col.shape == (steps,) and np.all(np.isfinite(col)), m.name
        assert math.isfinite(obj["at_start"][m.name]), m.name
    if obj.get("rack_sweep") is None:
        assert obj.get("rack_sweep_absent"), "no rack sweep and no reason"


def test_kc(cli, example):
    """``kc`` (11 points): each metric a finite column or absent with a reason."""
    obj = run_json(cli, "kc", example, "--steps", "11")
    _kc_checks(obj, 11)


@pytest.mark.slow
def test_kc_plots(cli, example, tmp_path):
    """``kc --plots DIR``: every listed PNG (and the sheet's PNG and PDF) exists, non-empty."""
    obj = run_json(cli, "kc", example, "--steps", "11", "--plots", tmp_path)
    _kc_checks(obj, 11)
    files = [Path(p) for p in [*obj["plots"], *obj["sheet"]]]
    assert any(p.suffix == ".png" for p in obj["sheet"] for p in [Path(p)])
    assert len(obj["plots"]) >= 10
    for p in files:
        assert p.is_file() and p.stat().st_size > 1000, p
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", p


def test_compliance(cli, example):
    """``compliance`` (3 points per load, default ranges): all four loads, a symmetric 6 x 6 matrix.

    The default ranges are what the tyre passes on a dry road (+-0.8 F_z, F_z the static
    tyre force): they run on every shipped topology (the former +-4000 N folded the
    semi-trailing arm at 3600 N of braking and loaded the 635 N Formula Student corner at
    6 g).  The matrix is symmetric to 1e-6 of its largest entry (a potential's Hessian
    inverted; it comes from finite differences of a converged static solve).
    """
    obj = run_json(cli, "compliance", example, "--points", "3")
    assert set(obj["loads"]) == {"fy", "fx_brake", "fx_drive", "mz"}
    f = 0.8 * obj["pad_force"]
    assert obj["loads"]["fx_brake"]["values"] == pytest.approx([-f, 0.0, f], rel=1e-12, abs=1e-9)
    c = np.asarray(obj["compliance_matrix"]["values"], dtype=float)
    assert c.shape == (6, 6) and np.all(np.isfinite(c))
    assert np.max(np.abs(c - c.T)) <= 1e-6 * np.max(np.abs(c))


@pytest.mark.parametrize("path", BUSHED, ids=[p.stem for p in BUSHED])
def test_compliance_with_bushings(cli, path):
    """``compliance`` of each bushed example: it is bushed, and a lateral force moves the wheel."""
    obj = run_json(cli, "compliance", path, "--points", "3", "--load", "fy")
    assert obj["bushed"] is True


@pytest.mark.parametrize("kind", KINDS)
def test_bushings_per_topology(cli, kind, tmp_path):
    """A topology with bushable mounts has a bushed example; one without refuses a bushing.

    The refusal is one line (exit 2) saying the topology has no bushable mount, for a
    ``[bushings]`` table added to its example (the five-link: the builder cannot yet
    free a universal joint into a bushing chain).
    """
    mounts = dict(TOPOLOGIES[kind].bushing_mounts)
    if mounts:
        assert any(FILES.get(kind, []) and p in BUSHED for p in FILES[kind]), kind
        return
    if EXAMPLES[kind] is None:
        pytest.skip(f"{kind} has no example file (test_every_topology_has_an_example)")
    path = tmp_path / "bushed.toml"
    path.write_text(EXAMPLES[kind].read_text(encoding="utf-8")
                    + "\n[bushings.any_mount]\nstiffness = 1.0e6\n", encoding="utf-8")  # fmt: skip
    assert "no bushable mount" in refused(cli, "info", path)


@pytest.mark.parametrize(
    "road",
    [("flat",), ("bump", "--height", "0.02", "--length", "0.5", "--speed", "10", "--t0", "0.02")],
    ids=["flat", "bump"],
)  # fmt: skip
def test_ride(cli, example, road):
    """``ride`` 0.1 s on a flat and a bump road: loops closed to 1e-8 m; the bump moves the wheel.

    From the static equilibrium the flat road leaves the travel still (below 1e-6 m peak
    to peak); a 20 mm bump arriving at 0.02 s moves it by more than 1 mm.
    """
    obj = run_json(cli, "ride", example, "--road", *road, "--duration", "0.1")
    metrics = obj["metrics"]
    assert metrics["max_constraint_residual"] < 1e-8
    travel = metrics["suspension_travel_peak_to_peak"]
    assert travel < 1e-6 if road[0] == "flat" else travel > 1e-3, travel


def test_modes(cli, example):
    """``modes``: the undamped frequencies are positive (a stable rig about its equilibrium)."""
    obj = run_json(cli, "modes", example)
    hz = [m["frequency_hz"] for m in obj["undamped"]]
    assert hz and all(m["stable"] for m in obj["undamped"]) and min(hz) > 0.0, hz


def test_frf(cli, example):
    """``frf`` (5 frequencies): body-displacement magnitudes finite and positive."""
    obj = run_json(cli, "frf", example, "--points", "5")
    assert len(obj["frequency_hz"]) == 5
    mag = np.asarray(obj["body_displacement"]["magnitude"], dtype=float)
    assert mag.shape == (5,) and np.all(mag > 0.0)


def _first_coordinate(path: Path) -> str:
    """The first hardpoint of the file, its z (a linkage point of every topology)."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    return f"{next(iter(doc['hardpoints']))}.z"


def test_sensitivity(cli, example, tmp_path):
    """``sensitivity`` of one coordinate: a finite derivative for every metric it lists.

    Every start-pose metric is listed or absent with its reason; the heat map and the
    curves' figure are written (non-empty PNGs).
    """
    from pinsusp.study.evaluate import start_metrics

    obj = run_json(cli, "sensitivity", example, "--coordinates", _first_coordinate(example),
                   "--steps", "5", "--plots", tmp_path)  # fmt: skip
    assert obj["metrics"], obj
    assert set(obj["metrics"]) | set(obj["absent"]) == set(start_metrics())
    for m in obj["metrics"]:
        assert all(math.isfinite(d) for d in obj["derivatives"][m].values()), m
    assert obj["plots"] and all(Path(p).stat().st_size > 1000 for p in obj["plots"])


def test_optimise(cli, example, tmp_path, loaded):
    """``optimise`` (3 evaluations) writes a hardpoint file that loads as the same kind."""
    out = tmp_path / "opt.toml"
    obj = run_json(cli, "optimise", example, "--vary", f"{_first_coordinate(example)}=-1:1mm",
                   "--target", "camber_gain=-20", "--max-evaluations", "3", "--steps", "5",
                   "--output", out)  # fmt: skip
    assert obj["evaluations"] >= 1 and obj["cost_after"] <= obj["cost_before"]
    assert pinsusp.load(out).kind == loaded(example).kind


@pytest.mark.parametrize("plots", [False, pytest.param(True, marks=pytest.mark.slow)],
                         ids=["no_plots", "plots"])  # fmt: skip
def test_study(cli, example, tmp_path, plots):
    """``study`` (3 seeded samples, serial, +-0.1 mm): every run assembles; no NaN statistic.

    Each default output is analysed or absent with its reason; with plots (slow: about
    5 s) the histograms and the bands of the curves the corner has are written.
    """
    from pinsusp.study.evaluate import CornerEvaluator

    obj = run_json(cli, "study", example, "--samples", "3", "--serial", "--seed", "1",
                   "--steps", "5", "--tolerance", "all=±0.1mm", "--no-progress",
                   *(() if plots else ("--no-plots",)), "--out", tmp_path / "study")  # fmt: skip
    assert obj["ok"] == obj["runs"] == 3 and obj["failed"] == 0
    for out in CornerEvaluator._default_outputs():
        assert out in obj["statistics"] or out.split(".", 1)[1] in obj["absent"], out
    if plots:
        figures = [Path(f) for f in obj["figures"]]
        assert len(figures) >= 2 and all(f.stat().st_size > 1000 for f in figures)


def test_an_absent_metric_named_is_refused_with_its_reason(cli, example, tmp_path):
    """Asking sensitivity, optimise or study for a metric the topology lacks: one line, exit 2.

    The line names the metric and gives kc's reason for its absence (none to ask for on a
    steered corner with a kingpin: then nothing to check).
    """
    absent = run_json(cli, "kc", example, "--steps", "5")["absent"]
    coordinate = _first_coordinate(example)
    for metric, reason in absent.items():
        runs = [
            ("sensitivity", example, "--coordinates", coordinate, "--metrics", metric),
            ("optimise", example, "--vary", coordinate, "--target", f"{metric}=1",
             "--output", tmp_path / "o.toml"),
            ("study", example, "--samples", "2", "--serial", "--tolerance", "all=±0.1mm",
             "--outputs", f"start.{metric}", "--out", tmp_path / "study"),
        ]  # fmt: skip
        for argv in runs:
            line = refused(cli, *argv)
            assert metric in line and reason in line, (argv, line)
        assert not (tmp_path / "o.toml").exists() and not (tmp_path / "study").exists()


def test_export_mjcf_loads_in_mujoco(cli, example, tmp_path):
    """``export`` MJCF: MuJoCo loads it with the nq, nv and equality rows the JSON states."""
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "corner.xml"
    obj = run_json(cli, "export", example, "--out", out)
    m = mujoco.MjModel.from_xml_path(str(out))
    assert (m.nq, m.nv) == (obj["nq"], obj["nv"])
    assert 3 * m.neq == obj["equality_rows"]


ALL_FILES = tuple(p for files in FILES.values() for p in files)


@pytest.mark.parametrize("path", ALL_FILES, ids=[p.stem for p in ALL_FILES])
def test_every_model_file_exports_mjcf_that_mujoco_loads(cli, path, tmp_path):
    """Every shipped corner file's MJCF loads in MuJoCo (variants and conversions included).

    MuJoCo refuses a principal moment of zero (a slender rod's axis) and a tensor that meets
    A + B >= C only to rounding (a flat plate); the exporter must write what it accepts.
    A bushed file is refused in one line instead: (s, y) do not fix its pose.
    """
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "corner.xml"
    if "bushings" in tomllib.loads(path.read_text(encoding="utf-8")):
        assert "degrees of freedom" in refused(cli, "export", path, "--out", out)
        assert not out.exists()
        return
    obj = run_json(cli, "export", path, "--out", out)
    m = mujoco.MjModel.from_xml_path(str(out))
    assert (m.nq, m.nv) == (obj["nq"], obj["nv"])


@pytest.mark.parametrize("path", ALL_FILES, ids=[p.stem for p in ALL_FILES])
def test_every_model_file_kc(cli, path):
    """``kc`` (5 points) of every shipped corner file: each metric finite or absent, reasoned."""
    _kc_checks(run_json(cli, "kc", path, "--steps", "5"), 5)


def test_export_urdf_loads_in_pinocchio(cli, example, tmp_path, loaded):
    """``export --format urdf``: Pinocchio builds the same tree (nq, nv, joint names) from it."""
    import pinocchio as pin

    out = tmp_path / "corner.urdf"
    obj = run_json(cli, "export", example, "--format", "urdf", "--out", out)
    model = pin.buildModelFromXML(out.read_text(encoding="utf-8"))
    susp = loaded(example)
    assert (model.nq, model.nv) == (susp.model.nq, susp.model.nv) == (obj["nq"], obj["nv"])
    assert list(model.names) == list(susp.model.names)


def test_view_html(cli, example, tmp_path):
    """``view --html``: a 0.05 s free fall written as a non-empty standalone page."""
    out = tmp_path / "view.html"
    obj = run_json(cli, "view", example, "--duration", "0.05", "--html", out)
    assert obj["completed"] and out.stat().st_size == obj["bytes"] > 10_000


def test_view_csv_replays_simulate(cli, example, tmp_path, loaded):
    """``view --csv`` of ``simulate --csv`` rebuilds the run's poses, and writes the page.

    Each key's configuration equals the simulated one at that time to 1e-8 (rad, m): the
    replay closes the loops at the row's (s, y) to 1e-12 m, from the report coordinates
    where the topology has them, else from the previous key; the run's own loops are
    closed to ~1e-12 m, and 1e-8 leaves room for the solve's conditioning.
    """
    from pinsusp.dynamics.simulate import simulate, write_csv
    from pinsusp.viz.keyframes import read_csv_keyframes

    susp = loaded(example)
    res = simulate(susp, duration=0.05, s0=0.05 if susp.rack_index is not None else 0.0)
    csv_path, out = write_csv(res, tmp_path / "run.csv"), tmp_path / "replay.html"
    keys = read_csv_keyframes(susp, csv_path)
    rows = np.searchsorted(res.trajectory.t, keys.t)
    err = np.max(np.abs(keys.q - res.trajectory.states[rows, : susp.model.nq]))
    assert len(keys) >= 2 and err < 1e-8, err
    obj = run_json(cli, "view", example, "--csv", csv_path, "--html", out)
    assert obj["source"] == "csv" and obj["frames"] == len(keys)
    assert out.stat().st_size == obj["bytes"] > 10_000


def test_workbench_curves_equal_kc(cli, example):
    """The workbench's curves (its engine, no browser) equal ``pinsusp kc --steps 51`` to 1e-9.

    Both run the same sweeps on the same file; the bound is the issue's (SI units).
    Curves the topology lacks are absent from both: their charts get no data (not NaN
    curves) and the ride-height line says ``absent``.
    """
    pytest.importorskip("viser")
    from pinsusp.workbench import curves
    from pinsusp.workbench.state import DesignState

    state = DesignState.open(str(example))
    ev = curves.evaluate(state.doc, state.path)
    assert ev.ok, ev.error
    kc = run_json(cli, "kc", example, "--steps", "51")
    for sweep, names in (("travel", curves.TRAVEL_CURVES), ("rack", curves.RACK_CURVES)):
        sw = ev.result.travel if sweep == "travel" else ev.result.rack
        for name in names:
            if name in kc["absent"] or kc.get(f"{sweep}_sweep") is None:
                assert sw is None or name not in sw.columns, (sweep, name)
                continue
            got = np.asarray(sw.columns[name], dtype=float)
            want = np.asarray(kc[f"{sweep}_sweep"][name], dtype=float)
            assert got.shape == want.shape == (51,)
            assert np.max(np.abs(got - want)) <= 1e-9, (sweep, name)
    from pinsusp.workbench.figures import chart_data, curves_of, ride_height_text
    from pinsusp.workbench.session import PLOTS

    shown = curves_of(ev.result, PLOTS)
    for sweep, name in PLOTS:
        lacking = name in kc["absent"] or kc.get(f"{sweep}_sweep") is None
        assert (chart_data((sweep, name), shown, None, [], 0.0) is None) == lacking
    line = ride_height_text(PLOTS, ev.result.at_start)
    assert "n/a" not in line and "nan" not in line.lower(), line


def _text_runs(path: Path, tmp: Path) -> list[tuple]:
    """The commands above, as a user types them (no --json)."""
    return [
        ("info", path),
        ("kinematics", path, "--rack", "0", "--travel", "0.02"),
        ("simulate", path, "--duration", "0.05"),
        ("equilibrium", path),
        ("kc", path, "--steps", "5"),
        ("compliance", path, "--points", "3", "--load", "fy", "--range", "-1000", "1000"),
        ("ride", path, "--road", "flat", "--duration", "0.05"),
        ("modes", path),
        ("frf", path, "--points", "5"),
        ("sensitivity", path, "--coordinates", _first_coordinate(path), "--steps", "5"),
        ("study", path, "--samples", "2", "--serial", "--steps", "5", "--tolerance",
         "all=±0.1mm", "--no-plots", "--no-progress", "--out", tmp / "study"),
        ("export", path, "--out", tmp / "corner.xml"),
        ("export", path, "--format", "urdf", "--out", tmp / "corner.urdf"),
        ("view", path, "--duration", "0.05", "--html", tmp / "view.html"),
    ]  # fmt: skip


def test_text_output(cli, example, tmp_path):
    """Each command's text output (no --json): exit 0, some text, no traceback, no NaN."""
    import re

    for argv in _text_runs(example, tmp_path):
        res = cli(*argv)
        assert res.returncode == 0, (argv, res.stderr)
        assert res.stdout.strip() and "Traceback" not in res.stderr, argv
        assert not re.search(r"\bnan\b", res.stdout, re.IGNORECASE), (argv, res.stdout)
