"""The pushrod (or pullrod) double wishbone with a rocker (``kind = "pushrod_rocker"``).

The Formula Student double wishbone: the knuckle, the two arms, the rack and the
tie rod are the double wishbone's, but the spring and damper do not act on an arm.
A **rocker** (bell crank) turns on the chassis about the line through its two
pivots (``rocker_pivot``, ``rocker_pivot_rear``: a hinge ``Axis(through=...)``);
the **pushrod**, a two-ball link, joins the wheel-side arm (:data:`ROD_ARM`: the
lower arm for a pushrod; a pullrod is the same description on the upper arm,
:func:`rocker_topology`, :mod:`~pinsusp.corner.topologies.pullrod_rocker`)
at ``pushrod_outer`` to the rocker at ``pushrod_inner`` (a universal joint on the
arm, axes longitudinal then perpendicular to it and the rod, and a ball cut on
the rocker, as the builder does for tie rods: the rod's spin stays out of the
mobility); the coil-over (the double wishbone's spring leg: a universal joint at
``spring_top`` on the chassis, a slide, a ball cut at ``spring_lower`` on the
rocker) carries the spring and damper from the rocker to the chassis and
constrains nothing.  The wheel travel turns the rocker through the pushrod; the
rocker's angle sets the coil-over's length (the installation ratio is
``motion_ratio`` of kc, d(spring length)/d(wheel travel), read through both).

Model tree: the double wishbone's (the knuckle on the lower ball joint's 3-revolute
chain, the upper ball joint and the outer tie-rod joint cut), plus the pushrod (a
universal joint on the arm, cut at the rocker), the rocker (a hinge on the
chassis) and the coil-over (cut at the rocker).  nv 14, four ball cuts (12 rows):
mobility 2, the rack travel and the wheel travel.  No report coordinates (the
report has no rocker).

Internal names: the double wishbone's (``o1`` .. ``p8``) for the points it shares
with it, the file keys for the others.  :func:`rocker_topology` makes the description
from two data: the rod's name (``pushrod``: the part, its ``[bodies]`` key, its
hardpoints ``<rod>_outer`` / ``<rod>_inner`` and its joint coordinates) and the arm
carrying its outer end; :data:`TOPOLOGY` is the pushrod's.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology, Visual

__all__ = ["ROD_ARM", "TOPOLOGY", "rocker_topology"]

#: The arm the pushrod's outer end is on (a pullrod: ``upper_arm``).
ROD_ARM = "lower_arm"

_X = Axis(vector=(1.0, 0.0, 0.0))
# Bushable: the rocker pivot (two bushings on its axis, at its two pivot points) and the inner
# tie-rod joint on the rack (only with [bodies.rack]); the arms' chassis joints are rod ends
# and spherical bearings (ideal).
_LOWER = blocks.arm_hinge("lower_arm", "o1", "lower_arm_theta")
_UPPER = blocks.arm_hinge("upper_arm", "o2", "upper_arm_psi")
_STEER = blocks.rack_and_tie_rod("knuckle", mount="", inner_mount="tie_rod_inner")
_LEG = blocks.spring_leg("rocker", "spring_top", "spring_lower", where=", rocker", radius=0.02)
_ARM_BALLS = {
    "lower_arm": blocks.ball_frame("lower_arm_p1", "p1", 0.02),
    "upper_arm": blocks.ball_frame("upper_arm_p2", "p2", 0.018),
}
_PIVOTS = {"lower_arm": "o1", "upper_arm": "o2"}


def _arm(name: str, tip: str, colour: str, role: str, rod: str, rod_arm: str) -> Part:
    """A wishbone from its pivot to its ball joint; the rod arm also carries the rod's end."""
    end = blocks.ball_frame(f"{rod}_outer", f"{rod}_outer", 0.012)
    frames = (_ARM_BALLS[name], end) if name == rod_arm else (_ARM_BALLS[name],)
    visual = Visual(name, "segment", (_PIVOTS[name], tip), colour, 0.012)
    return Part(name, (name,), role, frames=frames, visuals=(visual,))


def rocker_topology(name: str, *, rod: str = "pushrod", rod_arm: str = ROD_ARM) -> Topology:
    """The double wishbone with a rod from ``rod_arm`` to a rocker and the coil-over on it.

    Args:
        name: the kind (``pushrod_rocker``, ``pullrod_rocker``).
        rod: the rod's part name, and the stem of its hardpoints (``<rod>_outer`` on the
            arm, ``<rod>_inner`` on the rocker) and joint coordinates.
        rod_arm: the arm carrying the rod's outer end (``lower_arm`` or ``upper_arm``).
    """
    outer, inner = f"{rod}_outer", f"{rod}_inner"
    return Topology(
    name=name,
    parts=(
        blocks.chassis(
            blocks.hinge_frame("o1", "lower_arm", 0.018, 0.1),
            blocks.hinge_frame("o2", "upper_arm", 0.015, 0.08),
            blocks.hinge_frame("rocker_pivot", "rocker", 0.015, 0.05),
            blocks.mount_frame("rocker_pivot_rear", 0.01),
            blocks.mount_frame("spring_top", 0.015),
            role="the car body (the monocoque or frame): every mount, the travel reference",
        ),
        _arm("lower_arm", "p1", "lower_arm", "the lower wishbone", rod, rod_arm),
        _arm("upper_arm", "p2", "upper_arm", "the upper wishbone", rod, rod_arm),
        Part(
            "knuckle", ("knuckle", "wheel"), "the upright with the wheel",
            frames=blocks.point_frames("p1", "p2", "p3", "p4", "p6", "p8"),
            visuals=(
                Visual("knuckle", "segment", ("p1", "p2"), "knuckle", 0.02),
                Visual("steering_arm", "segment", ("p3", "p4"), "steering_arm", 0.01),
                Visual("spindle", "segment", ("p6", "wheel_centre"), "knuckle", 0.015),
            ),
        ),
        Part(
            rod, (rod,), f"the {rod}: {rod_arm.replace('_', ' ')} to rocker",
            visuals=(Visual(rod, "segment", (outer, inner), "tie_rod", 0.008),),
        ),
        Part(
            "rocker", ("rocker",), "the rocker (bell crank) on its chassis axis",
            frames=(blocks.ball_frame(inner, inner, 0.012),
                    blocks.ball_frame("spring_lower", "spring_lower", 0.012)),
            visuals=(
                Visual("rocker_push", "segment", ("rocker_pivot", inner), "steering_arm", 0.01),
                Visual("rocker_spring", "segment", ("rocker_pivot", "spring_lower"),
                       "steering_arm", 0.01),
            ),
        ),
        *_STEER.parts,
        *_LEG.parts,
    ),
    hardpoints=(
        *_LOWER.hardpoints,
        Hardpoint("lower_ball_joint", "lower_arm", "the lower ball joint, in the lower arm", "p1"),
        *_UPPER.hardpoints,
        Hardpoint("upper_ball_joint", "upper_arm", "the upper ball joint, in the upper arm", "p2"),
        Hardpoint(outer, rod_arm, f"the {rod}'s ball joint on the wheel-side arm", outer),
        Hardpoint(inner, "rocker", f"the {rod}'s ball joint on the rocker", inner),
        Hardpoint("rocker_pivot", "chassis", "the rocker's pivot on the chassis (its hinge line)",
                  "rocker_pivot"),
        Hardpoint("rocker_pivot_rear", "chassis", "a second point on the rocker's hinge line",
                  "rocker_pivot_rear"),
        *_LEG.hardpoints,
        *_STEER.hardpoints,
        *blocks.kingpin_visual_hardpoints(),
        *blocks.wheel_hardpoints("knuckle"),
    ),
    joints=(
        *_LOWER.joints,
        *_UPPER.joints,
        *blocks.wishbone_knuckle_joints(),
        *_STEER.joints,
        Joint(
            outer, "universal", (rod_arm, rod), outer, _X,
            toward=inner, coordinates=(f"{rod}_1", f"{rod}_2"), axes=(f"{rod}_1", f"{rod}_2"),
        ),
        Joint(
            "rocker_hinge", "hinge", ("chassis", "rocker"), "rocker_pivot",
            Axis(through=("rocker_pivot", "rocker_pivot_rear")),
            coordinates=("rocker_theta",), axes=("rocker",), mount="rocker",
        ),
        Joint(inner, "ball", (rod, "rocker"), inner),
        *_LEG.joints,
    ),
    wheel_carrier="knuckle",
    toe_link=("tie_rod", "tie_rod_outer"),
    axis_keys=("lower_arm_hinge", "rack", "upper_arm_hinge", "upper_arm_reference"),
    geometry_points=(
        "o1", "o2", "p1", "p2", "p3", "p4", "p5", "p6", "p8", "wheel_centre",
        outer, inner, "rocker_pivot", "rocker_pivot_rear",
        "spring_top", "spring_lower",
    ),
    body_names=(
        "lower_arm", "upper_arm", "knuckle", "wheel", "tie_rod", rod, "rocker",
        "spring_leg_upper", "spring_leg_lower",
    ),
    bushing_mounts=(
        ("rocker_pivot", "rocker"),
        ("rocker_pivot_rear", "rocker"),
        ("tie_rod_inner", "tie_rod_inner"),  # on the rack: only with [bodies.rack]
    ),
    kingpin_top="p2",
    **blocks.spring_leg_fields("spring_top", "spring_lower"),
    damper_parts=("chassis", "rocker"),
    chain_parent="lower_arm",
    coil_radius=0.025,
    )  # fmt: skip


TOPOLOGY = rocker_topology("pushrod_rocker")
