"""Loaded static equilibrium on the closed-loop manifold (Newton on the KKT system).

The corner (chassis fixed) is at rest when the total potential

    V(q) = sum(m g z_COM) + 1/2 ks (L - l0)^2 + V_bushings(q; s) [+ tyre]
           + sum_e V_e(L_e(q)) - sum_k F_k . p_k(q)

is stationary on the constraint set g(q) = 0: the loop closures (cut ball
joints, p_a - p_b = 0 in world axes), the rack held (q_rack = s, for an ideal
rack mounting; a bushed rack mounting is a spring towards s instead) and
optionally the wheel travel held (z of the contact point p8 = y + reference, a
K&C rig's wheel pad).  The loads F_k are *dead* forces (constant in world axes)
at material points p_k of the knuckle; a moment is a couple of two such forces
(not a follower load).  The tyre is either the model's vertical spring or, as on
a K&C rig with the tyre removed, a dead vertical pad force at p8.

Stationarity is grad V + A^T mu = 0 with A = dg/dq and multipliers mu (the
cut-joint forces, the rack holding force, the pad force).  Newton solves

    [L  A^T] [dq ]     [grad V + A^T mu]
    [A   0 ] [dmu] = - [g              ],   L = hess V + sum_i mu_i hess g_i,

with every derivative analytic: gravity's Hessian is
``pin.computeGeneralizedGravityDerivatives``; the Hessian of a point p on joint
j contracted with a vector f is

    (f . d2p/dq_i dq_j) = omega_i . (Jv_j x f)   for i <= j (mirrored),

with omega_i the angular and Jv_j the linear point-Jacobian columns in world
axes (joint i an ancestor of joint j: for 1-DOF joints d Jv_j / d q_i =
omega_i x Jv_j); the bushings are quadratic in q (:mod:`pinsusp.model.bushings`).
A spring on its own line between points a and b (a ``FrameSpringDamper``: V_e(L) with
L = |p_b - p_a|, u = (p_b - p_a) / L, J = J_b - J_a)
adds V_e' J^T u to the gradient and V_e'' (J^T u)(J^T u)^T + V_e' (J^T (I - u u^T) J / L
+ u . d2(p_b - p_a)/dq dq) to the Hessian; a damper alone has V_e = 0 and adds nothing.
L contracted with the null space of A is the Hessian of V on the constraint
manifold, geometric terms of preload and gravity included (through mu and the
second derivatives).

Pinocchio's ``computeStaticTorqueDerivatives`` takes external forces in
joint-local frames, i.e. follower loads, whose derivative differs; the dead
loads here are differentiated directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgetrf, dgetrs

from pinsusp.corner.assembly import skew
from pinsusp.errors import InputError, UnreachableError
from pinsusp.model import closure
from pinsusp.model.bushings import bushing_forces
from pinsusp.model.forces import force_model

__all__ = [
    "DeadLoad",
    "FoldError",
    "StaticProblem",
    "StaticState",
    "constraint_cuts",
    "contracted_hessian",
    "kkt_matrix",
    "point_hessian_dot",
]


class FoldError(UnreachableError):
    """A load (or target) with no stable static equilibrium: the linkage folds."""

    def __init__(self, message: str, *, s: float = math.nan, y: float = math.nan) -> None:
        super().__init__(message, s=s, y=y)


#: A bushing deflected further than this (m) is crushed: the linkage folds (an error).
MAX_BUSHING_DEFLECTION = 0.02

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_EZ = np.array([0.0, 0.0, 1.0])


def _hessian_raw(j6: np.ndarray, f: np.ndarray) -> np.ndarray:
    """m[i, j] = omega_i . (Jv_j x f); its upper triangle is the contracted point Hessian."""
    return j6[3:].T @ (skew(f) @ j6[:3]) * -1.0


def _symmetric_upper(m: np.ndarray) -> np.ndarray:
    """The symmetric matrix with the upper triangle (diagonal included) of ``m``."""
    up = np.triu(m)
    return up + np.triu(m, 1).T


def point_hessian_dot(j6: np.ndarray, f: np.ndarray) -> np.ndarray:
    """sum_k f_k d2 p_k / dq dq of a point with LWA Jacobian ``j6`` (6 x nv, world axes).

    Valid for trees of 1-DOF joints (revolute, prismatic) numbered parents first.
    """
    return _symmetric_upper(_hessian_raw(j6, f))


def contracted_hessian(j6: np.ndarray, fk: np.ndarray) -> np.ndarray:
    """sum_k f_k . d2 p_k / dq dq of K points at once (:func:`point_hessian_dot` summed).

    Args:
        j6: the points' LWA Jacobians, K x 6 x nv (world axes).
        fk: the vector each point's Hessian is contracted with, K x 3.
    """
    # m[i, j] = sum_k omega_ki . (Jv_kj x f_k), i <= j
    jv = j6[:, :3]
    cr = np.empty_like(jv)  # Jv x f per column
    cr[:, 0] = jv[:, 1] * fk[:, 2, None] - jv[:, 2] * fk[:, 1, None]
    cr[:, 1] = jv[:, 2] * fk[:, 0, None] - jv[:, 0] * fk[:, 2, None]
    cr[:, 2] = jv[:, 0] * fk[:, 1, None] - jv[:, 1] * fk[:, 0, None]
    return _symmetric_upper(np.einsum("kai,kaj->ij", j6[:, 3:], cr))


def kkt_matrix(hess: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The KKT matrix [[H, A^T], [A, 0]] of a Hessian H (n x n) and a Jacobian A (m x n)."""
    nv, m = hess.shape[0], a.shape[0]
    kkt = np.zeros((nv + m, nv + m))
    kkt[:nv, :nv] = hess
    kkt[:nv, nv:] = a.T
    kkt[nv:, :nv] = a
    return kkt


def constraint_cuts(constraint_list) -> list[tuple]:
    """Each loop closure as (joint a, SE3 a, joint b, SE3 b) (:meth:`StaticProblem.set_points`)."""
    return [
        (cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement)
        for cm in constraint_list
    ]


@dataclass(frozen=True)
class DeadLoad:
    """A dead force at a material point of a body.

    Attributes:
        joint: the Pinocchio joint that carries the body.
        point: the point in that joint's frame (m).
        force: the force in world (chassis ISO) axes (N), per unit load factor.
    """

    joint: int
    point: np.ndarray
    force: np.ndarray


@dataclass
class StaticState:
    """A solved static state.

    Attributes:
        q: configuration.
        mu: multipliers (closures 3 per cut, world axes, on side 1 from side 2
            with the sign of Pinocchio's convention reversed: mu = -force; then the
            rack row, then the y row if held).
        iterations: Newton iterations.
        residual: |grad V + A^T mu| (N) at the solution.
        kkt: the KKT matrix at the solution.
        load_gradient: the loads' generalised force per unit factor at the solution.
    """

    q: np.ndarray
    mu: np.ndarray
    iterations: int
    residual: float
    kkt: np.ndarray | None = None
    load_gradient: np.ndarray | None = None
    lu: np.ndarray | None = None
    piv: np.ndarray | None = None
    det_sign: float = 1.0

    def tangent(self) -> np.ndarray:
        """d(q, mu)/d factor at the solution (the load path's tangent)."""
        rhs = np.zeros(self.kkt.shape[0])
        rhs[: self.q.shape[0]] = self.load_gradient
        return dgetrs(self.lu, self.piv, rhs)[0]


class StaticProblem:
    """Potential, constraints and their derivatives for the static analyses.

    The one assembly of the KKT system: the axle's and the four-post rig's statics
    (:class:`pinsusp.axle.statics.AxleStatics`, :class:`pinsusp.vehicle.rig_statics.VehicleStatics`)
    subclass it with their own :meth:`evaluate` (their potential's terms and held rows) and share
    the model's data (:meth:`set_model`), the batched cut points (:meth:`set_points`,
    :meth:`points`), the closure rows (:meth:`closure_rows`), the contracted point Hessians
    (:func:`contracted_hessian`), the residual and KKT matrix (:meth:`system`) and Newton
    (:meth:`solve`).

    Args:
        susp: the suspension (ideal or bushed).
        tyre: ``"spring"`` (the model's tyre spring) or ``"pad"`` (tyre removed,
            a dead vertical force ``pad_force`` at p8, as on a K&C rig).
        pad_force: the pad force (N, up) for ``tyre="pad"``.
        hold_y: hold the wheel travel y (the pad moves the wheel; its force is
            then a multiplier and ``pad_force`` is unused).
        rack: the commanded rack travel s (m).
        hold_rack: hold the rack joint at ``rack`` by a constraint row even with a
            rack-mounting bushing (whose spring is then commanded to ``rack`` and
            undeflected); default: hold it only without a rack-mounting bushing.
        loads: dead loads; each is scaled by the load factor of :meth:`solve`.
        extra: further fixed dead loads (not scaled).
    """

    def __init__(
        self,
        susp,
        *,
        tyre: str = "spring",
        pad_force: float = 0.0,
        hold_y: bool = False,
        rack: float = 0.0,
        hold_rack: bool = False,
        loads: tuple = (),
        extra: tuple = (),
    ) -> None:
        if tyre not in ("spring", "pad"):
            raise InputError(f"tyre must be 'spring' or 'pad', got {tyre!r}")
        self.susp = susp
        model = susp.model
        self.set_model(model)
        self.nv = model.nv
        self.fm = force_model(susp)
        self.bush = bushing_forces(susp)
        self.rack_spring = self.bush is not None and self.bush.rack is not None
        #: the rack joint held by a constraint row (the rack's multiplier is its holding force)
        self.rack_row = susp.rack_index is not None and (bool(hold_rack) or not self.rack_spring)
        self.tyre = tyre
        self.pad_force = float(pad_force)
        self.hold_y = bool(hold_y)
        self.rack = float(rack)
        self.y_target = 0.0
        self.loads = tuple(loads)
        self.extra = tuple(extra)
        p8 = model.frames[susp.frames["p8"]]
        self.p8 = (p8.parentJoint, np.array(p8.placement.translation))
        loads = [(ld.joint, np.asarray(ld.point, float)) for ld in self.loads + self.extra]
        self.set_points(constraint_cuts(susp.constraint_list), [self.p8, *loads])
        self.rack_index = susp.rack_index  # None: no rack (no steering), no rack row
        self.m = self.nc + (1 if self.rack_row else 0) + (1 if self.hold_y else 0)
        self.z_ref = float(susp.chart.p8_reference[1])
        self.spring = self.fm.spring
        self.tyre_element = self.fm.tyre()
        #: springs on their own lines (a damper alone exerts no static force: left out)
        self.lines = tuple(ln for ln in self.fm.lines if ln.rate != 0.0 or ln.preload != 0.0)
        self._p8_row = 2 * len(self.cuts)
        self._nload = len(self.loads)

    # ------------------------------------------------------------ kinematics
    def set_model(self, model: pin.Model) -> None:
        """The Pinocchio model and its two data (kinematics ``pd``, gravity ``pg``)."""
        self.model = model
        self.pd = model.createData()
        self.pg = model.createData()

    def set_points(self, cuts, points=()) -> None:
        """The loop cuts and the problem's other points, as arrays for batched Jacobians.

        Sets ``cuts`` (joint a, point a, joint b, point b, in the joints' frames) and their
        ``nc`` rows; :meth:`points` then returns both sides of every cut (a, b, a, b, ...),
        then ``points`` in their order.

        Args:
            cuts: each loop cut as (joint a, SE3 a, joint b, SE3 b) (:func:`constraint_cuts`).
            points: further (joint, point in its frame) pairs.
        """
        self.cuts = [(ja, np.array(ma.translation), jb, np.array(mb.translation))
                     for ja, ma, jb, mb in cuts]  # fmt: skip
        self.nc = 3 * len(self.cuts)
        pts = []
        for ja, la, jb, lb in self.cuts:
            pts += [(ja, la), (jb, lb)]
        pts += list(points)
        self._joints = sorted({j for j, _ in pts})
        pos = {j: k for k, j in enumerate(self._joints)}
        self._pidx = np.array([pos[j] for j, _ in pts])
        self._plocal = np.array([lp for _, lp in pts])

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """(P, J) of every problem point after the joint Jacobians: K x 3 and K x 6 x nv."""
        model, pd = self.model, self.pd
        rots = np.array([pd.oMi[j].rotation for j in self._joints])
        trs = np.array([pd.oMi[j].translation for j in self._joints])
        jacs = np.array([pin.getJointJacobian(model, pd, j, _LWA) for j in self._joints])
        rot, tr = rots[self._pidx], trs[self._pidx]
        r = np.einsum("kij,kj->ki", rot, self._plocal)  # p - o (world)
        j6 = jacs[self._pidx]
        w = j6[:, 3:]
        # v_p = v_o + omega x r:  (omega x r)_a = w_b r_c - w_c r_b
        j6[:, 0] += w[:, 1] * r[:, 2, None] - w[:, 2] * r[:, 1, None]
        j6[:, 1] += w[:, 2] * r[:, 0, None] - w[:, 0] * r[:, 2, None]
        j6[:, 2] += w[:, 0] * r[:, 1, None] - w[:, 1] * r[:, 0, None]
        return r + tr, j6

    def closure_rows(self, pts: np.ndarray, j6: np.ndarray, mu: np.ndarray, a, g) -> np.ndarray:
        """The loop closures' rows p_a - p_b = 0: A's first ``nc`` rows in ``a``, g's in ``g``.

        Args:
            pts: the points of :meth:`points` (both sides of every cut first), K x 3.
            j6: their Jacobians, K x 6 x nv (the model's nv).
            mu: the multipliers (the closures' first).
            a: A (rows x the model's nv), its closure rows written in place.
            g: the constraint values, written in place likewise.

        Returns:
            The vector each cut point's Hessian is contracted with (2 per cut x 3: mu on
            side a, -mu on side b; :func:`contracted_hessian`).
        """
        nc = self.nc
        ncut = nc // 3
        ja, jb = j6[0 : 2 * ncut : 2, :3], j6[1 : 2 * ncut : 2, :3]
        a[:nc] = (ja - jb).reshape(nc, a.shape[1])
        g[:nc] = (pts[0 : 2 * ncut : 2] - pts[1 : 2 * ncut : 2]).reshape(nc)
        mk = mu[:nc].reshape(ncut, 3)
        fk = np.empty((2 * ncut, 3))
        fk[0::2] = mk
        fk[1::2] = -mk
        return fk

    def system(self, grad, hess, a: np.ndarray, g: np.ndarray, mu: np.ndarray, hessian=True):
        """The residual [grad V + A^T mu; g] and the KKT matrix of :meth:`evaluate`.

        Keeps A as ``jacobian`` (the last evaluation's dg/dx).

        Returns:
            (r, K): K = [[hess, A^T], [A, 0]] (None without ``hessian``).
        """
        self.jacobian = a
        r = np.concatenate([grad + a.T @ mu, g])
        return r, (kkt_matrix(hess, a) if hessian else None)

    def world_point(self, joint: int, local: np.ndarray) -> np.ndarray:
        """A body point (``local`` in ``joint``'s frame) in world axes, after the kinematics."""
        m = self.pd.oMi[joint]
        return m.rotation @ local + m.translation

    def point(self, joint: int, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(p, J6) of one body point after the joint Jacobians (world axes)."""
        p = self.world_point(joint, local)
        j = pin.getJointJacobian(self.model, self.pd, joint, _LWA)
        j[:3] -= skew(p - self.pd.oMi[joint].translation) @ j[3:]  # v_p = v_o + omega x (p - o)
        return p, j

    def line_terms(self, line, hessian: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """(dV/dq, d2V/dq2) of a spring on its own line, after the joint Jacobians."""
        ends = []
        for joint, local in ((line.joint_a, line.point_a), (line.joint_b, line.point_b)):
            if joint == 0:  # fixed in the world
                ends.append((np.asarray(local, dtype=float), np.zeros((6, self.model.nv))))
            else:
                ends.append(self.point(joint, local))
        (pa, ja), (pb, jb) = ends
        d = pb - pa
        length = math.sqrt(float(d @ d))
        u = d / length
        jr = jb[:3] - ja[:3]
        g = jr.T @ u  # dL/dq
        dv = line.rate * (length - line.rest) - line.preload  # dV/dL
        if not hessian:
            return dv * g, None
        jp = jr - np.outer(u, u @ jr)  # (I - u u^T) J
        curvature = jr.T @ jp / length + point_hessian_dot(jb, u) - point_hessian_dot(ja, u)
        return dv * g, line.rate * np.outer(g, g) + dv * curvature

    def evaluate(self, q: np.ndarray, mu: np.ndarray, factor: float = 0.0, *, hessian=True):
        """Residual and KKT matrix at (q, mu) for load factor ``factor``.

        Returns:
            (r, K): r = [grad V + A^T mu; g] and K = [[L, A^T], [A, 0]] (None
            without ``hessian``: a residual check only).
        """
        model, nv, m = self.model, self.nv, self.m
        pin.computeJointJacobians(model, self.pd, q)
        grad = pin.computeGeneralizedGravity(model, self.pg, q).copy()
        hess = (
            pin.computeGeneralizedGravityDerivatives(model, self.pg, q).copy()
            if hessian
            else np.zeros((nv, nv))
        )
        spring = self.spring
        i = spring.index
        grad[i] -= spring.force(q[i], 0.0, False)[0]  # V' = -f
        hess[i, i] += spring.rate
        if self.bush is not None:
            gb, hb = self.bush.gradient_hessian(q, self.rack)
            grad += gb
            hess += hb
        for line in self.lines:
            gl, hl = self.line_terms(line, hessian)
            grad += gl
            if hessian:
                hess += hl
        pts, j6 = self.points()
        fk = np.zeros((len(pts), 3))  # per point: the vector its Hessian is contracted with
        a = np.zeros((m, nv))
        g = np.zeros(m)
        row = self.nc
        fk[: 2 * len(self.cuts)] = self.closure_rows(pts, j6, mu, a, g)
        if self.rack_row:
            a[row, self.rack_index] = 1.0
            g[row] = q[self.rack_index] - self.rack
            row += 1
        k8 = self._p8_row
        j8z = j6[k8, 2]
        z = pts[k8, 2]
        if self.hold_y:
            a[row] = j8z
            g[row] = z - self.z_ref - self.y_target
            fk[k8, 2] = mu[row]
        elif self.tyre == "spring":
            f = -self.tyre_element.force(z, 0.0, 0.0, 0.0, False)[0]  # dV/dz
            grad += f * j8z
            hess += self.tyre_element.rate * np.outer(j8z, j8z)
            fk[k8, 2] = f
        else:
            grad -= self.pad_force * j8z
            fk[k8, 2] = -self.pad_force
        nl = self._nload
        lo = k8 + 1
        forces = np.array([ld.force for ld in self.loads + self.extra]).reshape(-1, 3)
        self.load_gradient = np.einsum("kai,ka->i", j6[lo : lo + nl, :3], forces[:nl])
        scaled = forces.copy()
        scaled[:nl] *= factor
        if len(scaled):
            grad -= np.einsum("kai,ka->i", j6[lo:, :3], scaled)
            fk[lo:] = -scaled
        if hessian:
            hess += contracted_hessian(j6, fk)
        return self.system(grad, hess, a, g, mu, hessian)

    def potential(self, q: np.ndarray, factor: float = 0.0) -> float:
        """The total potential V(q) (J) of this problem (for finite-difference checks)."""
        model = self.model
        pin.forwardKinematics(model, self.pd, q)
        v = float(pin.computePotentialEnergy(model, self.pd))
        v += self.spring.potential(q[self.spring.index])
        if self.bush is not None:
            v += self.bush.potential(q, self.rack)
        for line in self.lines:
            v += line.potential(model, self.pd, q)
        z = self.world_point(*self.p8)[2]
        if not self.hold_y:
            if self.tyre == "spring":
                v += self.tyre_element.potential(z)
            else:
                v -= self.pad_force * z
        for ld, scale in [(ld, factor) for ld in self.loads] + [(ld, 1.0) for ld in self.extra]:
            v -= float(scale * ld.force @ self.world_point(ld.joint, ld.point))
        return v

    # ---------------------------------------------------------------- solve
    def solve(
        self,
        q0: np.ndarray,
        mu0: np.ndarray | None = None,
        *,
        factor: float = 0.0,
        tol: float = 1e-6,
        max_iter: int = 30,
        what: str = "static equilibrium",
        det_sign: float | None = None,
    ) -> StaticState:
        """Newton on the KKT system from (q0, mu0).

        Args:
            q0: start configuration (need not close the loops exactly).
            mu0: start multipliers (default zeros).
            factor: load factor (the loads are ``factor * force``).
            tol: tolerance on |grad V + A^T mu| (N); |g| must be below 1e-4 tol (m).
            max_iter: iterations allowed.
            what: how to name the case in an error (e.g. ``"load fy = 4000 N"``).
            det_sign: the sign of det K on the stable branch (from a solved
                state's ``det_sign``): a change marks a fold, checked cheaply;
                ``None`` checks the Hessian on the manifold (eigenvalues) instead.

        Raises:
            UnreachableError: no convergence, or the solution is not a stable
                equilibrium (the load folds the linkage).
        """
        nv = self.nv
        q = np.array(q0, dtype=float)
        mu = np.zeros(self.m) if mu0 is None else np.array(mu0, dtype=float)
        lu = piv = kkt = None
        check_only = False
        for it in range(max_iter + 1):
            # after a step from a point that was nearly converged, check the residual alone
            # and keep the last KKT factors (a predictor and the stability sign need no more)
            with np.errstate(all="ignore"):  # a huge load overflows: not finite, below
                r, k_new = self.evaluate(q, mu, factor, hessian=not check_only)
                rs = math.sqrt(float(r[:nv] @ r[:nv]))
                rg = math.sqrt(float(r[nv:] @ r[nv:]))
            if not (math.isfinite(rs) and math.isfinite(rg)):
                break
            if k_new is not None:
                kkt = k_new
                lu, piv, info = dgetrf(kkt)
                if info != 0:
                    raise FoldError(f"{what}: the linkage folds (singular equilibrium equations)")
            # the force residual cannot go below rounding: eps x stiffness x |q| (stiff bushings)
            converged = rg < 1e-4 * tol and (
                rs < tol
                or rs
                < tol
                + 1e-15 * float(np.max(np.abs(np.diagonal(kkt)))) * (1.0 + float(np.max(np.abs(q))))
            )
            if converged:
                if self.bush is not None:
                    mount, d = self.bush.largest_deflection(q)
                    if d > MAX_BUSHING_DEFLECTION:
                        raise FoldError(
                            f"{what}: a {mount} bushing deflects {d * 1e3:.1f} mm (more than "
                            f"{MAX_BUSHING_DEFLECTION * 1e3:g} mm: the rubber is crushed, the "
                            "linkage folds)"
                        )
                sign = closure.det_sign(lu, piv)
                if det_sign is None:
                    self._check_stable(kkt, what)
                elif sign != det_sign:
                    raise FoldError(
                        f"{what}: the equilibrium is unstable (the load folds the linkage: the "
                        "stiffness on the manifold lost its positive definiteness)"
                    )
                return StaticState(q, mu, it, rs, kkt, self.load_gradient.copy(), lu, piv, sign)
            if check_only:  # not converged after all: a full Newton iteration here
                check_only = False
                r, kkt = self.evaluate(q, mu, factor)
                lu, piv, info = dgetrf(kkt)
                if info != 0:
                    raise FoldError(f"{what}: the linkage folds (singular equilibrium equations)")
            if it == max_iter:
                break
            step = dgetrs(lu, piv, -r)[0]
            dq = step[:nv]
            big = float(np.max(np.abs(dq)))
            scale = 1.0 if big <= 0.05 else 0.05 / big
            q = q + scale * dq
            mu = mu + scale * step[nv:]
            check_only = det_sign is not None and big < 1e-4
        raise FoldError(
            f"{what}: no static equilibrium found (the load folds the linkage or is too large)"
        )

    def reduced_hessian(self, kkt: np.ndarray) -> np.ndarray:
        """L on the null space of A: the Hessian of V on the constraint manifold."""
        nv = self.nv
        a = kkt[nv:, :nv]
        qf, _ = np.linalg.qr(a.T, mode="complete")
        n = qf[:, self.m :]
        return n.T @ kkt[:nv, :nv] @ n

    def _check_stable(self, kkt: np.ndarray, what: str) -> None:
        kr = self.reduced_hessian(kkt)
        ev = np.linalg.eigvalsh(0.5 * (kr + kr.T))
        if ev.size and not ev[0] > 0.0:
            raise FoldError(
                f"{what}: the equilibrium is unstable (the load folds the linkage; smallest "
                f"stiffness on the manifold {ev[0]:.3g})"
            )

    def sensitivity(self, kkt: np.ndarray, rhs_top: np.ndarray, rhs_bottom=None) -> np.ndarray:
        """Solve [[L, A^T], [A, 0]] [x; y] = [rhs_top; rhs_bottom] (columns), return x (nv x n)."""
        nv = self.nv
        top = np.atleast_2d(np.asarray(rhs_top, dtype=float).T).T
        if top.shape[0] != nv:
            top = top.T
        bottom = np.zeros((self.m, top.shape[1])) if rhs_bottom is None else rhs_bottom
        sol = np.linalg.solve(kkt, np.vstack([top, bottom]))
        return sol[:nv]
