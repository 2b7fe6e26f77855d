"""Travel stops on a damper's own line, and the ride's ``stop_force`` column.

The corner is models/double_wishbone_separate_damper.toml: the coil spring on the spring
leg's slide, the damper on its own line (``[damper]`` ``top`` chassis, ``bottom`` lower
arm).  ``Stops(line="damper")`` (``[rig] stops_on = "damper"``, ``--stops-on damper``)
puts the stops on that line: a :class:`pinsusp.model.elements.FrameStop` between the
damper's two points whose length is the damper's, eye to eye.  The stop law written out
below (k (L_bump - L)^2 in bump, -k (L - L_rebound)^2 in rebound) and the damper length
from the recorded states are the test's own, not the package's record pass.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from stop_ride import bump_ride, bump_rides

import pinsusp
from pinsusp import native
from pinsusp.errors import InputError
from pinsusp.model.elements import FrameStop, JointStop
from pinsusp.model.forces import force_model
from pinsusp.ride.forces import Stops
from pinsusp.ride.linear import linearise
from pinsusp.ride.rig import build_rig
from pinsusp.ride.simulate import KEEP_ROWS

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "models" / "double_wishbone_separate_damper.toml"
#: The file's [damper] top and bottom (ISO, m).
TOP, BOTTOM = np.array([-0.07, 0.15, 0.48]), np.array([-0.06, 0.33, 0.08])
RATE = 1e8

needs_native = pytest.mark.skipif(not native.available(), reason="C++ extension not built")


def law(length: float, bump: float | None, rebound: float | None) -> float:
    """The stops' force (N, + pushing the eyes apart) at length L: the test's own law."""
    if bump is not None and length < bump:
        return RATE * (bump - length) ** 2
    if rebound is not None and length > rebound:
        return -RATE * (length - rebound) ** 2
    return 0.0


def damper_length(rig, q: np.ndarray) -> float:
    """|bottom - top| of the damper's eyes at configuration q (FrameStop.length's points)."""
    stop = Stops(bump_length=1.0, line="damper").on(rig.fm)
    model = rig.susp.model
    return stop.length(model, model.createData(), q)


@pytest.fixture(scope="module")
def rig():
    """The separate-damper corner on the post rig."""
    return build_rig(pinsusp.load(str(FILE)))


def test_the_stops_go_on_the_damper_line(rig):
    """``line="damper"`` gives a FrameStop on the damper's eyes, offset 0, law JointStop's.

    Its length at the design pose (q neutral) is |top - bottom| of the file to 1e-12 m
    (points carried through the joints' placements: rounding only); the spring's stops
    on this corner stay the slide's JointStop.
    """
    import pinocchio as pin

    stop = Stops(bump_length=0.44, rebound_length=0.47, rate=RATE, line="damper").on(rig.fm)
    assert isinstance(stop, FrameStop) and stop.length_offset == 0.0
    design = damper_length(rig, pin.neutral(rig.susp.model))
    assert abs(design - float(np.linalg.norm(TOP - BOTTOM))) < 1e-12
    for length in (0.43, 0.45, 0.48):
        assert stop.force_at_length(length) == pytest.approx(law(length, 0.44, 0.47), rel=1e-15)
    assert isinstance(Stops(bump_length=0.1).on(rig.fm), JointStop)


def test_no_damper_line_is_refused(cli):
    """Stops on a damper line a corner lacks, or on an unknown line: one line, exit 2."""
    plain = force_model(pinsusp.load("double_wishbone"))
    with pytest.raises(InputError, match="no damper on its own line"):
        Stops(bump_length=0.1, line="damper").on(plain)
    with pytest.raises(InputError, match="'eye'"):
        Stops(bump_length=0.1, line="eye")
    plain_file = ROOT / "models" / "double_wishbone.toml"
    run = cli("ride", plain_file, "--road", "step", "--height", "0.01", "--duration", "0.01",
              "--bump-stop", "0.1", "--stops-on", "damper")  # fmt: skip
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.count("\n") == 1 and "no damper on its own line" in run.stderr, run.stderr


@pytest.fixture(scope="module")
def rides(rig):
    """The bump ride without stops, with the damper line's (C++ loop where built, Python).

    The bump stop 4 mm below the static damper length, the rebound stop 30 mm above.
    """
    static = damper_length(rig, linearise(rig).equilibrium.q)
    stops = Stops(bump_length=static - 0.004, rebound_length=static + 0.03, rate=RATE,
                  line="damper")  # fmt: skip
    out = bump_rides(rig, stops)
    return stops, out


def test_stop_force_is_the_law_on_the_recorded_damper_length(rig, rides):
    """stop_force = k (L_bump - L)^2 at every recorded row, L the damper's eyes' distance.

    Both loops.  The column and this evaluation see the same recorded state, so they
    differ by the rounding of L (~1e-16 m) times the law's slope 2 k d (<= 2e6 N/m here):
    ~1e-9 N; asserted 1e-9 of the peak (7e-6 N at 6.8 kN).  The stop is hit (peak above
    1 kN, measured 6.80 kN), zero exactly wherever L is between the stops, and the
    summary's ``peak_stop_force`` is the column's extremes.
    """
    stops, out = rides
    nq = rig.susp.model.nq
    for key in ("native", "python"):
        res = out[key]
        states = res.trajectory.states
        assert len(states) == len(res.t) <= KEEP_ROWS  # every row kept: the column's rows
        lengths = np.array([damper_length(rig, x[:nq]) for x in states])
        want = np.array([law(x, stops.bump_length, stops.rebound_length) for x in lengths])
        col = res.series["stop_force"]
        peak = float(np.max(col))
        assert peak > 1e3, (key, peak)
        np.testing.assert_allclose(col, want, rtol=0, atol=1e-9 * peak, err_msg=key)
        free = (lengths > stops.bump_length) & (lengths < stops.rebound_length)
        assert np.count_nonzero(free) > len(free) // 2 and np.all(col[free] == 0.0), key
        ps = res.metrics["peak_stop_force"]
        assert ps["bump"] == peak and ps["rebound"] == min(float(np.min(col)), 0.0), key
    assert not np.any(out["free"].series["stop_force"])
    assert out["free"].metrics["peak_stop_force"] == {"bump": 0.0, "rebound": 0.0}


def test_the_damper_stop_holds_the_wheel_and_keeps_the_energy_balance(rides):
    """The stop takes the bump: the largest bump travel falls; energy closes on both loops.

    The stop (up to kN on a line with a motion ratio ~0.7) holds the wheel: the largest
    travel over the bump is at least 1 mm below the run without stops (measured: see
    docs/ride.md).  The energy balance (its potential k d^3 / 3 in H) closes to 1e-5 of
    its scale, tests/test_line_stops.py's bound (RK4 at h = 1 ms over the stiff stop).
    """
    _, out = rides
    top = {k: float(np.max(r.series["travel"])) for k, r in out.items()}
    assert top["python"] < top["free"] - 1e-3, top
    for key in ("native", "python"):
        assert out[key].metrics["energy_balance"]["relative"] < 1e-5, key


@needs_native
def test_the_native_ride_equals_the_python_ride(rides):
    """C++ == Python: states to 1e-10 (m, m/s, J), the stop_force column to 1e-7 of its peak.

    The same RK4 steps on the same element arithmetic differ by rounding (measured ~1e-13,
    docs/ride.md), grown through the stiff stop; 1e-10 is tests/test_line_stops.py's bound.
    A state error of 1e-10 m moves the force by at most 2 k d x 1e-10 ~ 2e-4 N = 3e-8 of
    the 6.8 kN peak: asserted 1e-7 of it.
    """
    _, out = rides
    a, b = out["native"], out["python"]
    assert a.settings["loop"] == "native" and b.settings["loop"] == "python"
    np.testing.assert_allclose(a.trajectory.states, b.trajectory.states, rtol=0, atol=1e-10)
    peak = float(np.max(np.abs(b.series["stop_force"])))
    np.testing.assert_allclose(a.series["stop_force"], b.series["stop_force"], rtol=0,
                               atol=1e-7 * peak)  # fmt: skip


def test_the_slide_stop_column_is_the_law_on_the_spring_length(rig, monkeypatch):
    """The spring's stops on this corner (the leg's slide): stop_force = law(q_slide + offset).

    The C++ loop (Python where it is not built), 0.25 s over the bump with the bump stop
    4 mm below the static coil spring length: the column is the test's law on L =
    spring_offset + q_slide of every row to 1e-9 of its peak (rounding of L, as above).
    """
    fm = rig.fm
    q0 = linearise(rig).equilibrium.q
    static = fm.spring_offset + q0[fm.slide_index]
    stops = Stops(bump_length=static - 0.004, rate=RATE)
    res = bump_ride(rig, stops, monkeypatch, True)
    lengths = fm.spring_offset + res.trajectory.states[:, fm.slide_index]
    want = np.array([law(x, stops.bump_length, None) for x in lengths])
    peak = float(np.max(res.series["stop_force"]))
    assert peak > 1e3 and math.isfinite(peak)
    np.testing.assert_allclose(res.series["stop_force"], want, rtol=0, atol=1e-9 * peak)


def test_the_files_stops_on_key_and_the_csv_column(cli_json, tmp_path):
    """``[rig] stops_on = "damper"`` puts the file's stops on the damper; the CSV has the column.

    The run names the line in its settings, its summary's peak bump-stop force is above
    1 kN, and the CSV's ``stop_force`` column's largest value is that peak (to 1e-9 of it:
    the CSV's repr round-trips a float exactly, the bound covers a text rounding).  A
    ``stops_on`` outside spring/damper is one line, exit 2.
    """
    text = FILE.read_text("utf-8")
    rig_file = tmp_path / "damper_stops.toml"
    rig_file.write_text(text + '\n[rig]\nbump_stop_length = 0.450\nstops_on = "damper"\n',
                        "utf-8")  # fmt: skip
    csv_path = tmp_path / "ride.csv"
    out = cli_json("ride", str(rig_file), "--road", "bump", "--height", "0.04", "--length",
                   "0.5", "--speed", "10", "--t0", "0.05", "--duration", "0.25", "--csv",
                   str(csv_path))  # fmt: skip
    assert out["settings"]["stops"]["line"] == "damper"
    peak = out["metrics"]["peak_stop_force"]["bump"]
    assert peak > 1e3
    header = csv_path.read_text("utf-8").splitlines()[0].split(",")
    col = np.loadtxt(csv_path, delimiter=",", skiprows=1)[:, header.index("stop_force")]
    assert abs(float(np.max(col)) - peak) <= 1e-9 * peak


def test_a_bad_stops_on_key_is_one_line(cli, tmp_path):
    """``[rig] stops_on = "eye"``: one stderr line naming the key and the value, exit 2."""
    bad = tmp_path / "bad.toml"
    bad.write_text(FILE.read_text("utf-8") + '\n[rig]\nstops_on = "eye"\n', "utf-8")
    run = cli("ride", bad, "--road", "step", "--height", "0.01", "--duration", "0.01")
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.count("\n") == 1 and "rig.stops_on" in run.stderr and "'eye'" in run.stderr
