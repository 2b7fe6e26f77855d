"""The one assembly of a corner's linkage: joint axes and derived points from hardpoints.

Both the built-in models (:func:`pinsusp.corner.geometry.from_report`, from the
report's design pose) and hardpoint files (:mod:`pinsusp.corner.hardpoint_file`)
give the same description (hardpoints in the report frame {0} at the design pose,
the hinge and rack directions, the dead length) and derive every joint axis and
placement here, so "hardpoint file == registry model" holds by construction.
Vectors are in {0} (origin o1, X0 outboard, Y0 up, Z0 forward), in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinsusp.corner.topologies import topology

__all__ = [
    "DegenerateLinkageError",
    "Linkage",
    "Vec3",
    "assemble_linkage",
    "chain_axes",
    "default_com",
    "direction",
    "skew",
    "unit",
    "vec3",
    "wheel_points",
    "wheel_spin_axis",
]

Vec3 = tuple[float, float, float]


def vec3(v) -> Vec3:
    """A 3-vector as a tuple of Python floats."""
    a = np.asarray(v, dtype=float).reshape(3)
    return (float(a[0]), float(a[1]), float(a[2]))


def skew(v) -> np.ndarray:
    """The cross-product matrix [v]: ``skew(v) @ w == np.cross(v, w)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def unit(v) -> np.ndarray:
    """``v / |v|`` as a float array."""
    a = np.asarray(v, dtype=float)
    return a / np.linalg.norm(a)


def chain_axes(spin_axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes of a 3-revolute ball-joint chain whose last axis is ``spin_axis``.

    The first two (tilt) axes are perpendicular to the spin axis and to each
    other, [a1, a2, a3] right-handed; the chain R(a1) R(a2) R(a3) locks only when
    the second angle reaches +-90 degrees, so the large rotation (spin) is free.
    """
    a3 = unit(spin_axis)
    ref = np.array([0.0, 0.0, 1.0]) if abs(a3[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    a1 = unit(np.cross(ref, a3))
    a2 = np.cross(a3, a1)
    return a1, a2, a3


_X0 = np.array([1.0, 0.0, 0.0])
_Y0 = np.array([0.0, 1.0, 0.0])


def direction(v) -> np.ndarray:
    """Unit vector along ``v``; a vector of unit length to rounding (4e-16) is used as given."""
    n = float(np.linalg.norm(v))
    return v if abs(n - 1.0) <= 4e-16 else v / n


def wheel_spin_axis(camber: float, toe: float) -> np.ndarray:
    """Wheel spin axis (outboard) in {0} for static camber and toe-in (rad), left corner.

    Camber is positive with the top of the wheel leaning outboard, toe positive
    toe-in; with both zero the axis is X0.
    """
    if camber == 0.0 and toe == 0.0:
        return _X0.copy()
    return np.array(
        [math.cos(toe) * math.cos(camber), -math.sin(camber), math.sin(toe) * math.cos(camber)]
    )


def wheel_points(axis, radius: float, *, contact=None, centre=None):
    """The contact point p8 and the wheel centre from one of them ({0}, m).

    The wheel centre is ``radius`` above the contact point along the upward
    direction in the wheel plane (perpendicular to the spin ``axis``).

    Args:
        axis: unit wheel spin axis in {0}.
        radius: wheel radius R (m).
        contact: the contact point p8 ({0}, m), or ``None``.
        centre: the wheel centre ({0}, m), or ``None`` (exactly one is given).

    Returns:
        (p8, wheel_centre) as numpy arrays.
    """
    axis = np.asarray(axis, dtype=float)
    up = direction(_Y0 - float(_Y0 @ axis) * axis)
    if contact is not None:
        p8 = np.asarray(contact, dtype=float)
        return p8, p8 + radius * up
    centre = np.asarray(centre, dtype=float)
    return centre - radius * up, centre


class DegenerateLinkageError(ValueError):
    """A design pose at which a joint's axes are undefined.

    Attributes:
        part: ``"dead_length"`` (the dead length ``l7`` is not shorter than the
            strut, MPS, or the spring leg, DWB; ``length`` is that length in m),
            ``"tie_rod"`` (the tie rod is vertical), ``"spring_leg"`` (the DWB
            spring leg is lateral) or ``"upper_arm_reference"`` (the upper arm's
            psi reference is parallel to its hinge axis).
        length: the strut or leg length for ``"dead_length"`` (m), else ``None``.
    """

    def __init__(self, part: str, length: float | None = None) -> None:
        super().__init__(part if length is None else f"{part} ({length:.6g} m)")
        self.part = part
        self.length = length


@dataclass(frozen=True)
class Linkage:
    """The design-pose points and joint axes derived by :func:`assemble_linkage` ({0}).

    Attributes:
        hardpoints: every hardpoint of :data:`HARDPOINT_NAMES` (m, numpy arrays).
        axes: joint-axis name -> unit vector.
        upper_arm_frame: DWB only, 0_1R (rows).
    """

    hardpoints: dict[str, np.ndarray]
    axes: dict[str, Vec3]
    upper_arm_frame: tuple[Vec3, Vec3, Vec3] | None


def assemble_linkage(
    kind: str,
    points: dict[str, np.ndarray],
    *,
    lower_arm_axis,
    rack_axis,
    dead_length: float,
    upper_arm_axis=None,
    upper_arm_reference=None,
) -> Linkage:
    """Joint axes and derived points of a corner from its hardpoints (design pose, {0}).

    The one assembly of the built-in models (:func:`pinsusp.corner.geometry.from_report`) and of
    hardpoint files (:mod:`pinsusp.corner.hardpoint_file`): the kingpin axis x2
    runs from p1 to the strut top o2 (MPS) or the upper ball joint p2 (DWB); the
    ball joints are 3-revolute chains ending on it (:func:`chain_axes`); the tie
    rod's 2-DOF joint turns about Y0, then about rod x Y0; the DWB spring leg's
    about X0, then X0 x leg, and it slides along the leg; the MPS knuckle top is
    ``dead_length`` up the strut from p1.  A missing p3 (p6) is the projection of
    p4 (the wheel centre) on the kingpin axis.

    Args:
        kind: ``"macpherson"`` or ``"double_wishbone"``.
        points: hardpoints in {0} (m): o1, o2, p1, p4, p5, p8, wheel_centre, and
            for DWB p2, o3, p7; optionally p3 and p6.
        lower_arm_axis: unit lower-arm hinge axis in {0}.
        rack_axis: unit direction of positive rack travel 0_3R e1.
        dead_length: l7, the part of the strut/leg without spring (m).
        upper_arm_axis: DWB: unit upper-arm hinge axis 0_1R e3.
        upper_arm_reference: DWB: the direction psi is measured from (projected
            on the plane normal to the hinge); ``None``: from o2 to p2.

    Returns:
        The :class:`Linkage`.

    Raises:
        DegenerateLinkage: a joint's axes are undefined at this pose.
    """
    topo = topology(kind)  # an unknown kind: a one-line InputError
    hp = dict(points)
    l7 = dead_length
    x2 = direction(hp[topo.kingpin_top] - hp["p1"])
    slide_top, slide_bottom = topo.spring_points
    slide = float(np.linalg.norm(hp[slide_top] - hp[slide_bottom]))
    if not l7 < slide:
        raise DegenerateLinkageError("dead_length", slide)
    if "knuckle_top" in topo.geometry_points:  # the strut body's top, l7 up the strut
        hp["knuckle_top"] = hp["p1"] + l7 * x2
    if "p3" not in hp:
        hp["p3"] = hp["p1"] + float((hp["p4"] - hp["p1"]) @ x2) * x2
    if "p6" not in hp:
        hp["p6"] = hp["p1"] + float((hp["wheel_centre"] - hp["p1"]) @ x2) * x2
    rod = direction(hp["p4"] - hp["p5"])
    cross_rod = np.cross(rod, _Y0)
    if not np.linalg.norm(cross_rod) > 1e-6:
        raise DegenerateLinkageError("tie_rod")
    axes: dict[str, Vec3] = {
        "lower_arm": vec3(lower_arm_axis),
        "rack": vec3(rack_axis),
        "tie_rod_1": vec3(_Y0),
        "tie_rod_2": vec3(direction(cross_rod)),
    }
    a1, a2, a3 = chain_axes(x2)
    upper = None
    if kind == "macpherson":
        axes.update(
            strut_tilt_a=vec3(a1), strut_tilt_b=vec3(a2), strut_spin=vec3(a3), strut_slide=vec3(-x2)
        )
        return Linkage(hp, axes, upper)
    u = direction(hp["o3"] - hp["p7"])
    leg_cross = np.cross(_X0, u)
    if not np.linalg.norm(leg_cross) > 1e-6:
        raise DegenerateLinkageError("spring_leg")
    z1 = np.asarray(upper_arm_axis, dtype=float)
    xr = hp["p2"] - hp["o2"] if upper_arm_reference is None else upper_arm_reference
    d = float(xr @ z1)
    x1 = xr - d * z1 if abs(d) > 1e-15 else xr
    if not np.linalg.norm(x1) > 1e-9:
        raise DegenerateLinkageError("upper_arm_reference")
    x1 = direction(x1)
    r1 = np.column_stack([x1, np.cross(z1, x1), z1])
    upper = tuple(vec3(row) for row in r1)
    axes.update(
        knuckle_tilt_a=vec3(a1),
        knuckle_tilt_b=vec3(a2),
        knuckle_spin=vec3(a3),
        upper_arm=vec3(z1),
        leg_1=(1.0, 0.0, 0.0),
        leg_2=vec3(direction(leg_cross)),
        leg_slide=vec3(-u),
    )
    return Linkage(hp, axes, upper)


def default_com(kind: str, name: str, hp: dict, dead_length: float, mass: float) -> np.ndarray:
    """docs/model.md's centre-of-mass rule ("Bodies") of one body from the hardpoints ({0}, m).

    Arms at the middle of pivot - ball joint, the knuckle by its mass split
    between the kingpin segment (length l7, MPS, or |p2 - p1|, DWB) and the
    steering arm p3 - p4, the wheel at its centre, the tie rod at its middle, the
    strut tube at the middle of the spring segment, the spring-leg parts as
    Eqs. 4.20-4.21.

    Args:
        kind: ``"macpherson"`` or ``"double_wishbone"``.
        name: a body of :data:`BODY_NAMES`.
        hp: the hardpoints of :attr:`Linkage.hardpoints`.
        dead_length: l7 (m).
        mass: the body's mass (kg; the knuckle's must be positive).
    """
    l7 = dead_length
    if name == "lower_arm":
        return 0.5 * (hp["o1"] + hp["p1"])
    if name == "upper_arm":
        return 0.5 * (hp["o2"] + hp["p2"])
    if name == "wheel":
        return hp["wheel_centre"]
    if name == "tie_rod":
        return 0.5 * (hp["p4"] + hp["p5"])
    if name == "strut_tube":
        return 0.5 * (hp["knuckle_top"] + hp["o2"])
    if name == "knuckle":
        top = hp[topology(kind).kingpin_top]
        x2 = direction(top - hp["p1"])
        # the kingpin segment: l7 up to a strut body's top, else the whole kingpin
        lk = l7 if "knuckle_top" in hp else float(np.linalg.norm(top - hp["p1"]))
        l4 = float(np.linalg.norm(hp["p4"] - hp["p3"]))
        m_seg, m_arm = mass * lk / (lk + l4), mass * l4 / (lk + l4)
        c_seg = hp["p1"] + 0.5 * lk * x2
        c_arm = 0.5 * (hp["p3"] + hp["p4"])
        return (m_seg * c_seg + m_arm * c_arm) / mass
    u = direction(hp["o3"] - hp["p7"])
    if name == "spring_leg_lower":
        return hp["p7"] + 0.5 * l7 * u
    return 0.5 * (hp["p7"] + l7 * u + hp["o3"])  # spring_leg_upper
