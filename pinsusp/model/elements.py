"""Force elements described by data: one law per kind (docs/model.md#force-elements).

Each element says what it is (``kind``), what it acts on (its attachment: a joint
coordinate or a frame of the Pinocchio model) and its constants.  Its scalar law
(:meth:`force`, :meth:`potential`) is the one every Python caller uses (the forces of
:mod:`pinsusp.model.forces`, the statics of :mod:`pinsusp.model.statics`, the rig of
:mod:`pinsusp.ride.forces`), and :meth:`native` gives the dict the C++ kernel's
``Kernel(elements=...)`` reads (``ElementSpec`` in ``pinsusp/native/kernel.hpp``), whose
``element_force`` and ``potential`` do the same operations in the same order.

The kinds today (one per force element of the two corners):

- :class:`JointSpringDamper` (C++ ``joint_spring_damper``): coil spring and damper on a
  slide joint coordinate (the strut's ``strut_l2`` or the spring leg's ``leg_l8``).
- :class:`VerticalTyre` (``vertical_tyre``): the vertical tyre at a frame (the contact
  point p8) against a road height r(t), bilateral or one-sided.
- :class:`JointStop` (``joint_stop``): progressive travel stops on the spring length.
- :class:`FrameSpringDamper` (``frame_spring_damper``): a spring and damper between two
  points of two bodies, on the line joining them (a damper on its own line: a file's
  ``[damper]``, :mod:`pinsusp.corner.line_elements`).
- :class:`FrameStop` (``frame_stop``): the travel stops of :class:`JointStop` on the
  distance between two body points (the stops of a spring on its own line).

An element names its attachment by index (joint coordinate ``index``, Pinocchio frame
id ``frame``, or a joint and a point in its frame) of the model it was made for, not by a
fixed place in the corner, so a tyre on another frame or a damper between other bodies is
a new instance, not a change to the callers that sum them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = [
    "FrameSpringDamper",
    "FrameStop",
    "JointSpringDamper",
    "JointStop",
    "VerticalTyre",
    "frame_spec",
]


def frame_spec(model, frame: int) -> tuple[int, np.ndarray, np.ndarray]:
    """A Pinocchio frame as the kernel reads it: (parent joint, rotation, translation)."""
    f = model.frames[frame]
    return int(f.parentJoint), np.array(f.placement.rotation), np.array(f.placement.translation)


@dataclass(frozen=True)
class JointSpringDamper:
    """Spring and damper on one joint coordinate (a slide joint: the coil spring and damper).

    f = rate (rest - q_i) + preload - damping q_i' along +q_i (N); the spring length is
    L = length_offset + q_i, so that L - l0 = q_i - rest.

    Attributes:
        index: index in q and v of the joint coordinate.
        rate: spring rate (N/m).
        damping: damper rate (N s/m).
        rest: the coordinate at which the spring force is ``preload`` (m).
        length_offset: L - q_i (m): the spring length at q_i = 0.
        preload: force at q_i = rest (N, along +q_i); 0 for the corners' coil springs.
    """

    index: int
    rate: float
    damping: float
    rest: float
    length_offset: float
    preload: float = 0.0

    kind = "joint_spring_damper"

    def length(self, qi):
        """Spring length L (m) at coordinate q_i (a float or an array of them)."""
        return self.length_offset + qi

    def force(self, qi: float, vi: float, damper: bool) -> tuple[float, float]:
        """(f, P): the force along +q_i (N) and the power its damper dissipates (W)."""
        f = self.rate * (self.rest - qi)
        if self.preload != 0.0:
            f += self.preload
        if not damper:
            return f, 0.0
        f -= self.damping * vi
        return f, self.damping * vi * vi

    def potential(self, qi: float) -> float:
        """Spring potential (J) at q_i."""
        stretch = qi - self.rest
        v = 0.5 * self.rate * stretch * stretch
        if self.preload != 0.0:
            v -= self.preload * stretch
        return v

    def native(self) -> dict:
        """The kernel's description of this element."""
        return {"kind": self.kind, "index": int(self.index), "k": float(self.rate),
                "c": float(self.damping), "rest": float(self.rest),
                "preload": float(self.preload)}  # fmt: skip


@dataclass(frozen=True)
class VerticalTyre:
    """Vertical (world z) spring-damper at a frame against a road height r(t).

    With the deflection d = z - r - free_height (negative in compression) and its rate
    d' = z' - r':

    - bilateral: F = rate ((free_height + r) - z) - damping d' (it pulls when d > 0),
      dissipating damping d'^2;
    - unilateral: in contact (d < 0) F = max(0, -rate d - damping d'), else 0,
      dissipating (-rate d - F) d'.

    F acts upwards on the body carrying the frame; the potential is 1/2 rate d^2
    (unilateral: 1/2 rate min(d, 0)^2).

    Attributes:
        frame: Pinocchio frame id of the contact point.
        rate: radial rate (N/m).
        damping: damping (N s/m).
        free_height: the frame's height at zero force on a road at 0 (world z, m).
        unilateral: the one-sided tyre.
    """

    frame: int
    rate: float
    damping: float
    free_height: float
    unilateral: bool = False

    kind = "vertical_tyre"

    def force(
        self, z: float, z_rate: float, r: float, r_rate: float, damper: bool, contact=None
    ) -> tuple[float, float]:
        """(F, P): the force up on the wheel (N) and the power the tyre dissipates (W).

        Args:
            z: the frame's height (m).
            z_rate: its rate (m/s).
            r: the road height under it (m).
            r_rate: the road's rate (m/s).
            damper: include the damping.
            contact: unilateral only: None tests d < 0; True / False hold the tyre in
                contact / airborne (the landing split's sub-steps).
        """
        if self.unilateral:
            d = z - r - self.free_height
            rate = z_rate - r_rate
            f_spring = -self.rate * d
            f = f_spring - self.damping * rate if damper else f_spring
            if d >= 0.0 if contact is None else not contact:
                f_spring = f = 0.0
            elif f < 0.0:
                f = 0.0
            return f, (f_spring - f) * rate
        f = self.rate * ((self.free_height + r) - z)
        if not damper:
            return f, 0.0
        rate = z_rate - r_rate
        f -= self.damping * rate
        return f, self.damping * rate * rate

    def potential(self, z: float, r: float = 0.0) -> float:
        """Tyre potential (J) at height z over a road at r."""
        d = z - (self.free_height + r)
        if self.unilateral and d > 0.0:
            d = 0.0
        return 0.5 * self.rate * d * d

    def native(self, model, *, road_dt: float = 0.0, road_z=(), road_zdot=()) -> dict:
        """The kernel's description, the road tabulated every ``road_dt`` (none: flat at 0).

        Args:
            model: the Pinocchio model ``frame`` belongs to.
            road_dt: the road table's sample interval (s).
            road_z: road height per sample from t = 0 (m).
            road_zdot: its rate per sample (m/s).
        """
        return {"kind": self.kind, "frame": frame_spec(model, self.frame),
                "k": float(self.rate), "c": float(self.damping),
                "free_height": float(self.free_height), "road_dt": float(road_dt),
                "road_z": np.asarray(road_z, dtype=float).tolist(),
                "road_zdot": np.asarray(road_zdot, dtype=float).tolist(),
                "unilateral": bool(self.unilateral)}  # fmt: skip


@dataclass(frozen=True)
class JointStop:
    """Bump and rebound stops on the length L = length_offset + q_i of a joint coordinate.

    f = rate (bump - L)^2 below ``bump``, -rate (L - rebound)^2 above ``rebound``, along
    +L (C1 at contact); potential rate d^3 / 3; no dissipation.

    Attributes:
        index: index in q of the joint coordinate.
        length_offset: L - q_i (m).
        rate: k_stop (N/m^2).
        bump: the length below which the bump stop acts (m), or None.
        rebound: the length above which the rebound stop acts (m), or None.
    """

    index: int
    length_offset: float
    rate: float
    bump: float | None = None
    rebound: float | None = None

    kind = "joint_stop"

    def force_at_length(self, length: float) -> float:
        """Stop force along +L (N) at length L (m)."""
        f = 0.0
        if self.bump is not None and length < self.bump:
            f += self.rate * ((self.bump - length) * (self.bump - length))
        if self.rebound is not None and length > self.rebound:
            f -= self.rate * ((length - self.rebound) * (length - self.rebound))
        return f

    def potential_at_length(self, length: float) -> float:
        """Stop potential (J) at length L (m)."""
        v = 0.0
        if self.bump is not None and length < self.bump:
            v += self.rate * math.pow(self.bump - length, 3) / 3.0
        if self.rebound is not None and length > self.rebound:
            v += self.rate * math.pow(length - self.rebound, 3) / 3.0
        return v

    def force(self, qi: float) -> float:
        """Stop force along +q_i (N) at coordinate q_i."""
        return self.force_at_length(self.length_offset + qi)

    def potential(self, qi: float) -> float:
        """Stop potential (J) at coordinate q_i."""
        return self.potential_at_length(self.length_offset + qi)

    def native(self) -> dict:
        """The kernel's description of this element."""
        return {"kind": self.kind, "index": int(self.index), "k": float(self.rate),
                "offset": float(self.length_offset), "bump_length": self.bump,
                "rebound_length": self.rebound}  # fmt: skip


_WORLD = pin.ReferenceFrame.WORLD


@dataclass(frozen=True, eq=False)
class FrameSpringDamper:
    """Spring and damper between two body points, along the line joining them.

    With the points p_a, p_b (world), L = |p_b - p_a|, u = (p_b - p_a) / L and
    dL/dq = (J_b - J_a)^T u (the points' translational Jacobians, world axes):
    f = rate (rest - L) + preload - damping L' pushes the points apart; the generalised
    force is (dL/dq) f, the damper dissipates damping L'^2 and the potential is
    1/2 rate (L - rest)^2 - preload (L - rest).  :meth:`force` does the operations of the
    kernel's ``frame_spring_damper`` (``model.cpp``) in its order: each point's Jacobian is
    Pinocchio's ``computeFrameJacobian`` of a frame at the point (the joint's world
    Jacobian, its linear rows shifted to the point: v - p x omega).

    Attributes:
        name: what it is in a message (``damper``).
        joint_a, joint_b: the Pinocchio joints carrying the two points (0: the world).
        point_a, point_b: the points in their joints' frames (m).
        rate: spring rate (N/m); 0 for a damper alone.
        damping: damper rate (N s/m).
        rest: the length at which the spring force is ``preload`` (m).
        preload: force at L = rest (N, pushing apart).
    """

    name: str
    joint_a: int
    point_a: np.ndarray
    joint_b: int
    point_b: np.ndarray
    rate: float
    damping: float
    rest: float
    preload: float = 0.0

    kind = "frame_spring_damper"

    @staticmethod
    def _point(model, data, joint: int, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(p, J_v): the point (world) and its translational Jacobian (3 x nv, world axes)."""
        m = data.oMi[joint]
        p = m.rotation @ point + m.translation  # oMf = oMi * placement, as updateFramePlacement
        if joint == 0:
            return p, np.zeros((3, model.nv))
        j = pin.getJointJacobian(model, data, joint, _WORLD)
        return p, j[:3] - np.cross(p, j[3:], axisb=0, axisc=0)

    def length_gradient(self, model, data, q: np.ndarray) -> tuple[float, np.ndarray]:
        """(L, dL/dq) at configuration q (``data``'s joint Jacobians are recomputed)."""
        return _distance_gradient(model, data, q, self)

    def force(self, model, data, q: np.ndarray, v: np.ndarray, damper: bool):
        """(tau, P): the generalised force (nv) and the power the damper dissipates (W)."""
        length, g = self.length_gradient(model, data, q)
        f = self.force_at_length(length)
        power = 0.0
        if damper:
            rate = float(g @ v)
            f -= self.damping * rate
            power = self.damping * rate * rate
        return g * f, power

    def force_at_length(self, length: float) -> float:
        """The spring's force (N, pushing the points apart) at length L (m), no damper."""
        return self.rate * (self.rest - length) + self.preload

    def potential_at_length(self, length: float) -> float:
        """Spring potential (J) at length L (m)."""
        stretch = length - self.rest
        return 0.5 * self.rate * stretch * stretch - self.preload * stretch

    def length(self, model, data, q: np.ndarray) -> float:
        """The length L (m) at configuration q (``data``'s kinematics are recomputed)."""
        return _distance(model, data, q, self)

    def potential(self, model, data, q: np.ndarray) -> float:
        """Spring potential (J) at configuration q."""
        return self.potential_at_length(self.length(model, data, q))

    def native(self) -> dict:
        """The kernel's description of this element (frames as (joint, R = I, point))."""
        return {"kind": self.kind, **_frames(self),
                "k": float(self.rate), "c": float(self.damping), "rest": float(self.rest),
                "preload": float(self.preload)}  # fmt: skip


def _distance(model, data, q: np.ndarray, el) -> float:
    """|p_b - p_a| (m) of a line element's two body points at q (kinematics recomputed)."""
    pin.forwardKinematics(model, data, q)
    d = data.oMi[el.joint_b].act(el.point_b) - data.oMi[el.joint_a].act(el.point_a)
    return math.sqrt(float(d @ d))


def _distance_gradient(model, data, q: np.ndarray, el) -> tuple[float, np.ndarray]:
    """(|p_b - p_a|, its gradient dL/dq) of a line element's two body points at q."""
    pin.computeJointJacobians(model, data, q)
    pa, ja = FrameSpringDamper._point(model, data, el.joint_a, el.point_a)
    pb, jb = FrameSpringDamper._point(model, data, el.joint_b, el.point_b)
    d = pb - pa
    distance = math.sqrt(float(d @ d))
    return distance, (jb - ja).T @ (d / distance)


def _frames(el) -> dict:
    """The kernel's two frames of a line element: (joint, R = I, point) each."""
    eye = np.eye(3)
    return {"frame_a": (int(el.joint_a), eye, np.array(el.point_a, dtype=float)),
            "frame_b": (int(el.joint_b), eye, np.array(el.point_b, dtype=float))}  # fmt: skip


@dataclass(frozen=True, eq=False)
class FrameStop:
    """Bump and rebound stops on the distance between two body points (a line's stops).

    With the points p_a, p_b (world), D = |p_b - p_a| and the stop length
    L = D + length_offset (a spring line's: D - l7, the coil spring's length), the law is
    :class:`JointStop`'s: f = rate (bump - L)^2 below ``bump``, -rate (L - rebound)^2 above
    ``rebound``, pushing the points apart (C1 at contact), potential rate d^3 / 3, no
    dissipation; the generalised force is (dL/dq) f with dL/dq = (J_b - J_a)^T u,
    u = (p_b - p_a) / D, the operations of the kernel's ``frame_stop`` (``model.cpp``).

    Attributes:
        joint_a, joint_b: the Pinocchio joints carrying the two points (0: the world).
        point_a, point_b: the points in their joints' frames (m).
        rate: k_stop (N/m^2).
        bump: the length L below which the bump stop acts (m), or None.
        rebound: the length L above which the rebound stop acts (m), or None.
        length_offset: L - D (m).
    """

    joint_a: int
    point_a: np.ndarray
    joint_b: int
    point_b: np.ndarray
    rate: float
    bump: float | None = None
    rebound: float | None = None
    length_offset: float = 0.0

    kind = "frame_stop"

    @property
    def _law(self) -> JointStop:
        return JointStop(0, 0.0, self.rate, self.bump, self.rebound)

    def force_at_length(self, length: float) -> float:
        """Stop force (N, pushing the points apart) at stop length L (m)."""
        return self._law.force_at_length(length)

    def potential_at_length(self, length: float) -> float:
        """Stop potential (J) at stop length L (m)."""
        return self._law.potential_at_length(length)

    def length_gradient(self, model, data, q: np.ndarray) -> tuple[float, np.ndarray]:
        """(L, dL/dq) at configuration q (``data``'s joint Jacobians are recomputed)."""
        distance, grad = _distance_gradient(model, data, q, self)
        return distance + self.length_offset, grad

    def force(self, model, data, q: np.ndarray) -> np.ndarray:
        """The generalised force (nv) at configuration q."""
        length, g = self.length_gradient(model, data, q)
        return g * self.force_at_length(length)

    def length(self, model, data, q: np.ndarray) -> float:
        """The stop length L (m) at configuration q (``data``'s kinematics are recomputed)."""
        return _distance(model, data, q, self) + self.length_offset

    def potential(self, model, data, q: np.ndarray) -> float:
        """Stop potential (J) at configuration q."""
        return self.potential_at_length(self.length(model, data, q))

    def native(self) -> dict:
        """The kernel's description of this element (frames as (joint, R = I, point))."""
        return {"kind": self.kind, **_frames(self),
                "k": float(self.rate), "offset": float(self.length_offset),
                "bump_length": self.bump, "rebound_length": self.rebound}  # fmt: skip
