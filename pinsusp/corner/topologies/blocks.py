"""The building blocks several topology descriptions share, as data.

Each function returns the parts, joints and hardpoints (or the frames) of one
block, in the order a description lists them; a description splices them into
its tuples (``*leg.parts``).  The vocabulary is
:mod:`pinsusp.corner.topologies.description`; nothing here computes.

- :func:`spring_leg`: the spring leg (a universal joint at ``spring_top`` on the
  chassis, a slide, a ball joint at ``spring_lower`` on a link), with the
  :class:`~pinsusp.corner.topologies.description.Topology` fields that name it
  (:func:`spring_leg_fields`).
- :func:`rack`, :func:`tie_rod`, :func:`rack_and_tie_rod`: the steering rack (a
  slider on the chassis) and the tie rod (a universal joint inboard, a ball joint
  on the wheel carrier).
- :func:`mount_frame`, :func:`hinge_frame`, :func:`ball_frame`, :func:`cut_frame`,
  :func:`point_frames`: a part's named frames (with their drawn joint).
- :func:`arm_hinge`: an arm's hinge on the chassis and its pivot hardpoint.
- :func:`chassis`, :func:`wheel_hardpoints`, :func:`bushing_hardpoints`: the
  chassis part and the hardpoints every corner or every bushed arm has.
- :func:`kingpin_visual_hardpoints`, :func:`wishbone_knuckle_joints`: the knuckle's
  drawn roots on the kingpin (p3, p6) and its two ball joints between wishbones.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

from pinsusp.corner.topologies.description import Axis, Frame, Hardpoint, Joint, Part, Visual

__all__ = [
    "Block",
    "Z",
    "arm_hinge",
    "ball_frame",
    "bushing_hardpoints",
    "chassis",
    "cut_frame",
    "hinge_frame",
    "kingpin_visual_hardpoints",
    "mount_frame",
    "pitman_arm",
    "point_frames",
    "rack",
    "rack_and_tie_rod",
    "spring_leg",
    "spring_leg_fields",
    "tie_rod",
    "wheel_hardpoints",
    "wishbone_knuckle_joints",
    "with_pitman_steering",
]

_Y = Axis(vector=(0.0, 1.0, 0.0))
#: The vertical (ISO z): the first axis of the tie rod's and the links' universal joints.
Z = Axis(vector=(0.0, 0.0, 1.0))


class Block(NamedTuple):
    """A block's parts, joints and hardpoints, each in the description's order."""

    parts: tuple[Part, ...] = ()
    joints: tuple[Joint, ...] = ()
    hardpoints: tuple[Hardpoint, ...] = ()


def mount_frame(point: str, radius: float) -> Frame:
    """A chassis mount's frame at internal point ``point``, drawn as a ball."""
    return Frame(point, point, (Visual(f"{point}_mount", "ball", (point,), "mount", radius),))


def hinge_frame(point: str, axis: str, radius: float, length: float) -> Frame:
    """A chassis hinge mount's frame at ``point``, drawn as a cylinder along geometry ``axis``."""
    visual = Visual(f"{point}_hinge", "hinge", (point,), "mount", radius, length, axis=axis)
    return Frame(point, point, (visual,))


def ball_frame(name: str, point: str, radius: float) -> Frame:
    """A ball joint's frame ``name`` at ``point`` on a part, drawn as a ball."""
    return Frame(name, point, (Visual(f"{point}_ball", "ball", (point,), radius=radius),))


def cut_frame(part: str, point: str) -> Frame:
    """The frame ``<part>_<point>`` at ``point`` on ``part``: its side of a loop cut there."""
    return Frame(f"{part}_{point}", point)


def point_frames(*points: str) -> tuple[Frame, ...]:
    """Plain frames named by their internal points (the wheel carrier's)."""
    return tuple(Frame(p, p) for p in points)


def chassis(*frames: Frame, role: str = "the car body: every mount, the travel reference") -> Part:
    """The chassis part (the fixed root) with its mount frames."""
    return Part("chassis", (), role, frames=frames)


def wheel_hardpoints(carrier: str) -> tuple[Hardpoint, ...]:
    """The wheel's points: its centre and contact point on ``carrier``, the travel reference."""
    return (
        Hardpoint("wheel.centre", carrier, "the wheel centre"),
        Hardpoint("wheel.contact_point", carrier, "the wheel's lowest point (design pose)"),
        Hardpoint("wheel.travel_reference", "chassis", "the point wheel travel is measured from"),
    )


def kingpin_visual_hardpoints() -> tuple[Hardpoint, ...]:
    """The knuckle's drawn roots on the kingpin: the steering arm's (p3) and the spindle's (p6)."""
    return (
        Hardpoint("steering_arm_root", "knuckle", "visual: the steering arm on the kingpin", "p3"),
        Hardpoint("spindle_root", "knuckle", "visual: the spindle on the kingpin", "p6"),
    )


def wishbone_knuckle_joints() -> tuple[Joint, ...]:
    """The knuckle between two wishbones: on the lower ball joint's chain, the upper one cut.

    The chain (tilt a, tilt b, spin) carries the knuckle in the tree; the upper ball
    joint closes the loop (the double wishbone's and the pushrod rocker's).
    """
    return (
        Joint(
            "lower_ball_joint", "ball", ("lower_arm", "knuckle"), "lower_ball_joint",
            coordinates=("knuckle_tilt_a", "knuckle_tilt_b", "knuckle_spin"),
            axes=("knuckle_tilt_a", "knuckle_tilt_b", "knuckle_spin"),
        ),
        Joint("upper_ball_joint", "ball", ("upper_arm", "knuckle"), "upper_ball_joint"),
    )  # fmt: skip


def bushing_hardpoints(arm: str) -> tuple[Hardpoint, ...]:
    """The front and rear bushing points of ``arm`` (``lower_arm``), chassis-owned."""
    what = arm.replace("_", "-")
    return tuple(
        Hardpoint(f"{arm}_{end}", "chassis", f"{end} {what} bushing (bushed files)")
        for end in ("front", "rear")
    )


def arm_hinge(arm: str, symbol: str, coordinate: str, *, mount: str = "") -> Block:
    """An arm's hinge on the chassis about ``axes.<arm>_hinge`` through ``<arm>_pivot``.

    Args:
        arm: the arm's part (``lower_arm``); its geometry axis has the same name.
        symbol: the internal name of ``<arm>_pivot`` (``o1``).
        coordinate: the hinge's model coordinate (``lower_arm_theta``).
        mount: the bushing mount that frees it (``""``: never bushed).
    """
    joint = Joint(
        f"{arm}_hinge", "hinge", ("chassis", arm), f"{arm}_pivot", Axis(key=f"{arm}_hinge"),
        coordinates=(coordinate,), axes=(arm,), mount=mount,
    )  # fmt: skip
    what = arm.replace("_", "-")
    pivot = Hardpoint(f"{arm}_pivot", "chassis", f"a point on the {what} hinge axis", symbol)
    return Block((), (joint,), (pivot,))


def spring_leg(link: str, top: str, bottom: str, *, where: str, radius: float = 0.03) -> Block:
    """The spring leg: carries the spring and damper, constrains nothing.

    Its upper part turns about ``spring_top`` on the chassis (a universal joint), its
    lower part slides in it (the slide ``leg_l8``) and ends in a ball joint at
    ``spring_lower`` on ``link`` (which carries the ball's frame and visual).

    Args:
        link: the part the leg's lower ball joint is on.
        top: the internal name of ``spring_top``.
        bottom: the internal name of ``spring_lower``.
        where: the end of the ``spring_lower`` hardpoint's role (``", lower arm"``).
        radius: the drawn upper part's radius (m).
    """
    parts = (
        Part(
            "spring_leg_upper", ("spring_leg_upper",), "the spring leg's upper part",
            visuals=(Visual("spring_leg_upper", "line", (top,), "strut_tube", radius,
                            axis="spring", end=(0.0, 0.0, -0.55)),),
        ),
        Part(
            "spring_leg_lower", ("spring_leg_lower",), "the spring leg's lower part",
            origin=bottom,
            frames=(Frame(f"spring_leg_{bottom}", bottom),),
            visuals=(
                Visual("spring_leg_lower", "line", (bottom,), "strut_rod", 0.018,
                       axis="spring", end=(0.0, 1.0, 0.0)),
                Visual("spring_leg_rod", "line", (bottom,), "strut_rod", 0.012,
                       axis="spring", start=(0.0, 1.0, 0.0), end=(0.0, 1.0, 0.6)),
            ),
        ),
    )  # fmt: skip
    joints = (
        Joint(
            "spring_mount", "universal", ("chassis", "spring_leg_upper"), "spring_top", _Y,
            toward="spring_lower",
            coordinates=("leg_delta1", "leg_delta2"), axes=("leg_1", "leg_2"),
        ),
        Joint(
            "spring_slide", "prismatic", ("spring_leg_upper", "spring_leg_lower"), "spring_top",
            Axis(through=("spring_lower", "spring_top")),
            coordinates=("leg_l8",), axes=("leg_slide",),
        ),
        Joint("spring_lower", "ball", (link, "spring_leg_lower"), "spring_lower"),
    )  # fmt: skip
    hardpoints = (
        Hardpoint("spring_top", "chassis", "the spring-leg top mount", top),
        Hardpoint("spring_lower", link, f"the spring leg's ball joint{where}", bottom),
    )
    return Block(parts, joints, hardpoints)


def spring_leg_fields(top: str, bottom: str) -> dict[str, object]:
    """The :class:`Topology` fields naming the spring leg of :func:`spring_leg`."""
    return {
        "slide_name": "spring leg",
        "spring_joint": "leg_l8",
        "spring_points": (top, bottom),
        "spring_sites": (top, f"spring_leg_{bottom}"),
    }


def rack(*, role: str = "the steering rack", mount: str = "rack") -> Block:
    """The steering rack: a slider on the chassis at ``tie_rod_inner`` (``p5``), driven.

    The part lists no body: a file may give it one of its own name (``[bodies.rack]``, the
    share of the rack's mass this corner carries); without it the rack is massless, as before
    (:func:`pinsusp.corner.hardpoint_file.optional_bodies`).

    Args:
        role: the part's role line.
        mount: the bushing mount of the slider (``""``: never bushed).
    """
    part = Part(
        "rack", (), role,
        frames=(ball_frame("p5", "p5", 0.025),),
        visuals=(Visual("rack", "line", ("p5",), "rack", 0.018, axis="rack",
                        start=(-0.35, 0.0, 0.0)),),
    )  # fmt: skip
    joint = Joint(
        "rack", "slider", ("chassis", "rack"), "tie_rod_inner", Axis(key="rack"),
        coordinates=("rack_s",), axes=("rack",), mount=mount,
    )  # fmt: skip
    return Block((part,), (joint,))


def tie_rod(
    carrier: str,
    *,
    parent: str = "rack",
    role: str = "the tie rod",
    ball: float = 0.022,
    inner_role: str = "the inner tie-rod joint at the rack's end",
    outer_role: str = "the tie-rod end's taper in the steering arm",
    mount: str | None = None,
) -> Block:
    """The tie rod: a universal joint on ``parent`` at ``p5``, a ball on ``carrier`` at ``p4``.

    Args:
        carrier: the wheel carrier (the ball joint's child; owns ``tie_rod_outer``).
        parent: ``rack``, or ``chassis`` for a corner without one (owns ``tie_rod_inner``).
        role: the part's role line.
        ball: the drawn outer ball's radius (m).
        inner_role: the ``tie_rod_inner`` hardpoint's role line.
        outer_role: the ``tie_rod_outer`` hardpoint's role line.
        mount: the bushing mount of the inner universal joint (a bushing between the
            tie rod and its parent at ``tie_rod_inner``; ``""``: never bushed); default
            ``tie_rod_inner`` on the chassis, ``""`` on the rack.  A description may give
            ``tie_rod_inner`` on the rack too (the MacPherson strut's); a file then bushes
            it only when it gives the rack a mass (``[bodies.rack]``): a massless rack
            between the tie rod's bushing and its slider would keep a motion without
            inertia wherever it is not held (a singular mass matrix), so it is refused in
            one line (:mod:`pinsusp.corner.hardpoint_file`).
    """
    if mount is None:
        mount = "tie_rod_inner" if parent == "chassis" else ""
    part = Part(
        "tie_rod", ("tie_rod",), role,
        frames=(ball_frame("tie_rod_p4", "p4", ball),),
        visuals=(Visual("tie_rod", "segment", ("p5", "p4"), "tie_rod", 0.012),),
    )  # fmt: skip
    joints = (
        Joint(
            "tie_rod_inner", "universal", (parent, "tie_rod"), "tie_rod_inner", Z,
            toward="tie_rod_outer",
            coordinates=("tie_rod_beta", "tie_rod_gamma"), axes=("tie_rod_1", "tie_rod_2"),
            mount=mount,
        ),
        Joint("tie_rod_outer", "ball", ("tie_rod", carrier), "tie_rod_outer"),
    )  # fmt: skip
    hardpoints = (
        Hardpoint("tie_rod_inner", parent, inner_role, "p5"),
        Hardpoint("tie_rod_outer", carrier, outer_role, "p4"),
    )
    return Block((part,), joints, hardpoints)


def rack_and_tie_rod(
    carrier: str,
    *,
    rack_role: str = "the steering rack",
    mount: str = "rack",
    inner_mount: str = "",
    **tie: object,
) -> Block:
    """:func:`rack` then :func:`tie_rod` on it (``tie``: :func:`tie_rod`'s keywords).

    ``mount`` is the rack slider's bushing mount, ``inner_mount`` the tie rod's inner joint's
    (``tie_rod_inner``: bushable when a file gives the rack a mass; ``""``: never bushed).
    """
    r, t = rack(role=rack_role, mount=mount), tie_rod(carrier, mount=inner_mount, **tie)
    return Block(r.parts + t.parts, r.joints + t.joints, r.hardpoints + t.hardpoints)


def pitman_arm(*, role: str = "the steering box's Pitman arm") -> Block:
    """A steering box's Pitman arm: a driven hinge on the chassis, its angle the steering input.

    The box's output shaft turns about ``axes.pitman`` through ``pitman_pivot`` (``p9``);
    the arm (massless, as the rack) carries the tie rod's inner joint ``tie_rod_inner``
    (``p5``) at its end.  Its angle (rad, 0 at the design pose) is the driven steering
    coordinate ``pitman_theta``.
    """
    part = Part(
        "pitman_arm", (), role,
        frames=(ball_frame("p5", "p5", 0.022),),
        visuals=(Visual("pitman_arm", "segment", ("p9", "p5"), "steering_arm", 0.016),),
    )  # fmt: skip
    joint = Joint(
        "pitman", "driven_hinge", ("chassis", "pitman_arm"), "pitman_pivot", Axis(key="pitman"),
        coordinates=("pitman_theta",), axes=("pitman",),
    )  # fmt: skip
    pivot = Hardpoint(
        "pitman_pivot", "chassis", "a point on the steering box's output shaft (Pitman arm)", "p9"
    )
    return Block((part,), (joint,), (pivot,))


#: the rack's mounts (its slider's and the tie rod's inner joint on it): a Pitman arm
#: has no mass, so neither can be bushed there (the arm's joint stays rigid)
_RACK_MOUNTS = ("rack", "tie_rod_inner")


def with_pitman_steering(topo, name: str):
    """``topo`` (a rack-steered corner) with its rack replaced by a steering box's Pitman arm.

    The rack part and its slider go; :func:`pitman_arm` comes in their place, the tie rod's
    inner joint ``tie_rod_inner`` moves onto the arm (which owns its tolerance), the file's
    ``[axes] rack`` becomes ``[axes] pitman``, the rack's bushing mounts go (its slider's and
    the tie rod's inner joint's: the arm has no mass); the chassis
    gets the box's frame ``p9``, drawn as a hinge.

    Args:
        topo: the :class:`~pinsusp.corner.topologies.description.Topology` steered by a rack.
        name: the new kind.
    """
    arm = pitman_arm()

    def on_arm(j: Joint) -> Joint:
        if j.name != "tie_rod_inner":
            return j
        return replace(j, parts=("pitman_arm", j.parts[1]), mount="")

    def owner(h: Hardpoint) -> Hardpoint:
        return replace(h, owner="pitman_arm") if h.name == "tie_rod_inner" else h

    parts = tuple(
        replace(p, frames=(*p.frames, hinge_frame("p9", "pitman", 0.03, 0.08)))
        if p.name == "chassis"
        else p
        for p in topo.parts
        if p.name != "rack"
    )
    joints = tuple(on_arm(j) for j in topo.joints if j.type != "slider")
    return replace(
        topo,
        name=name,
        parts=(*parts, *arm.parts),
        hardpoints=(*(owner(h) for h in topo.hardpoints), *arm.hardpoints),
        joints=(*joints, *arm.joints),
        axis_keys=tuple("pitman" if k == "rack" else k for k in topo.axis_keys),
        geometry_points=(*topo.geometry_points, "p9"),
        bushing_mounts=tuple(m for m in topo.bushing_mounts if m[1] not in _RACK_MOUNTS),
        tree_order=tuple("pitman" if j == "rack" else j for j in topo.tree_order),
        steering_input="Pitman arm angle",
        steering_range=(-0.35, 0.35),  # rad: +-20 deg of arm, about +-26 deg of road wheel
    )
