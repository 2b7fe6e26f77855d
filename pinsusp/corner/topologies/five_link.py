"""The five-link corner (``kind = "five_link"``) as a topology description.

The upright (the wheel carrier) is held by five links with a ball joint at each
end: four to the chassis (lower front, lower rear, upper front, upper rear) and
the tie rod (toe link) to the rack; no link is an A-arm and there is no
kingpin (the steering axis of such a corner is a virtual one, the
instantaneous screw axis of the upright under rack travel).  The spring leg is
the double wishbone's: a universal joint at ``spring_top`` on the chassis, a
slide, a ball joint at ``spring_lower`` on the lower rear link (the spring
link); it carries the spring and damper and constrains nothing.

Model tree (joint types as :mod:`pinsusp.corner.topologies.description`):
chassis -universal- lower rear link -ball- upright, the ball a 3-revolute chain
spinning about the vertical (without a kingpin the upright's large rotation is
its steer; :func:`pinsusp.corner.assembly.assemble_linkage`); each other chassis
link hangs from the chassis by a universal joint (2 DOF: the link's spin about
its own line stays out of the mobility) and is cut at its ball joint on the
upright; the tie rod hangs from the rack by a universal joint and is cut at the
upright; the spring leg's lower ball joint is cut on the spring link.  Mobility
2: the rack travel and the wheel travel, as the report's corners.

Bushings (a bushed file's ``[bushings.<link>_inner]``): each chassis link's
universal joint becomes three translations before its two revolutes; a link's spin
stays locked (a coordinate for it would move no mass), so each bushed end adds 3
to the mobility.  The tie rod's inner joint is on the rack: bushable
(``[bushings.tie_rod_inner]``) only when the file gives the rack a mass (``[bodies.rack]``).

On a rear corner the rack stands for the toe link's chassis mount: rack travel
0 is the car as built, other values a rear-steer (or toe-adjustment) input.

Internal names: the file keys themselves, except ``lower_rear_inner`` (``o1``,
the model's origin in every topology), the tie rod's ``p5``/``p4`` and the
wheel's ``p8``/``wheel_centre``.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Hardpoint, Joint, Part, Topology, Visual

__all__ = ["LINKS", "TOPOLOGY"]

#: The four chassis links: (part, inner hardpoint, outer hardpoint, colour); the first
#: (the spring link) reaches the upright in the model's tree.
LINKS = (
    ("lower_rear_link", "lower_rear_inner", "lower_rear_outer", "lower_arm"),
    ("lower_front_link", "lower_front_inner", "lower_front_outer", "lower_arm"),
    ("upper_front_link", "upper_front_inner", "upper_front_outer", "upper_arm"),
    ("upper_rear_link", "upper_rear_inner", "upper_rear_outer", "upper_arm"),
)
_TREE_LINK = LINKS[0][0]


def _symbol(key: str) -> str:
    """The internal name of a link hardpoint: the file key (``o1`` for the origin)."""
    return "o1" if key == "lower_rear_inner" else key


def _link_joints(part: str, inner: str, outer: str, _colour: str) -> tuple[Joint, Joint]:
    """A two-ball link: a universal joint on the chassis, a ball joint on the upright."""
    universal = Joint(
        inner, "universal", ("chassis", part), inner, blocks.Z, toward=outer,
        coordinates=(f"{part}_1", f"{part}_2"), axes=(f"{part}_1", f"{part}_2"), mount=part,
    )  # fmt: skip
    if part != _TREE_LINK:
        return universal, Joint(outer, "ball", (part, "upright"), outer)
    chain = ("upright_tilt_a", "upright_tilt_b", "upright_spin")
    return universal, Joint(outer, "ball", (part, "upright"), outer, coordinates=chain, axes=chain)


def _link_hardpoints(part: str, inner: str, outer: str, _colour: str):
    what = part.replace("_", " ")
    return (
        Hardpoint(inner, "chassis", f"the {what}'s chassis ball joint", _symbol(inner)),
        Hardpoint(outer, "upright", f"the {what}'s ball joint on the upright", outer),
    )


def _link_part(part: str, inner: str, outer: str, colour: str) -> Part:
    """A link's part: on the spring link the spring leg's ball, on the others the cut's frame."""
    if part == _TREE_LINK:
        frames = (blocks.ball_frame("spring_lower", "spring_lower", 0.025),)
    else:
        frames = (blocks.cut_frame(part, outer),)
    return Part(
        part, (part,), f"the {part.replace('_', ' ')}",
        frames=frames,
        visuals=(Visual(part, "segment", (_symbol(inner), outer), colour, 0.015),
                 Visual(f"{outer}_ball", "ball", (outer,), radius=0.022)),
    )  # fmt: skip


_UPRIGHT_FRAMES = ("lower_rear_outer", "lower_front_outer", "upper_front_outer",
                   "upper_rear_outer", "p4", "p8")  # fmt: skip
_STEER = blocks.rack_and_tie_rod(
    "upright", rack_role="the steering rack (on a rear corner: the toe link's mount)", mount="",
    inner_mount="tie_rod_inner",
    role="the tie rod (toe link)", ball=0.02, outer_role="the tie rod's ball joint on the upright",
)  # fmt: skip
_LEG = blocks.spring_leg(_TREE_LINK, "spring_top", "spring_lower", where=", spring link")

TOPOLOGY = Topology(
    name="five_link",
    parts=(
        blocks.chassis(*(blocks.mount_frame(_symbol(inner), 0.025) for _, inner, _, _ in LINKS),
                blocks.mount_frame("spring_top", 0.03)),
        *(_link_part(*link) for link in LINKS),
        Part(
            "upright", ("upright", "wheel"), "the upright (wheel carrier) with the wheel",
            frames=blocks.point_frames(*_UPRIGHT_FRAMES),
            visuals=(
                Visual("upright", "segment", ("lower_rear_outer", "upper_rear_outer"), "knuckle",
                       0.025),
                Visual("upright_front", "segment", ("lower_front_outer", "upper_front_outer"),
                       "knuckle", 0.025),
                Visual("steering_arm", "segment", ("lower_rear_outer", "p4"), "steering_arm",
                       0.014),
            ),
        ),
        *_STEER.parts,
        *_LEG.parts,
    ),
    hardpoints=(
        *(h for link in LINKS for h in _link_hardpoints(*link)),
        *_LEG.hardpoints,
        *_STEER.hardpoints,
        *blocks.wheel_hardpoints("upright"),
    ),
    joints=(
        *(j for link in LINKS for j in _link_joints(*link)),
        *_STEER.joints,
        *_LEG.joints,
    ),
    wheel_carrier="upright",
    toe_link=("tie_rod", "tie_rod_outer"),
    axis_keys=("rack",),
    geometry_points=(
        "o1", "lower_rear_outer", "lower_front_inner", "lower_front_outer",
        "upper_front_inner", "upper_front_outer", "upper_rear_inner", "upper_rear_outer",
        "spring_top", "spring_lower", "p4", "p5", "p8", "wheel_centre",
    ),
    body_names=(
        "lower_rear_link", "lower_front_link", "upper_front_link", "upper_rear_link",
        "upright", "wheel", "tie_rod", "spring_leg_upper", "spring_leg_lower",
    ),
    bushing_mounts=(
        *((inner, part) for part, inner, _, _ in LINKS),
        ("tie_rod_inner", "tie_rod_inner"),  # on the rack: only with [bodies.rack]
    ),
    kingpin_top="",
    **blocks.spring_leg_fields("spring_top", "spring_lower"),
    damper_parts=("chassis", "lower_rear_link"),
    chain_parent="lower_rear_link",
    coil_radius=0.045,
)  # fmt: skip
