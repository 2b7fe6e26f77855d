"""MuJoCo MJCF of a suspension corner: the open tree, the loop closures and the force elements.

:func:`mjcf_xml` writes the corner of a :class:`~pinsusp.model.suspension.Suspension`
as an MJCF document that ``mujoco.MjModel.from_xml_path`` loads.  It is built
from the Pinocchio model itself (joint placements, axes, inertias, frames), so a
hardpoint file exports the same way as the report's corners.

What maps to what:

- World body = the chassis (ISO 8855: x forward, y left, z up, origin o1); gravity
  -g along z.  Every body frame is the Pinocchio joint frame (parallel to {0} at
  the design pose), so ``qpos0`` (all hinges and slides 0, ball quaternions 1) is
  the design pose.
- Joints: a ball joint kept in the tree as three revolutes through massless links
  (MPS strut mount o2, DWB lower ball joint p1) is one MuJoCo ``ball``
  (``strut_ball`` / ``knuckle_ball``); the 2-DOF joints (tie rod, DWB spring leg)
  are two ``hinge`` joints in one body, applied in the Pinocchio order; the strut /
  leg slide and the rack are ``slide`` joints.  The massless rack has no body of
  its own (MuJoCo refuses massless moving bodies): its slide ``rack_s`` is the
  first joint of the tie-rod body, which is the same kinematics (the tie rod's
  hinges sit at p5, the rack's origin).  Joint names are Pinocchio's.
- Bodies: Pinocchio's masses, centres of mass and rotational inertias (the
  knuckle carries the fixed wheel, as in Pinocchio).  A point mass (MPS strut tube,
  DWB spring-leg parts) has zero rotational inertia, which MuJoCo refuses: it gets
  :data:`POINT_INERTIA` = 1e-12 kg m^2 about each axis (MuJoCo's bound is
  mjMINVAL = 1e-15; docs/model.md measured that 1e-6 kg m^2 moves the MPS free fall's s by
  6e-5 m in 1 s, so 1e-12 is six orders below anything visible).  A massless moving
  link (a 0 kg tie rod, :mod:`pinsusp.model.massless`) gets :data:`MASSLESS_MASS` and
  its joints the model's armature (MuJoCo's joint ``armature``).
- Loop closures: one ``<equality><connect>`` per cut ball joint between the two
  Pinocchio cut frames (sites ``site1`` / ``site2``, the same names), softness from
  ``solref`` / ``solimp`` (the ``<default><equality>`` class; see
  :data:`DEFAULT_SOLREF`, :data:`DEFAULT_SOLIMP`).
- Spring and strut/leg damper: a ``<tendon><spatial>`` named ``spring`` from the top
  mount (MPS o2, DWB o3) to the slide's lower point (MPS p1, DWB p7) on the slide
  axis: its length is the slide length, so ``springlength`` = l0 + l7 gives the
  force ks (L - l0) with L = slide length - l7, and ``damping`` = cs; absent when the
  slide carries neither (both on lines of their own).
- A spring or damper on its own line (a file's ``[spring]`` or ``[damper]`` points,
  :class:`~pinsusp.model.elements.FrameSpringDamper`): a ``<spatial>`` tendon named
  after it (``damper``) between sites ``<name>_a`` and ``<name>_b`` at its two points,
  ``stiffness`` k, ``springlength`` its rest length, ``damping`` c.
- Tyre: a ``<general>`` actuator named ``tyre`` with zero gain and an affine bias,
  transmission ``site="p8"`` with ``refsite="ground"`` (a world site at o1) and
  ``gear="0 0 1 0 0 0"``: its length is the world height z of p8, and its force
  kt (z_free - z) - ct dz/dt acts along world z at p8, bilateral, exactly the
  tyre of :mod:`pinsusp.model.forces` (z_free = p8 reference height + m5 g / kt).
  It is a passive force element: ``ctrl`` is unused (force = bias).
- Rack: ``free`` (a massless slide with no force, the report's free fall) or
  ``held`` (no rack joint: the rack is fixed at s = 0).
- Visual shapes: the Pinocchio visual cylinders and spheres (no collisions:
  ``contype = conaffinity = 0`` and contacts disabled).  The rack's own cylinder is
  left out (it would turn with the tie rod).
- Keyframe ``free_fall`` (rack free): the report's free-fall start, s = y = 0.05 m
  (s = 0 without a rack: :func:`pinsusp.dynamics.simulate.free_fall_start`) at rest,
  solved by pinsusp's closed-loop kinematics.

Numbers are written with 17 significant digits (``repr``), so the connects close
at ``qpos0`` to the Pinocchio model's own design-pose residual (5e-13 m).
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import escape, quoteattr

import numpy as np
import pinocchio as pin

from pinsusp.corner.topologies import TOPOLOGIES, topology
from pinsusp.errors import InputError
from pinsusp.export.options import (
    DEFAULT_INTEGRATOR,
    DEFAULT_SOLIMP,
    DEFAULT_SOLREF,
    DEFAULT_TIMESTEP,
    INTEGRATORS,
    RACK_MODES,
    check_options,
)

__all__ = [
    "DEFAULT_INTEGRATOR",
    "DEFAULT_SOLIMP",
    "DEFAULT_SOLREF",
    "DEFAULT_TIMESTEP",
    "FREE_FALL_START",
    "INTEGRATORS",
    "MASSLESS_MASS",
    "POINT_INERTIA",
    "RACK_MODES",
    "SPRING_SITES",
    "MjBody",
    "MjJoint",
    "check_options",
    "mjcf_layout",
    "mjcf_xml",
    "mujoco_state",
]

#: Rotational inertia given to point masses (kg m^2, each principal axis); the least
#: principal moment and triangle-rule margin of an exported inertia (:func:`_mujoco_inertia`).
POINT_INERTIA = 1e-12
#: Mass (kg) written for a massless moving link (mass 0 in the file: a Chrono tie rod),
#: which MuJoCo refuses.  Where the link's joints carry no inertia they also carry the
#: model's armature (:data:`pinsusp.limits.MASSLESS_ARMATURE`, MuJoCo's joint
#: ``armature``, the same term of M as Pinocchio's); this mass, 1e-8 of the 0.1 kg link a
#: converted Chrono file has by default, is MuJoCo's only addition (the URDF extension's
#: ``boundmass``).
MASSLESS_MASS = 1e-9
#: Sites of the spring tendon per kind: (top mount, lower point on the slide axis);
#: each description's ``spring_sites``.
SPRING_SITES = {kind: t.spring_sites for kind, t in TOPOLOGIES.items()}
#: Rack and wheel travel (s, y) of the ``free_fall`` keyframe (m), the report's start.
FREE_FALL_START = (0.05, 0.05)

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class MjJoint:
    """One MuJoCo joint and the Pinocchio joints it stands for.

    Attributes:
        name: MuJoCo joint name (Pinocchio's, or ``<prefix>ball`` for a ball).
        kind: ``"hinge"``, ``"slide"`` or ``"ball"``.
        pin_joints: Pinocchio joint ids (three for a ball).
        axis: unit axis in the body frame (hinge, slide) or None (ball).
    """

    name: str
    kind: str
    pin_joints: tuple[int, ...]
    axis: tuple[float, float, float] | None


@dataclass(frozen=True)
class MjBody:
    """One MuJoCo body: a chain of Pinocchio joints at one point, ending in a massive link.

    Attributes:
        name: the Pinocchio link of the last joint.
        parent: index of the parent body in the layout, -1 for the world (chassis).
        pin_joints: the Pinocchio joints merged into this body (tree order).
        joints: the MuJoCo joints (the rack's slide is left out with ``rack="held"``).
    """

    name: str
    parent: int
    pin_joints: tuple[int, ...]
    joints: tuple[MjJoint, ...]

    @property
    def frame_joint(self) -> int:
        """The Pinocchio joint whose frame is the body frame and whose inertia it carries."""
        return self.pin_joints[-1]


def _f(x: float) -> str:
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def _v(v) -> str:
    return " ".join(_f(c) for c in np.asarray(v, dtype=float).reshape(-1))


def _quat(rot: np.ndarray) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(rot, dtype=float)).coeffs()
    qt = np.array([w, x, y, z])
    qt /= np.linalg.norm(qt)
    return -qt if qt[0] < 0 else qt


def _joint_kind(model: pin.Model, j: int) -> tuple[str, tuple[float, float, float]]:
    jm = model.joints[j]
    short = jm.shortname()
    if short in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return "hinge", _AXES[short[-1]]
    if short in ("JointModelPX", "JointModelPY", "JointModelPZ"):
        return "slide", _AXES[short[-1]]
    if short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        kind = "hinge" if "Revolute" in short else "slide"
        return kind, tuple(float(a) for a in jm.extract().axis)
    raise InputError(f"cannot export joint {model.names[j]!r} ({short}) to MJCF")


def _massless(model: pin.Model, j: int) -> bool:
    inertia = model.inertias[j]
    return inertia.mass == 0.0 and not np.any(inertia.inertia)


def _armature(model: pin.Model, joints) -> float:
    """The largest Pinocchio armature of ``joints`` (a massless link's: model.massless)."""
    return max((float(model.armature[model.joints[j].idx_v]) for j in joints), default=0.0)


def _is_identity(placement: pin.SE3) -> bool:
    return bool(
        np.all(np.abs(placement.translation) < 1e-15)
        and np.all(np.abs(placement.rotation - np.eye(3)) < 1e-15)
    )


def _body_name(model: pin.Model, j: int) -> str:
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY and frame.parentJoint == j:
            return frame.name
    return model.names[j]


def _mj_joints(
    model: pin.Model, group: list[int], rack: str, steer: str | None = "rack_s"
) -> tuple[MjJoint, ...]:
    kinds = [_joint_kind(model, j) for j in group]
    out: list[MjJoint] = []
    i = 0
    while i < len(group):
        run = [k for k, _ in kinds[i : i + 3]]
        if run == ["hinge"] * 3:
            names = [model.names[j] for j in group[i : i + 3]]
            words = [n.split("_") for n in names]
            common = [w[0] for w in zip(*words, strict=False) if len(set(w)) == 1]
            prefix = "_".join(common) or names[0]
            out.append(MjJoint(f"{prefix}_ball", "ball", tuple(group[i : i + 3]), None))
            i += 3
            continue
        name = model.names[group[i]]
        if not (rack == "held" and name == steer):  # the steering joint held: left out
            out.append(MjJoint(name, kinds[i][0], (group[i],), kinds[i][1]))
        i += 1
    return tuple(out)


def mjcf_layout(susp, *, rack: str = "free") -> tuple[MjBody, ...]:
    """The MuJoCo bodies and joints of a suspension, in MJCF (depth-first) order.

    A Pinocchio joint whose link is massless and has one child joint at the same
    frame is merged with that child into one MuJoCo body; three revolutes merged
    at a point become a ``ball``.

    Args:
        susp: the suspension.
        rack: ``"free"`` or ``"held"`` (no rack joint).

    Raises:
        InputError: a joint type has no MJCF form.  (A massless moving body is written
            with :data:`MASSLESS_MASS`: the model's build checked it is well posed.)
    """
    if rack not in RACK_MODES:
        raise InputError(f"unknown rack mode {rack!r}; valid: {', '.join(RACK_MODES)}")
    model = susp.model
    children: dict[int, list[int]] = {j: [] for j in range(model.njoints)}
    for j in range(1, model.njoints):
        children[model.parents[j]].append(j)
    groups: list[list[int]] = []
    group_of: dict[int, int] = {0: -1}
    for j in range(1, model.njoints):
        p = model.parents[j]
        if (
            p != 0
            and _massless(model, p)
            and len(children[p]) == 1
            and _is_identity(model.jointPlacements[j])
        ):
            groups[group_of[p]].append(j)
            group_of[j] = group_of[p]
        else:
            groups.append([j])
            group_of[j] = len(groups) - 1
    bodies = []
    for group in groups:
        last = group[-1]
        bodies.append(
            MjBody(
                name=_body_name(model, last),
                parent=group_of[model.parents[group[0]]],
                pin_joints=tuple(group),
                joints=_mj_joints(model, group, rack, susp.steering_coordinate),
            )
        )
    return tuple(bodies)


def _chain_state(model: pin.Model, joints, q: np.ndarray, v: np.ndarray):
    """Quaternion and body-frame angular velocity of a three-revolute chain."""
    rots, axes, rates = [], [], []
    for j in joints:
        _, axis = _joint_kind(model, j)
        a = np.array(axis)
        iq, iv = model.joints[j].idx_q, model.joints[j].idx_v
        rots.append(pin.exp3(a * q[iq]))
        axes.append(a)
        rates.append(v[iv])
    r1, r2, r3 = rots
    a1, a2, a3 = axes
    omega = r3.T @ r2.T @ a1 * rates[0] + r3.T @ a2 * rates[1] + a3 * rates[2]
    return _quat(r1 @ r2 @ r3), omega


def _joint_state(model: pin.Model, joint: MjJoint, q: np.ndarray, v: np.ndarray):
    if joint.kind == "ball":
        return _chain_state(model, joint.pin_joints, q, v)
    (j,) = joint.pin_joints
    return np.array([q[model.joints[j].idx_q]]), np.array([v[model.joints[j].idx_v]])


def _layout_qpos(susp, bodies, q: np.ndarray) -> np.ndarray:
    zero = np.zeros(susp.model.nv)
    parts = [_joint_state(susp.model, jt, q, zero)[0] for b in bodies for jt in b.joints]
    return np.concatenate(parts) if parts else np.zeros(0)


def mujoco_state(mj_model, susp, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo (qpos, qvel) of the exported model for a Pinocchio state (q, v).

    Joints are matched by name in ``mj_model`` (a ``mujoco.MjModel`` of
    :func:`mjcf_xml`'s output); a ball gets the chain's rotation as a quaternion
    and its angular velocity in the body frame (MuJoCo's convention).  With the
    rack held, q's rack travel must be 0.

    Args:
        mj_model: the loaded MuJoCo model.
        susp: the suspension it was exported from.
        q: Pinocchio configuration.
        v: Pinocchio velocity.

    Raises:
        InputError: the rack is held but q moves it.
    """
    names = {mj_model.joint(i).name for i in range(mj_model.njnt)}
    rack = "free" if susp.steering_coordinate in names else "held"
    i = susp.rack_index  # None: a corner without a rack (nothing to hold)
    if rack == "held" and i is not None and (q[i] != 0.0 or v[i] != 0.0):
        raise InputError("the exported rack is held at s = 0, but the state moves it")
    qpos = np.array(mj_model.qpos0, dtype=float)
    qvel = np.zeros(mj_model.nv)
    for body in mjcf_layout(susp, rack=rack):
        for joint in body.joints:
            qp, qv = _joint_state(susp.model, joint, q, v)
            jt = mj_model.joint(joint.name)
            qpos[jt.qposadr[0] : jt.qposadr[0] + len(qp)] = qp
            qvel[jt.dofadr[0] : jt.dofadr[0] + len(qv)] = qv
    return qpos, qvel


def _mujoco_inertia(i: np.ndarray) -> np.ndarray:
    """``i`` as MuJoCo accepts it: principal moments of at least POINT_INERTIA, A + B >= C.

    A tensor meeting both with a POINT_INERTIA margin is returned unchanged.  Else its
    principal moments are raised to POINT_INERTIA (a point mass; a slender rod's axis) and,
    where the triangle rule then fails or holds only to rounding (a flat plate: Chrono's
    double-wishbone lower arm, 0.4469 + 0.4469 = 0.8938 kg m^2, short by 2.4e-13), the two
    smaller ones by half the shortfall plus POINT_INERTIA: a change of at most the
    shortfall, which the file reader bounds by 1e-6 of the trace, plus 2e-12 kg m^2.
    """
    e, r = np.linalg.eigh(i)
    if e[0] >= POINT_INERTIA and e[0] + e[1] - e[2] >= POINT_INERTIA:
        return i
    e = np.maximum(e, POINT_INERTIA)
    short = e[2] - e[0] - e[1]
    if short > -POINT_INERTIA:
        e[:2] += max(short, 0.0) / 2.0 + POINT_INERTIA
    return r @ np.diag(e) @ r.T


def _inertial(model: pin.Model, j: int) -> str:
    inertia = model.inertias[j]
    i = _mujoco_inertia(np.array(inertia.inertia))
    full = (i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])
    mass = inertia.mass if inertia.mass > 0.0 else MASSLESS_MASS  # a regularised massless link
    return f'<inertial pos="{_v(inertia.lever)}" mass="{_f(mass)}" fullinertia="{_v(full)}"/>'


def _site_names(susp) -> list[str]:
    names = set(susp.frames) | set(topology(susp.kind).spring_sites)
    for fa, fb in susp.cut_frames:
        names |= {susp.model.frames[fa].name, susp.model.frames[fb].name}
    return sorted(names, key=susp.model.getFrameId)


def _geom(g) -> str | None:
    shape = type(g.geometry).__name__
    if shape == "Cylinder":
        kind, size = "cylinder", (g.geometry.radius, g.geometry.halfLength)
    elif shape == "Sphere":
        kind, size = "sphere", (g.geometry.radius,)
    else:
        return None
    rgba = " ".join(f"{c:.4g}" for c in np.asarray(g.meshColor, dtype=float))
    return (
        f'<geom name="{g.name}" type="{kind}" size="{_v(size)}" '
        f'pos="{_v(g.placement.translation)}" quat="{_v(_quat(g.placement.rotation))}" '
        f'rgba="{rgba}" contype="0" conaffinity="0" group="1"/>'
    )


def _attachments(susp, bodies, extra_sites=()) -> dict[int, list[str]]:
    """Sites and geoms per body index (-1: world), placed in the body frame.

    ``extra_sites``: (name, Pinocchio joint, point in its frame) of further sites (the
    ends of the force lines).
    """
    model = susp.model
    where: dict[int, int] = {0: -1}
    last: set[int] = {0}
    for k, b in enumerate(bodies):
        for j in b.pin_joints:
            where[j] = k
        last.add(b.frame_joint)
    out: dict[int, list[str]] = {-1: ['<site name="ground" pos="0 0 0" size="0.01"/>']}
    out.update({k: [] for k in range(len(bodies))})
    for name in _site_names(susp):
        frame = model.frames[model.getFrameId(name)]
        pos = frame.placement.translation
        if frame.parentJoint not in last and np.any(np.abs(pos) > 1e-12):
            raise InputError(f"cannot export site {name!r}: it sits off a merged joint's origin")
        out[where[frame.parentJoint]].append(f'<site name="{name}" pos="{_v(pos)}" size="0.008"/>')
    for name, joint, pos in extra_sites:
        if joint not in last and np.any(np.abs(pos) > 1e-12):
            raise InputError(f"cannot export site {name!r}: it sits off a merged joint's origin")
        out[where[joint]].append(f'<site name="{name}" pos="{_v(pos)}" size="0.008"/>')
    for g in susp.visual_model.geometryObjects:
        at_origin = not np.any(np.abs(g.placement.translation) > 1e-12)
        if g.parentJoint not in last and not (type(g.geometry).__name__ == "Sphere" and at_origin):
            continue  # e.g. the rack's cylinder: its joint has no body of its own
        text = _geom(g)
        if text is not None:
            out[where[g.parentJoint]].append(text)
    return out


def _bodies_xml(susp, bodies, attached, parent: int, indent: int) -> list[str]:
    model = susp.model
    pad = "  " * indent
    lines = []
    for k, b in enumerate(bodies):
        if b.parent != parent:
            continue
        place = model.jointPlacements[b.pin_joints[0]]
        lines.append(
            f'{pad}<body name="{b.name}" pos="{_v(place.translation)}" '
            f'quat="{_v(_quat(place.rotation))}">'
        )
        for jt in b.joints:
            axis = "" if jt.axis is None else f' axis="{_v(jt.axis)}"'
            arm = _armature(model, jt.pin_joints)
            axis += f' armature="{_f(arm)}"' if arm else ""
            lines.append(f'{pad}  <joint name="{jt.name}" type="{jt.kind}"{axis}/>')
        lines.append(f"{pad}  {_inertial(model, b.frame_joint)}")
        lines += [f"{pad}  {t}" for t in attached[k]]
        lines += _bodies_xml(susp, bodies, attached, k, indent + 1)
        lines.append(f"{pad}</body>")
    return lines


def _free_fall_qpos(susp, bodies) -> np.ndarray:
    from pinsusp.dynamics.simulate import free_fall_start
    from pinsusp.model.kinematics import solve
    from pinsusp.model.suspension import create_data

    q = solve(susp, create_data(susp), *free_fall_start(susp))  # s0 = 0 without a rack
    return _layout_qpos(susp, bodies, q)


def _line_tendons(lines, damper: bool) -> tuple[list[str], list[tuple[str, int, np.ndarray]]]:
    """The ``<spatial>`` tendons of the force lines and their end sites (name, joint, point)."""
    tendons, ends = [], []
    for k, line in enumerate(lines):
        if line.preload != 0.0:
            raise InputError(f"cannot export the {line.name}: a tendon has no preload")
        name = line.name if len(lines) == 1 else f"{line.name}{k}"
        ends += [
            (f"{name}_a", line.joint_a, line.point_a),
            (f"{name}_b", line.joint_b, line.point_b),
        ]
        c = line.damping if damper else 0.0
        tendons += [
            f'    <spatial name="{name}" stiffness="{_f(line.rate)}" damping="{_f(c)}" '
            f'springlength="{_f(line.rest)}" width="0.004" rgba="0.2 0.5 0.9 1">',
            f'      <site site="{name}_a"/>',
            f'      <site site="{name}_b"/>',
            "    </spatial>",
        ]
    return tendons, ends


def _slide_tendon(rate: float, damping: float, rest: float, top: str, low: str) -> list[str]:
    """The slide's spring and damper as the ``<spatial>`` tendon ``spring``, or nothing.

    Nothing when the slide carries neither (rate 0 N/m, damping 0 N s/m: a corner whose
    spring and damper are on lines of their own, whose tendons take the names).
    """
    if rate == 0.0 and damping == 0.0:
        return []
    return [
        f'    <spatial name="spring" stiffness="{_f(rate)}" damping="{_f(damping)}" '
        f'springlength="{_f(rest)}" width="0.006" rgba="0.9 0.9 0.2 1">',
        f'      <site site="{top}"/>',
        f'      <site site="{low}"/>',
        "    </spatial>",
    ]


def mjcf_xml(
    susp,
    *,
    rack: str = "free",
    solref=DEFAULT_SOLREF,
    solimp=DEFAULT_SOLIMP,
    timestep: float = DEFAULT_TIMESTEP,
    integrator: str = DEFAULT_INTEGRATOR,
    damper: bool = True,
) -> str:
    r"""MJCF text of the closed-loop corner (see the module docstring for the mapping).

    Args:
        susp: the suspension (:func:`pinsusp.load`).
        rack: ``"free"`` (massless rack, no force) or ``"held"`` (fixed at s = 0).
        solref: the connects' (time constant s, damping ratio), or (-stiffness,
            -damping).
        solimp: the connects' (dmin, dmax, width m[, midpoint, power]).
        timestep: ``<option timestep>`` (s).
        integrator: ``<option integrator>``.
        damper: include the strut/leg damper cs and the tyre damper ct.

    Returns:
        The MJCF document (``\\n`` line ends).

    Raises:
        InputError: invalid options (:func:`check_options`) or a model MJCF cannot hold.
    """
    from pinsusp.model.forces import force_model

    ref, imp = check_options(
        rack=rack, solref=solref, solimp=solimp, timestep=timestep, integrator=integrator
    )
    bodies = mjcf_layout(susp, rack=rack)
    fm = force_model(susp)
    tendons, ends = _line_tendons(fm.lines, damper)
    attached = _attachments(susp, bodies, ends)
    fe = susp.geometry.forces
    top, low = topology(susp.kind).spring_sites
    z_free = fm.p8_free_height
    cs, ct = (fm.spring.damping, fm.ct) if damper else (0.0, 0.0)  # the slide's damper
    source = escape(susp.source).replace("--", "- -")  # XML comments cannot hold "--"
    header = (
        f"pinsusp export: {susp.kind} corner {source!r}, closed loops as connects, "
        f"rack {rack}, dampers {'on' if damper else 'off'}. World = chassis (ISO 8855, z up, "
        f"origin o1). Point masses carry {POINT_INERTIA:g} kg m^2 (MuJoCo needs > 0). Tyre = "
        "actuator 'tyre' (zero gain, affine bias: a passive force, ctrl unused). SI units."
    )
    lines = [
        f"<mujoco model={quoteattr(susp.name)}>",
        f"  <!-- {header} -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_f(timestep)}" integrator="{integrator}" gravity="0 0 {_f(-fe.g)}">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        f'    <equality solref="{_v(ref)}" solimp="{_v(imp)}"/>',
        "  </default>",
        "  <worldbody>",
        *[f"    {t}" for t in attached[-1]],
        *_bodies_xml(susp, bodies, attached, -1, 2),
        "  </worldbody>",
        "  <equality>",
    ]
    for cut, (fa, fb) in zip(susp.constraint_names, susp.cut_frames, strict=True):
        a, b = susp.model.frames[fa].name, susp.model.frames[fb].name
        lines.append(f'    <connect name="{cut}" site1="{a}" site2="{b}"/>')
    lines += [
        "  </equality>",
        "  <tendon>",
        *_slide_tendon(fm.spring.rate, cs, fm.l0 + fm.l7, top, low),
        *tendons,
        "  </tendon>",
        "  <actuator>",
        f'    <general name="tyre" site="p8" refsite="ground" gear="0 0 1 0 0 0" '
        f'gainprm="0" biastype="affine" biasprm="{_v((fm.kt * z_free, -fm.kt, -ct))}"/>',
        "  </actuator>",
    ]
    if rack == "free":
        lines += [
            "  <keyframe>",
            f'    <key name="free_fall" qpos="{_v(_free_fall_qpos(susp, bodies))}"/>',
            "  </keyframe>",
        ]
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"
