"""Static equilibrium of the car on its four posts (docs/vehicle.md, "Four-post rig").

The vehicle model (:mod:`pinsusp.vehicle.multibody`) is at rest when the total potential

    V(q) = V_gravity(q) + sum_axles sum_e V_e(q_axle) + sum_wheels 1/2 kt (z_p8 - f_w - r_w)^2

is stationary on the constraint set: both axles' loop closures (cut ball joints,
p_a - p_b = 0 in world axes; the racks are welded at 0 in the model).  f_w is the wheel's
free tyre height and r_w its post's height.  The tyres are bilateral springs here (a
wheel off its post at rest is refused by the caller).  Newton on the KKT system is
:meth:`pinsusp.model.statics.StaticProblem.solve`, as :class:`pinsusp.axle.statics.AxleStatics`;
every derivative is analytic (the axle elements' own, scattered from the axle's slice of q).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinsusp.axle.statics import Gravity
from pinsusp.errors import InputError
from pinsusp.model.statics import (
    StaticProblem,
    StaticState,
    contracted_hessian,
    point_hessian_dot,
)
from pinsusp.vehicle.multibody import VehicleModel

__all__ = ["VehicleStatics", "rig_equilibrium"]

_EZ = np.array([0.0, 0.0, 1.0])


class VehicleStatics(StaticProblem):
    """Potential, constraints and their derivatives of the car on its posts.

    Args:
        vm: the vehicle model.
        posts: the four post heights (m, :data:`~pinsusp.vehicle.multibody.WHEELS` order).
        drop_groups: element groups left out (``("bar",)``: the car without its bar).
    """

    def __init__(self, vm: VehicleModel, *, posts=(0.0, 0.0, 0.0, 0.0), drop_groups=()) -> None:
        r = np.array(posts, dtype=float)
        if r.shape != (4,) or not np.all(np.isfinite(r)):
            raise InputError(f"post heights are four finite metres, got {posts!r}")
        self.vm = vm
        self.set_model(vm.model)
        self.nv = self.nq = vm.model.nv
        self.bush = None
        self.posts = r
        self.gravity = Gravity()
        self.slots = [
            (s, [e for e in s.elements if getattr(e, "group", "") not in drop_groups])
            for s in vm.slots
        ]
        self.set_points(vm.cuts)
        self.m = self.nc
        self.load_gradient = np.zeros(self.nv)
        self.jacobian = np.zeros((self.m, self.nv))

    def _internal(self, q: np.ndarray, grad: np.ndarray, hess: np.ndarray | None) -> None:
        for slot, elements in self.slots:
            ctx, sl, kept = slot.context, slice(slot.start, slot.stop), slot.kept
            qa = slot.axle_q(q)
            pin.computeJointJacobians(ctx.model, ctx.pd, qa)
            for e in elements:
                ge, he = e.terms(ctx, qa, hess is not None)
                grad[sl] += ge[kept]
                if hess is not None:
                    hess[sl, sl] += he[np.ix_(kept, kept)]

    def evaluate(self, q: np.ndarray, mu: np.ndarray, factor: float = 0.0, *, hessian=True):
        """Residual [grad V + A^T mu; g] and KKT matrix (``None`` without ``hessian``)."""
        nv, m = self.nv, self.m
        pin.computeJointJacobians(self.model, self.pd, q)
        grad, hess = self.gravity.terms(self, q, hessian)
        hess = hess if hessian else None
        self._internal(q, grad, hess)
        a = np.zeros((m, nv))
        g = np.zeros(m)
        pts, j6 = self.points()
        fk = self.closure_rows(pts, j6, mu, a, g)
        if hessian:
            hess += contracted_hessian(j6, fk)
        for t, r in zip(self.vm.tyres, self.posts, strict=True):
            p, jp = self.point(t.joint, t.point)
            f = t.rate * (float(p[2]) - t.free_height - r)  # dV/dz = -F
            grad += f * jp[2]
            if hessian:
                hess += t.rate * np.outer(jp[2], jp[2]) + point_hessian_dot(jp, f * _EZ)
        return self.system(grad, hess, a, g, mu, hessian)

    def potential(self, q: np.ndarray, factor: float = 0.0) -> float:
        """V(q) (J), for finite-difference checks."""
        v = self.gravity.potential(self, q)
        for slot, elements in self.slots:
            qa = slot.axle_q(q)
            pin.forwardKinematics(slot.context.model, slot.context.pd, qa)
            v += sum(e.potential(slot.context, qa) for e in elements)
        for t, d in zip(self.vm.tyres, self._deflections(q), strict=True):
            v += 0.5 * t.rate * d**2
        return float(v)

    def tyre_forces(self, q: np.ndarray) -> np.ndarray:
        """The four vertical tyre forces, up on the wheels (N; negative: a pull)."""
        return np.array(
            [-t.rate * d for t, d in zip(self.vm.tyres, self._deflections(q), strict=True)]
        )

    def _deflections(self, q: np.ndarray) -> list[float]:
        """Each tyre's z_p8 - f_w - r_w (m; negative: compressed) at q."""
        pin.forwardKinematics(self.model, self.pd, q)
        return [
            float(self.world_point(t.joint, t.point)[2]) - t.free_height - r
            for t, r in zip(self.vm.tyres, self.posts, strict=True)
        ]


def rig_equilibrium(
    problem: VehicleStatics, q0: np.ndarray | None = None, *, tol: float = 1e-8
) -> StaticState:
    """The car's static equilibrium on its posts (Newton from the design pose or ``q0``).

    Raises:
        FoldError: no stable equilibrium (one line).
        UnreachableError: a wheel pulls on its post at rest (the tyres lift off).
    """
    from pinsusp.errors import UnreachableError

    q = pin.neutral(problem.model) if q0 is None else np.array(q0, dtype=float)
    st = problem.solve(q, tol=tol, max_iter=60, what="four-post static equilibrium")
    forces = problem.tyre_forces(st.q)
    if not np.all(forces > 0.0):
        k = int(np.argmin(forces))
        raise UnreachableError(
            f"four-post static equilibrium: the {problem.vm.tyres[k].name} tyre pulls on its "
            f"post ({forces[k]:.1f} N): the wheel lifts off at rest"
        )
    return st
