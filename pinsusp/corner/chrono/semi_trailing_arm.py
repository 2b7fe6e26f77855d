"""Chrono's ``SemiTrailingArm`` template to pinsusp's ``semi_trailing_arm`` corner, with notes.

Read from Chrono's ``ChSemiTrailingArm.cpp`` and its JSON reader
``SemiTrailingArm.cpp`` (``src/chrono_vehicle/wheeled_vehicle/suspension/``): the
trailing arm is one body at ``COM`` on a revolute to the chassis along
``Location Chassis Outer`` - ``Location Chassis Inner`` (TA_O - TA_I, the joint
frame at their midpoint); the spindle turns on the arm about its own axis at
``Spindle.COM``; the spring and the shock are each a ``ChLinkTSDA`` from the
chassis to the arm, on two lines.  There is no steering.

The arm's body axes (``SetRot``): u along TA_O - TA_I, w normal to the arm's
plane, ``(TA_O - TA_S) x (TA_I - TA_S)`` with TA_S the ``Location Spindle``, and
v = w x u; its ``Inertia`` is the diagonal in those axes.
"""

from __future__ import annotations

import math

import numpy as np

from pinsusp.corner.chrono.fields import Fields
from pinsusp.corner.chrono.parts import angle_between, line_distance, read_part, unit
from pinsusp.corner.chrono.templates import (
    Corner,
    Options,
    spring_and_shock,
    spring_note,
    wheel,
)
from pinsusp.corner.topologies import semi_trailing_arm

__all__ = ["arm_axes", "read_semi_trailing_arm"]


def arm_axes(outer, inner, spindle) -> np.ndarray:
    """Chrono's trailing-arm body axes (columns).

    u along TA_O - TA_I, w = (TA_O - TA_S) x (TA_I - TA_S) normalised, v = w x u.
    """
    w = unit(np.cross(outer - spindle, inner - spindle))
    u = unit(outer - inner)
    return np.column_stack([u, np.cross(w, u), w])


def _check_points(f: Fields, to, ti, ts, sc, sa, hc, ha) -> None:
    """Refuse coincident joint points, a spindle point on the hinge, a spring that cannot move."""
    arm = "Trailing Arm.Location "
    f.apart((arm + "Chassis Outer", to), (arm + "Chassis Inner", ti), (arm + "Spindle", ts))
    if not line_distance(ts, ti, to) >= 1e-4:
        raise f.fail(arm + "Spindle", "lies on the arm's hinge (the line of Location Chassis "
                     "Inner and Outer): the arm's plane is undefined")  # fmt: skip
    f.apart(("Spring.Location Chassis", sc), ("Spring.Location Arm", sa))
    f.apart(("Shock.Location Chassis", hc), ("Shock.Location Arm", ha))
    # the spring leg's length must move with the arm (else its slide is a dead centre)
    if not abs(float(np.cross(unit(to - ti), sa - ti) @ unit(sa - sc))) > 1e-9:
        raise f.fail("Spring.Location Arm", "the spring's length does not change as the arm "
                     "turns (its line is perpendicular to the arm point's path)")  # fmt: skip


def read_semi_trailing_arm(f: Fields, opts: Options) -> Corner:
    """The ``SemiTrailingArm`` template (see the module docstring)."""
    vehicle_frame = False  # Chrono's SemiTrailingArm reader does not read Vehicle-Frame Inertia
    to = f.vector("Trailing Arm.Location Chassis Outer")
    ti = f.vector("Trailing Arm.Location Chassis Inner")
    ts = f.vector("Trailing Arm.Location Spindle")
    sc, sa = f.vector("Spring.Location Chassis"), f.vector("Spring.Location Arm")
    hc, ha = f.vector("Shock.Location Chassis"), f.vector("Shock.Location Arm")
    _check_points(f, to, ti, ts, sc, sa, hc, ha)
    law = spring_and_shock(f, math.dist(sc, sa), math.dist(hc, ha))
    k, l0, c = law["k"], law["l0"], law["c"]
    wheel_body, wheel_notes = wheel(f, opts, "arm")
    arm = read_part(f, "Trailing Arm", arm_axes(to, ti, ts), vehicle_frame)
    notes = [
        "arm: Chrono's revolute of the Trailing Arm to the chassis along Location Chassis Outer "
        "- Inner (TA_O - TA_I) is pinsusp's hinge through inner_pivot (TA_I) and outer_pivot "
        f"(TA_O), {math.dist(to, ti):.6g} m apart; Location Spindle (TA_S, "
        f"{line_distance(ts, ti, to):.3g} m off the hinge) only sets the arm's frame",
        "no steering: Chrono's SemiTrailingArm is not steerable; pinsusp's semi_trailing_arm "
        "has no rack (mobility 1: the wheel travel)",
        f"spring: Chrono's SPRING_C - SPRING_A ({math.dist(sc, sa):.6g} m) is pinsusp's spring "
        "leg spring_top - spring_lower (universal joint on the chassis, slide, ball on the arm), "
        f"dead_length 0; rate {k:.9g} N/m, free length {l0:.9g} m" + law["unchanged"],
        spring_note(k, l0, math.dist(sc, sa)),
        *law["notes"],
        "shock: Chrono's SHOCK_C - SHOCK_A is pinsusp's [damper] top - bottom, a damper on "
        f"its own line (chassis to arm), {angle_between(ha - hc, sa - sc):.3g} rad from the "
        f"spring's (chassis ends {math.dist(hc, sc):.3g} m apart, arm ends "
        f"{math.dist(ha, sa):.3g} m); damping {c:g} N s/m unchanged",
        "spring leg: Chrono's spring and shock are massless force elements; pinsusp's spring "
        f"leg is two bodies of {opts.link_mass:g} kg each (--link-mass), point masses at "
        "pinsusp's default places (docs/model.md, Eqs. 4.20-4.21)",
        *wheel_notes,
        "inertias: the Trailing Arm's in its own frame (x along TA_O - TA_I, z along "
        "(TA_O - TA_S) x (TA_I - TA_S)), the Spindle's in the spindle frame: rotated to ISO "
        "axes, I = R J R^T",
    ]
    return Corner(
        kind=semi_trailing_arm.TOPOLOGY.name,
        hardpoints={"inner_pivot": ti, "outer_pivot": to, "spring_top": sc, "spring_lower": sa},
        axes={},
        spring={"stiffness": k, "free_length": l0, "dead_length": 0.0}
        | ({"damping": law["c_spring"]} if law["c_spring"] else {}),
        bodies={
            "arm": arm,
            "wheel": wheel_body,
            "spring_leg_upper": None,
            "spring_leg_lower": None,
        },
        masses={"spring_leg_upper": opts.link_mass, "spring_leg_lower": opts.link_mass},
        notes=notes,
        damper={
            "top": hc,
            "bottom": ha,
            "damping": c,
            "between": "chassis to arm",
            "parts": ("chassis", "arm"),
        },
        origin_why="the Trailing Arm's Location Chassis Inner (TA_I), on Chrono's revolute "
        "axis (Chrono's joint frame sits at the TA_O - TA_I midpoint: the same hinge)",
    )
