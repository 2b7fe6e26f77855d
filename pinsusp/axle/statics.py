"""Static equilibrium of an axle on its closed-loop manifold (docs/axle.md, "Axle statics").

The axle (chassis fixed, rack held at s) is at rest when the total potential

    V(x) = sum_e V_e(q) + sum_sides V_tyre(z_p8 - g_side - h) - F_0 h - sum_k f F_k . p_k(q)

is stationary on the constraint set: the loop closures of both sides (cut ball joints,
p_a - p_b = 0, world axes), the rack row q_rack = s, and, for a side whose tyre is
rigid (a wheel pad, ``hold``), z_p8 - p8_ref = g_side + h.  x is q, plus the heave h of
the ground when ``total_force`` F_0 is given (then dV/dh = 0 holds the total vertical
tyre force at F_0).  The elements e are the list :func:`axle_elements` returns (gravity,
each side's spring, ...); the tyre of a side is the corner's vertical tyre spring
(rate kt, static deflection m5 g / kt) between its contact point p8 and a ground at
height g_side (+ h) above the corner's road (the corner's tyre at g = h = 0); the loads
F_k are dead forces (world axes) at material points, scaled by the load factor f.

Newton on the KKT system is :meth:`pinsusp.model.statics.StaticProblem.solve` (this class
is a :class:`~pinsusp.model.statics.StaticProblem` with its own :meth:`AxleStatics.evaluate`
and :meth:`AxleStatics.potential`); every derivative is analytic, the contracted point
Hessians :func:`~pinsusp.model.statics.point_hessian_dot`.

Each side's spring is the corner's: a :class:`~pinsusp.model.elements.FrameSpringDamper`
between the side's spring frames (:attr:`pinsusp.axle.model.Side.spring`,
``<side>_spring_end_top/_bottom``: the description's ``spring_points``, o2-p1 on a strut,
o3-p7 on a spring leg, on the slide joint's two parts, or the ends of a spring on its own
line), rate ks, rest length l0 + l7 (spring length L = |top - bottom| - l7, free length l0,
no preload beyond that: the corner file's values).  The corner files have no bump or
rebound stops (they are a ride-rig option) and a damper on its own line exerts no static
force: neither is an element here.  Bushed corners add their bushings
(:mod:`pinsusp.axle.corner_bushings`, group ``bushings``).

**Adding a force element** (the anti-roll bar): an element is any object with

    name: str      # what it is in a message
    group: str     # its roll-stiffness column: "springs", "gravity", "bar", ...
    def terms(self, problem, q, hessian) -> (grad (nv,), hess (nv, nv) or None)
    def potential(self, problem, q) -> float   # J

``terms`` is called with the joint Jacobians at q already computed in ``problem.pd``
(``problem.point(joint, local)`` gives a body point and its 6 x nv world Jacobian); grad is
dV_e/dq and hess d2V_e/dq2 (nv = ``axle.model.nv``).  Add it to the list in
:func:`axle_elements` (one line: ``return [*base, *bar_elements(axle)]``); the statics,
the roll test and its roll stiffness column for that ``group`` (``roll_stiffness_<group>``)
then include it with no other change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle.bar import bar_elements
from pinsusp.axle.bar_mounts import mount_elements
from pinsusp.axle.corner_bushings import CornerBushingElement
from pinsusp.axle.model import Axle
from pinsusp.errors import InputError
from pinsusp.model.elements import FrameSpringDamper
from pinsusp.model.forces import force_model
from pinsusp.model.statics import (
    StaticProblem,
    StaticState,
    constraint_cuts,
    contracted_hessian,
    point_hessian_dot,
)

__all__ = [
    "AxleState",
    "AxleStatics",
    "Gravity",
    "LineSpring",
    "Tyre",
    "axle_elements",
    "body_point",
    "equilibrium",
    "spring_elements",
]

_EZ = np.array([0.0, 0.0, 1.0])


class Gravity:
    """Gravity on every body of the axle (Pinocchio's generalised gravity and its derivative)."""

    name = "gravity"
    group = "gravity"

    def terms(self, problem, q, hessian):
        """(dV/dq, d2V/dq2) of gravity."""
        model, pg = problem.model, problem.pg
        grad = pin.computeGeneralizedGravity(model, pg, q).copy()
        if not hessian:
            return grad, None
        return grad, pin.computeGeneralizedGravityDerivatives(model, pg, q).copy()

    def potential(self, problem, q) -> float:
        """The potential sum m g z_COM (J)."""
        return float(pin.computePotentialEnergy(problem.model, problem.pg, q))


@dataclass(frozen=True, eq=False)
class LineSpring:
    """A spring on its line between two body points (a side's coil spring).

    Attributes:
        name: ``left_spring`` / ``right_spring``.
        line: the element (rate ks, rest l0 + l7, on the model's joints).
        l7: the strut's or leg's non-spring length (m): spring length = |p_b - p_a| - l7.
        group: ``springs``.
    """

    name: str
    line: FrameSpringDamper
    l7: float
    group: str = "springs"

    def terms(self, problem, q, hessian):
        """(dV/dq, d2V/dq2) (:meth:`StaticProblem.line_terms`)."""
        return problem.line_terms(self.line, hessian)

    def potential(self, problem, q) -> float:
        """1/2 ks (L - l0)^2 (J)."""
        return float(self.line.potential(problem.model, problem.pd, q))

    def force(self, problem, q) -> float:
        """The spring force (N, compression positive): ks (l0 - L)."""
        length = self.line.length(problem.model, problem.pd, q)
        return float(self.line.rate * (self.line.rest - length) + self.line.preload)

    def length(self, problem, q) -> float:
        """The spring length L (m)."""
        return float(self.line.length(problem.model, problem.pd, q)) - self.l7


def body_point(model, frame: int) -> tuple[int, np.ndarray]:
    """(parent joint, point in that joint's frame) of a frame's origin."""
    f = model.frames[frame]
    return int(f.parentJoint), np.array(f.placement.translation)


def spring_elements(axle: Axle) -> list[LineSpring]:
    """Each side's coil spring on its line between the side's spring-point frames."""
    out = []
    for side in axle.sides:
        fe = side.corner.geometry.forces
        (ja, pa), (jb, pb) = (body_point(axle.model, f) for f in side.spring)
        line = FrameSpringDamper(
            name=f"{side.name}_spring", joint_a=ja, point_a=pa, joint_b=jb, point_b=pb,
            rate=fe.ks, damping=0.0, rest=fe.l0 + fe.l7,
        )  # fmt: skip
        out.append(LineSpring(f"{side.name}_spring", line, fe.l7))
    return out


def axle_elements(axle: Axle) -> list:
    """The axle's force elements but the tyres, in the order the statics sum them.

    The one place they are listed: gravity, the two coil springs (and, appended here, any
    further element such as the anti-roll bar and its mount bushings; see the module
    docstring).
    """
    base = [Gravity(), *spring_elements(axle)]
    bushed = [] if axle.bushings is None else [CornerBushingElement(axle.bushings)]
    return [*base, *bar_elements(axle), *mount_elements(axle), *bushed]


@dataclass(frozen=True)
class Tyre:
    """A side's vertical tyre spring: F = -kt (z_p8 - p8_ref - offset - g - h), up on the wheel.

    Attributes:
        joint: p8's parent joint.
        point: p8 in that joint's frame.
        reference: the side's travel reference height p8_ref (world z, m).
        offset: the corner's static deflection m5 g / kt (m).
        rate: kt (N/m).
    """

    joint: int
    point: np.ndarray
    reference: float
    offset: float
    rate: float


def _tyres(axle: Axle) -> tuple[Tyre, Tyre]:
    out = []
    for side in axle.sides:
        fm = force_model(side.corner)
        j, p = body_point(axle.model, side.p8)
        out.append(Tyre(j, p, side.p8_height, fm.tyre_offset, fm.kt))
    return tuple(out)


class AxleStatics(StaticProblem):
    """Potential, constraints and their derivatives of the axle's statics.

    Args:
        axle: the axle.
        ground: (g_left, g_right): each tyre's ground height above the corner's road (m).
        rack: the rack travel s held (m; 0 without a rack).
        hold: per side, a rigid tyre (a wheel pad: z_p8 - p8_ref = g + h, its force a
            multiplier) instead of the tyre spring.
        total_force: ``None`` (the ground fixed), or F_0 (N): the ground's heave h is then
            an unknown (the last entry of x) and the tyre forces sum to F_0.
        loads: dead loads, scaled by the load factor of :meth:`solve`.
        elements: the force elements (default :func:`axle_elements`).
    """

    def __init__(self, axle: Axle, *, ground=(0.0, 0.0), rack: float = 0.0, hold=(False, False),
                 total_force: float | None = None, loads=(), elements=None) -> None:  # fmt: skip
        g = np.array(ground, dtype=float)
        if g.shape != (2,) or not np.all(np.isfinite(g)):
            raise InputError(f"ground heights are (left, right), 2 finite metres; got {ground!r}")
        if axle.rack_index is None and rack != 0.0:
            raise InputError(f"{axle.name} has no steering (no rack): s must be 0, got {rack!r}")
        self.axle = axle
        model = axle.model
        self.set_model(model)
        self.nq = model.nv
        self.heave = total_force is not None
        self.total_force = 0.0 if total_force is None else float(total_force)
        self.nv = model.nv + (1 if self.heave else 0)
        self.bush = axle.bushings  # the corners' (None: ideal joints; solve checks crushing)
        self.rack_index = axle.rack_index
        self.rack_row = axle.rack_index is not None
        self.rack = float(rack)
        self.ground = g
        self.hold = tuple(bool(h) for h in hold)
        self.elements = axle_elements(axle) if elements is None else list(elements)
        self.tyres = _tyres(axle)
        self.loads = tuple(loads)
        self.extra = ()
        self.set_points(constraint_cuts(axle.constraint_list))
        self.m = self.nc + (1 if self.rack_row else 0) + sum(self.hold)
        self.load_gradient = np.zeros(self.nv)
        self.jacobian = np.zeros((self.m, self.nv))

    # ------------------------------------------------------------ pieces
    def heave_of(self, x: np.ndarray) -> float:
        """The ground's heave h (m) of x (0 with the ground fixed)."""
        return float(x[self.nq]) if self.heave else 0.0

    def deflection(self, i: int, z: float, x: np.ndarray) -> float:
        """z_p8 - p8_ref - g_i - h (m): the side's travel above its ground."""
        return z - self.tyres[i].reference - self.ground[i] - self.heave_of(x)

    def evaluate(self, x: np.ndarray, mu: np.ndarray, factor: float = 0.0, *, hessian=True):
        """Residual [grad V + A^T mu; g] and KKT matrix (``None`` without ``hessian``)."""
        model, nq, nv, m = self.model, self.nq, self.nv, self.m
        q = x[:nq]
        pin.computeJointJacobians(model, self.pd, q)
        grad = np.zeros(nv)
        hess = np.zeros((nv, nv))
        for e in self.elements:
            ge, he = e.terms(self, q, hessian)
            grad[:nq] += ge
            if hessian:
                hess[:nq, :nq] += he
        a = np.zeros((m, nv))
        g = np.zeros(m)
        pts, j6 = self.points()
        fk = self.closure_rows(pts, j6, mu, a[:, :nq], g)
        if hessian:
            hess[:nq, :nq] += contracted_hessian(j6, fk)
        row = self.nc
        if self.rack_row:
            a[row, self.rack_index] = 1.0
            g[row] = q[self.rack_index] - self.rack
            row += 1
        for i, t in enumerate(self.tyres):
            p, jp = self.point(t.joint, t.point)
            jz = jp[2]
            travel = self.deflection(i, float(p[2]), x)
            if self.hold[i]:
                a[row, :nq] = jz
                if self.heave:
                    a[row, nq] = -1.0
                g[row] = travel
                if hessian:
                    hess[:nq, :nq] += point_hessian_dot(jp, mu[row] * _EZ)
                row += 1
                continue
            f = t.rate * (travel - t.offset)  # dV/dz = -F
            grad[:nq] += f * jz
            if self.heave:
                grad[nq] -= f
            if hessian:
                hess[:nq, :nq] += t.rate * np.outer(jz, jz) + point_hessian_dot(jp, f * _EZ)
                if self.heave:
                    hess[:nq, nq] -= t.rate * jz
                    hess[nq, :nq] -= t.rate * jz
                    hess[nq, nq] += t.rate
        if self.heave:
            grad[nq] -= self.total_force
        self.load_gradient = np.zeros(nv)
        for ld in self.loads:
            p, jp = self.point(ld.joint, np.asarray(ld.point, dtype=float))
            gl = jp[:3].T @ ld.force
            self.load_gradient[:nq] += gl
            grad[:nq] -= factor * gl
            if hessian:
                hess[:nq, :nq] -= point_hessian_dot(jp, factor * np.asarray(ld.force, dtype=float))
        return self.system(grad, hess, a, g, mu, hessian)

    def potential(self, x: np.ndarray, factor: float = 0.0) -> float:
        """V(x) (J), for finite-difference checks."""
        model, nq = self.model, self.nq
        q = x[:nq]
        v = sum(e.potential(self, q) for e in self.elements)
        pin.forwardKinematics(model, self.pd, q)
        for i, t in enumerate(self.tyres):
            mj = self.pd.oMi[t.joint]
            z = float((mj.rotation @ t.point + mj.translation)[2])
            if not self.hold[i]:
                v += 0.5 * t.rate * (self.deflection(i, z, x) - t.offset) ** 2
        v -= self.total_force * self.heave_of(x)
        for ld in self.loads:
            mj = self.pd.oMi[ld.joint]
            v -= float(factor * ld.force @ (mj.rotation @ ld.point + mj.translation))
        return float(v)

    def tyre_forces(self, state: StaticState) -> tuple[float, float]:
        """Each side's vertical tyre (or pad) force, up on the wheel (N)."""
        x, mu = state.q, state.mu
        pin.forwardKinematics(self.model, self.pd, x[: self.nq])
        out = []
        row = self.nc + (1 if self.rack_row else 0)
        for i, t in enumerate(self.tyres):
            if self.hold[i]:
                out.append(-float(mu[row]))
                row += 1
                continue
            mj = self.pd.oMi[t.joint]
            z = float((mj.rotation @ t.point + mj.translation)[2])
            out.append(-t.rate * (self.deflection(i, z, x) - t.offset))
        return out[0], out[1]

    def start(self, q0: np.ndarray | None = None) -> np.ndarray:
        """The unknowns x at the design pose (or ``q0``) with the rack at s and the heave 0."""
        q = pin.neutral(self.model) if q0 is None else np.array(q0[: self.nq], dtype=float)
        if self.rack_row:
            q[self.rack_index] = self.rack
        return np.concatenate([q, [0.0]]) if self.heave else q


@dataclass
class AxleState:
    """A solved static state of the axle.

    Attributes:
        problem: the :class:`AxleStatics` it solves.
        state: Newton's :class:`~pinsusp.model.statics.StaticState` (x = q [+ h], mu).
        tyre_forces: (left, right) vertical tyre forces, up on the wheel (N).
        spring_forces: (left, right) spring forces, compression positive (N).
        spring_lengths: (left, right) spring lengths (m).
        heave: the ground's heave h (m).
    """

    problem: AxleStatics
    state: StaticState
    tyre_forces: tuple[float, float]
    spring_forces: tuple[float, float]
    spring_lengths: tuple[float, float]
    heave: float

    @property
    def q(self) -> np.ndarray:
        """The configuration."""
        return self.state.q[: self.problem.nq]


def equilibrium(problem: AxleStatics, x0=None, mu0=None, *, factor: float = 0.0,
                tol: float = 1e-9, what: str = "axle static equilibrium") -> AxleState:  # fmt: skip
    """Solve ``problem`` from ``x0`` (default its design start) and evaluate its forces.

    Raises:
        FoldError: no stable equilibrium (one line saying when).
    """
    x = problem.start() if x0 is None else np.array(x0, dtype=float)
    st = problem.solve(x, mu0, factor=factor, tol=tol, what=what, max_iter=40)
    q = st.q[: problem.nq]
    springs = [e for e in problem.elements if isinstance(e, LineSpring)]
    fs = tuple(e.force(problem, q) for e in springs)
    ls = tuple(e.length(problem, q) for e in springs)
    return AxleState(problem, st, problem.tyre_forces(st), fs, ls, problem.heave_of(st.q))
