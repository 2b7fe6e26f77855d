"""Write a suspension's open kinematic tree as URDF text.

The tree is built from a :class:`~pinsusp.corner.geometry.SuspensionGeometry`.  Every
link frame is parallel to the report frame {0} at the design pose and sits at
its joint, so ``pin.neutral(model)`` *is* the design pose and joint axes are
design-pose directions in {0}.  The root link ``chassis`` uses ISO 8855 axes
(x forward, y left, z up); the fixed link ``frame0`` is the report frame {0}
(x_iso = Z0, y_iso = X0, z_iso = Y0), at the chassis origin.

Ball joints kept in the tree are chains of three revolutes through massless
links (URDF has no spherical joint); the last axis of each chain is the
large rotation (the spin about the strut or kingpin).  The 2-DOF joints of the
tie rod and the DWB spring leg are two revolutes (no spin coordinate).

Floats are written with 12 significant digits and values below 1e-12 in
magnitude as 0, so that regeneration is byte-stable across machines; the one
exception is the constant rpy (pi/2, 0, pi/2) of {0}, written in full so that
the world z axis is Y0 to rounding (1e-16).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pinsusp.corner.geometry import Body, SuspensionGeometry, spring_mount_length
from pinsusp.corner.topologies import TOPOLOGIES, topology
from pinsusp.errors import InputError

__all__ = [
    "BUSHING_JOINTS",
    "COLOURS",
    "FRAME0_RPY",
    "ISO_R_FRAME0",
    "JOINT_NAMES",
    "MUJOCO_EXTENSION",
    "urdf_tree",
    "urdf_xml",
]

#: Rotation from {0} axes to ISO 8855 chassis axes: columns are X0, Y0, Z0 in ISO.
ISO_R_FRAME0 = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

#: Movable joints in the URDF's document order (Pinocchio's q follows its own tree
#: traversal): each description's ``tree_joints`` hint.
JOINT_NAMES = {kind: t.tree_joints for kind, t in TOPOLOGIES.items()}

#: Suffixes of a bushed mount's compliant joints: translations along the bushing's
#: radial 1, radial 2 and axial directions, rotations about radial 1 and 2.
BUSHING_JOINTS = ("bush_x", "bush_y", "bush_z", "bush_rx", "bush_ry")

#: MuJoCo's URDF extension (ignored by Pinocchio and other URDF parsers).  MuJoCo refuses
#: moving bodies without mass and inertia (the massless links of the revolute-chain ball
#: joints, the massless rack): ``boundmass`` / ``boundinertia`` raise every body's mass to at
#: least 1e-9 kg and each principal inertia to at least 1e-12 kg m^2 in MuJoCo only, and
#: ``inertiafromgeom="false"`` keeps MuJoCo from inventing masses from the visual shapes.
#: The Pinocchio model parsed from the file is the same with or without it (tested).
MUJOCO_EXTENSION = (
    "  <mujoco>\n"
    '    <compiler boundmass="1e-9" boundinertia="1e-12" inertiafromgeom="false"/>\n'
    "  </mujoco>"
)

#: RGBA colour of each visual part (the viewer and the browser tests use these).
COLOURS = {
    "lower_arm": (0.12, 0.47, 0.71, 1.0),
    "upper_arm": (0.17, 0.63, 0.17, 1.0),
    "knuckle": (1.0, 0.5, 0.05, 1.0),
    "steering_arm": (0.58, 0.4, 0.74, 1.0),
    "strut_tube": (0.84, 0.15, 0.16, 1.0),
    "strut_rod": (0.75, 0.75, 0.75, 1.0),
    "tie_rod": (0.09, 0.75, 0.81, 1.0),
    "rack": (0.55, 0.34, 0.29, 1.0),
    "wheel": (0.2, 0.2, 0.2, 1.0),
    "ball_joint": (0.95, 0.85, 0.1, 1.0),
    "mount": (0.5, 0.5, 0.5, 1.0),
}


#: rpy of {0} in the chassis (R = Rz(pi/2) Rx(pi/2) = ISO_R_FRAME0), written exactly.
FRAME0_RPY = f"{np.pi / 2!r} 0 {np.pi / 2!r}"


def _num(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-12:
        return "0"
    s = f"{x:.12g}"
    return "0" if s in ("-0", "0") else s


def _vec(v) -> str:
    return " ".join(_num(c) for c in v)


def _rpy_z_to(direction) -> np.ndarray:
    """URDF rpy (R = Rz Ry Rx) of a rotation taking local z onto ``direction``."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    ref = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(ref, d)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    return _rpy(np.column_stack([e1, e2, d]))


def _rpy(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF convention)."""
    pitch = np.arctan2(-r[2, 0], np.hypot(r[0, 0], r[1, 0]))
    roll = np.arctan2(r[2, 1], r[2, 2])
    yaw = np.arctan2(r[1, 0], r[0, 0])
    return np.array([roll, pitch, yaw])


@dataclass
class _Visual:
    name: str
    shape: str  # "cylinder" | "sphere"
    centre: np.ndarray  # {0}, design pose
    colour: str
    radius: float
    length: float = 0.0
    axis: np.ndarray | None = None


@dataclass
class _Link:
    name: str
    origin: np.ndarray  # link frame origin in {0} at the design pose
    body: Body | None = None
    visuals: list[_Visual] = field(default_factory=list)


@dataclass
class _Joint:
    name: str
    kind: str  # revolute | prismatic | fixed
    parent: str
    child: str
    axis: tuple[float, float, float] | None = None
    limit: tuple[float, float] = (0.0, 0.0)


def _segment(name: str, a, b, colour: str, radius: float) -> _Visual:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return _Visual(
        name, "cylinder", 0.5 * (a + b), colour, radius, float(np.linalg.norm(b - a)), b - a
    )


def _ball(name: str, c, radius: float = 0.03, colour: str = "ball_joint") -> _Visual:
    return _Visual(name, "sphere", np.asarray(c, float), colour, radius)


class _Tree:
    def __init__(self) -> None:
        self.links: dict[str, _Link] = {}
        self.joints: list[_Joint] = []

    def link(self, name, origin, body=None, visuals=()) -> None:
        self.links[name] = _Link(name, np.asarray(origin, float), body, list(visuals))

    def joint(self, name, kind, parent, child, axis=None, limit=(0.0, 0.0)) -> None:
        self.joints.append(_Joint(name, kind, parent, child, axis, limit))

    def fixed_point(self, parent: str, name: str, point, visuals=()) -> None:
        """A massless link (a named frame) rigidly attached to ``parent``."""
        self.link(name, point, visuals=visuals)
        self.joint(f"{name}_fixed", "fixed", parent, name)

    def chain(self, parent: str, child: str, names, axes, origin, limits, body=None, visuals=()):
        """Revolute joints through massless links ending at ``child``."""
        prev = parent
        for i, (jn, ax) in enumerate(zip(names, axes, strict=True)):
            last = i == len(names) - 1
            ln = child if last else f"{jn}_link"
            self.link(ln, origin, body if last else None, visuals if last else ())
            self.joint(jn, "revolute", prev, ln, ax, limits[i])
            prev = ln

    def xml(self, robot: str, header: str) -> str:
        out = ['<?xml version="1.0"?>', f"<!-- {header} -->", f'<robot name="{robot}">']
        out.append(MUJOCO_EXTENSION)
        for m, rgba in COLOURS.items():
            out.append(f'  <material name="{m}"><color rgba="{_vec(rgba)}"/></material>')
        for ln in self.links.values():
            out.extend(self._link_xml(ln))
        for j in self.joints:
            out.extend(self._joint_xml(j))
        out.append("</robot>")
        return "\n".join(out) + "\n"

    def _link_xml(self, ln: _Link) -> list[str]:
        lines = [f'  <link name="{ln.name}">']
        if ln.body is not None:
            b = ln.body
            i = np.array(b.inertia)
            lines += [
                "    <inertial>",
                f'      <origin xyz="{_vec(np.array(b.com) - ln.origin)}" rpy="0 0 0"/>',
                f'      <mass value="{_num(b.mass)}"/>',
                f'      <inertia ixx="{_num(i[0, 0])}" ixy="{_num(i[0, 1])}" ixz="{_num(i[0, 2])}"'
                f' iyy="{_num(i[1, 1])}" iyz="{_num(i[1, 2])}" izz="{_num(i[2, 2])}"/>',
                "    </inertial>",
            ]
        for v in ln.visuals:
            if v.shape == "cylinder" and not np.linalg.norm(v.axis) > 1e-12:
                continue  # a zero-length segment (e.g. dead length 0) has no visual
            rpy = _rpy_z_to(v.axis) if v.shape == "cylinder" else np.zeros(3)
            if v.shape == "cylinder":
                shape = f'<cylinder radius="{_num(v.radius)}" length="{_num(v.length)}"/>'
            else:
                shape = f'<sphere radius="{_num(v.radius)}"/>'
            lines += [
                f'    <visual name="{v.name}">',
                f'      <origin xyz="{_vec(v.centre - ln.origin)}" rpy="{_vec(rpy)}"/>',
                f"      <geometry>{shape}</geometry>",
                f'      <material name="{v.colour}"/>',
                "    </visual>",
            ]
        lines.append("  </link>")
        return lines

    def _joint_xml(self, j: _Joint) -> list[str]:
        parent, child = self.links[j.parent], self.links[j.child]
        if j.parent == "chassis":
            # pi/2 is a constant, not a solve result: full precision keeps world z = Y0 to 1e-16.
            origin = f'<origin xyz="0 0 0" rpy="{FRAME0_RPY}"/>'
        else:
            origin = f'<origin xyz="{_vec(child.origin - parent.origin)}" rpy="0 0 0"/>'
        lines = [f'  <joint name="{j.name}" type="{j.kind}">', f"    {origin}"]
        lines += [f'    <parent link="{j.parent}"/>', f'    <child link="{j.child}"/>']
        if j.kind != "fixed":
            lines.append(f'    <axis xyz="{_vec(j.axis)}"/>')
            lo, hi = j.limit
            lines.append(
                f'    <limit lower="{_num(lo)}" upper="{_num(hi)}" effort="1e4" velocity="100"/>'
            )
        lines.append("  </joint>")
        return lines


def _bushed_mount(t: _Tree, g: SuspensionGeometry, parent: str, mount: str, origin) -> str:
    """The compliant joints of a bushed mount (massless links); returns the last link.

    Three prismatic joints along the bushing axes (radial 1, radial 2, axial) and,
    for an arm, two revolutes about the radial axes, at ``origin``: with the
    mount's ideal rotation(s) after them (arm hinge; the strut's tilt-tilt-spin
    chain, whose axes are the top mount's) the freed body has 6 DOF relative to
    the chassis.  Nothing is added when the mount has no bushing (``parent`` is
    returned).
    """
    bushes = g.mount_bushings(mount)
    if not bushes:
        return parent
    axes = bushes[0].axes
    n = 3 if mount == "strut_top" else 5
    kinds = ("prismatic",) * 3 + ("revolute",) * 2
    dirs = (axes[0], axes[1], axes[2], axes[0], axes[1])
    prev = parent
    for suffix, kind, ax in list(zip(BUSHING_JOINTS, kinds, dirs, strict=True))[:n]:
        name = f"{mount}_{suffix}"
        t.link(f"{name}_link", origin)
        t.joint(name, kind, prev, f"{name}_link", ax, _SLIDE if kind == "prismatic" else _ANGLE)
        prev = f"{name}_link"
    return prev


_ANGLE = (-np.pi, np.pi)
_SPIN = (-2 * np.pi, 2 * np.pi)
_SLIDE = (-0.3, 0.3)


def _common(t: _Tree, g: SuspensionGeometry) -> None:
    """Chassis, {0}, lower arm, rack and tie rod (the same in both kinds)."""
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    b = g.bodies
    t.link("chassis", np.zeros(3))
    t.link("frame0", np.zeros(3))
    t.joint("frame0_fixed", "fixed", "chassis", "frame0")
    t.fixed_point(
        "frame0",
        "o1",
        hp["o1"],
        [
            _Visual(
                "o1_hinge",
                "cylinder",
                hp["o1"],
                "mount",
                0.025,
                0.12,
                np.array(g.axes["lower_arm"]),
            )
        ],
    )
    t.link(
        "lower_arm",
        hp["o1"],
        b["lower_arm"],
        [_segment("lower_arm", hp["o1"], hp["p1"], "lower_arm", 0.018)],
    )
    mount = _bushed_mount(t, g, "frame0", "lower_arm", hp["o1"])
    t.joint("lower_arm_theta", "revolute", mount, "lower_arm", g.axes["lower_arm"], _ANGLE)
    t.fixed_point("lower_arm", "lower_arm_p1", hp["p1"], [_ball("p1_ball", hp["p1"])])
    if "p7" in hp:  # the spring leg's lower ball joint is on the lower arm (DWB)
        t.fixed_point("lower_arm", "p7", hp["p7"], [_ball("p7_ball", hp["p7"], 0.025)])


def _rack_and_tie_rod(t: _Tree, g: SuspensionGeometry) -> None:
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    axis = np.array(g.rack_axis)
    t.link(
        "rack", hp["p5"], None, [_segment("rack", hp["p5"] - 0.35 * axis, hp["p5"], "rack", 0.018)]
    )
    t.joint("rack_s", "prismatic", "frame0", "rack", g.rack_axis, _SLIDE)
    t.fixed_point("rack", "p5", hp["p5"], [_ball("p5_ball", hp["p5"], 0.025)])
    t.chain(
        "rack", "tie_rod", ("tie_rod_beta", "tie_rod_gamma"),
        (g.axes["tie_rod_1"], g.axes["tie_rod_2"]), hp["p5"], (_ANGLE, _ANGLE),
        g.bodies["tie_rod"], [_segment("tie_rod", hp["p5"], hp["p4"], "tie_rod", 0.012)],
    )  # fmt: skip
    t.fixed_point("tie_rod", "tie_rod_p4", hp["p4"], [_ball("p4_ball", hp["p4"], 0.022)])


def _knuckle_frames(t: _Tree, g: SuspensionGeometry, names) -> None:
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    for n in names:
        t.fixed_point("knuckle", n, hp[n])
    wc = hp["wheel_centre"]
    t.link(
        "wheel",
        wc,
        g.bodies["wheel"],
        [
            _Visual(
                "tyre",
                "cylinder",
                wc,
                "wheel",
                g.wheel_radius,
                g.wheel_width,
                np.array(g.wheel_axis),
            )
        ],
    )
    t.joint("wheel_fixed", "fixed", "knuckle", "wheel")
    t.fixed_point("knuckle", "wheel_centre", wc)


def _knuckle_visuals(g: SuspensionGeometry, top: str) -> list[_Visual]:
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    return [
        _segment("knuckle", hp["p1"], hp[top], "knuckle", 0.028),
        _segment("steering_arm", hp["p3"], hp["p4"], "steering_arm", 0.014),
        _segment("spindle", hp["p6"], hp["wheel_centre"], "knuckle", 0.02),
    ]


def _macpherson(t: _Tree, g: SuspensionGeometry) -> None:
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    o2, top = hp["o2"], hp["knuckle_top"]
    x2 = (o2 - hp["p1"]) / np.linalg.norm(o2 - hp["p1"])
    spring = float(np.linalg.norm(o2 - top))
    t.fixed_point("frame0", "o2", o2, [_ball("o2_mount", o2, 0.035, "mount")])
    tube = _segment("strut_tube", o2, o2 - 0.55 * spring * x2, "strut_tube", 0.035)
    mount = _bushed_mount(t, g, "frame0", "strut_top", o2)
    t.chain(
        mount, "strut_tube", ("strut_tilt_a", "strut_tilt_b", "strut_spin"),
        (g.axes["strut_tilt_a"], g.axes["strut_tilt_b"], g.axes["strut_spin"]), o2,
        (_ANGLE, _ANGLE, _SPIN), g.bodies["strut_tube"], [tube],
    )  # fmt: skip
    rod = _segment("strut_rod", top, top + 0.6 * spring * x2, "strut_rod", 0.014)
    t.link("knuckle", hp["p1"], g.bodies["knuckle"], [*_knuckle_visuals(g, "knuckle_top"), rod])
    t.joint("strut_l2", "prismatic", "strut_tube", "knuckle", g.axes["strut_slide"], _SLIDE)
    _knuckle_frames(t, g, ("p1", "knuckle_top", "p3", "p4", "p6", "p8"))
    _rack_and_tie_rod(t, g)


def _double_wishbone(t: _Tree, g: SuspensionGeometry) -> None:
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    t.chain(
        "lower_arm", "knuckle", ("knuckle_tilt_a", "knuckle_tilt_b", "knuckle_spin"),
        (g.axes["knuckle_tilt_a"], g.axes["knuckle_tilt_b"], g.axes["knuckle_spin"]), hp["p1"],
        (_ANGLE, _ANGLE, _SPIN), g.bodies["knuckle"], _knuckle_visuals(g, "p2"),
    )  # fmt: skip
    _knuckle_frames(t, g, ("p1", "p2", "p3", "p4", "p6", "p8"))
    t.fixed_point(
        "frame0",
        "o2",
        hp["o2"],
        [
            _Visual(
                "o2_hinge", "cylinder", hp["o2"], "mount", 0.02, 0.1, np.array(g.axes["upper_arm"])
            )
        ],
    )
    t.link(
        "upper_arm",
        hp["o2"],
        g.bodies["upper_arm"],
        [_segment("upper_arm", hp["o2"], hp["p2"], "upper_arm", 0.015)],
    )
    mount = _bushed_mount(t, g, "frame0", "upper_arm", hp["o2"])
    t.joint("upper_arm_psi", "revolute", mount, "upper_arm", g.axes["upper_arm"], _ANGLE)
    t.fixed_point("upper_arm", "upper_arm_p2", hp["p2"], [_ball("p2_ball", hp["p2"], 0.025)])
    o3, p7 = hp["o3"], hp["p7"]
    u = (o3 - p7) / np.linalg.norm(o3 - p7)
    t.fixed_point("frame0", "o3", o3, [_ball("o3_mount", o3, 0.03, "mount")])
    spring = spring_mount_length(g) - g.forces.l7
    tube = _segment("spring_leg_upper", o3, o3 - 0.55 * spring * u, "strut_tube", 0.032)
    t.chain(
        "frame0", "spring_leg_upper", ("leg_delta1", "leg_delta2"),
        (g.axes["leg_1"], g.axes["leg_2"]), o3, (_ANGLE, _ANGLE), g.bodies["spring_leg_upper"],
        [tube],
    )  # fmt: skip
    lower = _segment("spring_leg_lower", p7, p7 + g.forces.l7 * u, "strut_rod", 0.018)
    rod = _segment("spring_leg_rod", p7 + g.forces.l7 * u, p7 + (g.forces.l7 + 0.6 * spring) * u,
                   "strut_rod", 0.012)  # fmt: skip
    t.link("spring_leg_lower", p7, g.bodies["spring_leg_lower"], [lower, rod])
    t.joint("leg_l8", "prismatic", "spring_leg_upper", "spring_leg_lower", g.axes["leg_slide"],
            _SLIDE)  # fmt: skip
    t.fixed_point("spring_leg_lower", "spring_leg_p7", p7)
    _rack_and_tie_rod(t, g)


def urdf_tree(geom: SuspensionGeometry):
    """The open tree (links with design-pose origins in {0}, joints) before it is written.

    :mod:`pinsusp.model.variant` reads it to update a parsed model in place;
    :func:`urdf_xml` writes it.  Objects with ``links`` (name -> link with
    ``origin``, ``body``) and ``joints`` (list with ``name``, ``kind``,
    ``parent``, ``child``, ``axis``), in document order.
    """
    builder = _tree_builder(geom.kind)
    t = _Tree()
    _common(t, geom)
    builder(t, geom)
    return t


def _tree_builder(kind: str):
    """The hand-written tree of a kind below the common part (:func:`_common`).

    Raises:
        InputError: an unknown kind, or a described one without a tree builder yet.
    """
    name = topology(kind).name
    builders = {"macpherson": _macpherson, "double_wishbone": _double_wishbone}
    if name not in builders:
        raise InputError(f"topology {name!r} has no model builder yet (issue 20 §1)")
    return builders[name]


def urdf_xml(geom: SuspensionGeometry, robot_name: str | None = None) -> str:
    r"""URDF text of the suspension's open tree (design pose = neutral configuration).

    Args:
        geom: the corner's geometry at the design pose.
        robot_name: the ``<robot name>``; defaults to ``geom.kind``.

    Returns:
        The URDF document as a string (UTF-8 text, ``\\n`` line ends).
    """
    t = urdf_tree(geom)
    header = (
        "pinsusp: generated by scripts/generate_urdf.py from the report's tables; do not edit. "
        "Loop closures (cut ball joints) are added in code: pinsusp.model.suspension"
    )
    return t.xml(robot_name or geom.kind, header)
