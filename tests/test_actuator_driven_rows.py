"""The actuator space proper for mobility m > 2: the driven coordinates and what m adds.

theta = the description's driven coordinates plus the coordinates the mobility adds
(:class:`pinsusp.dynamics.actuator.DrivenCoordinates`):

- the bushed MacPherson corner (models/macpherson_bushed.toml, nv 16, m = 10): (s, the 8
  bushing-chain coordinates, y) (:func:`pinsusp.dynamics.actuator.driven_rows`), from its
  held static start at (s, y) = (0.05, 0.05) m, damped;
- the four-post rig (models/macpherson_sta_vehicle.toml, nv 31, m = 7): body z, roll,
  pitch and the four contact points' heights (:func:`pinsusp.vehicle.reduced.rig_rows`),
  damped, on level posts, the body lifted 4 mm, rolled 2 mrad, pitched 1 mrad.

Properties per model: against the configuration space (BushedConfiguration / the ride's
``constraintDynamics`` + projection) the q gap falls at RK4's order per halving of h and
is within the two spaces' step-halving error estimates; the states close the loops to
the Newton tolerance; the energy balance error falls at RK4's order; the C++ loop equals
the Python loop.  Rows that do not fix the mechanism are refused in one line naming them.
Measured figures: docs/model.md, "Actuator spaces for any mobility".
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
from pinsusp.dynamics.driven import DrivenRow, driven_rows
from pinsusp.dynamics.integrators import run
from pinsusp.dynamics.partition import ActuatedSystem, closed_loop_system
from pinsusp.errors import InputError
from pinsusp.vehicle import native_ride
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.reduced import rig_rows
from pinsusp.vehicle.ride import FourPostFormulation
from pinsusp.vehicle.setup import build_vehicle_model

MODELS = Path(__file__).resolve().parents[1] / "models"
#: per model: duration (s), the two steps (s), the row spacing (s) (as
#: tests/test_actuator_high_mobility.py: the bushings need h <= 0.2 ms).
RUNS = {"bushed": (0.02, (2e-4, 1e-4), 2e-3), "rig": (0.1, (2e-3, 1e-3), 1e-2)}
#: RK4's global error falls 16x per halving; 2^3.5 allows the pre-asymptotic range.
ORDER = 2**3.5
NATIVE = pytest.mark.skipif(not native.enabled(), reason="the C++ kernel is off or not built")


def _level(t):
    """Level posts: z = z' = 0 at every time."""
    shape = (4, *np.shape(t))
    return np.zeros(shape), np.zeros(shape)


class _Bushed:
    """The bushed corner: configuration space and the actuator space from the held start."""

    name = "bushed"

    def __init__(self) -> None:
        susp = pinsusp.load(str(MODELS / "macpherson_bushed.toml"))
        self.cfg = BushedConfiguration(susp, damper=True, s0=0.05, y0=0.05)
        self.susp, self.q0, self.nq = self.cfg.susp, self.cfg.held.q, susp.model.nq

    def config(self, h):
        return self.cfg

    def actuator(self, h=None, *, python: bool = False, rows=None):
        form = PinocchioActuator(self.susp, damper=True, q0=self.q0, rows=rows)
        if python:
            form._kernel = None
        return form


class _Rig:
    """The four-post rig on level posts: the ride and its actuator space."""

    name = "rig"

    def __init__(self) -> None:
        self.vm = build_vehicle_model(load_vehicle(MODELS / "macpherson_sta_vehicle.toml"))
        q0 = pin.neutral(self.vm.model)
        q0[:3] += (0.004, 0.002, 0.001)  # body z, roll, pitch: any body pose closes the loops
        self.q0, self.nq = q0, self.vm.nv

    def config(self, h):
        return FourPostFormulation(self.vm, _level, q0=self.q0, damper=True, dt=h or 1e-3,
                                   duration=RUNS["rig"][0])  # fmt: skip

    def actuator(self, h=None, *, python: bool = False, rows=None):
        ride = self.config(h)

        def forces(q, v, damper, t):
            ride.damper = damper
            tau, power, _, _ = ride.forces(t, q, v)
            ride.damper = True
            return tau, power

        zero = np.zeros(self.vm.nv)
        system = closed_loop_system(self.vm.model, self.vm.cuts, forces,
                                    lambda q: ride.energy(0.0, np.concatenate((q, zero))),
                                    name="rig", kernel=None if python else native_ride.kernel(ride),
                                    driven=rig_rows(self.vm) if rows is None else rows)  # fmt: skip
        return ActuatedSystem(system, self.q0, damper=True)


@pytest.fixture(scope="module", params=sorted(RUNS))
def model(request):
    """Each model with its runs at both steps in both spaces (cached: properties share them)."""
    mdl = _Bushed() if request.param == "bushed" else _Rig()
    duration, steps, row = RUNS[mdl.name]
    mdl.runs = {}
    for h in steps:
        for space, make in (("configuration", mdl.config), ("actuator", mdl.actuator)):
            form = make(h)
            mdl.runs[space, h] = (run(form, duration=duration, dt=h, every=round(row / h)), form)
    return mdl


def _q(model, space, h):
    tr, form = model.runs[space, h]
    return tr.states[:, form._iq] if space == "actuator" else tr.states[:, : model.nq]


def test_the_rows_are_the_driven_coordinates_and_what_the_mobility_adds(model):
    """The m rows: (s, 8 bushing coordinates, y) on the bushed corner; body + 4 wheels on the rig.

    Property: as many rows as the mobility nv - nc, the description's driven coordinates
    first/last as in the m = 2 actuator space ((s, ..., y)), every joint row a distinct q
    index, and theta(0) their values at the start (y0 = 0.05 m on the corner).
    """
    form = model.runs["actuator", RUNS[model.name][1][0]][1]
    names = form.coords.names
    assert len(names) == form.m == form.nv - form.susp.n_constraints
    index = [r.index for r in form.coords.rows if r.index >= 0]
    assert len(set(index)) == len(index)
    units = dict(zip(names, form.coords.units, strict=True))
    if model.name == "bushed":
        assert form.m == 10 and names[0] == "s" and names[-1] == "y"
        assert all("_bush_" in n for n in names[1:-1])
        assert abs(form.theta0[0] - 0.05) < 1e-9 and abs(form.theta0[-1] - 0.05) < 1e-6
        # a bushing chain's rotations (rx, ry) are in rad, its translations and s, y in m
        assert all(u == ("rad" if n.split("_")[-1][0] == "r" else "m") for n, u in units.items())
    else:
        assert form.m == 7 and names[:3] == ("body_z", "body_roll", "body_pitch")
        assert all(n.endswith("_z") for n in names[3:])
        np.testing.assert_allclose(form.theta0[:3], model.q0[:3], rtol=0, atol=1e-15)
        assert [units[n] for n in names[:3]] == ["m", "rad", "rad"]
        assert all(units[n] == "m" for n in names[3:])


def test_actuator_equals_the_configuration_space(model):
    """Both spaces follow one trajectory: their q gap is RK4's error and falls at its order.

    Property: RK4 on one system in two coordinate sets, so at the finer step their q differ
    by at most the sum of their global errors, each estimated by halving (|q_2h - q_h|;
    the error at h is 1/15 of it; factor 2 x 16/15 for its variation over rows), plus 1e-9
    for the kinematics (Newton to 1e-12 times ||A^-1|| < 1e3); the gap falls > 2^3.5x per
    halving (fourth order).  Measured: docs/model.md.
    """
    h1, h2 = RUNS[model.name][1]
    for tr, _ in model.runs.values():
        assert tr.error is None, tr.error
    gaps = [np.abs(_q(model, "actuator", h) - _q(model, "configuration", h)) for h in (h1, h2)]
    est = sum(np.abs(_q(model, sp, h1) - _q(model, sp, h2)) for sp in ("configuration", "actuator"))
    bound = 2 * 16 / 15 * est.max(axis=1) + 1e-9
    assert np.all(gaps[1].max(axis=1) <= bound), (gaps[1].max(), bound.min())
    assert gaps[0].max() / gaps[1].max() > ORDER, (gaps[0].max(), gaps[1].max())


def test_states_close_the_loops_and_energy_converges(model):
    """|eta| < 1e-12 m, |J v| < 1e-12 m/s at every row; the energy error falls at RK4's order.

    Property: each stage's q solves [eta; rows - theta] to |r| < 1e-12 m; v = A^-1 [0; I]
    theta' makes J v vanish up to rounding (eps cond(A) |v| < 1e-13).  H + W_damp = H(0)
    holds exactly for the ODE, so its error falls > 2^3.5x per halving and is below 1e-6
    of H(0) at the finer step (the corners' bound, tests/test_actuator_any_mobility.py).
    """
    errs = []
    for h in RUNS[model.name][1]:
        c = model.runs["actuator", h][0].checks
        assert np.all(c[:, 0] < 1e-12) and np.all(c[:, 1] < 1e-12), c[:, :2].max(0)
        errs.append(np.max(np.abs(c[:, 2] + c[:, 3] - c[0, 2] - c[0, 3])))
    assert errs[0] / errs[1] > ORDER and errs[1] < 1e-6 * abs(c[0, 2]), errs


@NATIVE
@pytest.mark.parametrize("name", sorted(RUNS))
def test_native_equals_python(name):
    """The C++ and Python loops agree on every output.

    Property: the same arithmetic in another order (Eigen against LAPACK/numpy): a Newton
    solve that stops one iterate apart (|r| < 1e-12) moves q by up to 1e-12 ||A^-1|| ~ 1e-9,
    so the state (q, J_q_theta, theta'' ~ 1e2..1e4) agrees to 1e-9 absolute plus 1e-9
    relative, checks and energies (H ~ 1e3..1e4 J) to the same.  Measured: docs/model.md.
    """
    mdl = _Bushed() if name == "bushed" else _Rig()
    h = RUNS[name][1][1]
    n = 30 if name == "bushed" else 40
    forms = [mdl.actuator(h, python=p) for p in (False, True)]
    nat, py = (run(form, duration=n * h, dt=h, every=10) for form in forms)
    assert nat.meta["loop"] == "native" and py.meta["loop"] == "python"
    assert nat.error is None and py.error is None
    np.testing.assert_allclose(nat.t, py.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(nat.states, py.states, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(nat.report_q, py.report_q, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(nat.checks, py.checks, rtol=1e-9, atol=1e-9)


def test_rows_that_do_not_fix_the_mechanism_are_refused():
    """Rows whose matrix A is singular at the start: one InputError naming them.

    Property: the bushed corner's rows with the wheel travel y replaced by a second copy of
    the rack row leave the wheel free (A has two equal rows, sigma_min = 0 exactly): the
    message names the rows and the bound; the wrong number of rows names the mobility.
    """
    mdl = _Bushed()
    rows = driven_rows(mdl.susp)
    bad = (*rows[:-1], DrivenRow("s_again", index=rows[0].index))
    with pytest.raises(InputError, match=r"driven coordinates \(s, .*s_again\) do not fix") as e:
        mdl.actuator(rows=bad).initial_state()
    assert "\n" not in str(e.value) and "< 0.005" in str(e.value)
    with pytest.raises(InputError, match="has mobility 10 but 9 driven coordinates"):
        mdl.actuator(rows=rows[:-1])


def test_a_singular_stop_names_each_value_in_its_unit():
    """The singular-coordinates message of mixed rows: each value with its own unit.

    Property: the bushed corner's rows hold rotations (rad) beside lengths (m); the stop's
    message (the Python loop's and the C++ loop's, one formatter) writes ``name = value
    unit`` for each, never a rotation in m; all-length rows keep "(s, y) = (a, b) m".
    """
    mdl = _Bushed()
    form = mdl.actuator()
    theta = np.arange(form.m) * 1e-3
    msg = native.singular_message("t = 0 s", form.driven_names, theta, 1e-4, 5e-3,
                                  units=form.driven_units)  # fmt: skip
    assert "lower_arm_bush_rx = 0.004 rad" in msg and "lower_arm_bush_x = 0.001 m" in msg, msg
    assert "s = 0 m" in msg and f"y = {theta[-1]:g} m" in msg, msg
    assert native.driven_text(("s", "y"), (0.01, 0.02), ("m", "m")) == "(s, y) = (0.01, 0.02) m"
