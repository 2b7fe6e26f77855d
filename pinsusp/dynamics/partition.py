"""Generalized coordinate partitioning (Wehage and Haug): an m-DOF reduction without a dead centre.

The actuator coordinates (s, y) stop being coordinates where the MPS steering
linkage reaches its dead centre (docs/model.md), and
:class:`~pinsusp.dynamics.actuator.PinocchioActuator`
stops there.  Here the m independent coordinates (m the mobility: 2 with a rack,
1 without) are m joint coordinates theta = (q_i, q_j, ...), chosen where the square
matrix

    A = [J_eta; e_i^T; e_j^T; ...]

is best conditioned (the largest smallest singular value over all sets of m
joints), and chosen again between steps when sigma_min(A) falls below
``switch_ratio`` times its value at the last choice.  Everything else is the
actuator-space method: the closed-loop kinematics solved at every Runge-Kutta
stage from the step's anchor (Newton on [eta; q_i - theta_1; ...]),
J_q_theta = A^-1 [0; I_m], the drift term (zero for the coordinate rows),
M_theta, C_theta theta', G_theta, tau_theta and theta''.  A new partition is a
change of coordinates of the same state between two steps: theta = q[(i, j, ...)],
theta' = v[(i, j, ...)].  The partition in use is part of the state (its last m + 1
entries: the m indices and sigma_min at the choice), so nothing is kept between calls.

SI units: theta in m or rad according to the joint (prismatic or revolute).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from pinsusp import native
from pinsusp.dynamics.actuator import (
    LAPACK_LU,
    ActuatorSpace,
    DrivenCoordinates,
    Reduction,
    driven_columns,
)
from pinsusp.errors import InputError, SingularityError
from pinsusp.model.kinematics import closure_error
from pinsusp.model.suspension import Suspension

__all__ = [
    "EXHAUSTIVE_LIMIT",
    "TIE",
    "ActuatedSystem",
    "ClosedLoopSystem",
    "JointPairCoordinates",
    "PartitionedSystem",
    "PinocchioPartitioned",
    "best_partition",
    "closed_loop_system",
    "greedy_partition",
    "partition_system",
]

#: Most m-subsets of the joints :func:`best_partition` tries one by one (C(16, 10) = 8008:
#: the bushed MacPherson corner); above it the choice is greedy.
EXHAUSTIVE_LIMIT = 20_000
#: Relative band of a tie between two pivots of :func:`greedy_partition`.
TIE = 1e-9


def partition_system(
    susp: Suspension, data, q: np.ndarray, pair: tuple[int, ...], theta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Residual and Jacobian of [eta; q_i - theta_1; q_j - theta_2; ...].

    The eta rows are those of :func:`pinsusp.model.kinematics.closure_system` (cut
    errors in the cuts' local frames, sign flipped so that A = d r / dv).

    Args:
        susp: the suspension (q in R^nv).
        data: its workspace.
        q: configuration.
        pair: the indices (i, j, ...) in q and v of the m independent coordinates.
        theta: their target values.

    Returns:
        (r, A): r of size nv and A = d r / dv (nv x nv).
    """
    e, jac = closure_error(susp, data, q)
    nv, nc = susp.model.nv, susp.n_constraints
    a = np.zeros((nv, nv))
    a[:nc] = jac
    r = np.empty(nv)
    r[:nc] = -e
    for row, (k, target) in enumerate(zip(pair, theta, strict=True)):
        a[nc + row, k] = 1.0
        r[nc + row] = q[k] - target
    return r, a


def greedy_partition(jac: np.ndarray, m: int) -> tuple[int, ...]:
    """The m joints chosen greedily: pivoted Cholesky of the null-space projector of J_eta.

    P = I - J^T (J J^T)^-1 J is the row Gram matrix N N^T of any orthonormal basis N of
    the null space (the joint velocities the closures allow), so each pivot adds the
    joint whose row of N has the largest part outside the rows already chosen: a greedy
    maximum of |det N[(i, j, ...)]|, on which ||J_q_theta|| = 1 / sigma_min(N[(i, j, ...)])
    depends.  O(nv^2 m) instead of C(nv, m) subsets.  A pivot within a relative
    :data:`TIE` of the largest goes to the lowest index (a symmetric car's left and right
    joints tie to rounding; the C++ loop decides ties alike).

    Returns:
        The m indices, increasing.
    """
    nv = jac.shape[1]
    p = np.eye(nv) - jac.T @ np.linalg.solve(jac @ jac.T, jac)
    d = np.diag(p).copy()
    low = np.zeros((nv, m))
    free = np.ones(nv, dtype=bool)
    for k in range(m):
        top = np.max(d[free])
        if not top > 0.0:  # the closures lost rank: any joint left (sigma_min(A) will tell)
            free[np.flatnonzero(free)[0]] = False
            continue
        i = int(np.flatnonzero(free & (d >= (1.0 - TIE) * top))[0])
        low[:, k] = (p[:, i] - low[:, :k] @ low[i, :k]) / math.sqrt(d[i])
        d -= low[:, k] ** 2
        free[i] = False
    return tuple(int(i) for i in np.flatnonzero(~free))


def best_partition(
    susp: Suspension, data, q: np.ndarray
) -> tuple[tuple[int, ...], float, np.ndarray]:
    """The m joint coordinates (m the mobility) that make A well conditioned at q.

    Every m-subset of the nv joints is tried (the largest sigma_min(A)) when there are
    at most :data:`EXHAUSTIVE_LIMIT` of them (every corner, the bushed ones too); else
    the choice is :func:`greedy_partition`'s (the four-post rig: C(31, 7) = 2.6 million
    subsets).

    Returns:
        ((i, j, ...), sigma_min of A, A).
    """
    m = susp.mobility
    _, a = partition_system(susp, data, q, tuple(range(m)), np.zeros(m))
    nc = susp.n_constraints
    if math.comb(susp.model.nv, m) > EXHAUSTIVE_LIMIT:
        pair = greedy_partition(a[:nc], m)
        a[nc:] = 0.0
        a[np.arange(nc, nc + m), list(pair)] = 1.0
        return pair, native.smallest_singular_value(a), a
    best = (tuple(range(m)), -1.0, a)
    for pair in itertools.combinations(range(susp.model.nv), m):
        cand = a.copy()
        cand[nc:] = 0.0
        cand[np.arange(nc, nc + m), list(pair)] = 1.0
        sigma = native.smallest_singular_value(cand)
        if sigma > best[1]:
            best = (pair, sigma, cand)
    return best


class JointPairCoordinates:
    """Coordinate selector theta = (q_i, q_j, ...) (m joints), re-chosen as the linkage moves.

    The other selector of :class:`~pinsusp.dynamics.actuator.ActuatorSpace` (see
    :class:`~pinsusp.dynamics.actuator.ActuatorCoordinates`): the state's tail is
    (i, j, ..., sigma_min of A at the choice).

    Args:
        joint_names: the joint of each coordinate of q (messages, history).
        switch_ratio: choose the coordinates again when sigma_min(A) falls below
            this fraction of its value at the last choice (0 < ratio < 1).
        m: the number of coordinates (the mobility).

    Raises:
        InputError: a switch ratio outside (0, 1).
    """

    def __init__(self, joint_names: tuple[str, ...], switch_ratio: float, m: int = 2) -> None:
        if not (math.isfinite(switch_ratio) and 0.0 < switch_ratio < 1.0):
            raise InputError(f"switch_ratio must be in (0, 1), got {switch_ratio!r}")
        self.joint_names = tuple(joint_names)
        self.switch_ratio = float(switch_ratio)
        self.native_switch_ratio = self.switch_ratio
        self.m = int(m)

    def partition(self, x: np.ndarray) -> tuple[int, ...]:
        """The indices (i, j, ...) in q of the state's independent coordinates."""
        return tuple(int(k) for k in x[-self.m - 1 : -1])

    def theta0(self, form, s0: float, y0: float) -> np.ndarray:
        """Unused: the start's theta is the best partition's (:meth:`start`)."""
        return np.zeros(self.m)

    def system(self, form, q: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual and matrix A of [eta; q_i - theta_1; q_j - theta_2; ...]."""
        return partition_system(form.susp, form.data, q, self.partition(x), x[: self.m])

    #: No driven rows for the kernel (the partition's joints are in the state's tail).
    native_rows: tuple = ()

    def terms(self, form, q, a, thetad, t: float = 0.0):
        """The reduction in joint coordinates (their drift rows are zero)."""
        return form.red.terms(q, a, thetad, p8_row=False, t=t)

    def where(self, form, x: np.ndarray) -> str:
        """The state's coordinates, for messages."""
        return native.joint_text([self.joint_names[k] for k in self.partition(x)], x[: self.m])

    def start(self, form) -> tuple[np.ndarray, np.ndarray, tuple]:
        """(A, head, tail) at t = 0 (zero velocity) in the best partition at form.q0."""
        q0 = form.q0
        pair, sigma, a = best_partition(form.susp, form.data, q0)
        head = np.concatenate((q0[list(pair)], np.zeros(self.m + 1)))
        return a, head, (*(float(k) for k in pair), sigma)

    def step_end(self, form, t: float, x: np.ndarray, q: np.ndarray, a: np.ndarray):
        """(q, A, head, tail) after a step; new coordinates when A's conditioning drops."""
        m = self.m
        sigma = native.smallest_singular_value(a)
        tail = x[-m - 1 :]
        if sigma >= self.switch_ratio * tail[-1]:
            return q, a, x[: 2 * m + 1].copy(), tail.copy()
        v = driven_columns(LAPACK_LU.require(a, "closure matrix A is singular"), m) @ x[m : 2 * m]
        pair, sigma, a = best_partition(form.susp, form.data, q)
        if sigma < form.min_singular_value:
            at, bound = f"t = {t:.6g} s", form.min_singular_value
            raise SingularityError(native.no_partition_message(at, sigma, bound, m), t=t)
        idx = list(pair)
        head = np.concatenate((q[idx], v[idx], [x[2 * m]]))
        return q, a, head, (*(float(k) for k in pair), sigma)

    def sy(self, form, x: np.ndarray, rq: np.ndarray) -> tuple[float, float]:
        """(s, y) (m) from the report coordinates rq."""
        return float(rq[5]), float(rq[7])

    def batch_sy(self, form, states: np.ndarray, rq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(s, y) of recorded states from their report coordinates (one row each)."""
        return rq[:, 5], rq[:, 7]

    def history(self, times: np.ndarray, states: np.ndarray) -> list[dict]:
        """The independent coordinates in use: one entry per change, with its first time (s).

        Returns:
            ``[{"t": t, "joints": [name_i, name_j]}, ...]`` over the recorded states.
        """
        out: list[dict] = []
        for t, x in zip(times, states, strict=True):
            joints = [self.joint_names[k] for k in self.partition(x)]
            if not out or out[-1]["joints"] != joints:
                out.append({"t": float(t), "joints": joints})
        return out


class PinocchioPartitioned(ActuatorSpace):
    """Pinocchio, m-DOF reduction in m joint coordinates re-chosen as the linkage moves.

    :class:`~pinsusp.dynamics.actuator.ActuatorSpace` with the selector
    :class:`JointPairCoordinates`.  The state is the actuator-space state
    [theta, theta', W | anchor] followed by (i, j, ..., sigma_min at the choice).
    Fixed-step RK4 runs use the C++ loop (:mod:`pinsusp.native`) unless
    ``PINSUSP_NATIVE=0``.

    Args:
        susp: the suspension.
        damper: include the dampers.
        s0, y0: initial (s, y) (m); zero initial velocity.
        switch_ratio: choose the coordinates again when sigma_min(A) falls below
            this fraction of its value at the last choice (0 < ratio < 1).
        min_singular_value: stop (SingularityError) if even the best pair gives
            sigma_min below this (the loop-closure Jacobian itself losing rank).
        tol: kinematics residual tolerance (m).
        q0: the start's configuration instead of the one solved at (s0, y0)
            (:class:`~pinsusp.dynamics.actuator.ActuatorSpace`; a bushed corner's held start).
    """

    space = "partitioned"

    def __init__(
        self,
        susp: Suspension,
        *,
        damper: bool = False,
        s0: float = 0.05,
        y0: float = 0.05,
        switch_ratio: float = 0.5,
        min_singular_value: float = 1e-6,
        tol: float = 1e-12,
        q0: np.ndarray | None = None,
    ) -> None:
        coords = JointPairCoordinates(susp.model.names[1:], switch_ratio, susp.mobility)
        super().__init__(susp, coords, damper=damper, s0=s0, y0=y0,
                         min_singular_value=min_singular_value, tol=tol, q0=q0)  # fmt: skip
        self.switch_ratio = coords.switch_ratio
        self.joint_names = coords.joint_names

    def partition(self, x: np.ndarray) -> tuple[int, ...]:
        """The indices (i, j, ...) in q of the state's independent coordinates."""
        return self.coords.partition(x)

    def coordinate_history(self, times: np.ndarray, states: np.ndarray) -> list[dict]:
        """The independent coordinates in use (:meth:`JointPairCoordinates.history`)."""
        return self.coords.history(times, states)


@dataclass(frozen=True, eq=False)
class ClosedLoopSystem:
    """A closed-loop model that is not a corner, for :class:`PartitionedSystem` (the rig).

    Made by :func:`closed_loop_system`; it has what :mod:`pinsusp.model.kinematics`'s
    closure functions read of a suspension, and the forces and potential of its elements.

    Attributes:
        name: for messages.
        model: the open tree (1-DOF joints) with a frame pair per loop cut.
        constraint_models: its loop cuts (``CONTACT_3D``, LOCAL).
        constraint_list: the same in a list.
        cut_frames: per cut, the frames (side 1, side 2) at the cut's two placements.
        forces: (q, v, damper, t) -> (tau, P): every generalised force but gravity (N, N m)
            and the power the dampers dissipate (W), at time t (s).
        potential: q -> V (J), gravity's and every conservative force's.
        kernel: the C++ kernel of the same model and forces, or None (the Python loop).
        driven: its driven coordinates for the actuator space (:class:`ActuatedSystem`):
            :class:`~pinsusp.dynamics.driven.DrivenRow`, as many as the mobility.
    """

    name: str
    model: pin.Model
    constraint_models: pin.StdVec_RigidConstraintModel
    constraint_list: list
    cut_frames: tuple[tuple[int, int], ...]
    forces: Callable
    potential: Callable
    kernel: object = None
    frames: dict = field(default_factory=dict)
    driven: tuple = ()

    @property
    def n_constraints(self) -> int:
        """Loop-closure rows (3 per cut)."""
        return 3 * len(self.cut_frames)

    @property
    def mobility(self) -> int:
        """The velocity dimension less the loop-closure rows."""
        return self.model.nv - self.n_constraints


def closed_loop_system(model: pin.Model, cuts, forces: Callable, potential: Callable, *,
                       name: str = "model", kernel=None,
                       driven: tuple = ()) -> ClosedLoopSystem:  # fmt: skip
    """A :class:`ClosedLoopSystem` from a model and its cuts (the model is copied, not changed).

    Args:
        model: the open tree.
        cuts: per cut (joint a, SE3 a, joint b, SE3 b), as
            :attr:`pinsusp.vehicle.multibody.VehicleModel.cuts`.
        forces: (q, v, damper, t) -> (tau, P), gravity excluded.
        potential: q -> V (J), gravity included.
        name: for messages.
        kernel: the C++ kernel of the same model and forces, or None.
        driven: the actuator space's driven coordinates (:class:`ClosedLoopSystem`).
    """
    model = pin.Model(model)
    cms, frames = pin.StdVec_RigidConstraintModel(), []
    for k, (ja, pa, jb, pb) in enumerate(cuts):
        pair = tuple(model.addFrame(pin.Frame(f"cut{k}_{side}", int(j), 0, place,
                                              pin.FrameType.OP_FRAME), False)
                     for side, j, place in (("a", ja, pa), ("b", jb, pb)))  # fmt: skip
        frames.append(pair)
        cms.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, int(ja), pa,
                                            int(jb), pb, pin.ReferenceFrame.LOCAL))  # fmt: skip
    return ClosedLoopSystem(name, model, cms, list(cms), tuple(frames), forces, potential, kernel,
                            driven=tuple(driven))  # fmt: skip


def _bind_system(form, system: ClosedLoopSystem, q0, *, damper: bool, min_singular_value: float,
                 tol: float) -> None:  # fmt: skip
    """Set up ``form`` (coordinates already in form.coords) on a closed-loop system from q0."""
    if not (math.isfinite(min_singular_value) and min_singular_value >= 0):
        raise InputError(f"min_singular_value must be >= 0, got {min_singular_value!r}")
    model = system.model
    form.susp, form.damper = system, bool(damper)
    form.report_names = tuple(model.names[1:])
    form.min_singular_value, form.tol = min_singular_value, tol
    cds = pin.StdVec_RigidConstraintData()
    for cm in system.constraint_models:
        cds.append(cm.createData())
    form.data = SimpleNamespace(pin=model.createData(), constraint_datas=cds,
                                constraint_data_list=list(cds))  # fmt: skip
    form.red = Reduction(system, form.data, damper=form.damper, forces=system.forces)
    form._layout(model.nq, model.nv, system.mobility)
    form.q0 = np.array(q0, dtype=float)
    if form.q0.shape != (model.nq,):
        raise InputError(f"q0 has shape {form.q0.shape}, the model has nq = {model.nq}")
    form._kernel = system.kernel


class PartitionedSystem(PinocchioPartitioned):
    """The partitioned space of a :class:`ClosedLoopSystem` (any mobility), from a given q0.

    :class:`PinocchioPartitioned` with the system's forces and potential instead of a
    corner's; outputs (0, 0, q) (no (s, y): the four-post rig's as
    :class:`pinsusp.vehicle.ride.FourPostFormulation`'s).  Forces must not depend on time
    (the rig on level posts).

    Args:
        system: the model.
        q0: the start (on the loop closures), zero velocity.
        damper: include the dampers.
        switch_ratio, min_singular_value, tol: as :class:`PinocchioPartitioned`.
    """

    kind = "closed_loop"

    def __init__(self, system: ClosedLoopSystem, q0: np.ndarray, *, damper: bool = False,
                 switch_ratio: float = 0.5, min_singular_value: float = 1e-6,
                 tol: float = 1e-12) -> None:  # fmt: skip
        model = system.model
        self.coords = JointPairCoordinates(model.names[1:], switch_ratio, system.mobility)
        self.switch_ratio, self.joint_names = self.coords.switch_ratio, self.coords.joint_names
        _bind_system(self, system, q0, damper=damper, min_singular_value=min_singular_value,
                     tol=tol)  # fmt: skip
        self.theta0 = np.zeros(self.m)

    def batch_records(self, states: np.ndarray, times: np.ndarray | None = None):
        """None: the checks and outputs per state (:meth:`checks`, :meth:`outputs`)."""
        return None

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta| (m), |J v| (m/s), H = T + V (J), W (J), T (J)] at the state."""
        q, v = self._configuration_velocity(t, x)
        e, jac = closure_error(self.susp, self.data, q)
        kin = float(pin.computeKineticEnergy(self.susp.model, self.data.pin, q, v))
        h = kin + float(self.susp.potential(q))
        return np.array([math.sqrt(e @ e), float(np.linalg.norm(jac @ v)), h, x[2 * self.m], kin])

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(0, 0, q): no (s, y) on such a model."""
        q, _ = self.configuration(t, x)
        return 0.0, 0.0, q


class ActuatedSystem(PartitionedSystem):
    """The actuator space of a :class:`ClosedLoopSystem` in its driven rows (``system.driven``).

    :class:`PartitionedSystem`'s forces, energy and outputs with the coordinates fixed to
    the system's driven coordinates (:class:`~pinsusp.dynamics.actuator.DrivenCoordinates`:
    the four-post rig's body joints and wheel heights), never re-chosen; the run stops
    (``SingularityError``) below ``min_singular_value`` and a start where they do not fix
    the mechanism is an ``InputError`` naming them.

    Args:
        system: the model (with ``driven``).
        q0: the start (on the loop closures), zero velocity.
        damper: include the dampers.
        min_singular_value, tol: as :class:`~pinsusp.dynamics.actuator.PinocchioActuator`.
    """

    space = "actuator"

    def __init__(self, system: ClosedLoopSystem, q0: np.ndarray, *, damper: bool = False,
                 min_singular_value: float = 5e-3, tol: float = 1e-12) -> None:  # fmt: skip
        self.coords = DrivenCoordinates(system.driven)
        self.driven_names, self.driven_units = self.coords.names, self.coords.units
        _bind_system(self, system, q0, damper=damper, min_singular_value=min_singular_value,
                     tol=tol)  # fmt: skip
        self.theta0 = self.coords.theta0(self, 0.0, 0.0)

    #: The coordinates never change.
    coordinate_history = None

    def partition(self, x: np.ndarray) -> tuple[int, ...]:
        """Not a partition: the driven rows (:attr:`coords`)."""
        raise InputError("the actuator space has driven rows, not a partition of the joints")
