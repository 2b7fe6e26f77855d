"""The templates' readers: a Chrono document to the corner pinsusp describes, with notes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinsusp.corner.chrono.fields import Fields
from pinsusp.corner.chrono.laws import damper_law, spring_law
from pinsusp.corner.chrono.parts import (
    Body,
    angle_between,
    arm_frame,
    check_arm,
    line_distance,
    read_part,
    rod_frame,
    slender_rod,
    spindle_frame,
    unit,
)
from pinsusp.corner.topologies import double_wishbone, macpherson, multi_link, semi_trailing_arm

__all__ = [
    "FIALA_COMMIT",
    "FIALA_INERTIA",
    "FIALA_MASS",
    "NOT_YET_SUPPORTED",
    "READERS",
    "TEMPLATES",
    "Corner",
    "Options",
    "spring_and_shock",
    "spring_note",
]

#: Templates this module converts (Chrono template -> pinsusp kind).
TEMPLATES = {
    "MacPhersonStrut": macpherson.TOPOLOGY.name,
    "DoubleWishbone": double_wishbone.TOPOLOGY.name,
    "MultiLink": multi_link.TOPOLOGY.name,  # read by pinsusp.corner.chrono.multi_link
    # read by pinsusp.corner.chrono.semi_trailing_arm
    "SemiTrailingArm": semi_trailing_arm.TOPOLOGY.name,
}
#: Chrono templates refused as not yet supported (none left).
NOT_YET_SUPPORTED: tuple[str, ...] = ()

#: Chrono's generic Fiala tyre (data/vehicle/generic/tire/FialaTire.json, commit
#: 31685f16278ba0174a4e99744317b5624afb7421): the defaults of :class:`Options`.
FIALA_COMMIT = "31685f16278ba0174a4e99744317b5624afb7421"
FIALA_INERTIA = (3.0, 6.0, 3.0)  # kg m^2 at 35 kg, spindle frame (y: spin)
FIALA_MASS = 35.0


@dataclass(frozen=True)
class Options:
    """What a Chrono suspension file does not hold.

    Attributes:
        tyre_rate: tyre vertical stiffness (N/m; Chrono's generic Fiala tyre: 310 000).
        tyre_damping: tyre vertical damping (N s/m; the Fiala tyre: 3100).
        tyre_radius: tyre radius (m; the Fiala tyre's unloaded radius 0.3099).
        tyre_mass: wheel and tyre mass added to the spindle (kg; the Fiala tyre: 35),
            with the Fiala tyre's inertia (3, 6, 3) kg m^2 scaled by mass / 35.
        link_mass: mass (kg) of each part Chrono models massless: the tie rod (a
            distance constraint) and the DWB's, multi-link's and semi-trailing arm's
            spring-leg parts
            (Chrono's spring and shock are massless force elements); pinsusp needs a
            positive mass.
        rack_axis: ISO direction of the rack's travel (Chrono's steering is
            another subsystem; its rack-pinion link slides along y).
        name: the model name written in the file.
        description: the description written in the file ('' for the default).
    """

    tyre_rate: float = 310000.0
    tyre_damping: float = 3100.0
    tyre_radius: float = 0.3099
    tyre_mass: float = FIALA_MASS
    link_mass: float = 0.1
    rack_axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    name: str = "chrono"
    description: str = ""


@dataclass
class Corner:
    """Everything the hardpoint file holds, gathered by a template's reader."""

    kind: str
    hardpoints: dict[str, np.ndarray]
    axes: dict[str, np.ndarray]
    spring: dict[str, float]
    bodies: dict[str, Body | None]  # None: pinsusp's default (mass given separately)
    masses: dict[str, float]
    notes: list[str]
    damper: dict | None = None  # a [damper] on its own line (top, bottom, damping), or None
    #: where pinsusp's origin o1 sits, in Chrono's terms (the frame note)
    origin_why: str = "the lower arm's Front/Back midpoint, Chrono's revolute joint"


def tie_rod(f: Fields, opts: Options, tc, tu, ends: tuple[str, str]) -> tuple[Body, str]:
    """Chrono's tie rod as pinsusp's body and its note (``ends``: the parts it joins).

    Chrono sets a tie-rod body's ``Inertia`` in the rod's own frame whatever the
    ``Vehicle-Frame Inertia`` flag (``SetInertiaXX``; :func:`rod_frame`).
    """
    if f.has("Tierod.Mass"):
        body = read_part(f, "Tierod", rod_frame(tc, tu), False, com=(tc + tu) / 2)
        return body, (
            f"tie rod: Chrono's tie-rod body (Tierod.Mass {body.mass:g} kg, universal joint "
            "inside, ball outside) is pinsusp's tie rod, at its midpoint"
        )
    return slender_rod(opts.link_mass, tc, tu), (
        "tie rod: Chrono's is a massless distance constraint TIEROD_C - TIEROD_U "
        f"({math.dist(tc, tu):.6g} m); pinsusp's is a body (universal joint at the {ends[0]}, "
        f"ball at the {ends[1]}: the same distance kept) of mass {opts.link_mass:g} kg "
        "(--link-mass) with a slender rod's inertia, at its midpoint"
    )


def wheel(f: Fields, opts: Options, carrier: str) -> tuple[Body, list[str]]:
    """The spindle with the tyre (pinsusp's wheel), and the wheel, tyre and angle notes."""
    camber_deg = f.number("Camber Angle (deg)", default=0.0)
    toe_deg = f.number("Toe Angle (deg)", default=0.0)
    centre = f.vector("Spindle.COM")
    if not centre[1] > 0:
        raise f.fail(
            "Spindle.COM",
            f"y = {centre[1]:g} m is not positive: a Chrono suspension file gives the left "
            "side (y > 0; Chrono mirrors it for the right)",
        )
    spin = spindle_frame(math.radians(camber_deg), math.radians(toe_deg))
    body = read_part(f, "Spindle", spin, False, com=centre)
    j_tyre = np.diag(FIALA_INERTIA) * (opts.tyre_mass / FIALA_MASS)
    body = Body(body.mass + opts.tyre_mass, centre, body.inertia + spin @ j_tyre @ spin.T)
    return body, [
        f"wheel: Spindle (mass {body.mass - opts.tyre_mass:g} kg) plus the wheel and tyre "
        f"(--tyre-mass {opts.tyre_mass:g} kg, inertia (3, 6, 3) kg m^2 x mass / 35 in the "
        f"spindle frame: Chrono's generic Fiala tyre), rigid on the {carrier} (pinsusp's wheel "
        "does not spin); centre = Spindle.COM",
        f"tyre: not in a Chrono suspension file: radius {opts.tyre_radius:g} m "
        f"(--tyre-radius), vertical rate {opts.tyre_rate:g} N/m (--tyre-rate), damping "
        f"{opts.tyre_damping:g} N s/m (--tyre-damping); defaults from Chrono's "
        f"data/vehicle/generic/tire/FialaTire.json (commit {FIALA_COMMIT[:10]}); the Spindle "
        f"Radius {f.doc.get('Spindle', {}).get('Radius', 'n/a')} m is the spindle's, "
        "not the tyre's",
        f"camber {camber_deg:g} deg, toe {toe_deg:g} deg: Chrono's left spindle turned by "
        "Rz(-toe) Rx(-camber) is pinsusp's static_camber_deg/static_toe_deg (same spin axis, "
        "camber + top outboard, toe + toe-in)",
    ]


def _common(
    f: Fields, opts: Options, kind: str, *, reads_vehicle_frame: bool
) -> tuple[Corner, bool]:
    """What both templates share: angles, spindle and tyre, upright, lower arm, tie rod.

    ``reads_vehicle_frame``: whether the Chrono template's reader reads ``Vehicle-Frame
    Inertia`` (only DoubleWishbone's does); otherwise its bodies always take their inertia
    in the body frame and the flag is left unread (named in the "not used" note).
    """
    vehicle_frame = f.flag("Vehicle-Frame Inertia") if reads_vehicle_frame else False
    arm = "Control Arm" if f.has("Control Arm") else "Lower Control Arm"
    lf, lb = f.vector(f"{arm}.Location Chassis Front"), f.vector(f"{arm}.Location Chassis Back")
    lu = f.vector(f"{arm}.Location Upright")
    tc, tu = f.vector("Tierod.Location Chassis"), f.vector("Tierod.Location Upright")
    check_arm(f, arm, lf, lb, lu)
    f.apart(("Tierod.Location Chassis", tc), ("Tierod.Location Upright", tu))
    rod, rod_note = tie_rod(f, opts, tc, tu, ("rack", "knuckle"))
    wheel_body, wheel_notes = wheel(f, opts, "knuckle")
    notes = [
        rod_note,
        "rack: a Chrono suspension file has no steering (TIEROD_C sits on the steering link, "
        "or on the chassis without steering); pinsusp's rack slides along "
        f"{list(opts.rack_axis)} (ISO; Chrono's rack-pinion link slides along y); "
        "hold it at s = 0 for an unsteered corner",
        *wheel_notes,
    ]
    frame_word = "ISO axes (Vehicle-Frame Inertia: true)" if vehicle_frame else "its own frame"
    notes.append(
        f"inertias: each control arm's in {frame_word} (x along Front - Back, z normal to the "
        "arm's plane), the Spindle's in the spindle frame: rotated to ISO axes, I = R J R^T; "
        "the Upright's (and an MPS's Strut's) in chassis axes: unchanged"
    )
    corner = Corner(
        kind=kind,
        hardpoints={
            "lower_arm_pivot": (lf + lb) / 2,
            "lower_ball_joint": lu,
            "tie_rod_inner": tc,
            "tie_rod_outer": tu,
        },
        axes={"lower_arm_hinge": unit(lf - lb), "rack": unit(opts.rack_axis)},
        spring={},
        bodies={
            "lower_arm": read_part(f, arm, arm_frame(lf, lb, lu), vehicle_frame),
            "knuckle": read_part(f, "Upright", np.eye(3), vehicle_frame),
            "wheel": wheel_body,
            "tie_rod": rod,
        },
        masses={},
        notes=notes,
    )
    return corner, vehicle_frame


def spring_and_shock(f: Fields, spring_length: float, shock_length: float) -> dict:
    """Chrono's ``Spring`` and ``Shock`` laws as pinsusp's linear ones (:mod:`.laws`).

    Returns:
        ``k`` (N/m), ``l0`` (m, the preload folded in), ``c`` (the shock's N s/m),
        ``c_spring`` (N s/m: a ``Spring`` with a damping law is a spring-damper in
        Chrono; 0 without), ``notes`` and ``unchanged`` (" unchanged" when the file's rate
        and free length are taken as they are, else "").
    """
    k, l0, notes = spring_law(f, "Spring", spring_length)
    c, shock_notes = damper_law(f, "Shock", shock_length)
    spring_damping = damper_law(f, "Spring", spring_length, required=False)
    c_spring = 0.0
    if spring_damping is not None:
        c_spring, more = spring_damping
        notes += [*more, f"spring: Chrono's Spring has a damping law too (a spring-damper): "
                  f"{c_spring:.6g} N s/m on the spring's line, besides the Shock's"]  # fmt: skip
    as_given = not notes and f.has("Spring.Spring Coefficient")
    return {"k": k, "l0": l0, "c": c, "c_spring": c_spring, "notes": notes + shock_notes,
            "unchanged": " unchanged" if as_given else ""}  # fmt: skip


def spring_note(k: float, l0: float, length: float) -> str:
    """The preload at the design pose, named as tension or compression."""
    force = k * (length - l0)
    if force > 0:
        return (
            f"the spring is in TENSION at the design pose: length {length:.6g} m against a "
            f"free length {l0:.6g} m, pulling {force:.6g} N (converted faithfully; a corner "
            "load or ride height has to set the preload)"
        )
    return f"spring: compressed {l0 - length:.6g} m at the design pose ({-force:.6g} N)"


def _macpherson(f: Fields, opts: Options) -> Corner:
    corner, vehicle_frame = _common(
        f, opts, TEMPLATES["MacPhersonStrut"], reads_vehicle_frame=False
    )
    sc, su = f.vector("Spring.Location Chassis"), f.vector("Spring.Location Upright")
    hc, hu = f.vector("Shock.Location Chassis"), f.vector("Shock.Location Upright")
    lu = corner.hardpoints["lower_ball_joint"]
    f.apart(("Spring.Location Chassis", sc), ("Spring.Location Upright", su),
            ("Control Arm.Location Upright", lu))  # fmt: skip
    f.apart(("Shock.Location Chassis", hc), ("Shock.Location Upright", hu))
    corner.hardpoints["strut_top"] = sc
    length = math.dist(sc, su)
    law = spring_and_shock(f, length, math.dist(hc, hu))
    k, l0, c = law["k"], law["l0"], law["c"] + law["c_spring"]
    dead = math.dist(sc, lu) - length
    corner.spring = {"stiffness": k, "damping": c, "free_length": l0, "dead_length": dead}
    strut = read_part(f, "Strut", np.eye(3), vehicle_frame, com=(sc + su) / 2)
    corner.bodies["strut_tube"] = strut
    axis = unit(sc - su)
    spin_inertia = float(axis @ strut.inertia @ axis)
    corner.notes[:0] = [
        "strut axis: Chrono's cylindrical strut runs along SPRING_U -> SPRING_C, pinsusp's "
        "slide along lower_ball_joint (LCA_U) -> strut_top (SPRING_C): "
        f"{angle_between(sc - su, sc - lu):.3g} rad apart, LCA_U "
        f"{line_distance(lu, su, sc):.3g} m off Chrono's strut line",
        "strut top: Chrono's universal joint at SPRING_C (the strut does not turn about its "
        "axis; the upright turns on the cylindrical joint) is pinsusp's ball joint with the "
        "strut tube sliding in the knuckle: the same knuckle motion; the strut tube (Strut, "
        f"{strut.mass:g} kg, at SPRING_C - SPRING_U's midpoint) turns with the knuckle when "
        f"steered, adding its spin inertia {spin_inertia:.3g} kg m^2 about the strut axis",
        f"spring: SPRING_C - SPRING_U ({length:.6g} m) is pinsusp's "
        f"|strut_top - lower_ball_joint| ({math.dist(sc, lu):.6g} m) minus dead_length "
        f"{dead:.6g} m; rate {k:.9g} N/m, free length {l0:.9g} m" + law["unchanged"],
        spring_note(k, l0, length),
        *law["notes"],
        _shock_note_mps(sc, su, hc, hu, c),
    ]
    return corner


def _shock_note_mps(sc, su, hc, hu, c: float) -> str:
    if np.array_equal(sc, hc) and np.array_equal(su, hu):
        return f"shock: on the spring's points: damping {c:g} N s/m on the strut, unchanged"
    return (
        f"shock: Chrono's SHOCK_C - SHOCK_U is {angle_between(hc - hu, sc - su):.3g} rad from the "
        f"spring's line (ends {math.dist(hc, sc):.3g} m and {math.dist(hu, su):.3g} m from "
        f"the spring's); pinsusp's damper acts on the strut: damping {c:g} N s/m, unscaled"
    )


def _double_wishbone(f: Fields, opts: Options) -> Corner:
    corner, vehicle_frame = _common(f, opts, TEMPLATES["DoubleWishbone"], reads_vehicle_frame=True)
    uf = f.vector("Upper Control Arm.Location Chassis Front")
    ub = f.vector("Upper Control Arm.Location Chassis Back")
    uu = f.vector("Upper Control Arm.Location Upright")
    check_arm(f, "Upper Control Arm", uf, ub, uu)
    sc, sa = f.vector("Spring.Location Chassis"), f.vector("Spring.Location Arm")
    hc, ha = f.vector("Shock.Location Chassis"), f.vector("Shock.Location Arm")
    f.apart(("Spring.Location Chassis", sc), ("Spring.Location Arm", sa))
    f.apart(("Shock.Location Chassis", hc), ("Shock.Location Arm", ha))
    corner.hardpoints.update(
        upper_arm_pivot=(uf + ub) / 2, upper_ball_joint=uu, spring_top=sc, spring_lower=sa
    )
    corner.axes["upper_arm_hinge"] = unit(uf - ub)
    frame = arm_frame(uf, ub, uu)
    corner.bodies["upper_arm"] = read_part(f, "Upper Control Arm", frame, vehicle_frame)
    law = spring_and_shock(f, math.dist(sc, sa), math.dist(hc, ha))
    k, l0, c = law["k"], law["l0"], law["c"]
    # the spring leg's length must move with the lower arm (else its slide is a dead centre)
    hinge, pivot = corner.axes["lower_arm_hinge"], corner.hardpoints["lower_arm_pivot"]
    if not abs(float(np.cross(hinge, sa - pivot) @ unit(sa - sc))) > 1e-9:
        raise f.fail("Spring.Location Arm", "the spring's length does not change as the lower "
                     "arm turns (its line is perpendicular to the arm point's path)")  # fmt: skip
    corner.spring = {"stiffness": k, "free_length": l0, "dead_length": 0.0}
    if law["c_spring"]:
        corner.spring["damping"] = law["c_spring"]
    corner.damper = {"top": hc, "bottom": ha, "damping": c}  # chassis -> lower arm
    corner.bodies["spring_leg_upper"] = corner.bodies["spring_leg_lower"] = None
    corner.masses.update(spring_leg_upper=opts.link_mass, spring_leg_lower=opts.link_mass)
    corner.notes[:0] = [
        f"spring: Chrono's SPRING_C - SPRING_A ({math.dist(sc, sa):.6g} m) is pinsusp's spring "
        f"leg spring_top - spring_lower, dead_length 0; rate {k:.9g} N/m, free length "
        f"{l0:.9g} m" + law["unchanged"],
        spring_note(k, l0, math.dist(sc, sa)),
        *law["notes"],
        "shock: Chrono's SHOCK_C - SHOCK_A is pinsusp's [damper] top - bottom, a damper on "
        f"its own line (chassis to lower arm), {angle_between(ha - hc, sa - sc):.3g} rad from "
        f"the spring's (chassis ends {math.dist(hc, sc):.3g} m apart, arm ends "
        f"{math.dist(ha, sa):.3g} m); damping {c:g} N s/m unchanged",
        "spring leg: Chrono's spring and shock are massless force elements; pinsusp's spring "
        f"leg is two bodies of {opts.link_mass:g} kg each (--link-mass), point masses at "
        "pinsusp's default places (docs/model.md, Eqs. 4.20-4.21)",
    ]
    return corner


READERS = {"MacPhersonStrut": _macpherson, "DoubleWishbone": _double_wishbone}
