"""Each side's wheel rate as a K&C rig measures it: d F_z / d y, tyre removed (docs/axle.md).

The corner's definition (:func:`pinsusp.analysis.sweeper.rig_wheel_rates`) on the axle:
both contact points p8 held by wheel pads at their travels and the rack at s, the
vertical pad force F_z of side i changes with that side's travel y_i (the other side
and s held) at the rate

    k_i = x_i^T (hess V + sum_k mu_k hess g_k) x_i,   A^T mu = -grad V,   x_i = A^-1 e_i

with V the axle's potential (:func:`pinsusp.axle.statics.axle_elements`: gravity, both
coil springs, the anti-roll bar), g the constraints of the statics with both pads held
(cuts, rack row, pads: A square) and x_i = dq/dy_i.  It includes the geometric
stiffness of the preloaded springs and of gravity, as the corner's; with a bar it is
the single-wheel rate (the bar twists as y_i moves alone); with compliant bar mounts
(free coordinates, A not square) the mounts are first put at their equilibrium with both
pads at the pose (one statics solve per pose) and x_i solves the KKT system there (the
mounts move with y_i: in series).  Both paths (the C++ sweep
and the Python loop) evaluate it here from the poses' q.
"""

from __future__ import annotations

import numpy as np

from pinsusp.axle.model import Axle
from pinsusp.axle.statics import AxleStatics, equilibrium

__all__ = ["wheel_rates"]


def wheel_rates(axle: Axle, poses, s: float) -> tuple[list[float], list[float]]:
    """(left, right) wheel rates (N/m) at each solved pose (rack held at ``s``).

    Args:
        axle: the axle.
        poses: solved :class:`~pinsusp.axle.kinematics.Pose` objects.
        s: the rack travel (m; 0 without a rack).
    """
    base = AxleStatics(axle, rack=s, hold=(True, True))
    out: tuple[list[float], list[float]] = ([], [])
    rows = base.nc + (1 if base.rack_row else 0)
    for p in poses:
        prob, q, mu = _pads_state(axle, base, p, s)
        _, kkt = prob.evaluate(q, mu, hessian=True)
        a = prob.jacobian
        hess = kkt[: prob.nv, : prob.nv]
        for i in range(2):
            e = np.zeros(prob.m)
            e[rows + i] = 1.0
            x = _travel_tangent(a, kkt, e, prob.nv)
            out[i].append(float(x @ hess @ x))
    return out


def _pads_state(axle: Axle, base: AxleStatics, pose, s: float):
    """(problem, q, mu) with both pads at the pose: its multipliers A^-T (-grad V).

    With compliant bar mounts (free coordinates) the mounts are first solved to their
    equilibrium with the pads at the pose's travels (one statics solve).
    """
    q = np.array(pose.q, dtype=float)
    if axle.held:
        prob = AxleStatics(axle, ground=pose.target[1:], rack=s, hold=(True, True))
        st = equilibrium(prob, q, what="wheel rate (bar mounts at equilibrium)").state
        return prob, st.q, st.mu
    r, _ = base.evaluate(q, np.zeros(base.m), hessian=False)
    return base, q, np.linalg.solve(base.jacobian.T, -r[: base.nv])


def _travel_tangent(a: np.ndarray, kkt: np.ndarray, e: np.ndarray, nv: int) -> np.ndarray:
    """dq/dy_i: A^-1 e when A is square; else (the bar's compliant mounts free) the KKT's.

    The KKT solve K [x; l] = [0; e] moves the free coordinates to their equilibrium, so the
    rate x^T H x is the condensed one (the mounts in series); for a square A it is A^-1 e.
    """
    if a.shape[0] == a.shape[1]:
        return np.linalg.solve(a, e)
    return np.linalg.solve(kkt, np.concatenate([np.zeros(nv), e]))[:nv]
