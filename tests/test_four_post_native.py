"""The four-post ride's C++ loop against its Python reference (pinsusp/vehicle/native_ride.py).

Properties: the C++ kernel's force elements of the car (springs, bar, dampers, the four
one-sided tyres on their own road tables) give Python's generalised forces, dissipated
power and potential; the anti-roll bar's ``joint_torsion`` equals
:class:`pinsusp.axle.bar.BarElement` on force and energy; a bump run (two tyre events per
step: both front wheels leave and land together) and an ISO 8608 run give every recorded
column of :func:`pinsusp.vehicle.ride.records` equal to the Python loop's, the same tyre
events at the same recorded times and the same energy balance residual; a diverging run
fails with the same class and message on both paths.

Tolerances: both loops do RK4 on the same steps with the same element arithmetic; they
differ by libm/BLAS and summation-order ulps (~1e-16 relative) per evaluation, amplified
by the run's conditioning (the wheel hop's growth over the run, and the landing root
finder, whose event time is found to 1e-12 s).  Measured (the bump and a 0.5 s ISO run,
2-core AMD EPYC, other jobs running): every column within 1e-11 of its scale (max
|column| + 1e-6 of its unit); the energy balance, a difference of H ~ 1e4 J terms, within
7e-12 J.  The bound: 1e-9 of each column's scale, the balance's scale being H's (its
absolute error is H's ulps times the run's growth), 100x the measured agreement and far
below any modelling difference (a changed element or a missed event moves them by 1e-4).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from four_post_road import front_rear_bump

from pinsusp import native
from pinsusp.axle.bar import BarElement
from pinsusp.errors import PinsuspError
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.modes import linearise
from pinsusp.vehicle.native_ride import _axle_elements
from pinsusp.vehicle.ride import FourPostFormulation, four_post_ride
from pinsusp.vehicle.setup import build_vehicle_model

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "macpherson_sta_vehicle.toml"
#: Relative agreement of every recorded column (see the module docstring).
REL = 1e-9
#: The bump's (left, right) shares: the right wheels see 0.9 of it (no mirror symmetry).
SIDES = (1.0, 0.9)

pytestmark = pytest.mark.skipif(not native.enabled(), reason="native loops off")


@pytest.fixture(scope="module")
def car():
    """(four-post model, its linearisation at rest)."""
    vm = build_vehicle_model(load_vehicle(VEHICLE))
    return vm, linearise(vm)


def _iso(vm, duration: float):
    from pinsusp.ride.road_tracks import wheel_inputs

    v = vm.vehicle
    track = 0.5 * sum(abs(c[0][1] - c[1][1]) for c in v.design_contacts)
    return wheel_inputs("iso8608", wheelbase=v.wheelbase, track=track, speed=20.0,
                        duration=duration, road_class="C")  # fmt: skip


def _both(monkeypatch, *args, **kwargs):
    """(native run, Python run) of four_post_ride(*args, **kwargs)."""
    nat = four_post_ride(*args, **kwargs)
    with monkeypatch.context() as m:
        m.setenv("PINSUSP_NATIVE", "0")
        py = four_post_ride(*args, **kwargs)
    return nat, py


def _assert_same(nat, py) -> None:
    assert (nat.loop, py.loop) == ("native", "python")
    assert set(nat.columns) == set(py.columns)
    for name, col in py.columns.items():
        a, b = np.asarray(nat.columns[name]), np.asarray(col)
        assert a.shape == b.shape, name
        ref = py.columns["energy_j"] if name == "energy_balance_j" else b
        scale = float(np.max(np.abs(ref))) + 1e-6
        assert np.max(np.abs(a - b)) <= REL * scale, (name, np.max(np.abs(a - b)), scale)
    for w in ("front_left", "front_right", "rear_left", "rear_right"):
        fa = np.asarray(nat.columns[f"{w}_tyre_force_n"])
        fb = np.asarray(py.columns[f"{w}_tyre_force_n"])
        assert np.array_equal(fa == 0.0, fb == 0.0), w  # the same events, recorded alike


def test_forces_and_potential_equal_python(car):
    """The kernel's tau, power and potential equal FourPostFormulation's at a moved state.

    The state: the equilibrium moved by 1e-3 per coordinate (m, rad) with velocities of
    0.1; tyres on a bump road mid-rise.  Bound 1e-9 relative to |tau|: the same
    operations, summed in a different order (ulps of forces ~1e4 N).
    """
    vm, lin = car
    form = FourPostFormulation(vm, front_rear_bump(0.03, SIDES), q0=lin.q, dt=1e-3, duration=0.2)
    assert form._kernel is not None
    rng = np.random.default_rng(3)
    q = lin.q + 1e-3 * rng.standard_normal(vm.nv)
    v = 0.1 * rng.standard_normal(vm.nv)
    t = 0.07
    tau_py, p_py, _, _ = form.forces(t, q, v)
    tau_c, p_c = form._kernel.forces(q, v, t, True)
    assert np.max(np.abs(tau_c - tau_py)) <= 1e-9 * np.max(np.abs(tau_py))
    assert abs(p_c - p_py) <= 1e-9 * abs(p_py)
    x = np.concatenate((q, v, (0.0, 0.0, t)))
    h_py = form.energy(t, x)
    import pinocchio as pin

    h_c = (
        form._kernel.potential(q, t)
        + pin.computePotentialEnergy(vm.model, vm.model.createData(), q)
        + pin.computeKineticEnergy(vm.model, vm.model.createData(), q, v)
    )
    assert abs(h_c - h_py) <= 1e-9 * abs(h_py)


def test_tree_kkt_acceleration_equals_constraint_dynamics(car):
    """The kernel's closed-loop acceleration and cut forces equal ``pin.constraintDynamics``.

    Property: the four-post kernel's own solve (CRBA, the cuts' Jacobian and drift, the
    tree L^T L of M, the Cholesky of J M^-1 J^T) gives Pinocchio's a and lambda for the
    kernel's tau at states off the loops and the equilibrium (1e-3 per coordinate, speeds
    0.1 and 1).  Bound 1e-9 of max |a| and of max |lambda|: the same linear system solved by
    two factorisations, measured 3e-15 (2-core AMD EPYC); leaving the velocity terms out
    moves a by 1e-4 (speed 0.1) and 4e-2 (speed 1) of its scale.
    """
    import pinocchio as pin

    vm, lin = car
    form = FourPostFormulation(vm, front_rear_bump(0.03, SIDES), q0=lin.q, dt=1e-3, duration=0.2)
    assert form._kernel is not None
    cms, cds = form.susp.constraint_models, form.data.constraint_datas
    rng = np.random.default_rng(5)
    for speed in (0.1, 1.0):
        q = lin.q + 1e-3 * rng.standard_normal(vm.nv)
        v = speed * rng.standard_normal(vm.nv)
        t = 0.07
        a_c, _, lam_c = form._kernel.acceleration(q, v, t)
        tau, _ = form._kernel.forces(q, v, t, True)
        a_py = pin.constraintDynamics(form.model, form.data.pin, q, v, tau, cms, cds)
        lam_py = form.data.pin.lambda_c
        assert np.max(np.abs(a_c - a_py)) <= 1e-9 * np.max(np.abs(a_py)), speed
        assert np.max(np.abs(lam_c - lam_py)) <= 1e-9 * np.max(np.abs(lam_py)), speed


def test_bar_torsion_equals_bar_element(car):
    """The C++ ``joint_torsion`` is BarElement: force -dV/dq and V = k phi^2 / 2.

    A kernel with the front bar's element alone at a twisted state: tau on the two halves'
    coordinates equals -BarElement.terms' gradient (scattered into the vehicle's q) and
    the potential BarElement.potential, to 1e-12 relative (one product and one sum).
    """
    vm, lin = car
    form = FourPostFormulation(vm, front_rear_bump(0.0, SIDES), q0=lin.q, dt=1e-3, duration=0.01)
    slot, elements = form.statics.slots[0]
    bar = next(e for e in elements if isinstance(e, BarElement))
    spec = next(d for d in _axle_elements(vm, form) if d["kind"] == "joint_torsion")
    wt = vm.tyres[0]
    kern = native.element_kernel(form.susp, [spec], p8=(wt.joint, np.eye(3), wt.point),
                                 damper=True, kinds=("joint_torsion",))  # fmt: skip
    q = lin.q.copy()
    q[spec["index"]] += 0.02
    q[spec["index_b"]] -= 0.01
    qa = slot.axle_q(q)
    grad, _ = bar.terms(slot.context, qa, False)
    want = np.zeros(vm.nv)
    want[slot.start : slot.stop] = -grad[slot.kept]
    tau, power = kern.forces(q, np.zeros(vm.nv), 0.0, True)
    scale = np.max(np.abs(want))
    assert scale > 0.0 and np.max(np.abs(tau - want)) <= 1e-12 * scale
    assert power == 0.0
    v_py = bar.potential(slot.context, qa)
    assert v_py > 0.0 and abs(kern.potential(q, 0.0) - v_py) <= 1e-12 * v_py


def test_bump_run_equals_python(car, monkeypatch):
    """A 60 mm bump throws both front wheels off: every column, event and balance agree."""
    vm, lin = car
    nat, py = _both(monkeypatch, vm, lin, front_rear_bump(0.06, SIDES), duration=0.2, dt=2e-3)
    assert nat.metrics()["wheels"]["front_left"]["airborne_fraction"] > 0.1
    _assert_same(nat, py)


def test_iso_run_equals_python(car, monkeypatch):
    """0.1 s of an ISO 8608 class C road at 20 m/s at the default step: the same columns."""
    vm, lin = car
    nat, py = _both(monkeypatch, vm, lin, _iso(vm, 0.1), duration=0.1)
    _assert_same(nat, py)


def _step_road(height: float):
    """Every post steps up by ``height`` (m) at t = 10 ms (NaN: a road that is not finite)."""

    def road(t):
        t = np.asarray(t, dtype=float)
        z = np.where(t > 0.01, height, 0.0)
        return np.array([z, z, z, z]), np.zeros((4, *t.shape))

    return road


@pytest.mark.parametrize(("height", "dt", "says"), [
    (0.3, 0.02, "energy balance error"), (float("nan"), 1e-3, "the state is not finite"),
])  # fmt: skip
def test_same_failure_on_both_paths(car, monkeypatch, height, dt, says):
    """A run that diverges fails alike on both loops: one class, one message.

    A 0.3 m step under every post at a 20 ms step (the energy balance bound trips), and a
    road that turns NaN (the state is not finite, found before the projection on both).
    """
    vm, lin = car
    errors = []
    for env in ("1", "0"):
        with monkeypatch.context() as m:
            m.setenv("PINSUSP_NATIVE", env)
            with pytest.raises(PinsuspError) as exc:
                four_post_ride(vm, lin, _step_road(height), duration=0.1, dt=dt)
        errors.append((type(exc.value), str(exc.value)))
    assert errors[0] == errors[1], errors
    assert says in errors[0][1]
