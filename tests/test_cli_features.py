"""Regression tests of the bugs found trying ride, modes, frf, compliance, kc and export.

Each test pins one bug that was seen (a traceback, a warning on stderr, a silent
wrong answer, a hang) with the property that now holds.  CLI runs are in this
process (``pinsusp.cli.main``); numpy/Python warnings are recorded, since a user
would see each one as an extra stderr line.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import signal
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from pinsusp.cli import main
from pinsusp.errors import InputError, UnreachableError
from pinsusp.ride import simulate as ride_sim
from pinsusp.ride.linear import rig_equilibrium
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import MAX_HARMONICS, iso8608_psd, make_road

ROOT = Path(__file__).resolve().parents[1]
BUSHED = str(ROOT / "models" / "macpherson_bushed.toml")


def _fail_on_model_load(monkeypatch) -> None:
    """Make every model loader of the command line fail the test when called."""
    import pinsusp
    from pinsusp.model import suspension
    from pinsusp.ride import rigfile

    def loaded(*args, **kwargs):
        pytest.fail(f"a model was loaded ({args[:1]}): the refusal came after work began")

    loaders = ((pinsusp, "load"), (suspension, "load"), (suspension, "load_hardpoint_file"),
               (rigfile, "load_corner"))  # fmt: skip
    for module, name in loaders:
        monkeypatch.setattr(module, name, loaded)


@pytest.fixture()
def no_model_loaded(monkeypatch):
    """A command refused "at once" loads no model (checked without a clock)."""
    _fail_on_model_load(monkeypatch)


def cli(capsys, argv: list[str]) -> tuple[int, str, str]:
    """Run ``pinsusp argv``; fail on any warning (a user sees it as an extra stderr line)."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        code = main(argv)
    cap = capsys.readouterr()
    shown = [f"{w.category.__name__}: {w.message}" for w in seen
             if not issubclass(w.category, DeprecationWarning)]  # fmt: skip
    assert not shown, shown
    assert "Traceback" not in cap.err
    assert len(cap.err.splitlines()) <= 1, cap.err
    return code, cap.out, cap.err


def test_ride_iso8608_runs_past_the_first_step(capsys):
    """ISO 8608 class C at 20 m/s runs (the driver's |H(0)| energy bound killed it at 1 ms).

    H(0) of the rig depends on the gravity datum and the road feeds energy in, so
    the driver's 1 % of |H(0)| bound does not apply to a ride: 0.5 s must exit 0,
    and with a realistic tyre damper (500 N s/m: the report's 8e4 makes a pole RK4
    resolves badly, a documented warning) the ride's own energy balance (scaled by
    the road's work) stays below 1e-5.
    """
    code, out, err = cli(capsys, ["ride", "macpherson", "--road", "iso8608", "--class", "C",
                                  "--speed", "20", "--duration", "0.5", "--json",
                                  "--tyre-damping", "500"])  # fmt: skip
    assert code == 0, err
    eb = json.loads(out)["metrics"]["energy_balance"]
    assert eb["relative"] is not None and eb["relative"] < 1e-5


def test_iso8608_harmonics_are_bounded():
    """A long or fast ISO road has at most MAX_HARMONICS harmonics (it was a 420 GiB arange).

    At 20 m/s over 1e4 s (or at the fastest road, pinsusp.limits.ROAD_MAX_SPEED; 1e300 m/s
    is refused) the road is built in well under a second with at most MAX_HARMONICS
    harmonics, repeats every 1/dn m, and its variance is still the band integral of G_d to
    2 % (the PSD is unchanged by the cap).
    """
    from pinsusp.limits import ROAD_MAX_SPEED

    with pytest.raises(InputError, match="--speed"):
        make_road("iso8608", road_class="C", speed=1e300, duration=0.1)
    for speed, duration in ((20.0, 1e4), (ROAD_MAX_SPEED, 1e4)):
        t0 = time.perf_counter()
        road = make_road("iso8608", road_class="C", speed=speed, duration=duration)
        assert time.perf_counter() - t0 < 1.0
        assert road.params["harmonics"] <= MAX_HARMONICS
    road = make_road("iso8608", road_class="C", speed=20.0, duration=1e4)
    dn = road.params["dn"]
    assert road.params["repeat_length"] == pytest.approx(1.0 / dn)
    lo, hi = road.params["band"]
    n = np.arange(math.ceil(lo / dn), math.floor(hi / dn) + 1) * dn
    target = float(np.sum(iso8608_psd("C", n)) * dn)  # sum G_d(n_i) dn, the variance
    # over exactly one repeat length the sample variance of the harmonics is exact
    period = 1.0 / dn / 20.0
    t = np.arange(20_000) * (period / 20_000)
    z, _ = road(t)
    assert np.mean(z**2) == pytest.approx(target, rel=1e-6)
    assert target == pytest.approx(256e-6 * 0.01 * (1 / lo - 1 / hi), rel=0.05)


def test_ride_refuses_more_rows_than_it_can_keep(capsys, monkeypatch):
    """More than MAX_ROWS recorded rows is refused before any work (exit 2), limit in --help.

    "Before any work": no model is loaded (:func:`no_model_loaded`; not a clock).
    """
    with monkeypatch.context() as m:
        _fail_on_model_load(m)
        code, _, err = cli(capsys, ["ride", "macpherson", "--road", "flat", "--duration", "2e4"])
    assert code == 2 and "1e+07" in err
    # --every makes the same duration acceptable to the limit check
    assert ride_sim.check_ride_times(2e4, 1e-3, every=2) == 2 * 10**7
    with pytest.raises(SystemExit):
        main(["ride", "--help"])
    assert "1e+07 recorded rows" in capsys.readouterr().out


def test_ride_series_keep_every_row_when_the_trajectory_is_thinned(capsys, monkeypatch, tmp_path):
    """The ride's CSV has every recorded row and the same values however the trajectory is thinned.

    The driver keeps at most KEEP_ROWS rows of its trajectory; the series come from
    every row: with KEEP_ROWS = 16 the 0.2 s CSV still has 201 rows at t = k dt and
    equals the unthinned run's CSV exactly.
    """
    argv = ["ride", "macpherson", "--road", "bump", "--height", "0.03", "--length", "0.5",
            "--speed", "10", "--duration", "0.2", "--dt", "1e-3", "--csv"]  # fmt: skip
    assert cli(capsys, [*argv, str(tmp_path / "a.csv")])[0] == 0
    monkeypatch.setattr(ride_sim, "KEEP_ROWS", 16)
    assert cli(capsys, [*argv, str(tmp_path / "b.csv")])[0] == 0
    a = list(csv.reader((tmp_path / "a.csv").open()))
    b = list(csv.reader((tmp_path / "b.csv").open()))
    assert len(b) == 1 + 201 and a == b
    t = np.array([float(r[0]) for r in b[1:]])
    assert np.allclose(t, np.arange(201) * 1e-3, atol=1e-12)


def test_ride_ctrl_c_stops_at_the_chunk_it_arrives_in(capsys, monkeypatch):
    """SIGINT during a long ride: exit 1, one line "interrupted at t = ..." naming that chunk.

    The signal is sent from inside the run, as its first chunks are recorded (a timer
    thread sent it after 1 s of wall, and a clock bounded the exit: on a loaded machine
    both were luck).  The loop polls it before the next chunk, so the run ends at the
    time of the last chunk recorded when it came, no step later; how long a chunk lasts
    is the chunk rule's (test_runtime.py, without a clock).
    """
    from pinsusp.dynamics import integrators

    real, sent = integrators.Recorder.add, {}

    def add(self, times, states):
        ok = real(self, times, states)
        if self.rows_total > 1 and not sent:
            sent["t"] = float(times[-1])
            os.kill(os.getpid(), signal.SIGINT)
        return ok

    monkeypatch.setattr(integrators.Recorder, "add", add)
    argv = ["ride", "macpherson", "--road", "iso8608", "--class", "C", "--speed", "20",
            "--duration", "1e4", "--dt", "1e-3"]  # fmt: skip
    code, _, err = cli(capsys, argv)
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert sent["t"] > 0 and f"interrupted at t = {sent['t']:.6g} s (Ctrl-C)" in err, err


def test_ride_progress_bar_follows_json_and_tty(capsys, monkeypatch):
    """Ride asks the driver for a progress bar exactly when stderr is a tty and not --json."""
    seen = []
    real = ride_sim.run

    def spy(*args, **kwargs):
        seen.append(kwargs.get("progress"))
        return real(*args, **kwargs)

    monkeypatch.setattr(ride_sim, "run", spy)
    argv = ["ride", "macpherson", "--road", "flat", "--duration", "0.01"]
    monkeypatch.setattr("sys.stderr.isatty", lambda: True, raising=False)
    assert cli(capsys, argv)[0] == 0
    assert cli(capsys, [*argv, "--json"])[0] == 0
    monkeypatch.setattr("sys.stderr.isatty", lambda: False, raising=False)
    assert cli(capsys, argv)[0] == 0
    assert seen == [True, False, False]


@pytest.mark.parametrize(
    "extra",
    [["--sprung-mass", "1e300"], ["--stop-rate", "1e300", "--bump-stop", "0.5"]],
    ids=["huge-sprung-mass", "huge-stop-rate"],
)
@pytest.mark.parametrize("command", ["modes", "frf", "ride"])
def test_no_rig_equilibrium_is_one_line(capsys, command, extra):
    """No rig equilibrium is one line, exit 2 (was LinAlgError, or a TypeError building it)."""
    argv = [command, "macpherson", *extra] + (["--road", "flat"] if command == "ride" else [])
    code, _, err = cli(capsys, argv)
    assert code == 2 and "no static equilibrium of the rig" in err


def test_rig_equilibrium_error_names_the_point():
    """UnreachableError of the rig carries (s, y) (it was constructed without them)."""
    from pinsusp.model.suspension import load

    rig = build_rig(load("macpherson"), RigParameters(sprung_mass=1e300))
    with pytest.raises(UnreachableError) as exc:
        rig_equilibrium(rig)
    assert exc.value.s == 0.0 and np.isfinite(exc.value.y)


@pytest.mark.parametrize(
    "argv",
    [
        ["frf", "macpherson", "--points", "100001"],
        ["frf", "macpherson", "--fmax", "1e300"],
        ["frf", "macpherson", "--fmin", "1e-300"],
        ["compliance", BUSHED, "--load", "fy", "--points", "100000000"],
        ["compliance", BUSHED, "--load", "fy", "--points", "10001"],
        ["kc", "macpherson", "--steps", "10001"],
    ],
)
@pytest.mark.usefixtures("no_model_loaded")
def test_point_counts_and_frequencies_are_bounded(capsys, argv):
    """Point counts and frequencies beyond the stated limits: exit 2 before any work.

    (1e8 compliance points was a MemoryError; 1e5 K&C or compliance points ran
    30-80 s without a progress bar: the limit is now 1e4, about 8 s at most.)
    "Before any work": no model is loaded (a clock bound, < 0.5 s, was luck on a
    loaded machine).
    """
    code, _, err = cli(capsys, argv)
    assert code == 2 and err.startswith("pinsusp: error:")


@pytest.mark.parametrize(
    "argv",
    [
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--csv", ""],
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--plots", ""],
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--html", ""],
        ["frf", "macpherson", "--csv", ""],
        ["frf", "macpherson", "--plots", ""],
        ["compliance", BUSHED, "--csv", ""],
        ["compliance", BUSHED, "--plots", ""],
        ["kc", "macpherson", "--csv", ""],
        ["kc", "macpherson", "--plots", ""],
    ],
)
def test_empty_output_path_is_an_error(capsys, argv):
    """An empty output path is refused (exit 2, "output path is empty"), not silently ignored."""
    code, out, err = cli(capsys, argv)
    assert code == 2 and "output path is empty" in err and out == ""


@pytest.mark.parametrize(
    "argv",
    [
        ["kc", "macpherson", "--fy", "-1e3", "--steps", "5", "--json"],
        ["kc", "macpherson", "--travel", "-5e-2", "5e-2", "--steps", "5", "--json"],
        ["compliance", BUSHED, "--load", "fy", "--range", "-1e3", "1e3", "--points", "3", "--json"],
        ["export", "macpherson", "--solref", "-1e5", "-1e2", "--json"],
        ["modes", "macpherson", "--rack-position", "-1e-2", "--json"],
    ],
)
def test_negative_numbers_in_exponent_form_are_values(capsys, tmp_path, argv):
    """``-1e3`` after an option is a value (argparse took it for an option: "expected ...")."""
    if argv[0] == "export":
        argv = [*argv, "--out", str(tmp_path / "m.xml")]
    code, _, err = cli(capsys, argv)
    assert code == 0, err


@pytest.mark.parametrize(
    "argv",
    [
        [
            "ride",
            "macpherson",
            "--road",
            "bump",
            "--height",
            "1e300",
            "--length",
            "0.5",
            "--speed",
            "10",
            "--duration",
            "0.2",
        ],
        ["ride", "macpherson", "--road", "flat", "--duration", "0.05", "--tyre-damping", "1e300"],
        [
            "ride",
            "macpherson",
            "--road",
            "iso8608",
            "--class",
            "C",
            "--speed",
            "1e300",
            "--duration",
            "0.05",
        ],
        ["compliance", BUSHED, "--rack", "1e300"],
        ["kc", BUSHED, "--fy", "1e300"],
        ["modes", "macpherson", "--sprung-mass", "1e300"],
    ],
)
def test_overflow_is_one_line_without_warnings(capsys, argv):
    """Absurd magnitudes end as one error line (exit 1 or 2), never as RuntimeWarnings on stderr."""
    code, _, err = cli(capsys, argv)
    assert code in (1, 2) and err.startswith("pinsusp: error:")


def test_rig_table_is_accepted_by_every_command(capsys, tmp_path):
    """A hardpoint file with a [rig] table (read by ride) loads in kc and export too."""
    src = (ROOT / "models" / "macpherson.toml").read_text(encoding="utf-8")
    p = tmp_path / "mps_rig.toml"
    p.write_text(src + "\n[rig]\nsprung_mass = 500.0\n", encoding="utf-8")
    assert cli(capsys, ["kc", str(p), "--steps", "5", "--json"])[0] == 0
    assert cli(capsys, ["export", str(p), "--out", str(tmp_path / "m.xml")])[0] == 0
    code, out, _ = cli(capsys, ["modes", str(p), "--json"])
    assert code == 0 and '"sprung_mass": 500.0' in out


def test_csv_road_error_names_the_real_option(capsys):
    """The csv road without a file names ``--profile`` (it named a non-existent --csv-profile)."""
    code, _, err = cli(capsys, ["ride", "macpherson", "--road", "csv"])
    assert code == 2 and "--profile" in err and "--csv-profile" not in err


def test_frf_at_an_exact_undamped_resonance_is_infinite_not_a_crash():
    """A singular dynamic stiffness at one frequency gives inf there (was LinAlgError).

    Undamped, with K replaced by w^2 M at f = 2 Hz, K - w^2 M is zero there: that
    response is not finite, the one at 1 Hz is.
    """
    from pinsusp.model.suspension import load
    from pinsusp.ride.linear import frf, linearise

    rig = build_rig(load("macpherson"), RigParameters(tyre_damping=0.0))
    lin = linearise(rig, damper=False)
    w = 2 * np.pi * 2.0
    lin_s = dataclasses.replace(lin, K=lin.M * w**2, C=np.zeros_like(lin.C))
    resp = frf(lin_s, np.array([1.0, 2.0]))
    assert np.all(np.isfinite(resp["coordinates"][0]))
    assert not np.all(np.isfinite(resp["coordinates"][1]))


def test_failed_ride_says_when(capsys):
    """A ride that fails inside the driver without a time (a lost-rank Jacobian) names the time.

    The report's tyre (two-way, 8e4 N s/m) on a 500 Hz road of 1 m (the largest road height,
    pinsusp.limits.ROAD_MAX_HEIGHT; 10 steps a period at the default 0.2 ms): its damper force
    ct z_r' (2.5e8 N) breaks the linkage (measured: at t = 0.0008 s, the loop-closure Jacobian
    lost rank; the rig's default, a one-sided tyre of 500 N s/m, rides it out).
    """
    code, _, err = cli(capsys, ["ride", "macpherson", "--road", "sine", "--amplitude", "1",
                                "--frequency", "500", "--duration", "0.05", "--tyre", "bilateral",
                                "--tyre-damping", "80000"])  # fmt: skip
    assert code == 1 and "t = " in err


@pytest.mark.parametrize(
    ("old", "new", "shown"),
    [
        ("damping = [300.0, 300.0, 100.0, 1.0, 1.0, 0.1]",
         "damping = [-300.0, 300.0, 100.0, 1.0, 1.0, 0.1]", "got -300.0"),
        ("stiffness = [3.0e6, 3.0e6, 5.0e5, 500.0, 500.0, 50.0]",
         "stiffness = [0.0, 3.0e6, 5.0e5, 500.0, 500.0, 50.0]", "got 0.0"),
    ],
)  # fmt: skip
def test_bushing_errors_print_plain_numbers(capsys, tmp_path, old, new, shown):
    """A bad bushing rate is named as a plain number ("got -300.0", not "np.float64(-300.0)")."""
    src = Path(BUSHED).read_text(encoding="utf-8")
    assert old in src
    p = tmp_path / "bad_bushing.toml"
    p.write_text(src.replace(old, new, 1), encoding="utf-8")
    code, _, err = cli(capsys, ["compliance", str(p), "--load", "fy", "--points", "3"])
    assert code == 2 and shown in err and "np.float64" not in err


def test_ride_plot_rows_keep_every_peak():
    """Thinned plot rows keep, bucket by bucket, the min and max of every series.

    2e6 rows of a noisy signal with one spike: at most ~MAX_PLOT_ROWS rows plotted, the
    global extremes of both series and the spike among them; short runs unchanged.
    """
    from pinsusp.viz.ride_plots import MAX_PLOT_ROWS, plot_rows

    rng = np.random.default_rng(0)
    n = 2_000_000
    t = np.arange(n) * 1e-3
    a = rng.standard_normal(n)
    b = np.sin(t)
    a[1_234_567] = 50.0
    tt, ss = plot_rows(t, {"a": a, "b": b})
    assert len(tt) <= 1.1 * MAX_PLOT_ROWS
    assert ss["a"].max() == 50.0 and ss["a"].min() == a.min()
    assert ss["b"].max() == b.max() and ss["b"].min() == b.min()
    assert tt[0] == t[0] and tt[-1] == t[-1] and np.all(np.diff(tt) > 0)
    t2, _ = plot_rows(t[:100], {"a": a[:100]})
    assert np.array_equal(t2, t[:100])


def test_ride_help_limits_are_the_enforced_ones(capsys):
    """The limits ``ride --help`` states are the ones the ride enforces (pinsusp.limits')."""
    with pytest.raises(SystemExit):
        main(["ride", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"at most {MAX_HARMONICS} harmonics" in text
    assert f"{ride_sim.MAX_ROWS:.0e} recorded rows" in text


@pytest.fixture()
def special_inputs(tmp_path):
    """A FIFO named like a hardpoint file and a road profile, /dev/zero, a folder."""
    fifo_toml = tmp_path / "corner.toml"
    os.mkfifo(fifo_toml)
    fifo_csv = tmp_path / "road.csv"
    os.mkfifo(fifo_csv)
    folder = tmp_path / "dir.toml"
    folder.mkdir()
    return {"fifo_toml": str(fifo_toml), "fifo_csv": str(fifo_csv), "zero": "/dev/zero",
            "dir": str(folder)}  # fmt: skip


def _alarm(signum, frame):
    raise TimeoutError("the read blocked")


@pytest.mark.parametrize(
    ("argv", "key"),
    [
        (["ride", "macpherson", "--road", "csv", "--duration", "0.01", "--profile"], "fifo_csv"),
        (["ride", "macpherson", "--road", "csv", "--duration", "0.01", "--profile"], "zero"),
        (["ride", "macpherson", "--road", "csv", "--duration", "0.01", "--profile"], "dir"),
        (["modes"], "fifo_toml"),
        (["kc"], "fifo_toml"),
        (["compliance"], "fifo_toml"),
        (["info"], "fifo_toml"),
        (["frf"], "dir"),
    ],
)
def test_special_input_files_are_refused_not_read(capsys, special_inputs, argv, key):
    """A FIFO (a read blocks forever), /dev/zero (never ends) or a folder as an input: exit 2.

    The hardpoint reader and the road profile reader refuse non-regular files before
    opening them (within 10 s here; the run hung before).
    """
    path = special_inputs[key]
    argv = [*argv, path] if argv[0] == "ride" else [argv[0], path]
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(10)
    try:
        code, _, err = cli(capsys, argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    assert code == 2 and err.startswith("pinsusp: error:"), err


@pytest.mark.parametrize(
    "argv",
    [
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--csv", "{p}",
         "--plots", "{p}"],
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--csv", "{p}",
         "--html", "{p}"],
        ["frf", "macpherson", "--points", "5", "--csv", "{p}", "--plots", "{p}"],
        ["kc", "macpherson", "--steps", "5", "--csv", "{p}", "--plots", "{p}"],
        ["compliance", BUSHED, "--points", "3", "--csv", "{p}", "--plots", "{p}"],
    ],
)  # fmt: skip
def test_two_outputs_at_one_path_are_refused_first(capsys, tmp_path, argv):
    """--csv and --plots (or --html) at one path: exit 2 before any work, nothing created.

    (The plots folder was created first, the run done, then the CSV failed on the folder.)
    """
    p = str(tmp_path / "out")
    code, _, err = cli(capsys, [a.replace("{p}", p) for a in argv])
    assert code == 2 and "the same path" in err
    assert not os.path.exists(p)


def test_zero_dead_length_builds_without_parser_noise(tmp_path, capfd):
    """A hardpoint file with spring.dead_length = 0 loads with nothing on stderr.

    The zero-length rod segment once became a NaN URDF visual, which urdfdom
    reported on file descriptor 2 (several lines, outside Python's sys.stderr);
    ``capfd`` reads the descriptors, so such output fails this test.
    """
    import json
    import tomllib

    from pinsusp.cli import main

    doc = tomllib.loads((ROOT / "models" / "macpherson.toml").read_text(encoding="utf-8"))
    doc.pop("report_model", None)
    doc["spring"]["dead_length"] = 0.0
    path = tmp_path / "zero_l7.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["info", str(path), "--json"]) == 0
    cap = capfd.readouterr()
    assert cap.err == "", cap.err
    assert json.loads(cap.out)["mobility"] == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["optimise", "macpherson", "--vary", "tie_rod_inner.z=-1:1mm",
         "--target", "bump_steer=0@-50:50", "--steps", "100000000"],
        ["study", "macpherson", "--samples", "4", "--tolerance", "all=±0.5mm",
         "--steps", "100000", "--serial"],
        ["sensitivity", "macpherson", "--steps", "20000"],
    ],
)  # fmt: skip
def test_sweep_point_bound_holds_on_every_command(tmp_path, capfd, argv):
    """Every command that sweeps K&C refuses more than MAX_POINTS points before any work.

    The bound lives in the library (pinsusp.analysis.kc.check_sweep_settings, also run by
    the study's settings), so optimise (which once died of a 36 GB allocation), study
    (whose samples all failed, exit 0) and sensitivity say it on one line, exit 2, and
    write nothing (the CLI and the library read the one bound, pinsusp.limits.KC_MAX_POINTS).
    """
    from pinsusp.cli import main

    out = tmp_path / "out"
    extra = ["--out", str(out)] if argv[0] == "study" else []
    extra += ["--output", str(tmp_path / "x.toml")] if argv[0] == "optimise" else []
    assert main([*argv, *extra]) == 2
    err = capfd.readouterr().err.strip()
    assert "\n" not in err and "at most 10000 points per sweep" in err, err
    assert not out.exists() and not (tmp_path / "x.toml").exists()
