"""The partitioned space on real mechanisms of mobility m > 2 (issue 20 s. 1: any mobility).

Two models, damped, from a start off equilibrium, at rest:

- the bushed MacPherson corner (models/macpherson_bushed.toml: nv 16, 2 cuts, m = 10, the
  bushing chains' 8 coordinates beside (s, y)), from its held static start at
  (s, y) = (0.05, 0.05) m (:class:`pinsusp.dynamics.bushed.BushedConfiguration`'s);
- the four-post rig (models/macpherson_sta_vehicle.toml, :func:`build_vehicle_model`:
  nv 31, 8 cuts, m = 7 with the racks welded) on level posts, body lifted 4 mm, rolled
  2 mrad and pitched 1 mrad from its design-pose equilibrium (every tyre stays on its
  post: the partitioned space has no landing split, so a lift-off would cost RK4 its
  order), through :class:`pinsusp.dynamics.partition.PartitionedSystem` with the
  ride's forces and energy (:class:`pinsusp.vehicle.ride.FourPostFormulation`).

The actuator space in (s, y) plus the coordinates the mobility adds runs both models too
(tests/test_actuator_driven_rows.py).
Properties, per model: the partitioned run equals the configuration space's (the ride's
``constraintDynamics`` + projection) and both converge to one trajectory at RK4's order;
its states stay on the closures to the Newton tolerance; the energy balance
H + W_damp = H(0) holds to RK4's order; the C++ loop equals the Python loop on every
output; the coordinates' conditioning stays near its value at the choice, and a forced
re-choice (the rig: greedy, C(31, 7) subsets being too many) picks the same joints in
both loops.  Measured figures: docs/model.md, "Actuator spaces for any mobility".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp import native
from pinsusp.dynamics.actuator import PinocchioActuator
from pinsusp.dynamics.bushed import BushedConfiguration
from pinsusp.dynamics.driven import driven_rows
from pinsusp.dynamics.integrators import run
from pinsusp.dynamics.partition import (
    PartitionedSystem,
    PinocchioPartitioned,
    best_partition,
    closed_loop_system,
)
from pinsusp.errors import InputError
from pinsusp.vehicle import native_ride
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.ride import FourPostFormulation
from pinsusp.vehicle.setup import build_vehicle_model

MODELS = Path(__file__).resolve().parents[1] / "models"
#: per model: duration (s), the two steps (s) and the row spacing (s).  The bushed
#: corner's bushings ring at ~1 kHz: RK4 needs h <= 0.2 ms (at 2 ms both spaces diverge).
RUNS = {"bushed": (0.02, (2e-4, 1e-4), 2e-3), "rig": (0.1, (2e-3, 1e-3), 1e-2)}
#: RK4's global error falls 16x per halving; 2^3.5 allows the pre-asymptotic range.
ORDER = 2**3.5
NATIVE = pytest.mark.skipif(not native.enabled(), reason="the C++ kernel is off or not built")


class _Bushed:
    """The bushed corner: configuration space and the partitioned space from the held start."""

    def __init__(self) -> None:
        susp = pinsusp.load(str(MODELS / "macpherson_bushed.toml"))
        self.cfg = BushedConfiguration(susp, damper=True, s0=0.05, y0=0.05)
        self.cfg_at = lambda h: self.cfg  # keeps no state between runs
        self.susp, self.q0, self.nq = self.cfg.susp, self.cfg.held.q, susp.model.nq

    def part(self, h=None, *, python: bool = False, switch_ratio: float = 0.5):
        form = PinocchioPartitioned(self.susp, damper=True, q0=self.q0, switch_ratio=switch_ratio)
        if python:
            form._kernel = None
        return form


class _Rig:
    """The four-post rig on level posts: the ride's formulation and the partitioned space."""

    def __init__(self) -> None:
        self.vm = build_vehicle_model(load_vehicle(MODELS / "macpherson_sta_vehicle.toml"))
        q0 = pin.neutral(self.vm.model)
        q0[:3] += (0.004, 0.002, 0.001)  # body z, roll, pitch: any body pose closes the loops
        self.q0, self.nq = q0, self.vm.nv
        self.cfg_at = lambda h: self._ride(h)

    def _ride(self, h):
        duration = RUNS["rig"][0]
        return FourPostFormulation(self.vm, _level, q0=self.q0, damper=True, dt=h or 1e-3,
                                   duration=duration)  # fmt: skip

    def part(self, h=None, *, python: bool = False, switch_ratio: float = 0.5):
        ride = self._ride(h)

        def forces(q, v, damper, t):
            ride.damper = damper
            tau, power, _, _ = ride.forces(t, q, v)
            ride.damper = True
            return tau, power

        zero = np.zeros(self.vm.nv)
        kern = None if python else native_ride.kernel(ride)
        system = closed_loop_system(self.vm.model, self.vm.cuts, forces,
                                    lambda q: ride.energy(0.0, np.concatenate((q, zero))),
                                    name="rig", kernel=kern)  # fmt: skip
        return PartitionedSystem(system, self.q0, damper=True, switch_ratio=switch_ratio)


def _level(t):
    """Level posts: z = z' = 0 at every time."""
    shape = (4, *np.shape(t))
    return np.zeros(shape), np.zeros(shape)


@pytest.fixture(scope="module", params=sorted(RUNS))
def model(request):
    """Each model with its runs at both steps in both spaces (cached: properties share them)."""
    mdl = _Bushed() if request.param == "bushed" else _Rig()
    duration, steps, row = RUNS[request.param]
    mdl.name, mdl.runs = request.param, {}
    for h in steps:
        for space, make in (("configuration", mdl.cfg_at), ("partitioned", mdl.part)):
            form = make(h)
            mdl.runs[space, h] = (run(form, duration=duration, dt=h, every=round(row / h)), form)
    return mdl


def _q(model, space, h):
    tr, form = model.runs[space, h]
    return tr.states[:, form._iq] if space == "partitioned" else tr.states[:, : model.nq]


def test_mobility_and_the_actuator_space_rows(model):
    """The mobility nv - nc is 10 (bushed) / 7 (rig); the partition holds m distinct joints.

    The actuator space's driven coordinates (s, y) alone fix no such model: given only them
    it refuses in one InputError naming the mobility (bushed).
    """
    form = model.runs["partitioned", RUNS[model.name][1][0]][1]
    m = {"bushed": 10, "rig": 7}[model.name]
    assert form.m == m == form.nv - form.susp.n_constraints
    pair = form.partition(form.initial_state())
    assert len(set(pair)) == m and all(0 <= k < form.nv for k in pair)
    if model.name == "bushed":
        rows = [r for r in driven_rows(model.susp) if r.name in ("s", "y")]
        with pytest.raises(InputError, match=r"has mobility 10 but 2 driven coordinates \(s, y\)"):
            PinocchioActuator(model.susp, q0=model.q0, rows=rows)


def test_partitioned_equals_the_configuration_space(model):
    """Both spaces follow one trajectory: q agree to their step-halving error, which is RK4's.

    Property: RK4 on one mechanical system in two coordinate sets, so at the finer step h
    their q differ by at most the sum of their global errors, each estimated by halving,
    |q_2h - q_h| (RK4: the error at h is 1/15 of it; the factor 2 x 16/15 allows for the
    estimate's variation over rows), plus 1e-9 for the kinematics (Newton to 1e-12 m
    times ||A^-1|| < 1e3); and the gap itself falls > 2^3.5x per halving (both converge
    to the same trajectory at fourth order).  Measured: gap 2.6e-9 -> 1.6e-10 (bushed),
    5.7e-9 -> 3.6e-10 (rig), ratio ~16.
    """
    h1, h2 = RUNS[model.name][1]
    for tr, _ in model.runs.values():
        assert tr.error is None
    gaps = [np.abs(_q(model, "partitioned", h) - _q(model, "configuration", h)) for h in (h1, h2)]
    est = sum(
        np.abs(_q(model, sp, h1) - _q(model, sp, h2)) for sp in ("configuration", "partitioned")
    )
    bound = 2 * 16 / 15 * est.max(axis=1) + 1e-9
    assert np.all(gaps[1].max(axis=1) <= bound), (gaps[1].max(), bound.min())
    assert gaps[0].max() / gaps[1].max() > ORDER, (gaps[0].max(), gaps[1].max())


def test_states_stay_on_the_closures(model):
    """Every recorded partitioned state closes the loops to the Newton tolerance.

    Property: each stage's q solves [eta; q_i - theta_i] to |r| < 1e-12 m, so |eta| < 1e-12 m
    at every row; v = A^-1 [0; I] theta' makes J v vanish up to rounding, eps cond(A) |v|
    < 1e-16 x 1e3 x 1 m/s: bound 1e-12 m/s.  Measured: |eta| <= 6e-16 m, |J v| <= 3e-16 m/s.
    """
    for h in RUNS[model.name][1]:
        checks = model.runs["partitioned", h][0].checks
        assert np.all(checks[:, 0] < 1e-12) and np.all(checks[:, 1] < 1e-12), checks[:, :2].max(0)


def test_energy_balance_at_fourth_order(model):
    """H(t) + W_damp(t) = H(0) (the work of the dampers and tyre damping against T + V).

    Property: the balance is exact for the ODE, so its error is RK4's: it falls > 2^3.5x
    per halving, and at the finer step it is small: below 1e-6 of H(0) (the corners'
    bound is 2e-6 at 1 ms, tests/test_actuator_any_mobility.py).  Measured: bushed
    3.1e-3 -> 1.6e-4 J of H(0) = 1506 J (19x, 1.0e-7 of H(0)); rig 1.9e-4 -> 6.0e-6 J of
    8530 J (32x, 7e-10), equal to the ride's own.
    """
    errs = []
    for h in RUNS[model.name][1]:
        c = model.runs["partitioned", h][0].checks
        errs.append(np.max(np.abs(c[:, 2] + c[:, 3] - c[0, 2] - c[0, 3])))
    assert errs[0] / errs[1] > ORDER and errs[1] < 1e-6 * abs(c[0, 2]), errs


def test_coordinates_stay_well_conditioned(model):
    """sigma_min(A) of the chosen joints stays within 1 % of its value at the choice.

    Property: the choice is made once (switch ratio 0.5, never reached), and the rows of A
    it selects stay independent over the run; ||J_q_theta|| stays bounded (< 10 on
    these unit-scale joints).  Measured: ratio >= 0.9996 (bushed, 20 ms; 0.2 s too),
    >= 0.998 (rig, 0.1 s); ||J_q_theta|| <= 1.9.
    """
    h = RUNS[model.name][1][1]
    tr, form = model.runs["partitioned", h]
    assert len(form.coordinate_history(tr.t, tr.states)) == 1
    for x in tr.states:
        _, a = form.coords.system(form, x[form._iq], x)
        assert native.smallest_singular_value(a) > 0.99 * x[-1]
        assert np.linalg.norm(x[form._ij].reshape(form.nv, form.m), 2) < 10.0


def test_rig_greedy_choice_is_a_local_optimum():
    """The rig's greedy joints: no single swap raises sigma_min(A) by more than rounding.

    Property: C(31, 7) = 2.6 million subsets are too many to try (the corners' search), so
    :func:`pinsusp.dynamics.partition.greedy_partition` chooses; it should still be as
    good as its neighbours: every one of the 7 x 24 one-joint swaps gives sigma_min <= its
    value + 1e-12 (measured: the best swap equals it to 1.5e-15; sigma_min 0.0846).
    """
    rig = _Rig()
    form = rig.part(python=True)
    pair, sigma, a = best_partition(form.susp, form.data, rig.q0)
    nc = form.susp.n_constraints
    for i in range(len(pair)):
        for j in sorted(set(range(form.nv)) - set(pair)):
            cand = sorted((*pair[:i], j, *pair[i + 1 :]))
            b = a.copy()
            b[nc:] = 0.0
            b[np.arange(nc, nc + len(pair)), cand] = 1.0
            assert native.smallest_singular_value(b) <= sigma + 1e-12, (i, j)


@NATIVE
@pytest.mark.parametrize("name", sorted(RUNS))
def test_native_equals_python(name):
    """The C++ and Python loops agree on every output (the rig: re-choosing at every step).

    Property: the same arithmetic in another order (Eigen against LAPACK/numpy), as
    tests/test_actuator_any_mobility.py::test_native_equals_python: a Newton solve that
    stops one iterate apart (|r| < 1e-12) moves q by up to 1e-12 ||A^-1|| ~ 1e-9, so the
    whole state (q, J_q_theta, theta'' ~ 1e2..1e4) agrees to 1e-9 absolute plus 1e-9
    relative, checks and energies (H ~ 1e3..1e4 J) to the same; the joint indices of the
    partition are equal (the rig's greedy re-choice, switch ratio 1 - 1e-6, decides
    ties alike in both).  Measured: states 1.5e-10 (bushed, 50 steps) / 5.5e-12 (rig).
    """
    mdl = _Bushed() if name == "bushed" else _Rig()
    h = RUNS[name][1][1]
    n = 50 if name == "bushed" else 100
    ratio = 0.5 if name == "bushed" else 1 - 1e-6
    forms = [mdl.part(h, python=p, switch_ratio=ratio) for p in (False, True)]
    trs = [run(form, duration=n * h, dt=h, every=10) for form in forms]
    nat, py = trs
    assert nat.meta["loop"] == "native" and py.meta["loop"] == "python"
    assert nat.error is None and py.error is None
    np.testing.assert_allclose(nat.t, py.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(nat.states, py.states, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(nat.report_q, py.report_q, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(nat.checks, py.checks, rtol=1e-9, atol=1e-9)
    m = forms[0].m
    np.testing.assert_array_equal(nat.states[:, -m - 1 : -1], py.states[:, -m - 1 : -1])
    if name == "rig":  # the re-choice happened: sigma at the choice moved
        assert np.ptp(py.states[:, -1]) > 0.0
