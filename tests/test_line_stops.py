"""Travel stops on a spring's own line: FrameStop, its kernel twin, and the ride that hits it.

The corner is models/pushrod_rocker.toml with its coil spring moved from the coil-over's
slide to its own line between the same two points (``[spring]`` ``top``/``bottom``,
chassis to rocker: tests/test_pushrod_rocker.py's line file), so the stops
(:class:`pinsusp.ride.forces.Stops`, lengths of the coil spring) act through
:class:`pinsusp.model.elements.FrameStop` on that line's length less l7.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from stop_ride import bump_rides

import pinsusp
from pinsusp import native
from pinsusp.model.elements import FrameStop, JointStop
from pinsusp.model.forces import force_model
from pinsusp.ride.forces import Stops
from pinsusp.ride.linear import linearise
from pinsusp.ride.rig import build_rig

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "models" / "pushrod_rocker.toml"
_MARKER = "dead_length = 0.12  # m: the coil-over's length that carries no spring\n"
_LINE = 'top = [-0.03, -0.15, 0.214]\nbottom = [-0.03, 0.02, 0.32]\nparts = ["chassis", "rocker"]\n'

needs_native = pytest.mark.skipif(not native.available(), reason="C++ extension not built")


@pytest.fixture(scope="module")
def line_file(tmp_path_factory) -> Path:
    """The pushrod corner with its spring on its own line (spring_top -> spring_lower)."""
    text = FILE.read_text("utf-8")
    assert _MARKER in text
    path = tmp_path_factory.mktemp("line_stops") / "pushrod_line.toml"
    path.write_text(text.replace(_MARKER, _MARKER + _LINE), "utf-8")
    return path


@pytest.fixture(scope="module")
def susp(line_file):
    """Its suspension."""
    return pinsusp.load(str(line_file))


@pytest.fixture(scope="module")
def stop(susp):
    """Stops 5 mm either side of the design spring length on the spring's line."""
    fm = force_model(susp)
    length = fm.spring_design_length
    return Stops(bump_length=length - 0.005, rebound_length=length + 0.005, rate=1e8).on(fm)


def _states(susp, rng, n):
    """Random (not closed) configurations about the design pose, the stop's both sides."""
    nv = susp.model.nv
    return [rng.uniform(-0.15, 0.15, nv) for _ in range(n)]


def test_the_stops_go_where_the_spring_is(susp, stop):
    """On a line spring the stops are a FrameStop whose length is the coil spring's.

    L = |p_b - p_a| - l7 equals ``spring_length_gradient``'s length and its gradient, at
    random states, to 1e-14 m (the same point arithmetic); on the slide spring they stay
    the JointStop of the slide (models/pushrod_rocker.toml as shipped).
    """
    assert isinstance(stop, FrameStop)
    fm = force_model(susp)
    data = susp.model.createData()
    for q in _states(susp, np.random.default_rng(1), 5):
        length, grad = stop.length_gradient(susp.model, data, q)
        ref, ref_grad = fm.spring_length_gradient(susp.model, data, q)
        assert abs(length - ref) < 1e-14
        np.testing.assert_allclose(grad, ref_grad, rtol=0, atol=1e-14)
    slide = force_model(pinsusp.load(str(FILE)))
    on_slide = Stops(bump_length=0.07, rebound_length=0.09).on(slide)
    assert isinstance(on_slide, JointStop) and on_slide.index == slide.slide_index


@needs_native
def test_python_stop_equals_the_kernels(susp, stop):
    """Python FrameStop == the kernel's frame_stop: tau and potential at 40 random states.

    Same law, same operations on Jacobians of the same forward pass (Python: the joint
    Jacobian shifted to the point; C++: the frame Jacobian, as FrameSpringDamper's twin),
    so rounding alone: a few eps of max |tau| (up to ~1e6 N here); asserted 1e-12 of it.
    Both stops and the free range are visited (counted), so a sign or side error fails.
    """
    joints, cuts = native._linkage(susp)
    fm = force_model(susp)
    kern = native._native.Kernel(
        joints, cuts, native.frame_spec(susp.model, fm.p8_frame),
        np.array(susp.model.gravity.linear), native._force_spec(fm.spring, fm.tyre()), True,
        0.0, 0.0, elements=[stop.native()],
    )  # fmt: skip
    data = susp.model.createData()
    seen = {"bump": 0, "rebound": 0, "free": 0}
    for q in _states(susp, np.random.default_rng(2), 40):
        tau = stop.force(susp.model, data, q)
        tau_c, power_c = kern.forces(q, np.zeros_like(q), 0.0, True)
        assert power_c == 0.0
        scale = max(float(np.max(np.abs(tau))), 1.0)
        np.testing.assert_allclose(tau_c, tau, rtol=0, atol=1e-12 * scale)
        v_py = stop.potential(susp.model, data, q)
        assert abs(kern.potential(q) - v_py) <= 1e-12 * max(abs(v_py), 1.0)
        length = stop.length(susp.model, data, q)
        seen["bump" if length < stop.bump else "rebound" if length > stop.rebound else "free"] += 1
    assert all(n > 0 for n in seen.values()), seen


def test_stop_force_is_minus_its_potential_gradient(susp, stop):
    """The stop's tau = -dV/dq, V = k d^3 / 3 (central differences, h = 1e-6 per coordinate).

    Truncation h^2 V''' / 6 with V''' ~ 2 k |dL/dq|^3 ~ 2e8 N/m^2: ~3e-5 N; rounding
    eps V / h ~ 1e-8 N; against |tau| of 1e2..1e6 N.  Asserted to 1e-6 of max |tau| (a
    missing Jacobian term or a wrong sign is O(1)); only states inside a stop count.
    """
    model, data = susp.model, susp.model.createData()
    h = 1e-6
    inside = 0
    for q in _states(susp, np.random.default_rng(4), 30):
        tau = stop.force(model, data, q)
        scale = float(np.max(np.abs(tau)))
        if scale == 0.0:
            continue
        inside += 1
        grad = np.zeros_like(q)
        for i in range(len(q)):
            dq = np.zeros_like(q)
            dq[i] = h
            grad[i] = (stop.potential(model, data, q + dq)
                       - stop.potential(model, data, q - dq)) / (2 * h)  # fmt: skip
        np.testing.assert_allclose(tau, -grad, rtol=0, atol=1e-6 * scale)
    assert inside >= 6


@pytest.fixture(scope="module")
def rides(susp):
    """The bump ride without stops, with them (C++ loop where built) and with them (Python)."""
    rig = build_rig(susp)
    eq = linearise(rig).equilibrium.q
    fm = rig.fm
    length = fm.spring_length_gradient(rig.susp.model, rig.susp.model.createData(), eq)[0]
    stops = Stops(bump_length=length - 0.004, rebound_length=length + 0.03, rate=1e8)
    out = bump_rides(rig, stops)
    return rig, stops, out


def test_the_ride_hits_the_stop_and_keeps_its_energy_balance(rides):
    """The bump drives the spring past the bump-stop length; the stop shows in the output.

    The run with stops keeps a smaller suspension travel than the run without (the stop
    force, up to kN, holds the wheel), its recorded states hold a stop force above 100 N,
    and the energy balance closes to 1e-5 of its scale (RK4 at h = 1 ms over the stiff
    stop; tests/test_ride.py's bound for the slide's stops) on both loops.
    """
    rig, stops, out = rides
    stop = stops.on(rig.fm)
    model, data = rig.susp.model, rig.susp.model.createData()
    nq = model.nq
    peak = max(stop.force_at_length(stop.length(model, data, x[:nq]))
               for x in out["python"].trajectory.states)  # fmt: skip
    assert peak > 100.0
    travel = {k: r.metrics["suspension_travel_peak_to_peak"] for k, r in out.items()}
    assert travel["python"] < travel["free"] - 5e-3, travel  # measured 34.5 against 42.5 mm
    for key in ("native", "python"):
        assert out[key].metrics["energy_balance"]["relative"] < 1e-5, key


@needs_native
def test_the_native_ride_equals_the_python_ride(rides):
    """The C++ loop steps the FrameStop as Python does: every state to 1e-10.

    The same RK4 steps on the same element arithmetic differ by rounding (1e-13 on the
    slide's ride, tests/test_ride_native.py), grown through the stiff stop (k = 1e8 N/m^2,
    contact rate 2 k d ~ 1e6 N/m on a 10 kg wheel): measured 5.1e-13 (docs/model.md);
    asserted 1e-10 (m, m/s, J) as tests/test_ride_native.py, far below the stop's effect
    on the travel (8 mm).
    """
    _, _, out = rides
    assert out["native"].settings["loop"] == "native" and out["python"].settings["loop"] == "python"
    a, b = out["native"].trajectory.states, out["python"].trajectory.states
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-10)


def test_frame_stop_native_dict_round_trips(stop):
    """native() names the kind, the frames as (joint, I, point), the lengths and the offset."""
    d = stop.native()
    assert d["kind"] == "frame_stop" and d["k"] == 1e8 and d["offset"] == stop.length_offset
    assert d["bump_length"] == stop.bump and d["rebound_length"] == stop.rebound
    no_rebound = dataclasses.replace(stop, rebound=None).native()
    assert no_rebound["rebound_length"] is None


def test_the_files_rig_stops_act_on_the_spring_line(line_file, cli_json, tmp_path):
    """``[rig] bump_stop_length`` of a spring-line file stops ``pinsusp ride`` on that line.

    The same bump ride as above through the CLI, with and without the table: the run with
    it names the stop in its settings and keeps the travel at least 5 mm smaller
    (measured 34.5 against 42.5 mm); the length is the coil spring's (static 83.8 mm).
    """
    rig_file = tmp_path / "with_rig.toml"
    rig_file.write_text(line_file.read_text("utf-8") + "\n[rig]\nbump_stop_length = 0.0798\n",
                        "utf-8")  # fmt: skip
    args = ("--road", "bump", "--height", "0.04", "--length", "0.5", "--speed", "10", "--t0",
            "0.05", "--duration", "0.25")  # fmt: skip
    free = cli_json("ride", str(line_file), *args)
    stopped = cli_json("ride", str(rig_file), *args)
    assert free["settings"]["stops"] is None
    assert stopped["settings"]["stops"]["bump_length"] == 0.0798
    travel = [o["metrics"]["suspension_travel_peak_to_peak"] for o in (free, stopped)]
    assert travel[1] < travel[0] - 5e-3, travel


def test_the_stop_force_column_is_the_law_on_the_recorded_spring_length(rides):
    """``stop_force`` = k (L_bump - L)^2 at every recorded row, L the coil spring's on its line.

    Both loops; L = |p_b - p_a| - l7 from each recorded state (FrameStop.length), the law
    written out here.  Same state on both sides: the rounding of L (~1e-16 m) times the
    slope 2 k d (<= 2e6 N/m): ~1e-9 N, asserted 1e-9 of the peak (measured 4.77 kN).
    Without stops the column is all zeros and the summary's peaks are 0.
    """
    rig, stops, out = rides
    stop = stops.on(rig.fm)
    model, data = rig.susp.model, rig.susp.model.createData()
    nq = model.nq
    for key in ("native", "python"):
        res = out[key]
        lengths = [stop.length(model, data, x[:nq]) for x in res.trajectory.states]
        # the rebound stop, 30 mm up, is not reached (asserted below)
        want = [1e8 * (stops.bump_length - x) ** 2 if x < stops.bump_length else 0.0
                for x in lengths]  # fmt: skip
        col = res.series["stop_force"]
        peak = float(np.max(col))
        assert peak > 1e3 and max(lengths) < stops.rebound_length, key
        np.testing.assert_allclose(col, want, rtol=0, atol=1e-9 * peak, err_msg=key)
        assert res.metrics["peak_stop_force"]["bump"] == peak, key
    assert not np.any(out["free"].series["stop_force"])
    assert out["free"].metrics["peak_stop_force"] == {"bump": 0.0, "rebound": 0.0}
