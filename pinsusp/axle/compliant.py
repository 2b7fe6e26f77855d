"""The sweeps of an axle of bushed corners: each point a static equilibrium (docs/axle.md).

With bushings an axle has more freedoms than its targets (s, y_left, y_right) fix: at
each target the bushing chains settle where the potential is stationary, as on the
corner's compliant K&C rig (:mod:`pinsusp.analysis.kc_compliant`): both contact points
held by wheel pads at the target's travels (tyres removed), the rack held at s, gravity,
the coil springs, the bar and the bushings loading the linkage
(:class:`pinsusp.axle.statics.AxleStatics` with ``hold = (True, True)``).  The point is
found by Newton from the rigid pose (the bushing chains at 0, solved by the kinematic
continuation, in C++ when the kernel runs), and its tangents dq/ds and dq/dy_i (the other
targets held, the bushings moving) solve the KKT system there, so every metric of
:func:`pinsusp.axle.kinematics.pose` (camber, toe, bump steer, roll centre, the corner's
K&C columns) is the elastokinematic one.  This step runs in Python on both paths
(:data:`NOTE`, in the tests' ``conventions``).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgetrs

from pinsusp.axle.statics import AxleStatics, equilibrium

__all__ = ["NOTE", "settle", "with_note"]

#: What the output conventions say of a bushed axle's sweeps.
NOTE = (
    "bushed corners: the corners' bushings (but a rack mounting: the rack is held at s) are "
    "force elements of the statics (group bushings: roll test, wheel rates, static loads), and "
    "each wheel-travel and steer sweep point is the static equilibrium with them (wheel pads "
    "at the target travels, tyres removed), solved in Python from the rigid pose (the C++ or "
    "Python kinematic sweep with the bushings held), its rates from the KKT system "
    "(elastokinematic)"
)


class _Tangents:
    """``solve(unit)`` of the closure system's rows, by the equilibrium's KKT factors."""

    def __init__(self, problem: AxleStatics, state) -> None:
        self.p, self.st = problem, state

    def solve(self, unit: np.ndarray) -> np.ndarray:
        """The tangent dq per unit of the driven row ``unit`` selects (rack, then each pad)."""
        nv, m = self.p.nv, self.p.m
        rhs = np.zeros(nv + m)
        rhs[nv:] = unit[:m]
        return dgetrs(self.st.lu, self.st.piv, rhs)[0][:nv]


def settle(axle, data, poses, pose_of) -> list:
    """The bushed axle's poses: each rigid pose's target solved as a static equilibrium.

    Args:
        axle: an axle with :attr:`~pinsusp.axle.model.Axle.bushings`.
        data: its workspace.
        poses: the rigid sweep's poses (targets and start configurations).
        pose_of: :func:`pinsusp.axle.kinematics.pose`.

    Raises:
        FoldError: no stable equilibrium at a target (one line saying which).
    """
    out = []
    for p in poses:
        s, yl, yr = p.target
        prob = AxleStatics(axle, ground=(yl, yr), rack=s if axle.rack_index is not None else 0.0,
                           hold=(True, True))  # fmt: skip
        what = f"bushed axle at (s, y_left, y_right) = ({s:.6g}, {yl:.6g}, {yr:.6g})"
        st = equilibrium(prob, p.q, what=what).state
        out.append(pose_of(axle, data, st.q[: prob.nq], _Tangents(prob, st), p.target))
    return out


def with_note(conventions):
    """A payload's ``conventions`` with :data:`NOTE` (a string extended, a dict keyed)."""
    if isinstance(conventions, dict):
        return {**conventions, "bushed_corners": NOTE}
    return NOTE if conventions is None else f"{conventions}; {NOTE}"
