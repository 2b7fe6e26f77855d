"""Chrono's ``MultiLink`` template to pinsusp's ``multi_link`` corner, with its notes.

Read from Chrono's ``ChMultiLink.cpp`` and its JSON reader ``MultiLink.cpp``
(``src/chrono_vehicle/wheeled_vehicle/suspension/``): the upper arm is a revolute
on the chassis at its Front/Back midpoint along Front - Back and a spherical
joint at the upright; the lateral link and the trailing link each a
``ChLinkUniversal`` at the chassis and a spherical joint at the upright; the tie
rod a distance constraint from the chassis (no steering) or, with
``Tierod.Mass``, a body; the spring and the shock each a ``ChLinkTSDA`` from the
chassis to the trailing link, on two lines.

``ChLinkUniversal::Initialize(link, chassis, frame)`` with the frame's x axis
the file's ``Universal Joint Axis Chassis`` and its y axis ``Universal Joint
Axis Link`` keeps x fixed in its first body (the link) and y in the second (the
chassis), perpendicular: so the cross axis held by the chassis is the file's
``Axis Link`` (pinsusp's ``axes.<link>_axis_chassis``) and the one held by the
link is ``Axis Chassis`` (``axes.<link>_axis_link``).
"""

from __future__ import annotations

import math

import numpy as np

from pinsusp.corner.chrono.fields import Fields
from pinsusp.corner.chrono.parts import (
    angle_between,
    arm_frame,
    check_arm,
    line_distance,
    read_part,
    unit,
)
from pinsusp.corner.chrono.templates import (
    Corner,
    Options,
    spring_and_shock,
    spring_note,
    tie_rod,
    wheel,
)
from pinsusp.corner.topologies import multi_link

__all__ = ["link_frame", "read_multi_link"]

#: Chrono's link body -> pinsusp's file prefix (``<prefix>_inner``, ``axes.<prefix>_axis_*``).
_LINKS = {"Lateral": "lateral", "Trailing Link": "trailing"}


def link_frame(chassis, upright, third) -> np.ndarray:
    """Chrono's lateral / trailing link body axes (columns).

    z along upright -> chassis, y normal to the plane of the link's two points and
    ``third`` (the trailing link's SPRING_L; for the lateral link the trailing
    link's upright point TL_U), x = y x z.
    """
    v = unit(np.cross(upright - third, chassis - third))
    w = unit(chassis - upright)
    return np.column_stack([np.cross(v, w), v, w])


def _universal(f: Fields, part: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(chassis-held axis, link-held axis, note) of a link's universal joint."""
    held_by_chassis = f.vector(f"{part}.Universal Joint Axis Link")
    held_by_link = f.vector(f"{part}.Universal Joint Axis Chassis")
    for key, v in (("Link", held_by_chassis), ("Chassis", held_by_link)):
        if not np.linalg.norm(v) > 1e-9:
            raise f.fail(f"{part}.Universal Joint Axis {key}", "must be a non-zero direction")
    off = abs(math.pi / 2 - angle_between(held_by_chassis, held_by_link))
    if not off < 1e-3:
        raise f.fail(f"{part}.Universal Joint Axis Chassis", f"is {math.degrees(off):.3g} deg "
                     "from perpendicular to Universal Joint Axis Link (a universal joint's "
                     "cross)")  # fmt: skip
    return unit(held_by_chassis), unit(held_by_link), f"{off:.3g} rad"


def read_multi_link(f: Fields, opts: Options) -> Corner:
    """The ``MultiLink`` template (see the module docstring)."""
    vehicle_frame = False  # Chrono's MultiLink reader does not read Vehicle-Frame Inertia
    uf = f.vector("Upper Arm.Location Chassis Front")
    ub = f.vector("Upper Arm.Location Chassis Back")
    uu = f.vector("Upper Arm.Location Upright")
    check_arm(f, "Upper Arm", uf, ub, uu)
    pts = {name: (f.vector(f"{name}.Location Chassis"), f.vector(f"{name}.Location Upright"))
           for name in (*_LINKS, "Tierod")}  # fmt: skip
    for name, (c, u) in pts.items():
        f.apart((f"{name}.Location Chassis", c), (f"{name}.Location Upright", u))
    sc, sl = f.vector("Spring.Location Chassis"), f.vector("Spring.Location Link")
    hc, hl = f.vector("Shock.Location Chassis"), f.vector("Shock.Location Link")
    f.apart(("Spring.Location Chassis", sc), ("Spring.Location Link", sl))
    f.apart(("Shock.Location Chassis", hc), ("Shock.Location Link", hl))
    (lc, lu), (tc, tu) = pts["Lateral"], pts["Trailing Link"]
    hardpoints = {"upper_arm_pivot": (uf + ub) / 2, "upper_ball_joint": uu}
    axes = {"upper_arm_hinge": unit(uf - ub)}
    notes = [
        "upper arm: Chrono's revolute at the Front/Back midpoint along Front - Back is "
        "pinsusp's hinge (upper_arm_pivot, axes.upper_arm_hinge); Location Upright -> "
        "upper_ball_joint",
    ]
    for name, prefix in _LINKS.items():
        c, u = pts[name]
        chassis_axis, link_axis, off = _universal(f, name)
        hardpoints |= {f"{prefix}_inner": c, f"{prefix}_outer": u}
        axes |= {f"{prefix}_axis_chassis": chassis_axis, f"{prefix}_axis_link": link_axis}
        notes.append(
            f"{name}: universal joint at Location Chassis -> {prefix}_inner, ball at Location "
            f"Upright -> {prefix}_outer; Chrono's ChLinkUniversal holds its frame's y axis "
            f"('Universal Joint Axis Link') in the chassis and x ('Axis Chassis') in the link: "
            f"axes.{prefix}_axis_chassis = Axis Link, axes.{prefix}_axis_link = Axis Chassis "
            f"(given {off} from perpendicular; pinsusp makes the link's perpendicular)"
        )
    tcc, tcu = pts["Tierod"]
    hardpoints |= {"tie_rod_inner": tcc, "tie_rod_outer": tcu, "spring_top": sc,
                   "spring_lower": sl}  # fmt: skip
    rod, rod_note = tie_rod(f, opts, tcc, tcu, ("chassis", "upright"))
    wheel_body, wheel_notes = wheel(f, opts, "upright")
    law = spring_and_shock(f, math.dist(sc, sl), math.dist(hc, hl))
    k, l0, c = law["k"], law["l0"], law["c"]
    notes += [
        f"trailing link: its spin about its own line is set by its universal joint and moves "
        f"spring_lower ({line_distance(sl, tc, tu):.3g} m off the link's line), so the "
        "spring's length depends on both cross axes; the lateral link's spin carries nothing",
        rod_note,
        "no steering: Chrono's MultiLink ties TIEROD_C to the chassis when the vehicle gives no "
        "steering (its generic multi-link is a rear suspension); pinsusp's multi_link has no "
        "rack (mobility 1: the wheel travel)",
        f"spring: Chrono's SPRING_C - SPRING_L ({math.dist(sc, sl):.6g} m) is pinsusp's spring "
        f"leg spring_top - spring_lower (a slide, ball on the trailing link), dead_length 0; "
        f"rate {k:.9g} N/m, free length {l0:.9g} m" + law["unchanged"],
        spring_note(k, l0, math.dist(sc, sl)),
        *law["notes"],
        "shock: Chrono's SHOCK_C - SHOCK_L is pinsusp's [damper] top - bottom, a damper on "
        f"its own line (chassis to trailing link), {angle_between(hl - hc, sl - sc):.3g} rad "
        f"from the spring's (chassis ends {math.dist(hc, sc):.3g} m apart, link ends "
        f"{math.dist(hl, sl):.3g} m); damping {c:g} N s/m unchanged",
        "spring leg: Chrono's spring and shock are massless force elements; pinsusp's spring "
        f"leg is two bodies of {opts.link_mass:g} kg each (--link-mass), point masses at "
        "pinsusp's default places (docs/model.md, Eqs. 4.20-4.21)",
        *wheel_notes,
        "inertias: the Upper Arm's in its own frame (x along Front - Back, z normal to the "
        "arm's plane), the Lateral's and Trailing Link's in theirs (z along Location Upright -> "
        "Location Chassis, y normal to the plane of that line and the Trailing Link's upright "
        "point (Lateral) or SPRING_L (Trailing Link)), the Spindle's in the spindle frame: "
        "rotated to ISO axes, I = R J R^T; the Upright's in chassis axes: unchanged",
    ]
    bodies = {
        "upper_arm": read_part(f, "Upper Arm", arm_frame(uf, ub, uu), vehicle_frame),
        "trailing_link": read_part(f, "Trailing Link", link_frame(tc, tu, sl), vehicle_frame),
        "lateral_link": read_part(f, "Lateral", link_frame(lc, lu, tu), vehicle_frame),
        "upright": read_part(f, "Upright", np.eye(3), vehicle_frame),
        "wheel": wheel_body,
        "tie_rod": rod,
        "spring_leg_upper": None,
        "spring_leg_lower": None,
    }
    return Corner(
        kind=multi_link.TOPOLOGY.name,
        hardpoints=hardpoints,
        axes=axes,
        spring={"stiffness": k, "free_length": l0, "dead_length": 0.0}
        | ({"damping": law["c_spring"]} if law["c_spring"] else {}),
        bodies=bodies,
        masses={"spring_leg_upper": opts.link_mass, "spring_leg_lower": opts.link_mass},
        notes=notes,
        damper={"top": hc, "bottom": hl, "damping": c, "between": "chassis to trailing link"},
        origin_why="the upper arm's Front/Back midpoint, Chrono's revolute joint",
    )
