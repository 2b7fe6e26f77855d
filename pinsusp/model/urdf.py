"""Write a suspension's open kinematic tree as URDF text.

The tree is derived from the kind's topology description (the spanning tree and
the cuts: :mod:`pinsusp.model.tree`; each part's link, frames and visuals, each
tree joint's coordinates about its geometry axes, the bushed mounts) at a
:class:`~pinsusp.corner.geometry.SuspensionGeometry`'s design pose.  Every
link frame is parallel to the report frame {0} at the design pose and sits at
its joint, so ``pin.neutral(model)`` *is* the design pose and joint axes are
design-pose directions in {0}.  The root link ``chassis`` uses ISO 8855 axes
(x forward, y left, z up); the fixed link ``frame0`` is the report frame {0}
(x_iso = Z0, y_iso = X0, z_iso = Y0), at the chassis origin.

Ball joints kept in the tree are chains of three revolutes through massless
links (URDF has no spherical joint); the last axis of each chain is the
large rotation (the spin about the strut or kingpin).  A universal joint (the
tie rod's, the DWB spring leg's) is two revolutes (no spin coordinate).

The visual shapes (colours, design-pose cylinders and spheres from the
description's visuals) are :mod:`pinsusp.model.visuals`; this module writes them.

Floats are written with 12 significant digits and values below 1e-12 in
magnitude as 0, so that regeneration is byte-stable across machines; the one
exception is the constant rpy (pi/2, 0, pi/2) of {0}, written in full so that
the world z axis is Y0 to rounding (1e-16).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pinsusp.corner.geometry import Body, SuspensionGeometry
from pinsusp.corner.topologies import TOPOLOGIES, topology
from pinsusp.corner.topologies.description import Joint, Part, Topology
from pinsusp.model.tree import spanning_tree
from pinsusp.model.visuals import COLOURS, DesignShapes, Shape

__all__ = [
    "BUSHED_CHAIN",
    "BUSHING_JOINTS",
    "COLOURS",
    "FRAME0_RPY",
    "ISO_R_FRAME0",
    "JOINT_NAMES",
    "MUJOCO_EXTENSION",
    "bushing_joint_names",
    "urdf_tree",
    "urdf_xml",
]

#: Rotation from {0} axes to ISO 8855 chassis axes: columns are X0, Y0, Z0 in ISO.
ISO_R_FRAME0 = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

#: Movable joints of each kind's ideal tree in the URDF's document order (Pinocchio's q
#: follows its own tree traversal): the tree joints' ``coordinates``.
JOINT_NAMES = {kind: spanning_tree(t).coordinates for kind, t in TOPOLOGIES.items()}

#: Suffixes of a bushed mount's compliant joints: translations along the bushing's
#: radial 1, radial 2 and axial directions, rotations about radial 1 and 2.
BUSHING_JOINTS = ("bush_x", "bush_y", "bush_z", "bush_rx", "bush_ry")

#: Joint type -> how many of :data:`BUSHING_JOINTS` a bushed mount of it adds: a hinge
#: three translations and two rotations before its revolute, a ball or a universal three
#: translations before its chain (a universal's third rotation stays locked, as the ideal
#: joint's: :mod:`pinsusp.model.bushings`).  A slider's bushing is a force on its
#: coordinate (no joints).
BUSHED_CHAIN = {"hinge": 5, "ball": 3, "universal": 3}


def bushing_joint_names(joint: Joint) -> tuple[str, ...]:
    """The compliant joints a bushed ``joint.mount`` adds (``lower_arm_bush_x``, ...), or ()."""
    n = BUSHED_CHAIN.get(joint.type, 0) if joint.mount else 0
    return tuple(f"{joint.mount}_{suffix}" for suffix in BUSHING_JOINTS[:n])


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
class _Link:
    name: str
    origin: np.ndarray  # link frame origin in {0} at the design pose
    body: Body | None = None
    visuals: list[Shape] = field(default_factory=list)


@dataclass
class _Joint:
    name: str
    kind: str  # revolute | prismatic | fixed
    parent: str
    child: str
    axis: tuple[float, float, float] | None = None
    limit: tuple[float, float] = (0.0, 0.0)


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


_ANGLE = (-np.pi, np.pi)
_SPIN = (-2 * np.pi, 2 * np.pi)
_SLIDE = (-0.3, 0.3)

#: Joint type -> (URDF joint type, limit per coordinate) of its tree coordinates.
_URDF_JOINTS = {
    "hinge": ("revolute", (_ANGLE,)),
    "prismatic": ("prismatic", (_SLIDE,)),
    "slider": ("prismatic", (_SLIDE,)),
    "driven_hinge": ("revolute", (_ANGLE,)),
    "universal": ("revolute", (_ANGLE, _ANGLE)),
    "ball": ("revolute", (_ANGLE, _ANGLE, _SPIN)),
}


def _bushed_mount(t: _Tree, g: SuspensionGeometry, parent: str, joint: Joint, origin) -> str:
    """The compliant joints of a bushed mount (massless links); returns the last link.

    Three prismatic joints along the bushing axes (radial 1, radial 2, axial) and,
    for a hinge, two revolutes about the radial axes, at ``origin``: with the
    mount's ideal rotation(s) after them (the hinge; a ball's tilt-tilt-spin
    chain) the freed body has 6 DOF relative to its parent (5 after a universal's
    two revolutes: its third rotation stays locked).  Nothing is added
    when the joint's mount has no bushing, or for a slider, whose bushing is a
    force on its coordinate (``parent`` is returned).
    """
    names = bushing_joint_names(joint)
    bushes = g.mount_bushings(joint.mount) if names else ()
    if not bushes:
        return parent
    axes = bushes[0].axes
    n = len(names)
    kinds = ("prismatic",) * 3 + ("revolute",) * 2
    dirs = (axes[0], axes[1], axes[2], axes[0], axes[1])
    prev = parent
    for name, kind, ax in zip(names, kinds[:n], dirs[:n], strict=True):
        t.link(f"{name}_link", origin)
        t.joint(name, kind, prev, f"{name}_link", ax, _SLIDE if kind == "prismatic" else _ANGLE)
        prev = f"{name}_link"
    return prev


def _tree_joint(
    t: _Tree, g, hp, shapes: DesignShapes, joint: Joint, parent: str, part: Part, x: str
):
    """The URDF joints of one tree joint, its child part's link and the bushed mount."""
    # a part without a body may be given one of its own name (the rack's optional mass)
    body = g.bodies[part.bodies[0]] if part.bodies else g.bodies.get(part.name)
    visuals = shapes.visuals(part.visuals)
    axes = [g.axes[k] for k in joint.axes]
    kind, limits = _URDF_JOINTS[joint.type]
    if len(joint.coordinates) == 1:  # the link first, then the mount and the joint (today's order)
        t.link(part.name, hp[part.origin or x], body, visuals)
        prev = _bushed_mount(t, g, parent, joint, hp[x])
        t.joint(joint.coordinates[0], kind, prev, part.name, axes[0], limits[0])
        return
    prev = _bushed_mount(t, g, parent, joint, hp[x])
    t.chain(prev, part.name, joint.coordinates, axes, hp[x], limits, body, visuals)


def _wheel(t: _Tree, g: SuspensionGeometry, hp, carrier: str) -> None:
    """The wheel link fixed to the wheel carrier at ``wheel_centre``, and that frame."""
    wc = hp["wheel_centre"]
    tyre = Shape(
        "tyre", "cylinder", wc, "wheel", g.wheel_radius, g.wheel_width, np.array(g.wheel_axis)
    )
    t.link("wheel", wc, g.bodies["wheel"], [tyre])
    t.joint("wheel_fixed", "fixed", carrier, "wheel")
    t.fixed_point(carrier, "wheel_centre", wc)


def _build(topo: Topology, g: SuspensionGeometry) -> _Tree:
    """The open tree of ``topo`` at ``g``'s design pose (:mod:`pinsusp.model.tree`)."""
    st = spanning_tree(topo)
    hp = {k: np.array(v) for k, v in g.hardpoints.items()}
    shapes = DesignShapes(topo, g, hp)
    parts = {p.name: p for p in topo.parts}
    root = st.root
    t = _Tree()
    t.link("chassis", np.zeros(3))
    t.link("frame0", np.zeros(3))
    t.joint("frame0_fixed", "fixed", "chassis", "frame0")
    at_joints = {st.points[j.name] for j in st.joints if j.parts[0] == root}
    pending = [f for f in st.frames[root] if f.point in at_joints]
    for f in st.frames[root]:  # root frames at no tree joint: right after frame0
        if f.point not in at_joints:
            t.fixed_point("frame0", f.name, hp[f.point], shapes.visuals(f.visuals))
    for j in st.joints:
        x = st.points[j.name]
        parent, child = j.parts
        if parent == root:  # the root's frames at this joint's point, just before it
            for f in [f for f in pending if f.point == x]:
                t.fixed_point("frame0", f.name, hp[f.point], shapes.visuals(f.visuals))
                pending.remove(f)
        link = "frame0" if parent == root else parent
        _tree_joint(t, g, hp, shapes, j, link, parts[child], x)
        for f in st.frames[child]:
            t.fixed_point(child, f.name, hp[f.point], shapes.visuals(f.visuals))
        if child == topo.wheel_carrier:
            _wheel(t, g, hp, child)
    return t


def urdf_tree(geom: SuspensionGeometry, topo: Topology | None = None):
    """The open tree (links with design-pose origins in {0}, joints) before it is written.

    Derived from the topology description (:mod:`pinsusp.model.tree` for the
    spanning tree; each part's link, frames and visuals, each tree joint's
    coordinates and axes, the bushed mounts).  :mod:`pinsusp.model.variant`
    reads it to update a parsed model in place; :func:`urdf_xml` writes it.
    Objects with ``links`` (name -> link with ``origin``, ``body``) and
    ``joints`` (list with ``name``, ``kind``, ``parent``, ``child``, ``axis``),
    in document order.

    Args:
        geom: the corner's geometry at the design pose.
        topo: the description; default: ``geom.kind``'s (an unknown kind is a
            one-line :class:`~pinsusp.errors.InputError`).
    """
    return _build(topology(geom.kind) if topo is None else topo, geom)


def urdf_xml(
    geom: SuspensionGeometry, robot_name: str | None = None, topo: Topology | None = None
) -> str:
    r"""URDF text of the suspension's open tree (design pose = neutral configuration).

    Args:
        geom: the corner's geometry at the design pose.
        robot_name: the ``<robot name>``; defaults to ``geom.kind``.
        topo: the description; default: ``geom.kind``'s.

    Returns:
        The URDF document as a string (UTF-8 text, ``\\n`` line ends).
    """
    t = urdf_tree(geom, topo)
    header = (
        "pinsusp: generated by scripts/generate_urdf.py from the report's tables; do not edit. "
        "Loop closures (cut ball joints) are added in code: pinsusp.model.suspension"
    )
    return t.xml(robot_name or geom.kind, header)
