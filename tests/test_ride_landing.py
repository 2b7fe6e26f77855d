"""The unilateral tyre's landing split: RK4 keeps its order across a landing, both loops alike.

The unilateral tyre force jumps at a landing (0 -> -ct d' > 0), so a plain RK4 step
across it is first order; :class:`~pinsusp.ride.formulation.RideFormulation` (and the C++
loop) split such a step at the root of the deflection, d = 0.  Runs: the 80 mm x 0.5 m
bump at 10 m/s (one hard landing for either suspension) and an ISO 8608 class H road at
20 m/s (seed 1: 6 lift-offs for the MPS, 7 for the DWB in 1 s), default steps with the
unilateral tyre (MPS 1/9 ms, DWB 1 ms).  Energy balance =
max |H - H0 - W_road + W_damp| / (int |F_tyre z_r'| dt + W_damp)
(``metrics["energy_balance"]["relative"]``).
"""

from __future__ import annotations

import numpy as np
import pytest
from loop_agreement import assert_same_lift_off

import pinsusp
from pinsusp import native
from pinsusp.dynamics.integrators import rk4_step, run
from pinsusp.ride.linear import linearise
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import RideFormulation, initial_state, ride

MODELS = ("macpherson", "double_wishbone")
#: The issue's target at the default step.
BALANCE_TARGET = 1e-5
STATE_ATOL = 1e-10


def report_rig(name: str):
    """The rig with the report's tyre damping (MPS 8e4 N s/m).

    The hard landings these tests are about; the rig's default is a real tyre's
    (:data:`pinsusp.limits.RIDE_TYRE_DAMPING`).
    """
    base = pinsusp.load(name)
    return build_rig(base, RigParameters(tyre_damping=base.geometry.forces.ct))


@pytest.fixture(scope="module", params=MODELS)
def rig_lin(request):
    """(model name, rig, its linear model) of each suspension, the report's tyre damping."""
    rig = report_rig(request.param)
    return request.param, rig, linearise(rig)


def _bump():
    return make_road("bump", height=0.08, length=0.5, speed=10)


def _rough():
    return make_road("iso8608", road_class="H", speed=20.0, seed=1)


def _balance(res) -> float:
    return res.metrics["energy_balance"]["relative"]


@pytest.mark.parametrize("road, duration", [(_bump, 0.3), (_rough, 1.0)], ids=["bump", "iso-H"])
def test_balance_at_the_default_step_with_landings(rig_lin, road, duration):
    """Energy balance at the default step <= 1e-5 (the issue's target), with >= 1 landing.

    Measured at the unilateral default step (MPS 1/9 ms, DWB 1 ms), 2 s bump / 1 s class H:
    MPS 1.8e-6 / 3.3e-6.  At the bilateral rule's 0.2 ms the MPS gave 1.8e-5 / 1.2e-5 with
    the split and 3.9e-4 / 1.4e-4 without it (RK4's fourth-order error on the transient of
    the report's tyre damper, real pole near -2049 1/s, after each landing).
    """
    _, rig, lin = rig_lin
    res = ride(rig, road(), duration=duration, tyre="unilateral", lin=lin)
    assert res.trajectory.error is None
    assert res.metrics["lift_off"]["events"] >= 1
    assert _balance(res) <= BALANCE_TARGET, _balance(res)


def test_balance_on_a_class_g_road_at_the_default_step(rig_lin):
    """Class G at 20 m/s, 1 s (seed 1: 14 MPS landings): balance <= 1e-5 at the default step.

    Measured 4.6e-6 (MPS, 1/9 ms); 4.8e-5 at 0.2 ms and 7.6e-4 without the split there.
    """
    _, rig, lin = rig_lin
    road = make_road("iso8608", road_class="G", speed=20.0, seed=1)
    res = ride(rig, road, duration=1.0, tyre="unilateral", lin=lin)
    assert res.metrics["lift_off"]["events"] >= 1
    assert _balance(res) <= BALANCE_TARGET, _balance(res)


def test_balance_converges_at_fourth_order_across_a_landing():
    """MPS 80 mm bump (one hard landing): halving h divides the balance error by >= 10.

    Measured ratios 13.6 (0.2 -> 0.1 ms) and 16.9 (0.1 -> 0.05 ms): RK4's 16.  Without the
    split they were 8.9 and 3.0 (first order once the landing's error dominates), so a
    ratio bound of 10 on both halvings fails there.
    """
    rig = report_rig("macpherson")
    lin = linearise(rig)
    errs = [_balance(ride(rig, _bump(), duration=0.3, dt=h, tyre="unilateral", lin=lin))
            for h in (2e-4, 1e-4, 5e-5)]  # fmt: skip
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert min(ratios) >= 10.0, (errs, ratios)


@pytest.mark.skipif(not native.available(), reason="C++ extension not built")
def test_native_and_python_split_the_same_landing(rig_lin, monkeypatch):
    """A hard landing (80 mm bump) in both loops: states 1e-10, the same lift-offs.

    Lift-offs by :func:`loop_agreement.assert_same_lift_off`: every row whose tyre
    deflection and force are farther from zero than the loops' 1e-10 state difference
    can move them is off in both loops or in neither, and with no row that close the
    lift-off metrics are equal (row times come from the step number in both loops).

    The works W_damp, W_road to 1e-10 + 1e-12 relative (tests/test_ride_native_outputs.py,
    WORK_RTOL).

    Both loops locate the landing by the same Illinois iteration on the same trial
    steps, with the same Hermite road between samples: a missed or differently placed
    split moves the states after it by about 1e-3 (the jump of ct d' over part of a step).
    """
    _, rig, lin = rig_lin
    out = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", flag)
        out[flag] = ride(rig, _bump(), duration=0.12, tyre="unilateral", lin=lin)
    nat, py = out["1"], out["0"]
    assert (nat.settings["loop"], py.settings["loop"]) == ("native", "python")
    assert_same_lift_off(nat, py, STATE_ATOL)
    assert nat.metrics["lift_off"]["events"] >= 1
    sn, sp = nat.trajectory.states, py.trajectory.states
    np.testing.assert_allclose(sn[:, :-3], sp[:, :-3], rtol=0, atol=STATE_ATOL)
    # the works: the landing time moves with the loops' 1e-15 m rounding of d (P x 5e-16 s)
    np.testing.assert_allclose(sn[:, -3:], sp[:, -3:], rtol=1e-12, atol=STATE_ATOL)
    # a difference of energies: H (1.7e3 J on the MPS) and the works agree to about 1e-12
    # relative (WORK_RTOL), ~2e-9 J, against a balance error of 1.6e-3 J: ~1e-6 relative
    # (measured 1.4e-10 MPS, 0 DWB)
    assert _balance(nat) == pytest.approx(_balance(py), rel=1e-6)


@pytest.mark.parametrize("tyre", ["bilateral", "unilateral"])
def test_steps_without_a_sign_change_are_plain_rk4_bit_for_bit(tyre):
    """A run whose tyre deflection keeps its sign gives the plain RK4 loop's states exactly.

    The bilateral tyre has no split (``fixed_step`` None); the unilateral tyre on a 5 mm
    bump stays in contact (no lift-off), so its split step returns the plain RK4 step:
    np.array_equal with a run whose ``fixed_step`` is the classical step.
    """
    rig = report_rig("macpherson")
    road = make_road("bump", height=0.005, length=0.5, speed=10)
    q0, v0 = initial_state(rig, linearise(rig), road)
    states = []
    for plain in (False, True):
        form = RideFormulation(rig, road, q0=q0, v0=v0, tyre=tyre, dt=2e-4, duration=0.1)
        form._kernel = None  # the Python loop
        assert (form.fixed_step is None) == (tyre == "bilateral")
        if plain:
            form.fixed_step = rk4_step
        traj = run(form, duration=0.1, dt=2e-4)
        states.append(traj.states)
        assert traj.error is None and np.all(form.records["tyre_force"] > 0.0)  # no lift-off
    # exact: one loop (Python), the same machine, and the split step returns the plain
    # step's own array when d keeps its sign (the same rk4_step call on the same inputs)
    assert np.array_equal(states[0], states[1])


def test_split_step_lands_on_the_road():
    """The landing sub-step ends at d = 0: the split step's first part, from its own root.

    On the MPS bump, the first step that starts airborne and ends in contact is split at
    tau*; an RK4 step of tau* (tyre held airborne) from the step's start ends with |d| <=
    1e-12 m (the root finder's tolerance), and 0 < tau* < h.
    """
    from pinsusp.ride import formulation as rf

    rig = report_rig("macpherson")
    road = _bump()
    h = 2e-4
    q0, v0 = initial_state(rig, linearise(rig), road)
    form = RideFormulation(rig, road, q0=q0, v0=v0, tyre="unilateral", dt=h, duration=0.1)
    form._kernel = None
    x, nq, f = form.initial_state(), form.nq, form.rhs
    for k in range(500):
        t0 = k * h
        plain = rk4_step(f, t0, x, h)
        d0, d1 = form._deflection(x[:nq], t0), form._deflection(plain[:nq], t0 + h)
        if d0 > 0.0 > d1:
            break
        x = form.end_step(t0 + h, form.fixed_step(f, t0, x, h))
    else:
        pytest.fail("no landing in 0.1 s")
    seen = []
    orig = rf.rk4_step

    def spy(fun, t, xs, step):
        seen.append((t, step, form._contact[0]))
        return orig(fun, t, xs, step)

    rf.rk4_step = spy
    try:
        split = form.fixed_step(f, t0, x, h)
    finally:
        rf.rk4_step = orig
    _, rest, mode = seen[-1]
    assert mode is True  # the second part is held in contact
    tau = h - rest
    assert 0.0 < tau < h
    form._contact[0] = False
    try:
        first = rk4_step(f, t0, x, tau)
    finally:
        form._contact[0] = None
    assert abs(form._deflection(first[:nq], t0 + tau)) <= rf.LANDING_DEFLECTION_TOL
    assert np.max(np.abs(split - plain)) > 1e-6  # the split changed the step


def test_road_between_samples_is_the_hermite_interpolant():
    """Between table samples z_r is cubic Hermite, z_r' the derivative of that z_r.

    Exact for a cubic road (z_r to 1e-15 m, z_r' to 1e-10 m/s); on the bump z_r' equals
    central differences of z_r (1e-7 of the peak rate).
    """
    rig = report_rig("macpherson")
    road = _bump()
    h = 2e-4
    q0 = np.zeros(rig.susp.model.nq)
    form = RideFormulation(rig, road, q0=q0, tyre="unilateral", dt=h, duration=0.1)
    # a cubic road in the table (two blocks' worth of samples are read)
    c = np.array([0.01, 0.3, -20.0, 500.0])
    n = form._table[1]
    ts = np.arange(n) * (h / 2)
    form._table[2:] = [0, c[0] + c[1] * ts + c[2] * ts**2 + c[3] * ts**3,
                       c[1] + 2 * c[2] * ts + 3 * c[3] * ts**2]  # fmt: skip
    rng = np.random.default_rng(4)
    for t in rng.uniform(0.0, 0.099, 50):
        z, zd = form.road_at(t)
        assert z == pytest.approx(c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3, abs=1e-15)
        assert zd == pytest.approx(c[1] + 2 * c[2] * t + 3 * c[3] * t**2, abs=1e-10)
    form = RideFormulation(rig, road, q0=q0, tyre="unilateral", dt=h, duration=0.1)
    eps = 1e-9
    peak = max(abs(form.road_at(t)[1]) for t in np.linspace(0, 0.05, 200))
    for t in rng.uniform(0.001, 0.05, 50):
        if abs(t / (h / 2) - round(t / (h / 2))) < 1e-3:
            continue  # keep the difference inside one sample interval
        fd = (form.road_at(t + eps)[0] - form.road_at(t - eps)[0]) / (2 * eps)
        assert abs(form.road_at(t)[1] - fd) <= 1e-7 * peak
