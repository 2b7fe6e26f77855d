"""The multi-link corner of Chrono's ``MultiLink`` template (``kind = "multi_link"``).

The upright (the wheel carrier) is held by an upper A-arm (a hinge on the
chassis about ``axes.upper_arm_hinge`` through ``upper_arm_pivot``, a ball joint
at ``upper_ball_joint``), two single links with a universal joint at the chassis
and a ball joint at the upright (the lateral link and the trailing link; each
universal's two cross axes are file directions: ``axes.<link>_axis_chassis``
fixed in the chassis, ``axes.<link>_axis_link`` fixed in the link, as Chrono's
``ChLinkUniversal`` holds them) and the tie rod (toe link: a universal joint on
the chassis, a ball joint on the upright).  There is no rack: the corner does
not steer (Chrono's generic multi-link is a rear suspension, its tie rod a
distance constraint to the chassis).  No kingpin either: K&C reads the virtual
one.  The spring leg is the double wishbone's, on the trailing link: a universal
joint at ``spring_top`` on the chassis, a slide, a ball joint at
``spring_lower`` on the trailing link; it carries the spring and constrains
nothing.  Chrono's shock is on another line: a file's ``[damper]`` between the
chassis and the trailing link (:attr:`Topology.damper_parts`).

The universal joints matter for the trailing link only: its spin about its own
line is fixed by its universal joint and carries ``spring_lower`` (off the
link's line), so the spring's length depends on both cross axes.  For the
upright, a link with a universal joint at the chassis and a ball joint at the
upright keeps one distance, inner to outer point.

Model tree (joint types as :mod:`pinsusp.corner.topologies.description`):
chassis -universal- trailing link -ball- upright, the ball a 3-revolute chain
spinning about the vertical; the upper arm (hinge), the lateral link and the tie
rod (universal joints) hang from the chassis and are cut at their ball joints on
the upright; the spring leg's lower ball joint is cut on the trailing link.
13 tree coordinates, four ball cuts (12 rows): mobility 1, the wheel travel.

Bushings (a bushed file): the upper arm's hinge as an A-arm's (two bushings on its
axis, ``upper_arm_front`` / ``upper_arm_rear``), each single link's and the tie
rod's chassis universal joint (``trailing_inner``, ``lateral_inner``,
``tie_rod_inner``: three translations before the two revolutes, the third rotation
locked as the ideal universal's).

Internal names: the file keys themselves, except ``upper_arm_pivot`` (``o1``,
the model's origin in every topology), the tie rod's ``p5``/``p4`` and the
wheel's ``p8``/``wheel_centre``.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology, Visual

__all__ = ["LINKS", "TOPOLOGY"]

#: The two single links: (part, file prefix); the trailing link (the spring link)
#: reaches the upright in the model's tree.
LINKS = (("trailing_link", "trailing"), ("lateral_link", "lateral"))

_CHAIN = ("upright_tilt_a", "upright_tilt_b", "upright_spin")


def _link_joints(part: str, prefix: str) -> tuple[Joint, Joint]:
    """A single link: a universal joint on the chassis (both file axes), a ball on the upright."""
    inner, outer = f"{prefix}_inner", f"{prefix}_outer"
    universal = Joint(
        inner, "universal", ("chassis", part), inner, Axis(key=f"{prefix}_axis_chassis"),
        toward=outer, second=Axis(key=f"{prefix}_axis_link"),
        coordinates=(f"{part}_1", f"{part}_2"), axes=(f"{part}_1", f"{part}_2"), mount=part,
    )  # fmt: skip
    if part == LINKS[0][0]:
        ball = Joint(outer, "ball", (part, "upright"), outer, coordinates=_CHAIN, axes=_CHAIN)
    else:
        ball = Joint(outer, "ball", (part, "upright"), outer, cut=True)
    return universal, ball


def _link_part(part: str, prefix: str) -> Part:
    """A link's part: on the trailing link the spring leg's ball, on the lateral the cut's frame."""
    inner, outer = f"{prefix}_inner", f"{prefix}_outer"
    if part == LINKS[0][0]:
        frames = (blocks.ball_frame("spring_lower", "spring_lower", 0.025),)
        extra = (Visual("trailing_link_spring", "segment", (inner, "spring_lower"), "lower_arm",
                        0.02),)  # fmt: skip
    else:
        frames, extra = (blocks.cut_frame(part, outer),), ()
    return Part(
        part, (part,), f"the {part.replace('_', ' ')}",
        frames=frames,
        visuals=(Visual(part, "segment", (inner, outer), "lower_arm", 0.02),
                 Visual(f"{outer}_ball", "ball", (outer,), radius=0.022), *extra),
    )  # fmt: skip


_UPPER = blocks.arm_hinge("upper_arm", "o1", "upper_arm_theta", mount="upper_arm")
_TIE = blocks.tie_rod(
    "upright", parent="chassis", role="the tie rod (toe link)", ball=0.02,
    inner_role="the tie rod's universal joint, chassis",
    outer_role="the tie rod's ball joint on the upright",
)  # fmt: skip
_LEG = blocks.spring_leg(LINKS[0][0], "spring_top", "spring_lower", where=", trailing link")


TOPOLOGY = Topology(
    name="multi_link",
    parts=(
        blocks.chassis(
            blocks.hinge_frame("o1", "upper_arm", 0.02, 0.1),
            *(blocks.mount_frame(p, 0.025)
              for p in ("trailing_inner", "lateral_inner", "p5", "spring_top")),
        ),
        Part(
            "upper_arm", ("upper_arm",), "the upper A-arm",
            frames=(blocks.ball_frame("upper_arm_upper_ball_joint", "upper_ball_joint", 0.022),),
            visuals=(Visual("upper_arm", "segment", ("o1", "upper_ball_joint"), "upper_arm",
                            0.018),),
        ),
        *(_link_part(*link) for link in LINKS),
        Part(
            "upright", ("upright", "wheel"), "the upright (wheel carrier) with the wheel",
            frames=blocks.point_frames(
                "upper_ball_joint", "trailing_outer", "lateral_outer", "p4", "p8"
            ),
            visuals=(
                Visual("upright", "segment", ("trailing_outer", "upper_ball_joint"), "knuckle",
                       0.025),
                Visual("upright_lateral", "segment", ("lateral_outer", "upper_ball_joint"),
                       "knuckle", 0.02),
                Visual("toe_arm", "segment", ("trailing_outer", "p4"), "steering_arm", 0.014),
            ),
        ),
        *_TIE.parts,
        *_LEG.parts,
    ),
    hardpoints=(
        *_UPPER.hardpoints,
        Hardpoint("upper_ball_joint", "upper_arm", "the upper arm's ball joint on the upright",
                  "upper_ball_joint"),
        Hardpoint("trailing_inner", "chassis", "the trailing link's universal joint, chassis",
                  "trailing_inner"),
        Hardpoint("trailing_outer", "upright", "the trailing link's ball joint on the upright",
                  "trailing_outer"),
        Hardpoint("lateral_inner", "chassis", "the lateral link's universal joint, chassis",
                  "lateral_inner"),
        Hardpoint("lateral_outer", "upright", "the lateral link's ball joint on the upright",
                  "lateral_outer"),
        *_TIE.hardpoints,
        *_LEG.hardpoints,
        *blocks.wheel_hardpoints("upright"),
        *blocks.bushing_hardpoints("upper_arm"),
    ),
    joints=(
        *_UPPER.joints,
        *(j for link in LINKS for j in _link_joints(*link)),
        Joint("upper_ball_joint", "ball", ("upper_arm", "upright"), "upper_ball_joint", cut=True),
        *_TIE.joints,
        *_LEG.joints,
    ),
    wheel_carrier="upright",
    toe_link=("tie_rod", "tie_rod_outer"),
    axis_keys=(
        "upper_arm_hinge", "trailing_axis_chassis", "trailing_axis_link",
        "lateral_axis_chassis", "lateral_axis_link",
    ),
    geometry_points=(
        "o1", "upper_ball_joint", "trailing_inner", "trailing_outer", "lateral_inner",
        "lateral_outer", "spring_top", "spring_lower", "p4", "p5", "p8", "wheel_centre",
    ),
    body_names=(
        "upper_arm", "trailing_link", "lateral_link", "upright", "wheel", "tie_rod",
        "spring_leg_upper", "spring_leg_lower",
    ),
    bushing_points=("upper_arm_front", "upper_arm_rear"),
    bushing_mounts=(
        ("upper_arm_front", "upper_arm"),
        ("upper_arm_rear", "upper_arm"),
        ("trailing_inner", "trailing_link"),
        ("lateral_inner", "lateral_link"),
        ("tie_rod_inner", "tie_rod_inner"),
    ),
    kingpin_top="",
    **blocks.spring_leg_fields("spring_top", "spring_lower"),
    damper_parts=("chassis", "trailing_link"),
    chain_parent="trailing_link",
    coil_radius=0.045,
)  # fmt: skip
