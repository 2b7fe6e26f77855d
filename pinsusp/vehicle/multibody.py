"""The car on a four-post rig as one Pinocchio model (docs/vehicle.md, "Four-post rig").

The **body** (the file's sprung mass m_s, its pitch and roll inertia about the sprung
CG) hangs on three joints on a fixed world: heave z (prismatic along world z), roll φ
(about x) then pitch θ (about y), all through the sprung CG, so a body point p goes to
``Rx(φ) Ry(θ) (p - cg) + cg + (0, 0, z)`` (the signs of :mod:`pinsusp.vehicle.motion`:
roll + lifts the left side, pitch + lowers the nose).  No x, y or yaw: the posts carry
vertical loads only.

Each **axle** is its own composed Pinocchio model (:mod:`pinsusp.axle.model`: both
corners' descriptions composed by :mod:`pinsusp.axle.compose`) re-hung joint by joint
under the body: an axle joint on its chassis (the axle's universe) gets the body as
parent and its placement moved by the axle's offset in the vehicle frame
(:attr:`pinsusp.vehicle.model.Vehicle.offsets`); every other joint, body, frame and loop
cut is copied with the prefix ``front_`` / ``rear_``, but the rack's joint: the rack is
held at 0 (welded to its parent, as the corner rig's ``pin.buildReducedModel`` locks
it).  An axle's joints keep their order, so its coordinates are one contiguous slice of
the vehicle's q (all 1-DOF joints: q and v indices agree), the axle's own q less its
rack (:meth:`AxleSlot.axle_q`).

The **force elements** of an axle other than gravity (springs, the anti-roll bar: the
list :func:`pinsusp.axle.statics.axle_elements` returns) act between the chassis and the
linkage, so their potential depends on the axle's own coordinates only: each is
evaluated on the axle's model at its slice of q (:class:`~pinsusp.axle.statics.AxleStatics`
as the evaluation context) and its gradient and Hessian scattered into the vehicle's.
Gravity acts on the whole vehicle model.  No code here knows a topology, and an
element's kind only for the bar mounts' group (below): an element is skipped when its
``group`` is ``gravity``, and the roll test without the bar drops the elements of group
``bar``.

The **dampers** (:attr:`AxleSlot.damping_lines`, no static force): a corner's damper on
its slide, on its spring's line, or on its own line (a corner file's ``[damper]``): then a
rate-0 :class:`~pinsusp.model.elements.FrameSpringDamper` between the same two parts of
the axle model, its points the corner's mapped to the side (:func:`_own_lines`).

**Tyres**: per wheel the corner's vertical tyre (rate kt, free height p8_ref +
m5 g / kt, as :class:`~pinsusp.axle.statics.Tyre`) between the contact point p8 and its
post (height r above the rest position), one-sided in the ride (no pull), a
spring in the statics (every wheel is loaded at rest).  Tyre damping: the corner file's
``tyre.damping`` when at most :data:`~pinsusp.limits.MAX_PLAUSIBLE_TYRE_DAMPING`
(a physical tyre), else :data:`~pinsusp.limits.RIDE_TYRE_DAMPING` (500 N s/m), the rule
of the corner's post rig.

**Body inertia** defaults (no ``mass.pitch_inertia`` / ``mass.roll_inertia`` in the file):
pitch ``m_s a b`` (a, b: the sprung CG to the front and rear axle lines; a dynamic index
k²/(a b) of 1, the usual value of a passenger car), roll ``m_s (0.4 t)²`` (t the mean
design track: a roll radius of gyration of 0.4 t); yaw (no joint) ``I_pitch + I_roll``.
The sprung CG is the file's whole-vehicle CG less the four ``unsprung_mass`` at their
design wheel centres (as :mod:`pinsusp.vehicle.lateral`); the linkage itself carries the
corner files' link masses (the ``unsprung_mass`` keys are the anti-geometry's, not the
model's).

**Bushed anti-roll bar mounts** (an axle file's ``mount_radial_n_per_m`` /
``mount_axial_n_per_m``, :mod:`pinsusp.axle.bar_mounts`): the mounts' prismatic chains
are copied as every other joint and are free coordinates here (the axle's kinematics
hold them at 0; the vehicle does not); their bushing element is one of the axle's
elements, in group ``bar_mounts`` here, not the axle's ``bar`` (the car without its bar,
:mod:`pinsusp.vehicle.modes`, loses the bar's torsion and keeps the halves on their
mounts).  The axle's bar halves are massless, which on a compliant mount leaves a motion
without inertia (the half translating and turning with its arm's end still): the
vehicle gives each half the mass and inertia of a solid steel rod from its mount to the
centreline whose torsional rate over the mount spacing L is the file's (G J / L = k,
:func:`bar_half_inertia`; 0.745 kg a half for the 20 N m/deg, 0.735 m bar of
``macpherson_axle.toml``).  An axle with rigid mounts gets it only with
``bar_mass=True`` (the references of the tests).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from pinsusp.axle.bar_mounts import MountBushingElement
from pinsusp.axle.model import Axle, Side
from pinsusp.axle.statics import AxleStatics, Tyre, axle_elements, body_point
from pinsusp.errors import InputError
from pinsusp.limits import MAX_PLAUSIBLE_TYRE_DAMPING, RIDE_TYRE_DAMPING
from pinsusp.model.elements import FrameSpringDamper
from pinsusp.model.forces import force_model
from pinsusp.vehicle.file import AXLES
from pinsusp.vehicle.model import Vehicle

__all__ = [
    "BODY_JOINTS",
    "ROLL_GYRATION_PER_TRACK",
    "STEEL_DENSITY",
    "STEEL_SHEAR_MODULUS",
    "WHEELS",
    "AxleSlot",
    "VehicleModel",
    "WheelTyre",
    "bar_half_inertia",
    "build_rig_model",
    "tyre_damping",
]

#: The body's joints, in q order: heave (m), roll (rad), pitch (rad).
BODY_JOINTS = ("body_z", "body_roll", "body_pitch")
#: The four wheels, in the order every per-wheel tuple uses.
WHEELS = ("front_left", "front_right", "rear_left", "rear_right")
#: The default roll radius of gyration of the sprung mass per unit mean track.
ROLL_GYRATION_PER_TRACK = 0.4
#: A bar half's density (kg/m^3) and shear modulus (Pa): steel, :func:`bar_half_inertia`.
STEEL_DENSITY = 7850.0
STEEL_SHEAR_MODULUS = 79.3e9


def tyre_damping(model_ct: float) -> float:
    """The rig's tyre damping (N s/m): the corner's when physical, else 500 N s/m."""
    return float(model_ct) if model_ct <= MAX_PLAUSIBLE_TYRE_DAMPING else RIDE_TYRE_DAMPING


@dataclass(frozen=True)
class WheelTyre:
    """One wheel's vertical tyre in the vehicle model.

    Attributes:
        name: ``front_left``, ... (:data:`WHEELS`).
        joint: p8's parent joint in the vehicle model.
        point: p8 in that joint's frame (m).
        free_height: world z of p8 at zero tyre force on a post at rest (m).
        rate: kt (N/m).
        damping: ct (N s/m, :func:`tyre_damping`).
        frame: the vehicle model's ``<wheel>_p8`` frame id.
    """

    name: str
    joint: int
    point: np.ndarray
    free_height: float
    rate: float
    damping: float
    frame: int


@dataclass(frozen=True, eq=False)
class AxleSlot:
    """Where one axle lives in the vehicle model.

    Attributes:
        position: ``front`` or ``rear``.
        axle: the axle.
        start: its first q (and v) index in the vehicle model.
        kept: the axle q indices in the vehicle model, in order (all but the rack's:
            the rack is welded at 0, held).
        context: an :class:`~pinsusp.axle.statics.AxleStatics` of the axle: the
            evaluation context of its elements.
        elements: its force elements but gravity.
        damping_lines: the corners' dampers as (side index, axle q index of a damper on
            a slide joint or ``None``, the line element of a damper on the spring's line
            or on its own line (a corner file's ``[damper]``, rate 0) or ``None``, cs in
            N s/m).
    """

    position: str
    axle: Axle
    start: int
    kept: np.ndarray
    context: AxleStatics
    elements: list
    damping_lines: tuple

    @property
    def stop(self) -> int:
        """One past its last q index."""
        return self.start + len(self.kept)

    def axle_q(self, q: np.ndarray) -> np.ndarray:
        """The axle's own configuration at the vehicle's q (the rack at 0)."""
        out = np.zeros(self.axle.model.nq)
        out[self.kept] = q[self.start : self.stop]
        return out


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """The vehicle on a four-post rig as one Pinocchio model.

    Attributes:
        vehicle: the vehicle (:mod:`pinsusp.vehicle.model`).
        model: the Pinocchio model (world fixed; gravity the corners').
        sprung_cg: the sprung CG at the design pose (vehicle frame, m).
        sprung_mass: m_s (kg).
        inertia: (roll, pitch) about the sprung CG (kg m^2).
        inertia_source: per inertia ``file`` or ``default``.
        slots: the (front, rear) :class:`AxleSlot`.
        cuts: every loop cut as (joint a, SE3 a, joint b, SE3 b) in the vehicle model.
        tyres: the four :class:`WheelTyre` (:data:`WHEELS` order).
        setup: where the springs' and tyres' preloads come from
            (:class:`pinsusp.vehicle.setup.VehicleSetup`, the file's ``[setup] springs``).
    """

    vehicle: Vehicle
    model: pin.Model
    sprung_cg: np.ndarray
    sprung_mass: float
    inertia: tuple[float, float]
    inertia_source: tuple[str, str]
    slots: tuple[AxleSlot, AxleSlot]
    cuts: tuple
    tyres: tuple[WheelTyre, ...]
    setup: object = None

    @property
    def nv(self) -> int:
        """Velocity (and configuration) dimension."""
        return self.model.nv

    @property
    def mobility(self) -> int:
        """Velocity dimension less the loop rows (7: two axles of two wheels)."""
        return self.nv - 3 * len(self.cuts)


def _sprung_cg(vehicle: Vehicle) -> np.ndarray:
    f = vehicle.file
    ms = f.sprung_mass
    m = f.total_mass
    x, z = m * f.cg_x, m * f.cg_z
    for spec, axle, off in zip(f.axles, vehicle.axles, vehicle.offsets, strict=True):
        data = axle.model.createData()
        pin.framesForwardKinematics(axle.model, data, pin.neutral(axle.model))
        for side in axle.sides:
            wc = data.oMf[side.wheel_centre].translation + off
            x -= spec.unsprung_mass * wc[0]
            z -= spec.unsprung_mass * wc[2]
    return np.array([x / ms, 0.0, z / ms])


def _inertias(vehicle: Vehicle, cg: np.ndarray) -> tuple[tuple[float, float], tuple[str, str]]:
    f = vehicle.file
    ms = f.sprung_mass
    a, b = -cg[0], f.wheelbase + cg[0]
    tracks = [abs(c[0][1] - c[1][1]) for c in vehicle.design_contacts]
    t = 0.5 * sum(tracks)
    roll = f.roll_inertia if f.roll_inertia is not None else ms * (ROLL_GYRATION_PER_TRACK * t) ** 2
    if f.pitch_inertia is None and not (a > 0.0 and b > 0.0):  # the default m_s a b <= 0
        raise InputError(
            f"{f.path}: the sprung mass' centre of gravity (cg less the unsprung masses at "
            f"the wheel centres) is at x = {cg[0]:.3f} m, outside the wheelbase (0 to "
            f"{-f.wheelbase:.3f} m): check mass.sprung, unsprung_mass and cg.x, or give "
            "mass.pitch_inertia"
        )
    pitch = f.pitch_inertia if f.pitch_inertia is not None else ms * a * b
    src = tuple("file" if v is not None else "default" for v in (f.roll_inertia, f.pitch_inertia))
    return (float(roll), float(pitch)), src


def _body(model: pin.Model, cg: np.ndarray, ms: float, roll: float, pitch: float) -> int:
    jz = model.addJoint(0, pin.JointModelPZ(), pin.SE3(np.eye(3), cg), BODY_JOINTS[0])
    jr = model.addJoint(jz, pin.JointModelRX(), pin.SE3.Identity(), BODY_JOINTS[1])
    jp = model.addJoint(jr, pin.JointModelRY(), pin.SE3.Identity(), BODY_JOINTS[2])
    inertia = pin.Inertia(ms, np.zeros(3), np.diag([roll, pitch, roll + pitch]))
    model.appendBodyToJoint(jp, inertia, pin.SE3.Identity())
    model.addBodyFrame("body", jp, pin.SE3.Identity(), 0)
    return jp


def _hang(model: pin.Model, axle: Axle, prefix: str, body: int, to_body: np.ndarray):
    """Copy the axle's joints, bodies and frames under ``body``, its rack (if any) welded.

    Returns:
        (axle joint -> (vehicle joint, placement of the axle joint's frame in it), the
        axle q indices kept, in order).
    """
    src = axle.model
    rack = None if axle.rack_index is None else _joint_of(src, axle.rack_index)
    where = {0: (body, pin.SE3(np.eye(3), to_body))}
    kept = []
    for j in range(1, src.njoints):
        vj, pre = where[src.parents[j]]
        place = pre * src.jointPlacements[j]
        if j == rack:  # held at 0: its body rides on the parent
            where[j] = (vj, place)
            model.appendBodyToJoint(vj, src.inertias[j], place)
            continue
        nj = model.addJoint(vj, src.joints[j], place, prefix + src.names[j])
        model.appendBodyToJoint(nj, src.inertias[j], pin.SE3.Identity())
        model.armature[model.joints[nj].idx_v] = src.armature[src.joints[j].idx_v]
        where[j] = (nj, pin.SE3.Identity())
        kept.append(src.joints[j].idx_q)
    if src.inertias[0].mass > 0.0:
        model.appendBodyToJoint(body, src.inertias[0], where[0][1])
    fmap = {0: 0}
    for k in range(1, len(src.frames)):
        f = src.frames[k]
        vj, pre = where[f.parentJoint]
        nf = pin.Frame(prefix + f.name, vj, fmap.get(f.parentFrame, 0), pre * f.placement,
                       f.type)  # fmt: skip
        fmap[k] = model.addFrame(nf, False)
    return where, np.array(kept, dtype=int)


def bar_half_inertia(axle: Axle) -> list[tuple[int, pin.Inertia]]:
    """Per bar half (left, right): (its hinge joint in the axle model, its inertia there).

    A solid steel rod (:data:`STEEL_DENSITY`) along the bar's axis from the half's mount
    (the hinge's origin) to the centreline, of the diameter d whose torsional rate over the
    mount spacing L is the bar's: pi d^4 G / (32 L) = k (:data:`STEEL_SHEAR_MODULUS`).
    ``[]`` without a bar.
    """
    bar = axle.bar
    if bar is None:
        return []
    model = axle.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    joints = [_joint_of(model, int(i)) for i in bar.theta_q]
    ends = [data.oMi[j].translation for j in joints]
    span = float(np.linalg.norm(ends[1] - ends[0]))
    d = (32.0 * float(bar.rate) * span / (math.pi * STEEL_SHEAR_MODULUS)) ** 0.25
    half = 0.5 * span
    mass = STEEL_DENSITY * math.pi * d * d / 4.0 * half
    out = []
    for j, p, other in zip(joints, ends, ends[::-1], strict=True):
        u = (other - p) / span
        # a solid cylinder: m r^2 / 2 about its axis, m (3 r^2 + l^2) / 12 across it, r = d / 2
        axial, transverse = mass * d * d / 8.0, mass * (3.0 * d * d / 4.0 + half * half) / 12.0
        world = transverse * np.eye(3) + (axial - transverse) * np.outer(u, u)
        rot = data.oMi[j].rotation
        com = data.oMi[j].actInv(p + 0.5 * half * u)
        out.append((j, pin.Inertia(mass, com, rot.T @ world @ rot)))
    return out


def _joint_of(model: pin.Model, iq: int) -> int:
    return next(j for j in range(1, model.njoints) if model.joints[j].idx_q == iq)


def _cut(cm, where: dict) -> tuple:
    """(joint a, SE3 a, joint b, SE3 b) of an axle cut in the vehicle model."""
    out = []
    for jid, place in ((cm.joint1_id, cm.joint1_placement), (cm.joint2_id, cm.joint2_placement)):
        vj, pre = where[jid]
        out += [vj, pre * place]
    return tuple(out)


def _damping_lines(axle: Axle) -> tuple:
    """The corners' dampers as (side index, axle q index or None, line element or None, cs)."""
    out = []
    springs = [e for e in axle_elements(axle) if getattr(e, "group", "") == "springs"]
    for k, side in enumerate(axle.sides):
        fm = force_model(side.corner)
        out += [(k, None, line, line.damping) for line in _own_lines(axle, side)]
        if fm.cs == 0.0:
            continue
        if fm.spring_line is None:
            names = {i: n for n, i in side.corner.joint_q.items()}
            out.append((k, axle.joint_q[f"{side.name}_{names[fm.slide_index]}"], None, fm.cs))
        else:
            out.append((k, None, springs[k].line, fm.cs))
    return tuple(out)


def _own_lines(axle: Axle, side: Side) -> list[FrameSpringDamper]:
    """A side's dampers on their own lines (the corner file's ``[damper]``) on the axle's joints.

    Each end stays on its part (the side's copy, or the shared chassis or rack); its point in
    the axle's {0} (mapped from the corner's as the hardpoints are, the axle geometry's
    ``line_points``: the identity on the left, the mirror image on the right) goes into the
    frame of the joint carrying that part at the design pose.  Rate 0, rest the design
    length: the twin of :func:`pinsusp.model.forces.line_elements`.
    """
    given = side.corner.geometry.extras.get("line_elements", ())
    if not given:
        return []
    mapped = axle.geometry.extras["line_points"][side.name]
    data = axle.model.createData()
    pin.forwardKinematics(axle.model, data, pin.neutral(axle.model))
    parts = {p.name for p in axle.topology.parts}
    out = []
    for line, points in zip(given, mapped, strict=True):
        if line.rate != 0.0:
            raise InputError(
                f"{axle.name}: corner {side.corner.source}: a spring on the line "
                f"{line.name} (rate {line.rate:g} N/m) is not supported in a vehicle"
            )
        ends = []
        for part, p0 in zip(line.parts, points, strict=True):
            name = f"{side.name}_{part}" if f"{side.name}_{part}" in parts else part
            joint = int(axle.model.frames[axle.model.getFrameId(name)].parentJoint)
            world = axle.to_world(p0)
            ends.append((joint, data.oMi[joint].actInv(world)))
        (ja, pa), (jb, pb) = ends
        out.append(FrameSpringDamper(name=f"{side.name}_{line.name}", joint_a=ja, point_a=pa,
                                     joint_b=jb, point_b=pb, rate=0.0, damping=line.damping,
                                     rest=line.design_length))  # fmt: skip
    return out


def _tyres(model: pin.Model, vehicle: Vehicle, given: float | None) -> tuple[WheelTyre, ...]:
    out = []
    for pos, axle, off in zip(AXLES, vehicle.axles, vehicle.offsets, strict=True):
        for side in axle.sides:
            fm = force_model(side.corner)
            name = f"{pos}_{side.name}"
            frame = model.getFrameId(f"{pos}_{side.name}_p8")
            joint, point = body_point(model, frame)
            t = Tyre(joint, point, side.p8_height + off[2], fm.tyre_offset, fm.kt)
            out.append(WheelTyre(name, joint, point, t.reference + t.offset, t.rate,
                                 tyre_damping(fm.ct) if given is None else float(given),
                                 frame))  # fmt: skip
    return tuple(out)


def _vehicle_group(element):
    """The element, the bar's mount bushings in group ``bar_mounts`` (the module docstring)."""
    if isinstance(element, MountBushingElement):
        return replace(element, group="bar_mounts")
    return element


def _add_bar_mass(model: pin.Model, axle: Axle, prefix: str) -> None:
    """Each bar half's rod (:func:`bar_half_inertia`) on its hinge in the vehicle model."""
    for j, inertia in bar_half_inertia(axle):
        model.appendBodyToJoint(model.getJointId(prefix + axle.model.names[j]), inertia,
                                pin.SE3.Identity())  # fmt: skip


def build_rig_model(
    vehicle: Vehicle, tyre_damping_given: float | None = None, *, bar_mass: bool | None = None
) -> VehicleModel:
    """The rig model with the corner files' preloads as they are.

    :func:`pinsusp.vehicle.setup.build_vehicle_model` is the model with the file's spring
    setup applied (what every command uses).

    Args:
        vehicle: the vehicle.
        tyre_damping_given: ct of every tyre (N s/m) instead of :func:`tyre_damping`'s.
        bar_mass: give the bar halves their rods' mass (:func:`bar_half_inertia`); ``None``:
            on an axle with bushed bar mounts only.
    """
    cg = _sprung_cg(vehicle)
    (roll, pitch), src = _inertias(vehicle, cg)
    model = pin.Model()
    model.name = vehicle.name
    model.gravity = vehicle.axles[0].model.gravity
    body = _body(model, cg, vehicle.file.sprung_mass, roll, pitch)
    slots, cuts = [], []
    for pos, axle, off in zip(AXLES, vehicle.axles, vehicle.offsets, strict=True):
        start = model.nv
        where, kept = _hang(model, axle, f"{pos}_", body, np.asarray(off, dtype=float) - cg)
        cuts += [_cut(cm, where) for cm in axle.constraint_list]
        if bar_mass or (bar_mass is None and axle.bar is not None and axle.bar.mounts is not None):
            _add_bar_mass(model, axle, f"{pos}_")
        context = AxleStatics(axle, rack=0.0)
        elements = [_vehicle_group(e) for e in context.elements
                    if getattr(e, "group", "") != "gravity"]  # fmt: skip
        slots.append(AxleSlot(
            position=pos, axle=axle, start=start, kept=kept, context=context,
            elements=elements, damping_lines=_damping_lines(axle),
        ))  # fmt: skip
    return VehicleModel(
        vehicle=vehicle,
        model=model,
        sprung_cg=cg,
        sprung_mass=float(vehicle.file.sprung_mass),
        inertia=(roll, pitch),
        inertia_source=src,
        slots=tuple(slots),
        cuts=tuple(cuts),
        tyres=_tyres(model, vehicle, tyre_damping_given),
    )
