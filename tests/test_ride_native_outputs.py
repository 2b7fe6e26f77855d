"""Every output of a ride run is the same from the C++ RK4 loop and the Python loop.

For both suspensions, the bilateral and the unilateral tyre, with and without travel
stops, over a bump that lifts the wheel off (and, with the stops, drives the spring onto
them): every CSV column, every number of the ``pinsusp ride --json`` payload (settings,
metrics with the lift-off time, duration and events, the energy terms), and every
recorded state.  Tolerances: states 1e-10 (absolute, SI; the works W_damp, W_road and the clock
1e-10 + 1e-12 of their size, see WORK_RTOL), every JSON number
rtol 1e-7 + atol 1e-12 (SI), every CSV column 1e-10 of its peak; the lift-off metrics
by :func:`loop_agreement.assert_same_lift_off` (exactly where no row's tyre force or
deflection is within the loops' 1e-10 state difference of the threshold, which decides
"off"; row times come from the step number in both loops, so they are equal).
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from loop_agreement import assert_same_lift_off

import pinsusp
from pinsusp import native
from pinsusp.ride.export import write_ride_csv
from pinsusp.ride.forces import Stops
from pinsusp.ride.linear import linearise
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride
from pinsusp.ride.text import rig_payload

pytestmark = pytest.mark.skipif(not native.available(), reason="C++ extension not built")

MODELS = ("macpherson", "double_wishbone")
TYRES = ("bilateral", "unilateral")
STATE_ATOL = 1e-10
#: The accumulated works (W_damp, W_road, J) of the states, relative: the landing split puts
#: a landing at the root of the tyre deflection, so rounding differences of the two loops'
#: kinematics (about 1e-15 m) shift it by about 5e-16 s, and the work integral just after
#: it by P x 5e-16 s: 3.4e-10 J of 4936 J after the MPS's 100 mm bump landing with stops
#: (P about 5.5e5 W, the report's tyre damper); the state moves by 5e-12.
WORK_RTOL = 1e-12
JSON_RTOL, JSON_ATOL = 1e-7, 1e-12
CSV_RTOL_OF_PEAK = 1e-10
#: Numbers that are measured, not computed: wall times and the speed ratio.
UNTIMED = ("speed",)


def _stops(rig, lin) -> Stops:
    """Stops 10 mm either side of the static spring length (the bump reaches them)."""
    length = rig.fm.slide_design - rig.fm.l7 + lin.equilibrium.q[rig.fm.slide_index]
    return Stops(bump_length=length - 0.01, rebound_length=length + 0.01, rate=1e8)


def _run_both(monkeypatch, model, tyre, with_stops, road, duration, dt=None, damper=True,
              tyre_damping=None):  # fmt: skip
    rig = build_rig(pinsusp.load(model), RigParameters(tyre_damping=tyre_damping))
    lin = linearise(rig, damper=damper)
    stops = _stops(rig, lin) if with_stops else None
    out = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", flag)
        out[flag] = ride(rig, road, duration=duration, dt=dt, tyre=tyre, stops=stops,
                         damper=damper, lin=lin)  # fmt: skip
    return out["1"], out["0"], rig, stops


def _numbers(obj, prefix=""):
    """(path, value) of every number in a JSON-ready object (speed figures left out)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k not in UNTIMED and k != "loop":
                yield from _numbers(v, f"{prefix}.{k}")
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{prefix}[{i}]")
    elif isinstance(obj, bool) or obj is None or isinstance(obj, str):
        yield prefix, obj
    else:
        yield prefix, float(obj)


def _payload(res) -> dict:
    """The numbers of ``pinsusp ride --json`` (cli/ride.py's payload, without files)."""
    return {**rig_payload(res.linear.rig, res.linear), "settings": res.settings,
            "metrics": res.metrics}  # fmt: skip


def _csv(res, path) -> tuple[list[str], np.ndarray]:
    write_ride_csv(res, path)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def _assert_same_outputs(nat, py, tmp_path):
    assert (nat.settings["loop"], py.settings["loop"]) == ("native", "python")
    assert nat.trajectory.states.shape == py.trajectory.states.shape
    sn, sp = nat.trajectory.states, py.trajectory.states
    np.testing.assert_allclose(sn[:, :-3], sp[:, :-3], rtol=0, atol=STATE_ATOL)
    np.testing.assert_allclose(sn[:, -3:], sp[:, -3:], rtol=WORK_RTOL, atol=STATE_ATOL)
    a, b = dict(_numbers(_payload(nat))), dict(_numbers(_payload(py)))
    assert a.keys() == b.keys()
    for key, vb in b.items():
        va = a[key]
        if key.startswith(".metrics.lift_off.") and key != ".metrics.lift_off.meaning":
            continue  # decided by a float threshold: assert_same_lift_off below
        if not isinstance(vb, float):
            assert va == vb, key  # strings, flags, None: the same settings
        elif math.isnan(vb):
            assert math.isnan(va), key
        else:
            assert abs(va - vb) <= JSON_RTOL * abs(vb) + JSON_ATOL, (key, va, vb)
    assert_same_lift_off(nat, py, STATE_ATOL)
    head_n, rows_n = _csv(nat, tmp_path / "native.csv")
    head_p, rows_p = _csv(py, tmp_path / "python.csv")
    assert head_n == head_p and rows_n.shape == rows_p.shape
    for j, name in enumerate(head_p):
        peak = max(1.0, float(np.max(np.abs(rows_p[:, j]))))
        np.testing.assert_allclose(rows_n[:, j], rows_p[:, j], rtol=0,
                                   atol=CSV_RTOL_OF_PEAK * peak, err_msg=name)  # fmt: skip


def _bump():
    return make_road("bump", height=0.05, length=0.5, speed=10, t0=0.05)


#: The bump ride's tyre damper (N s/m): the report's MPS value, with which the 50 mm bump
#: lifts the unilateral tyre off and makes the bilateral one pull (with the ride's default
#: tyre damping the MPS wheel stays on this bump).
BUMP_TYRE_DAMPING = 80_000.0


@pytest.mark.parametrize("with_stops", [False, True], ids=["no-stops", "stops"])
@pytest.mark.parametrize("tyre", TYRES)
@pytest.mark.parametrize("model", MODELS)
def test_every_output_of_a_bump_ride_is_the_python_loops(model, tyre, with_stops,
                                                         monkeypatch, tmp_path):  # fmt: skip
    """Every CSV column and JSON number of a 0.3 s bump ride agree between the loops.

    At the default step.  The 50 mm bump lifts the wheel off (unilateral: lift-off
    duration > 0; bilateral: the tyre pulls) and, with stops 10 mm either side of the
    static spring length, drives the spring beyond a stop: so the one-sided branches of
    the C++ elements are exercised, and a wrong clip, dissipation or stop force would
    move the states by far more than 1e-10.
    """
    nat, py, rig, stops = _run_both(monkeypatch, model, tyre, with_stops, _bump(), 0.3,
                                    tyre_damping=BUMP_TYRE_DAMPING)  # fmt: skip
    _assert_same_outputs(nat, py, tmp_path)
    lo = py.metrics["lift_off"]
    assert lo["duration"] > 0.0 and lo["events"] >= 1  # the wheel left the road (or pulled)
    if with_stops:
        q = py.trajectory.states[:, rig.fm.slide_index]
        length = rig.fm.slide_design - rig.fm.l7 + q
        assert np.min(length) < stops.bump_length or np.max(length) > stops.rebound_length


#: (road, damper): without dampers only on the ISO road; over the 100 mm bump without
#: dampers or stops the DWB's linkage is thrown about at 60 rad/s and rounding grows 1e5-fold
#: within a second (a motion both loops follow only to about 1e-5).
ROADS = [("iso8608", True), ("iso8608", False), ("big-bump", True)]


@pytest.mark.slow
@pytest.mark.parametrize("with_stops", [False, True], ids=["no-stops", "stops"])
@pytest.mark.parametrize("tyre", TYRES)
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize(("kind", "damper"), ROADS, ids=["iso8608", "iso8608-no-damper",
                                                         "big-bump"])  # fmt: skip
def test_every_output_agrees_on_more_roads(kind, damper, model, tyre, with_stops,
                                           monkeypatch, tmp_path):  # fmt: skip
    """The same agreement over longer roads.

    2 s of an ISO 8608 class C road at 20 m/s (h = 1e-3 s, the benchmark's; dampers on
    and off) and a 100 mm x 1 m bump at 15 m/s (default step): a long road through the
    table and repeated lift-offs and stop contacts.
    """
    if kind == "iso8608":
        road, dt = make_road("iso8608", road_class="C", speed=20.0, duration=2.0), 1e-3
    else:
        road, dt = make_road("bump", height=0.1, length=1.0, speed=15, t0=0.05), None
    nat, py, _, _ = _run_both(monkeypatch, model, tyre, with_stops, road, 2.0, dt=dt,
                              damper=damper)  # fmt: skip
    _assert_same_outputs(nat, py, tmp_path)
