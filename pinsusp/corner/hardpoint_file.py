"""Hardpoint files: a suspension corner described in an ISO 8855 vehicle frame.

A hardpoint file (TOML, ``*.toml``; the same keys as a JSON object, ``*.json``)
describes one corner of a described topology (:mod:`pinsusp.corner.topologies`:
the MacPherson strut, the double wishbone, the five-link) by its hardpoints at
the design pose, in the spirit of Chrono::Vehicle's JSON suspension templates.
:func:`read_hardpoint_file` reads it into a geometry, which
:func:`pinsusp.model.suspension.load_hardpoint_file` turns into the URDF and loop closures
of :func:`pinsusp.model.suspension.build` (and checks that the linkage assembles).
``pinsusp.load(path)`` and every command's MODEL argument accept a ``*.toml`` path
(``pinsusp.model.suspension.load`` routes ``.toml`` there; ``load_hardpoint_file``
itself also reads ``*.json``).  The report's two suspensions ship as
``models/macpherson.toml`` and ``models/double_wishbone.toml`` and build exactly
the model that ``pinsusp.load("macpherson")`` / ``("double_wishbone")`` builds;
``models/five_link.toml`` is pinsusp's own illustrative five-link rear corner.

Frames and units
----------------
Positions are in metres in an ISO 8855 vehicle frame: x forward, y left, z up
(ISO only: not SAE's z-down axes), with any origin (e.g. on the vehicle
centreline at ground level).  The corner is a *left-hand* corner: the wheel is at
larger y than the origin hardpoint (below).  Directions are ISO vectors of any length
(normalised by the builder).  Masses in kg, inertias in kg m^2 about the body's
centre of mass in ISO axes, stiffnesses in N/m, damping in N s/m, angles in
degrees (keys ending in ``_deg``).  Everything is at the design pose with the
rack at its centre (s = 0).

The builder puts the model's origin at the hardpoint whose internal name is o1
(``lower_arm_pivot``; the five-link's ``lower_rear_inner``) and
maps ISO to the report frame {0} by X0 = y, Y0 = z, Z0 = x (docs/model.md); the
Pinocchio world frame is the chassis ISO frame with its origin at o1.

Keys (report symbols in brackets)
---------------------------------
Top level:

- ``kind`` (required): a described topology (:func:`pinsusp.corner.topologies.names`).
- ``format_version`` (optional): 1.
- ``name`` (optional): the model's name; default the file's stem.
- ``description`` (optional): free text.
- ``report_model`` (optional): ``"macpherson"`` or ``"double_wishbone"``: the
  file claims to be that report model; the builder checks that the geometry,
  bodies and force elements equal the report's (hardpoints to 1e-12 m) and then
  attaches the report's parameters (``Suspension.params``), so the Lagrangian
  formulation also runs on it.  Without it ``params`` is ``None``.

``[hardpoints]`` (3-vectors, m, ISO):

- both kinds: ``lower_arm_pivot`` [o1] (a point on the lower-arm hinge axis,
  chassis), ``lower_ball_joint`` [p1] (lower arm - knuckle), ``tie_rod_inner``
  [p5] (rack - tie rod, rack centred), ``tie_rod_outer`` [p4] (tie rod -
  steering arm), optional ``steering_arm_root`` [p3] (default: the projection of
  ``tie_rod_outer`` on the kingpin axis) and ``spindle_root`` [p6] (default: the
  projection of the wheel centre on the kingpin axis); these two only place
  visuals and default centres of mass.
- ``macpherson``: ``strut_top`` [o2] (strut top mount, chassis; the strut and
  kingpin axis runs from ``lower_ball_joint`` to it).
- ``double_wishbone``: ``upper_arm_pivot`` [o2] (a point on the upper-arm hinge
  axis), ``upper_ball_joint`` [p2] (upper arm - knuckle; the kingpin axis runs
  from ``lower_ball_joint`` to it), ``spring_top`` [o3] (spring-leg top mount,
  chassis), ``spring_lower`` [p7] (spring-leg ball joint on the lower arm).
- ``five_link`` (instead of all the above but the tie rod's): for each of the
  four chassis links ``lower_rear``, ``lower_front``, ``upper_front``,
  ``upper_rear`` its ``<link>_inner`` (chassis ball joint; ``lower_rear_inner``
  is o1) and ``<link>_outer`` (ball joint on the upright); ``tie_rod_inner``
  [p5], ``tie_rod_outer`` [p4]; ``spring_top`` (spring-leg top mount, chassis)
  and ``spring_lower`` (its ball joint on the lower rear link).  No kingpin: K&C
  reads a virtual one (:mod:`pinsusp.analysis.kingpin`); no report coordinates.
- ``multi_link`` (Chrono's MultiLink; instead of all the above but the tie rod's):
  ``upper_arm_pivot`` [o1] and ``upper_ball_joint`` (the upper A-arm), for the
  ``lateral`` and ``trailing`` links ``<link>_inner`` (universal joint, chassis)
  and ``<link>_outer`` (ball joint, upright), ``tie_rod_inner`` [p5] (on the
  chassis: no rack), ``tie_rod_outer`` [p4], ``spring_top`` and ``spring_lower``
  (on the trailing link); ``[axes]`` ``upper_arm_hinge`` and each link's
  ``<link>_axis_chassis`` / ``<link>_axis_link`` (its universal joint's cross
  axes, held by the chassis / by the link).  No kingpin, no rack, no report
  coordinates (:mod:`pinsusp.corner.topologies.multi_link`).
- ``pushrod_rocker`` (the Formula Student double wishbone; the double wishbone's
  keys but its spring leg's): ``pushrod_outer`` (on the lower arm),
  ``pushrod_inner`` (on the rocker), ``rocker_pivot`` and ``rocker_pivot_rear``
  (the rocker's chassis hinge line), ``spring_lower`` (the coil-over's eye on the
  rocker) and ``spring_top`` (on the chassis); ``models/pushrod_rocker.toml``
  (:mod:`pinsusp.corner.topologies.pushrod_rocker`).
- ``pullrod_rocker`` (the same with the rod on the upper arm): ``pushrod_rocker``'s
  keys with ``pullrod_outer`` (on the upper arm) and ``pullrod_inner`` (on the
  rocker) for the rod's, and ``[bodies.pullrod]``; ``models/pullrod_rocker.toml``
  (:mod:`pinsusp.corner.topologies.pullrod_rocker`).

``[axes]`` (ISO directions):

- ``lower_arm_hinge`` (required; not for the five-link): the lower-arm hinge axis
  through ``lower_arm_pivot`` (the report's Z0: forward, ``[1, 0, 0]``).
- ``rack`` (required): the direction of positive rack travel s [0_3R e1].
- ``double_wishbone``: ``upper_arm_hinge`` (required) [0_1R e3] and
  ``upper_arm_reference`` (optional) [0_1R e1]: the direction from which the
  report coordinate psi is measured (default: from ``upper_arm_pivot`` to
  ``upper_ball_joint``, so psi = 0 at the design pose); it only changes the
  report coordinates, never the kinematics.

``[wheel]``:

- exactly one of ``centre`` (wheel centre) and ``contact_point`` [p8] (the
  contact point: the lowest point of the wheel's circle at the design pose).
  The other follows from ``radius`` and the spin axis.
- ``radius`` [R] (m, required), ``width`` (m, default 0.2, visual only).
- ``static_camber_deg``, ``static_toe_deg`` (default 0): the wheel spin axis
  fixed in the knuckle.  Camber is positive with the top of the wheel leaning
  outboard, toe positive toe-in (front of the wheel inboard).  With both zero the
  spin axis is lateral (y, the report's X0).
- ``travel_reference`` (optional, default the contact point): the point from
  which the contact-point travel (x, y, z) is measured; the report measures it
  from its Table p8, a few millimetres from the design contact point.

``[spring]`` (the coil-over of the strut, MPS, or of the spring leg, DWB):
``stiffness`` [k_s] (N/m), ``damping`` [c_s] (N s/m), ``free_length`` [l_0]
(m), ``dead_length`` [l_7] (m: the part of the strut/leg that carries no
spring; spring length = |strut_top - lower_ball_joint| - dead_length (MPS) or
|spring_top - spring_lower| - dead_length (DWB)).  ``damping`` is optional (default
0) when the file has a ``[damper]``.  With ``top`` and ``bottom`` (and optionally
``parts``, as ``[damper]``'s) the spring and its ``damping`` act on their own line
between those points instead of the slide (spring length = |top - bottom| -
dead_length; :mod:`pinsusp.corner.line_elements`).

``[damper]`` (optional): a damper on its own line instead of (or besides) the
slide's: ``top`` and ``bottom`` (3-vectors, m, ISO, at the design pose),
``damping`` (N s/m, along the line top - bottom) and ``parts`` (optional, two
part names of the kind: the parts carrying ``top`` and ``bottom``; default the
description's ``damper_parts``: chassis and lower arm for the DWB, chassis and
knuckle for the MPS, chassis and lower rear link for the five-link); see
:mod:`pinsusp.corner.line_elements` and ``models/double_wishbone_separate_damper.toml``.

``[tyre]``: ``stiffness`` [k_t] (N/m), ``damping`` [c_t] (N s/m),
``preload_mass`` (kg, default the wheel's mass): the tyre carries this weight at
zero travel, V = 1/2 k_t (y - m g / k_t)^2 (vertical, at the contact point).

``[vehicle]`` (optional): ``half_track`` (m, the lateral distance from the
vehicle centreline to the design contact point; used by the roll centre of
``pinsusp kc``; default the contact point's lateral distance from
``lower_arm_pivot``), ``gravity`` (m/s^2, default 9.81), ``steering_box_ratio``
(optional, positive: steering-wheel angle per unit of the driven steering angle, a
steering box's ratio for a Pitman arm; ``pinsusp kc`` then reports the overall ratio,
steering-wheel angle per road-wheel angle).

``[bodies.<name>]`` for each body of the kind (MPS: ``lower_arm``,
``knuckle``, ``wheel``, ``tie_rod``, ``strut_tube``; DWB: ``lower_arm``,
``upper_arm``, ``knuckle``, ``wheel``, ``tie_rod``, ``spring_leg_upper``,
``spring_leg_lower``; five-link: the four links ``<link>_link``, ``upright``,
``wheel``, ``tie_rod``, ``spring_leg_upper``, ``spring_leg_lower``):

- ``mass`` (kg, required);
- ``com`` (3-vector, m, ISO; default docs/model.md's rule: arms at the middle of
  pivot - ball joint, knuckle by its mass split between the kingpin segment and
  the steering arm, wheel at its centre, tie rod at its middle, strut tube at
  the middle of the spring segment, spring-leg parts as Eqs. 4.20-4.21, a
  five-link link at its middle and the upright at the mean of its five ball
  joints: :func:`pinsusp.corner.assembly.default_com`);
- ``inertia`` ([Ixx, Iyy, Izz], kg m^2 about the COM in ISO axes, default 0: a
  point mass) and ``products`` ([Ixy, Ixz, Iyz], the tensor's off-diagonal
  entries as in URDF, default 0).

``[bodies.rack]`` (optional, a kind with a rack): the same keys for the steering rack, for a
corner the share of the rack's mass it carries (kg; ``com`` default ``tie_rod_inner``).
Without it the rack is massless, as the report's.  With it the MacPherson strut may bush the
inner tie-rod joint on the rack (``[bushings.tie_rod_inner]``), which a massless rack refuses
(docs/model.md, "The rack's mass").

The knuckle body carries the knuckle and steering arm; the wheel is rigidly
fixed to it (no spin coordinate).  The MPS strut tube pivots about
``strut_top``; the DWB spring leg is a 2-DOF joint at ``spring_top`` (no spin
about the leg) with its lower part sliding on it.

``[bushings.<name>]`` (optional): rubber bushings instead of ideal chassis-side
joints, with the new hardpoints ``lower_arm_front``/``lower_arm_rear`` (and DWB
``upper_arm_front``/``upper_arm_rear``) that place them; see
:mod:`pinsusp.corner.bushing_file`.  Without it every joint is ideal.

Validation
----------
Every problem is a :class:`~pinsusp.errors.ModelFileError` with a one-line
message naming the file and the key: unreadable or malformed files, missing and
unknown keys, wrong types, non-finite numbers, non-positive stiffnesses or
lengths, negative masses (mass 0: :mod:`pinsusp.model.massless`), a bushing whose joint hangs
from a massless part (the tie-rod inner joint on a rack without ``[bodies.rack]``),
non-physical inertias (beyond rounding: :data:`~pinsusp.corner.hardpoint_reader.INERTIA_RTOL`),
coincident hardpoints (closer
than 0.1 mm), a right-hand corner, a dead length longer than the strut, and a
linkage that cannot assemble into a 2-DOF mechanism with (s, y) as coordinates
at the design pose (rank-deficient loop closures).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pinsusp.corner import assembly as asm
from pinsusp.corner import geometry as geo
from pinsusp.corner.bushing_file import read_bushings
from pinsusp.corner.geometry import BODY_NAMES
from pinsusp.corner.hardpoint_reader import (
    FORMAT_VERSION,
    HARDPOINT_KEYS,
    KINDS,
    OPTIONAL_HARDPOINTS,
    FileInfo,
    Reader,
    check_coincident,
    check_inertia,
    inertia_to0,
    parse_document,
    to0,
)
from pinsusp.corner.hardpoint_report import report_params
from pinsusp.corner.line_elements import SPRING_LINE_KEYS, read_line_elements, read_spring_line
from pinsusp.corner.params import GRAVITY
from pinsusp.corner.topologies import topology

__all__ = [
    "BODY_NAMES",
    "FORMAT_VERSION",
    "HARDPOINT_KEYS",
    "KINDS",
    "FileInfo",
    "geometry_from_document",
    "optional_bodies",
    "read_hardpoint_file",
    "report_params",
]


_TOP_KEYS = (
    "kind",
    "format_version",
    "name",
    "description",
    "report_model",
    "hardpoints",
    "axes",
    "wheel",
    "spring",
    "tyre",
    "vehicle",
    "bodies",
    "bushings",
    "damper",  # a damper on its own line: pinsusp.corner.line_elements
    "rig",  # the ride rig's data: read (and validated) by pinsusp.ride.rigfile
)
_WHEEL_KEYS = (
    "centre",
    "contact_point",
    "radius",
    "width",
    "static_camber_deg",
    "static_toe_deg",
    "travel_reference",
)


def _read_header(rd: Reader, stem: str) -> tuple[str, str, str, str | None]:
    """(kind, name, description, report_model) of the document's top level."""
    rd.check_keys("", rd.doc, _TOP_KEYS)
    kind = rd.string("kind", choices=KINDS)
    version = rd.number("format_version", required=False, default=FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise rd.fail("format_version", f"unsupported version {version!r} (this reads 1)")
    name = rd.string("name", required=False) or stem
    description = rd.string("description", required=False) or ""
    report_model = rd.string("report_model", required=False, choices=KINDS)
    if report_model is not None and report_model != kind:
        raise rd.fail("report_model", f"{report_model!r} is not of kind {kind!r}")
    return kind, name, description, report_model


def _read_hardpoints(rd: Reader, kind: str) -> tuple[dict, dict]:
    """``[hardpoints]`` (ISO, m): the linkage's, and those plus the bushings' placements."""
    topo = topology(kind)
    keys = topo.hardpoint_keys()
    rd.check_keys("hardpoints", rd.table("hardpoints"), (*keys, *topo.bushing_points))
    iso: dict[str, np.ndarray] = {}
    for k in keys:
        v = rd.vector(f"hardpoints.{k}", required=k not in OPTIONAL_HARDPOINTS)
        if v is not None:
            iso[k] = v
    bush_iso = dict(iso)
    for k in topo.bushing_points:
        v = rd.vector(f"hardpoints.{k}", required=False)
        if v is not None:
            bush_iso[k] = v
    return iso, bush_iso


def _read_axes(rd: Reader, kind: str) -> dict[str, np.ndarray]:
    """``[axes]``: non-zero ISO directions, normalised."""
    axis_keys = topology(kind).axis_keys
    rd.check_keys("axes", rd.table("axes"), axis_keys)
    axes_iso = {}
    for k in axis_keys:
        v = rd.vector(f"axes.{k}", required=not k.endswith("_reference"))
        if v is None:
            continue
        if not np.linalg.norm(v) > 1e-9:
            raise rd.fail(f"axes.{k}", "must be a non-zero direction")
        axes_iso[k] = asm.direction(v)
    return axes_iso


def _read_forces(rd: Reader) -> dict:
    """``[spring]``, ``[tyre]`` (but its preload mass) and ``[vehicle]``."""
    rd.check_keys(
        "spring",
        rd.table("spring"),
        ("stiffness", "damping", "free_length", "dead_length", *SPRING_LINE_KEYS),
    )
    out = {
        "ks": rd.number("spring.stiffness", positive=True),
        # with a [damper] on its own line, the slide's damper is optional (default none)
        "cs": rd.number(
            "spring.damping",
            minimum=0.0,
            default=0.0,
            required=not rd.table("damper", required=False),
        ),
        "l0": rd.number("spring.free_length", positive=True),
        "l7": rd.number("spring.dead_length", minimum=0.0),
    }
    rd.check_keys("tyre", rd.table("tyre"), ("stiffness", "damping", "preload_mass"))
    out["kt"] = rd.number("tyre.stiffness", positive=True)
    out["ct"] = rd.number("tyre.damping", minimum=0.0)
    vehicle = rd.table("vehicle", required=False)
    rd.check_keys("vehicle", vehicle, ("half_track", "gravity", "steering_box_ratio"))
    out["half_track"] = rd.number("vehicle.half_track", required=False, positive=True)
    out["steering_box_ratio"] = rd.number(
        "vehicle.steering_box_ratio", required=False, positive=True
    )
    out["g"] = rd.number("vehicle.gravity", required=False, default=GRAVITY, positive=True)
    return out


def _read_wheel(rd: Reader, origin: np.ndarray, hp: dict) -> dict:
    """``[wheel]``: puts p8 and wheel_centre ({0}) into ``hp``; returns the rest."""
    rd.check_keys("wheel", rd.table("wheel"), _WHEEL_KEYS)
    radius = rd.number("wheel.radius", positive=True)
    width = rd.number("wheel.width", required=False, default=0.2, positive=True)
    camber_deg = rd.number("wheel.static_camber_deg", required=False, default=0.0)
    toe_deg = rd.number("wheel.static_toe_deg", required=False, default=0.0)
    for key, val in (("wheel.static_camber_deg", camber_deg), ("wheel.static_toe_deg", toe_deg)):
        if abs(val) >= 45.0:
            raise rd.fail(key, f"must be within +-45 degrees, got {val!r}")
    camber, toe = math.radians(camber_deg), math.radians(toe_deg)
    axis0 = asm.wheel_spin_axis(camber, toe)
    centre = rd.vector("wheel.centre", required=False)
    contact = rd.vector("wheel.contact_point", required=False)
    if (centre is None) == (contact is None):
        raise rd.fail("wheel", "give exactly one of centre and contact_point")
    if contact is not None:
        key, given = "wheel.contact_point", contact
        hp["p8"], hp["wheel_centre"] = asm.wheel_points(axis0, radius, contact=to0(given - origin))
    else:
        key, given = "wheel.centre", centre
        hp["p8"], hp["wheel_centre"] = asm.wheel_points(axis0, radius, centre=to0(given - origin))
    ref = rd.vector("wheel.travel_reference", required=False)
    return {
        "radius": radius,
        "width": width,
        "camber": camber,
        "toe": toe,
        "axis": axis0,
        "key": key,
        "given": given,
        "p8_reference": hp["p8"].copy() if ref is None else to0(ref - origin),
    }


def _assemble_linkage(rd: Reader, kind: str, hp: dict, axes_iso: dict, l7: float):
    """:func:`pinsusp.corner.assembly.assemble_linkage`, its refusals named by file key."""
    topo = topology(kind)
    try:
        return asm.assemble_linkage(
            kind, hp, axes={k: to0(v) for k, v in axes_iso.items()}, dead_length=l7
        )
    except asm.DegenerateLinkageError as exc:
        keys = {sym: key for key, sym in topo.hardpoint_keys().items()}
        if exc.part == "dead_length":
            top, bottom = (keys[p] for p in topo.spring_points)
            what = f"{topo.slide_name} (|{top} - {bottom}|"
            raise rd.fail(
                "spring.dead_length",
                f"{l7!r} m is not shorter than the {what} = {exc.length:.6g} m)",
            ) from None
        universal = next((j for j in topo.joints if j.name == exc.part), None)
        if universal is not None:
            raise rd.fail(*_singular_universal(topo, universal)) from None
        hinge = exc.part.removesuffix("_reference") + "_hinge"
        joint = next(j for j in topo.joints if j.axis is not None and j.axis.key == hinge)
        tip = next(j.point for j in topo.joints if joint.parts[1] in j.parts and j is not joint)
        key = f"axes.{exc.part}" if exc.part in axes_iso else f"hardpoints.{tip}"
        raise rd.fail(key, f"is parallel to axes.{hinge}") from None


#: How a universal joint's first axis (an ISO direction) is named in a message.
_DIRECTION_WORDS = {(1.0, 0.0, 0.0): "longitudinal", (0.0, 1.0, 0.0): "lateral",
                    (0.0, 0.0, 1.0): "vertical"}  # fmt: skip


def _singular_universal(topo, joint) -> tuple[str, str]:
    """(key, problem) of a universal joint whose link runs along its first axis.

    The key is the link's end on the wheel carrier if it has one (the tie rod's
    outer joint), else the joint's centre (the spring leg's top mount).
    """
    if joint.axis.key is not None:  # a file axis: the given second axis (or the link) along it
        given = joint.second is not None and joint.second.key is not None
        key = f"axes.{joint.second.key}" if given else f"hardpoints.{joint.toward}"
        return key, f"runs along axes.{joint.axis.key}: universal joint {joint.name!r} is singular"
    end = joint.toward if topo.owner(joint.toward) == topo.wheel_carrier else joint.point
    vec = tuple(float(c) for c in joint.axis.vector)
    first = {(1.0, 0.0, 0.0): "x", (0.0, 1.0, 0.0): "y", (0.0, 0.0, 1.0): "z"}.get(vec, "a1")
    word = _DIRECTION_WORDS.get(vec, f"along ISO {list(vec)}")
    what = joint.parts[1].replace("_upper", "").replace("_", " ")
    return (
        f"hardpoints.{end}",
        f"the {what} is {word}: its 2-DOF joint (about {first}, then about {first} x "
        f"{what.split()[-1]}) is singular",
    )


def optional_bodies(kind: str) -> dict[str, str]:
    """The bodies a file may give but need not (absent: massless) -> their default COM point.

    The part a ``slider`` joint drives (the rack), when the description gives it no body:
    a file's ``[bodies.<part>]`` is its mass (a corner's share of the rack).  Its default
    centre of mass is the slider's point (internal name; the rack's ``tie_rod_inner``).
    """
    topo = topology(kind)
    sym = {h.name: h.symbol for h in topo.hardpoints if h.symbol is not None}
    return {j.parts[1]: sym[j.point] for j in topo.joints
            if j.type == "slider" and not topo.part(j.parts[1]).bodies}  # fmt: skip


def _read_bodies(rd: Reader, kind: str, hp: dict, l7: float, origin: np.ndarray) -> dict:
    """``[bodies.<name>]``: mass, centre of mass (default docs/model.md's rule), inertia ({0}).

    The description's ``body_names`` are required; an :func:`optional_bodies` one (the
    rack's) is read when the file gives it (mass >= 0 kg, default centre of mass at its
    joint's point) and is absent from the geometry otherwise (a massless part).
    """
    required = topology(kind).body_names
    optional = optional_bodies(kind)
    table = rd.table("bodies")
    rd.check_keys("bodies", table, (*required, *optional))
    bodies: dict[str, geo.Body] = {}
    for b in (*required, *(o for o in optional if o in table)):
        key = f"bodies.{b}"
        rd.check_keys(key, rd.table(key), ("mass", "com", "inertia", "products"))
        mass = rd.number(f"{key}.mass", minimum=0.0)  # 0: pinsusp.model.massless
        com_iso = rd.vector(f"{key}.com", required=False)
        if com_iso is not None:
            com = to0(com_iso - origin)
        elif b in optional:
            com = np.array(hp[optional[b]], dtype=float)
        else:
            com = asm.default_com(kind, b, hp, l7, mass)
        diag = rd.vector(f"{key}.inertia", required=False)
        diag = np.zeros(3) if diag is None else diag
        if np.any(diag < 0.0):
            raise rd.fail(f"{key}.inertia", f"moments must be non-negative, got {diag.tolist()}")
        prod = rd.vector(f"{key}.products", required=False)
        prod = np.zeros(3) if prod is None else prod
        check_inertia(rd, f"{key}.inertia", diag, prod)
        bodies[b] = geo.Body(float(mass), asm.vec3(com), inertia_to0(diag, prod))
    return bodies


def _check_bushed_parents(rd: Reader, kind: str, bushings, bodies: dict) -> None:
    """Refuse a bushing on a joint whose parent part has no mass (the rack's tie-rod joint).

    The part would sit between the bushing and its own joint with no inertia: a motion
    wherever it is not held (a singular mass matrix; docs/model.md, "The rack's mass").
    """
    topo = topology(kind)
    for b in bushings:
        parent = next(j.parts[0] for j in topo.joints if j.mount == b.mount)
        if parent == topo.parts[0].name:
            continue
        names = topo.part(parent).bodies or (parent,)  # an optional body has the part's name
        if sum(bodies[n].mass for n in names if n in bodies) > 0.0:
            continue
        optional = parent in optional_bodies(kind) or bool(topo.part(parent).bodies)
        give = f"give bodies.{names[0]}.mass > 0 kg" if optional else f"the {parent} has no body"
        raise rd.fail(
            f"bushings.{b.name}",
            f"needs a {parent} with mass: the massless {parent} between this bushing and its "
            f"joint would keep a motion without inertia (a singular mass matrix); {give} "
            "or remove the bushing",
        )


def geometry_from_document(doc: dict, *, where: str = "<document>", stem: str = "model"):
    """Validate a parsed hardpoint document and build its geometry.

    The points and axes go through the one assembly of the built-in models
    (:func:`pinsusp.corner.assembly.assemble_linkage` and ``default_com``,
    :func:`pinsusp.corner.geometry.assemble`).

    Args:
        doc: the parsed TOML/JSON document.
        where: how to name the document in error messages (its path).
        stem: the default model name.

    Returns:
        (geometry, info): a :class:`~pinsusp.corner.geometry.SuspensionGeometry` in {0}
        and the :class:`FileInfo`.

    Raises:
        ModelFileError: a key is missing, unknown, malformed or inconsistent.
    """
    rd = Reader(doc, where)
    kind, name, description, report_model = _read_header(rd, stem)
    iso, bush_iso = _read_hardpoints(rd, kind)
    keys = topology(kind).hardpoint_keys()
    origin_key = next(k for k, sym in keys.items() if sym == "o1")
    origin = iso[origin_key].copy()
    hp = {keys[k]: to0(v - origin) for k, v in iso.items()}
    axes_iso = _read_axes(rd, kind)
    fe = _read_forces(rd)
    wheel = _read_wheel(rd, origin, hp)

    # --- consistency of the hardpoints, then the one assembly ---------------------
    named = {f"hardpoints.{k}": iso[k] for k in iso}
    named[wheel["key"]] = wheel["given"]
    check_coincident(rd, named)
    if not hp["wheel_centre"][0] > 0.0:
        raise rd.fail(
            wheel["key"],
            f"the wheel must be outboard (+y) of hardpoints.{origin_key}: "
            "files describe a left-hand corner",
        )
    l7 = fe["l7"]
    linkage = _assemble_linkage(rd, kind, hp, axes_iso, l7)
    bodies = _read_bodies(rd, kind, linkage.hardpoints, l7, origin)
    preload = rd.number(
        "tyre.preload_mass", required=False, default=bodies["wheel"].mass, minimum=0.0
    )
    forces = geo.ForceElements(
        ks=fe["ks"],
        cs=fe["cs"],
        l0=fe["l0"],
        l7=l7,
        kt=fe["kt"],
        ct=fe["ct"],
        tyre_preload_mass=preload,
        g=fe["g"],
    )
    bushings = read_bushings(rd, kind, bush_iso, origin, linkage.axes)
    _check_bushed_parents(rd, kind, bushings, bodies)
    if report_model is not None and any(b in bodies for b in optional_bodies(kind)):
        raise rd.fail("report_model", "a file with [bodies.rack] is not the report's model (the "
                      "report's rack is massless); remove report_model")  # fmt: skip
    lines = read_line_elements(rd, kind, origin)
    spring_line = read_spring_line(rd, kind, origin)
    if spring_line is not None and not l7 < spring_line.design_length:
        raise rd.fail("spring.dead_length", f"{l7!r} m is not shorter than the spring's line "
                      f"(|top - bottom| = {spring_line.design_length:.6g} m)")  # fmt: skip
    if spring_line is not None and report_model is not None:
        raise rd.fail("report_model", "a file with the spring on its own line is not the "
                      "report's model (its spring is on the slide); remove it")  # fmt: skip
    if lines and report_model is not None:
        raise rd.fail("report_model", "a file with a [damper] is not the report's model (the "
                      "report's damper is on the slide); remove report_model")  # fmt: skip
    if bushings and report_model is not None:
        raise rd.fail(
            "report_model",
            "a file with bushings is not the report's model (the report's joints are ideal); "
            "remove report_model",
        )
    geometry = geo.assemble(
        kind,
        linkage,
        bodies=bodies,
        forces=forces,
        p8_reference=wheel["p8_reference"],
        wheel_axis=wheel["axis"],
        wheel_radius=wheel["radius"],
        wheel_width=wheel["width"],
        extras={
            "source_file": where,
            "origin_iso": asm.vec3(origin),
            "half_track": fe["half_track"],
            "steering_box_ratio": fe["steering_box_ratio"],
            "static_camber": wheel["camber"],
            "static_toe": wheel["toe"],
            "line_elements": lines,
            "spring_line": spring_line,
        },
        bushings=bushings,
    )
    info = FileInfo(
        path=where, name=name, kind=kind, description=description, report_model=report_model
    )
    return geometry, info


def read_hardpoint_file(path: str | Path):
    """Read and validate a hardpoint file (TOML, or JSON for ``*.json``).

    Args:
        path: the file.

    Returns:
        (geometry, info) as :func:`geometry_from_document`.

    Raises:
        ModelFileError: the file is unreadable, malformed or inconsistent.
    """
    p = Path(path)
    return geometry_from_document(parse_document(p), where=str(p), stem=p.stem)
