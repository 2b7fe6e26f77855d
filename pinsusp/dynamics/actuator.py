"""Actuator space: the m-DOF reduction in the driven coordinates theta on the Pinocchio model.

theta = (s, y) on a corner with a rack, theta = y alone without one (m = nv - nc, the
mobility; docs/model.md, "Actuator spaces for any mobility").  On the constraint
manifold the joint velocity is v = J_q_theta theta' with J_q_theta = A^-1 [0; I_m],
A = [J_eta; ds/dq; dy/dq] (or [J_eta; dy/dq]: the square closure system of
:mod:`pinsusp.model.kinematics`).  Differentiating A v = [0; theta'] gives
v' = J_q_theta theta'' + Jdot theta' with Jdot theta' = -A^-1 [a_eta; 0; a_y],
where a_eta and a_y are the drift accelerations (classical accelerations of the
cut points and of p8 at zero joint acceleration, from Pinocchio's
``forwardKinematics(q, v, 0)``; no finite differences).  Projecting the joint
equations of motion with J_q_theta^T (report Eqs. 2.12-2.18):

    M_theta theta'' + C_theta theta' + G_theta = tau_theta
    M_theta = J^T M J,   C_theta theta' = J^T (M Jdot theta' + C(q, v) v),
    G_theta = J^T (g(q) - tau_springs(q)),   tau_theta = J^T tau_dampers(q, v).

:class:`PinocchioActuator` integrates (theta, theta') with the closed-loop
kinematics solved at every Runge-Kutta stage (the report's Method 2), warm
started from the last step, and stops with a
:class:`~pinsusp.errors.SingularityError` when the smallest singular value of A
drops below a threshold (the MPS steering linkage's dead centre, docs/model.md).
Fixed-step RK4 runs go through the same loop in C++
(``PinocchioActuator.native_rk4``, :mod:`pinsusp.native`) unless
``PINSUSP_NATIVE=0``.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgetrf, dgetrs

from pinsusp import native
from pinsusp.dynamics.driven import driven_rows, driven_system
from pinsusp.errors import DivergenceError, InputError, SimulationError, SingularityError
from pinsusp.formulation import FormulationBase
from pinsusp.model import coordinates
from pinsusp.model.closure import LapackLU, newton
from pinsusp.model.forces import energy, force_function, force_model
from pinsusp.model.kinematics import actuators, closure_error, closure_system
from pinsusp.model.kinematics import solve as solve_kinematics
from pinsusp.model.suspension import Suspension, create_data

__all__ = [
    "DEFAULT_MIN_SINGULAR_VALUE",
    "LAPACK_LU",
    "ActuatorCoordinates",
    "ActuatorSpace",
    "ActuatorTerms",
    "DrivenCoordinates",
    "PinocchioActuator",
    "Reduction",
    "actuator_terms",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: Default stop threshold on the smallest singular value of A (see the README).
#: The MPS free fall crosses it just before the steering dead centre, while its energy
#: error is still small (a lower threshold lets the error grow: docs/validation.md,
#: "Actuator space at the MPS dead centre", measures both); the DWB stays far above it.
#: The Lagrangian formulation uses the same value in its coordinates.
DEFAULT_MIN_SINGULAR_VALUE = 5e-3


@dataclass(frozen=True)
class ActuatorTerms:
    """The actuator-space equation of motion at one state (SI units).

    Attributes:
        J_qtheta: joint velocity per unit theta' (nv x m).
        Jdot_thetadot: Jdot theta' (nv), the joint acceleration at theta'' = 0.
        M_theta: m x m mass matrix (kg).
        velocity_term: C_theta theta' (N).
        G_theta: gravity, spring and tyre forces along theta (N).
        tau_theta: damper forces along theta (N), zero without dampers.
        theta_dd: theta'' (m/s^2).
        v: joint velocity J_q_theta theta' (nv).
        power: power dissipated by the dampers (W).
    """

    J_qtheta: np.ndarray
    Jdot_thetadot: np.ndarray
    M_theta: np.ndarray
    velocity_term: np.ndarray
    G_theta: np.ndarray
    tau_theta: np.ndarray
    theta_dd: np.ndarray
    v: np.ndarray
    power: float


#: LU of the closure matrix by LAPACK (scipy), one right-hand side per call
#: (:mod:`pinsusp.model.closure`).
LAPACK_LU = LapackLU(dgetrf, dgetrs)


def driven_columns(factors, m: int) -> np.ndarray:
    """A^-1 [0; I_m]: the last m unit columns solved one at a time (nv x m).

    For a closure system whose last m rows fix the driven coordinates theta this is
    J_q_theta, the joint velocities per unit theta' on the manifold (m = 2:
    :func:`pinsusp.model.closure.tangent`).
    """
    n = factors.n
    out = np.empty((n, m))
    unit = np.zeros(n)
    for k in range(m):
        unit[:] = 0.0
        unit[n - m + k] = 1.0
        out[:, k] = factors.solve(unit)
    return out


def solve_mass(m_theta: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Solve M_theta theta'' = f: closed form for m = 1 and 2 (as the kernel), else an LU solve.

    M_theta = J^T M J is symmetric positive definite wherever J has full rank.
    """
    m = len(f)
    if m == 1:
        return f / m_theta[0, 0]
    if m == 2:
        (m00, m01), (_, m11) = m_theta
        det = m00 * m11 - m01 * m01
        return np.array([(m11 * f[0] - m01 * f[1]) / det, (m00 * f[1] - m01 * f[0]) / det])
    return np.linalg.solve(m_theta, f)


class Reduction:
    """Bound constants for the reduction of one suspension (a workspace).

    ``forces``: (q, v, damper) -> (tau, P) of every force but gravity, for a closed-loop
    model that is not a corner (:class:`pinsusp.dynamics.partition.PartitionedSystem`);
    None: the corner's (:func:`pinsusp.model.forces.force_function`).  Such a model has
    no p8 (the partitioned space needs none).
    """

    def __init__(self, susp: Suspension, data, *, damper: bool, forces=None) -> None:
        self.susp, self.data = susp, data
        model = susp.model
        self.model, self.pd = model, data.pin
        self.nv = model.nv
        self.nc = susp.n_constraints
        self.cut_frames = susp.cut_frames
        self.p8 = susp.frames.get("p8")
        self.m = self.nv - self.nc  # the driven coordinates (the mobility)
        if forces is None:  # a corner's forces do not depend on time
            spring_tyre = force_function(susp, data, damper=False)
            full = force_function(susp, data, damper=True) if damper else None
            self.spring_tyre = lambda q, v, t: spring_tyre(q, v)
            self.full_forces = (lambda q, v, t: full(q, v)) if damper else None
        else:
            self.spring_tyre = lambda q, v, t: forces(q, v, False, t)
            self.full_forces = (lambda q, v, t: forces(q, v, True, t)) if damper else None
        self.zero = np.zeros(self.nv)

    def drift(self, q: np.ndarray, v: np.ndarray, *, p8_row: bool = True, rows=None) -> np.ndarray:
        """[a_eta; 0; a_y]: accelerations of the closure rows at zero joint acceleration.

        The driven rows are the rack's (a joint coordinate: drift zero), if any, then
        the wheel travel's (the last row: the vertical acceleration of p8).  With
        ``p8_row=False`` all m driven rows are joint coordinates (the coordinate
        partitioning of :mod:`pinsusp.dynamics.partition`), whose drift is zero.  With
        ``rows`` (:class:`DrivenRow`, m of them) row nc + k is row k's: zero for a joint
        coordinate, the classical vertical acceleration of its point for a point's height.

        The eta rows are those of :func:`pinsusp.model.kinematics.closure_system` (the
        cut errors in each cut's side-1 frame, R1^T (p1 - p2)).  On the manifold
        the two points of a cut move together (J v = 0), so the drift of a row
        block is R1^T (a1 - a2) with a1, a2 the points' classical accelerations
        at q'' = 0 (the frame's rotation rate multiplies p1' - p2' = 0).
        """
        model, pd = self.model, self.pd
        pin.forwardKinematics(model, pd, q, v, self.zero)
        classical = pin.getFrameClassicalAcceleration
        out = np.zeros(self.nv)
        for k, (fa, fb) in enumerate(self.cut_frames):
            rot = pin.updateFramePlacement(model, pd, fa).rotation
            acc = classical(model, pd, fa, _LWA).linear - classical(model, pd, fb, _LWA).linear
            out[3 * k : 3 * k + 3] = rot.T @ acc
        if rows is not None:
            for k, row in enumerate(rows):
                if row.index < 0:
                    out[self.nc + k] = row.classical_z(model, pd)
        elif p8_row:
            out[self.nv - 1] = classical(model, pd, self.p8, _LWA).linear[2]
        return out

    def terms(
        self, q: np.ndarray, a: np.ndarray, thetad: np.ndarray, *, p8_row: bool = True,
        rows=None, t: float = 0.0,
    ) -> ActuatorTerms:  # fmt: skip
        """Actuator-space terms at q (on the manifold) with closure matrix A = a.

        ``p8_row=False``: the last m rows of A select joint coordinates; ``rows``: they are
        those driven coordinates (see :meth:`drift`).  ``t``: the time (s), for forces
        that depend on it (a rig's road).

        M J is m inverse-dynamics calls (rnea(q, 0, J e_k) - g), so the full
        joint-space mass matrix is never formed; theta'' solves the m x m system
        (:func:`solve_mass`).
        """
        factors = LAPACK_LU.require(a, "closure matrix A is singular")
        jqt = driven_columns(factors, self.m)
        v = jqt @ thetad
        jdot = -factors.solve(self.drift(q, v, p8_row=p8_row, rows=rows))
        model, pd, zero = self.model, self.pd, self.zero
        rnea = pin.rnea
        grav = pin.computeGeneralizedGravity(model, pd, q).copy()
        mj = np.column_stack([rnea(model, pd, q, zero, jqt[:, k]) - grav for k in range(self.m)])
        m_theta = np.triu(jqt.T @ mj)  # upper triangle, mirrored: symmetric to the bit
        m_theta += np.triu(m_theta, 1).T
        vel_term = jqt.T @ (rnea(model, pd, q, v, jdot) - grav)
        tau_k, _ = self.spring_tyre(q, v, t)
        g_theta = jqt.T @ (grav - tau_k)
        if self.full_forces is None:
            tau_theta = np.zeros(self.m)
            power = 0.0
        else:
            tau_all, power = self.full_forces(q, v, t)
            tau_theta = jqt.T @ (tau_all - tau_k)
        theta_dd = solve_mass(m_theta, tau_theta - vel_term - g_theta)
        return ActuatorTerms(jqt, jdot, m_theta, vel_term, g_theta, tau_theta, theta_dd, v, power)


def actuator_terms(
    susp: Suspension, data, q: np.ndarray, thetad: np.ndarray, *, damper: bool = False
) -> ActuatorTerms:
    """The actuator-space equation of motion at (q, theta') (report Eqs. 2.12-2.18).

    Args:
        susp: the suspension.
        data: its workspace.
        q: configuration on the constraint manifold.
        thetad: theta' in m/s: (s', y'), or (y',) without a rack.
        damper: include the dampers in tau_theta.
    """
    r, a = closure_system(susp, data, q, 0.0, 0.0)
    del r
    return Reduction(susp, data, damper=damper).terms(q, a, np.asarray(thetad, dtype=float))


class ActuatorCoordinates:
    """Coordinate selector theta = the corner's driven coordinates: (s, y), or y without a rack.

    The report's actuator coordinates (s, y) on a steered corner; y alone on a corner
    without a rack (mobility 1).  A selector is what distinguishes one m-DOF reduction
    of :class:`ActuatorSpace` from another: the closure system whose last m rows fix theta, the
    reduction's terms, the start and the end of a step, and (s, y) of a state.
    :class:`~pinsusp.dynamics.partition.JointPairCoordinates` is the other one.
    Every method takes the formulation (its suspension, workspace, reduction).
    """

    #: The kernel's partition switch ratio (0: theta = (s, y), never re-chosen).
    native_switch_ratio = 0.0
    #: None: the coordinates never change (see :class:`pinsusp.formulation.FormulationBase`).
    history = None

    def theta0(self, form, s0: float, y0: float) -> np.ndarray:
        """The start's theta: (s0, y0), or (y0,) without a rack.

        Raises:
            InputError: the driven coordinates do not fix the linkage (their number is
                not its mobility: a bushed corner).
        """
        if len(form.driven_names) != form.m:
            raise InputError(
                f"{form.susp.name} has mobility {form.m} but {len(form.driven_names)} driven "
                "coordinates: the actuator space needs as many"
            )
        return np.array([{"s": s0, "y": y0}[n] for n in form.driven_names], dtype=float)

    def system(self, form, q: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual and matrix A of the closure system for the state's coordinates."""
        return closure_system(form.susp, form.data, q, *form.sy_of(x[: form.m]))

    #: The driven coordinates' rows for the kernel (empty: (s, y) of the closure system).
    native_rows: tuple = ()

    def terms(self, form, q: np.ndarray, a: np.ndarray, thetad: np.ndarray,
              t: float = 0.0) -> ActuatorTerms:  # fmt: skip
        """The reduction for the state's coordinates."""
        return form.red.terms(q, a, thetad, t=t)

    def where(self, form, x: np.ndarray) -> str:
        """The state's coordinates, for messages."""
        return native.driven_text(form.driven_names, x[: form.m], form.driven_units)

    def start(self, form) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(A, head, tail) of the state at t = 0 (zero velocity, at form.q0)."""
        _, a = closure_system(form.susp, form.data, form.q0, *form.sy_of(form.theta0))
        return a, np.concatenate((form.theta0, np.zeros(form.m + 1))), ()

    def step_end(self, form, t: float, x: np.ndarray, q: np.ndarray, a: np.ndarray):
        """(q, A, head, tail) of the state after a step; stop before A becomes singular."""
        sigma = native.smallest_singular_value(a)
        if sigma < form.min_singular_value:
            at, names, bound = f"t = {t:.6g} s", form.driven_names, form.min_singular_value
            raise SingularityError(
                native.singular_message(
                    at, names, x[: form.m], sigma, bound, units=form.driven_units
                ),
                t=t,
            )
        return q, a, x[: 2 * form.m + 1].copy(), ()

    def sy(self, form, x: np.ndarray, rq: np.ndarray) -> tuple[float, float]:
        """(s, y) (m) of a state with report coordinates rq (s = 0 without a rack)."""
        return tuple(float(v) for v in form.sy_of(x[: form.m]))

    def batch_sy(self, form, states: np.ndarray, rq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(s, y) of recorded states with report coordinates rq (one row each)."""
        n = rq.shape[0]
        return tuple(np.array(c, dtype=float) for c in form.sy_of(states[:n, : form.m].T))


class DrivenCoordinates(ActuatorCoordinates):
    """theta = given driven rows (:class:`DrivenRow`): the actuator space for any mobility.

    A corner whose mobility exceeds its (s, y) (a bushed corner: :func:`driven_rows` adds
    its bushing chains' coordinates), or a closed-loop model that is not a corner (the
    four-post rig: the body's joints and the wheels' heights).  Never re-chosen; the run
    stops (``SingularityError``) when sigma_min(A) falls below the formulation's threshold,
    and a start where the rows do not fix the mechanism is an ``InputError`` naming them.

    Args:
        rows: the m driven coordinates.
    """

    def __init__(self, rows) -> None:
        self.rows = tuple(rows)
        self.names = tuple(r.name for r in self.rows)
        self.units = tuple(r.unit for r in self.rows)
        self.native_rows = tuple(r.native() for r in self.rows)

    def values(self, form, q: np.ndarray) -> np.ndarray:
        """The rows' values theta at q."""
        pd = form.data.pin
        pin.forwardKinematics(form.susp.model, pd, q)
        return np.array([q[r.index] if r.index >= 0
                         else pd.oMi[r.joint].act(np.array(r.point))[2] - r.offset
                         for r in self.rows])  # fmt: skip

    def theta0(self, form, s0: float, y0: float) -> np.ndarray:
        """The rows' values at the start's configuration form.q0.

        Raises:
            InputError: not as many rows as the mobility.
        """
        if len(self.rows) != form.m:
            raise InputError(
                f"{form.susp.name} has mobility {form.m} but {len(self.rows)} driven "
                f"coordinates ({', '.join(self.names)}): the actuator space needs as many"
            )
        return self.values(form, form.q0)

    def system(self, form, q: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual and matrix A of [eta; rows - theta]."""
        return driven_system(form.susp, form.data, q, self.rows, x[: form.m])

    def terms(self, form, q, a, thetad, t: float = 0.0) -> ActuatorTerms:
        """The reduction in the rows' coordinates."""
        return form.red.terms(q, a, thetad, rows=self.rows, t=t)

    def start(self, form) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(A, head, tail) at t = 0.

        Raises:
            InputError: the rows do not fix the mechanism at the start (sigma_min(A) below
                the formulation's threshold), naming them.
        """
        _, a = driven_system(form.susp, form.data, form.q0, self.rows, form.theta0)
        sigma = native.smallest_singular_value(a)
        if not sigma >= form.min_singular_value:
            raise InputError(
                f"the driven coordinates ({', '.join(self.names)}) do not fix "
                f"{form.susp.name} at its start: smallest singular value of "
                f"[J_eta; {'; '.join(f'd{n}/dq' for n in self.names)}] {sigma:.3g} < "
                f"{form.min_singular_value:g}"
            )
        return a, np.concatenate((form.theta0, np.zeros(form.m + 1))), ()


class ActuatorSpace(native.NativeLoop, FormulationBase):
    """Pinocchio, an m-DOF reduction: theta integrated, kinematics solved at every stage.

    m is the mobility (nv - constraint rows): 2 on a steered corner, 1 without a rack.
    State x = [theta (m), theta' (m), W | anchor | tail], the anchor being the
    configuration at the last step's end with what was computed there: q_a
    (nq), theta_a, theta'_a, J_q_theta (m nv, row-major), Jdot theta' (nv) and the
    right-hand side (theta'', P); the tail is the selector's (empty for (s, y)).
    The anchor has zero time derivative and is refreshed by :meth:`end_step`; it
    warm-starts every stage solve with a second-order predictor q_a + J Dtheta
    + 1/2 tau^2 Jdot theta' (tau = Dtheta . theta'_a / |theta'_a|^2), and the
    first stage of a step (the anchor's own state) reuses the stored right-hand
    side.  So the object keeps no state between calls.  What theta is comes from
    the coordinate selector (:class:`ActuatorCoordinates`, or
    :class:`~pinsusp.dynamics.partition.JointPairCoordinates`).

    Args:
        susp: the suspension.
        coords: the coordinate selector.
        damper: include the dampers.
        s0, y0: initial (s, y) (m); zero initial velocity.
        min_singular_value: stop (SingularityError) when the smallest singular
            value of A falls below this.
        tol: kinematics residual tolerance (m).
        q0: the start's configuration (on the manifold) instead of the one solved at
            (s0, y0): a model whose (s, y) do not fix it (a bushed corner, mobility > 2:
            its held static start, :func:`pinsusp.model.held.held_equilibrium`).
    """

    space = "actuator"
    formulation = "pinocchio"
    load_names: tuple[str, ...] = ()

    def __init__(
        self,
        susp: Suspension,
        coords,
        *,
        damper: bool = False,
        s0: float = 0.05,
        y0: float = 0.05,
        min_singular_value: float = DEFAULT_MIN_SINGULAR_VALUE,
        tol: float = 1e-12,
        q0: np.ndarray | None = None,
    ) -> None:
        if not (math.isfinite(min_singular_value) and min_singular_value >= 0):
            raise InputError(f"min_singular_value must be >= 0, got {min_singular_value!r}")
        self.coords = coords
        self.susp = susp
        self.kind = susp.kind
        self.damper = bool(damper)
        self.report_names = susp.chart.names
        self.min_singular_value = min_singular_value
        self.tol = tol
        self.data = create_data(susp)
        self.red = Reduction(susp, self.data, damper=self.damper)
        self.fm = force_model(susp)
        nq, nv = susp.model.nq, susp.model.nv
        self._layout(nq, nv, susp.mobility)
        #: the driven coordinates' names: ("s", "y") with a rack, ("y",) without (or the rows')
        self.driven_names = getattr(coords, "names", None) or (
            ("s", "y") if susp.rack_index is not None else ("y",)
        )
        #: their units (m; a rotation's rad), for messages
        self.driven_units = getattr(coords, "units", None) or ("m",) * len(self.driven_names)
        if q0 is None:
            self.q0 = solve_kinematics(susp, self.data, s0, y0)
        else:
            self.q0 = np.array(q0, dtype=float)
            if self.q0.shape != (nq,):
                raise InputError(f"q0 has shape {self.q0.shape}, the model has nq = {nq}")
        self.theta0 = coords.theta0(self, s0, y0)
        self._kernel = native.kernel(susp, damper=self.damper)

    def _layout(self, nq: int, nv: int, m: int) -> None:
        """The sizes and the state's slices (the class docstring's layout; m the mobility)."""
        self.nq, self.nv = nq, nv
        self.m = m
        self.mass_matrix_dim = m
        i = 2 * m + 1
        self._iq = slice(i, i + nq)
        self._ith = slice(i + nq, i + nq + m)
        self._ithd = slice(i + nq + m, i + nq + 2 * m)
        self._ij = slice(i + nq + 2 * m, i + nq + 2 * m + m * nv)
        self._ijd = slice(i + nq + 2 * m + m * nv, i + nq + 2 * m + (m + 1) * nv)
        self._ider = slice(i + nq + 2 * m + (m + 1) * nv, i + nq + 3 * m + 1 + (m + 1) * nv)

    def sy_of(self, theta):
        """(s, y) (m) of the driven coordinates theta (rows: m of them; s = 0 without a rack)."""
        names = self.driven_names
        y = theta[names.index("y")]
        return (theta[names.index("s")] if "s" in names else 0.0 * y), y

    def _native_call(self, x0: np.ndarray, n_steps: int, dt: float, every: int,
                     first_step: int = 0):  # fmt: skip
        """The C++ RK4 loop's raw result (:class:`pinsusp.native.NativeLoop`)."""
        return self._kernel.run_actuator(
            x0, n_steps, dt, every, self.tol, self.min_singular_value,
            self.coords.native_switch_ratio, first_step=first_step,
            driven=list(self.coords.native_rows),
        )  # fmt: skip

    def batch_records(self, states: np.ndarray, times: np.ndarray | None = None):
        """Checks and outputs of recorded states in one kernel call, or None without it.

        A state recorded at a step's end carries its own configuration as anchor
        (end_step solved it at the state's theta): there q is the anchor and
        v = J_q_theta theta'.  A state the adaptive integrator interpolated
        between two steps carries the anchor of the step's start: its q and A are
        solved here from that anchor (:meth:`configuration`, as :meth:`checks`
        does), never read from the anchor.

        Returns:
            (checks, outputs) as
            :meth:`pinsusp.dynamics.configuration.PinocchioConfiguration.batch_records`.
        """
        if self._kernel is None:
            return None
        n, nv, m = states.shape[0], self.nv, self.m
        qs = states[:, self._iq].copy()
        vs = np.einsum("kij,kj->ki", states[:, self._ij].reshape(n, nv, m), states[:, m : 2 * m])
        for k in np.flatnonzero(np.any(states[:, :m] != states[:, self._ith], axis=1)):
            qs[k], vs[k] = self._configuration_velocity(0.0, states[k])
        checks, rows = native.records(self._kernel, self.susp, qs, vs, states[:, 2 * m])
        coords = self.coords

        def outputs(m: int):
            rq = rows(m)
            if not rq.shape[1]:  # no report coordinates: (s, y) from the rack joint and p8
                pairs = np.array([actuators(self.susp, self.data, q) for q in qs[:m]])
                return pairs[:, 0], pairs[:, 1], rq
            return (*coords.batch_sy(self, states, rq), rq)

        return checks, outputs

    def _configuration_velocity(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) at the state: q solved from its anchor, v = A^-1 [0; I_m] theta'."""
        q, a = self.configuration(t, x)
        factors = LAPACK_LU.require(a, "closure matrix A is singular")
        return q, driven_columns(factors, self.m) @ x[self.m : 2 * self.m]

    def _anchor(self, q: np.ndarray, a: np.ndarray, head: np.ndarray, tail=(),
                t: float = 0.0) -> np.ndarray:  # fmt: skip
        """The state [head | anchor at (q, A) | tail] with the anchor's terms evaluated at t."""
        m = self.m
        terms = self.coords.terms(self, q, a, head[m : 2 * m], t)
        return np.concatenate((head, q, head[: 2 * m], terms.J_qtheta.reshape(-1),
                               terms.Jdot_thetadot, terms.theta_dd, (terms.power,),
                               tail))  # fmt: skip

    def configuration(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, A) on the manifold at the state's theta, warm-started from its anchor.

        Raises:
            SimulationError: the kinematics do not converge (time, theta in the message).
        """
        dth = x[: self.m] - x[self._ith]
        q = x[self._iq] + x[self._ij].reshape(self.nv, self.m) @ dth
        thd = x[self._ithd]
        speed2 = thd @ thd
        if speed2 > 0.0:
            tau = (dth @ thd) / speed2
            q += (0.5 * tau * tau) * x[self._ijd]
        system = self.coords.system
        res = newton(lambda qq: system(self, qq, x), q, retract=operator.sub, lu=LAPACK_LU,
                     tol=self.tol, max_iter=9, factor_solution=False)  # fmt: skip
        if res is not None:
            return res.q, res.a
        raise SimulationError(f"{self.space}-space kinematics failed at t = {t:.6g} s, "
                              f"{self.coords.where(self, x)}", t=t)  # fmt: skip

    # -- Formulation protocol ---------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """The state at t = 0 (zero velocity)."""
        a, head, tail = self.coords.start(self)
        return self._anchor(self.q0, a, head, tail)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """[theta', theta'', P, 0...]."""
        m = self.m
        out = np.zeros_like(x)
        out[0:m] = x[m : 2 * m]
        if np.array_equal(x[: 2 * m], x[self._ith.start : self._ithd.stop]):
            out[m : 2 * m + 1] = x[self._ider]  # the anchor's own state (first stage): reuse
            return out
        q, a = self.configuration(t, x)
        terms = self.coords.terms(self, q, a, x[m : 2 * m], t)
        out[m : 2 * m] = terms.theta_dd
        out[2 * m] = terms.power
        return out

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Refresh the anchor (the selector may choose new coordinates or stop)."""
        if not math.isfinite(x[: 2 * self.m + 1].sum()):
            raise DivergenceError(f"run diverged at t = {t:.6g} s: the state is not finite", t=t)
        q, a = self.configuration(t, x)
        q, a, head, tail = self.coords.step_end(self, t, x, q, a)
        return self._anchor(q, a, head, tail, t)

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta| (m), |J v| (m/s), H (J), W (J), T (J)] at the state's configuration."""
        q, v = self._configuration_velocity(t, x)
        e, jac = closure_error(self.susp, self.data, q)
        h, kin = energy(self.susp, self.fm, self.data, q, v)
        w = x[2 * self.m]
        return np.array([math.sqrt(e @ e), float(np.linalg.norm(jac @ v)), h, w, kin])

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q) at the state."""
        q, _ = self.configuration(t, x)
        rq = coordinates.report_q(self.susp, self.data, q)
        if not rq.size:  # no report coordinates: (s, y) from the rack joint and p8
            return (*actuators(self.susp, self.data, q), rq)
        return (*self.coords.sy(self, x, rq), rq)

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Not provided in actuator space (the constraint forces are eliminated)."""
        raise InputError("cut-joint loads are not computed in actuator space")


class PinocchioActuator(ActuatorSpace):
    """Pinocchio, actuator space: theta = (s, y), or y without a rack (`ActuatorCoordinates`).

    Args:
        susp: the suspension.
        damper: include the dampers.
        s0, y0: initial (s, y) (m); zero initial velocity.
        min_singular_value: stop (SingularityError) when the smallest singular
            value of A = [J_eta; ds/dq; dy/dq] (no ds/dq row without a rack) falls below this.
        tol: kinematics residual tolerance (m).
        q0: the start instead of the one solved at (s0, y0) (:class:`ActuatorSpace`).
        rows: the driven coordinates (:class:`DrivenRow`) instead of the description's;
            by default (s, y) where they fix the corner, else :func:`driven_rows` (its
            bushing chains' coordinates too: :class:`DrivenCoordinates`).
    """

    def __init__(
        self,
        susp: Suspension,
        *,
        damper: bool = False,
        s0: float = 0.05,
        y0: float = 0.05,
        min_singular_value: float = DEFAULT_MIN_SINGULAR_VALUE,
        tol: float = 1e-12,
        q0: np.ndarray | None = None,
        rows=None,
    ) -> None:
        if rows is None and susp.mobility != susp.driven:
            rows = driven_rows(susp)
        coords = ActuatorCoordinates() if rows is None else DrivenCoordinates(rows)
        super().__init__(susp, coords, damper=damper, s0=s0, y0=y0,
                         min_singular_value=min_singular_value, tol=tol, q0=q0)  # fmt: skip
