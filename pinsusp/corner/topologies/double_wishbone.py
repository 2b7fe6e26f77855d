"""The double wishbone (``kind = "double_wishbone"``) as a topology description.

The knuckle hangs on two ball joints, one on each arm (each arm a hinge on the
chassis); the kingpin axis runs from ``lower_ball_joint`` to
``upper_ball_joint``.  The spring leg turns about ``spring_top`` (a universal
joint), its lower part slides in it and ends in a ball joint on the lower arm;
it carries the spring and damper and constrains nothing.  The tie rod joins the
rack to the steering arm.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Hardpoint, Part, Topology, Visual

__all__ = ["TOPOLOGY"]

_LOWER = blocks.arm_hinge("lower_arm", "o1", "lower_arm_theta", mount="lower_arm")
_UPPER = blocks.arm_hinge("upper_arm", "o2", "upper_arm_psi", mount="upper_arm")
_STEER = blocks.rack_and_tie_rod("knuckle", inner_mount="tie_rod_inner")
_LEG = blocks.spring_leg("lower_arm", "o3", "p7", where=", lower arm", radius=0.032)

TOPOLOGY = Topology(
    name="double_wishbone",
    parts=(
        blocks.chassis(
            blocks.hinge_frame("o1", "lower_arm", 0.025, 0.12),
            blocks.hinge_frame("o2", "upper_arm", 0.02, 0.1),
            blocks.mount_frame("o3", 0.03),
        ),
        Part(
            "lower_arm", ("lower_arm",), "the lower wishbone",
            frames=(blocks.ball_frame("lower_arm_p1", "p1", 0.03),
                    blocks.ball_frame("p7", "p7", 0.025)),
            visuals=(Visual("lower_arm", "segment", ("o1", "p1"), "lower_arm", 0.018),),
        ),
        Part(
            "upper_arm", ("upper_arm",), "the upper wishbone",
            frames=(blocks.ball_frame("upper_arm_p2", "p2", 0.025),),
            visuals=(Visual("upper_arm", "segment", ("o2", "p2"), "upper_arm", 0.015),),
        ),
        Part(
            "knuckle", ("knuckle", "wheel"), "the upright with the wheel",
            frames=blocks.point_frames("p1", "p2", "p3", "p4", "p6", "p8"),
            visuals=(
                Visual("knuckle", "segment", ("p1", "p2"), "knuckle", 0.028),
                Visual("steering_arm", "segment", ("p3", "p4"), "steering_arm", 0.014),
                Visual("spindle", "segment", ("p6", "wheel_centre"), "knuckle", 0.02),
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
        *_LEG.hardpoints,
        *_STEER.hardpoints,
        *blocks.kingpin_visual_hardpoints(),
        *blocks.wheel_hardpoints("knuckle"),
        *blocks.bushing_hardpoints("lower_arm"),
        *blocks.bushing_hardpoints("upper_arm"),
    ),
    joints=(
        *_LOWER.joints,
        *_UPPER.joints,
        *blocks.wishbone_knuckle_joints(),
        *_STEER.joints,
        *_LEG.joints,
    ),
    wheel_carrier="knuckle",
    toe_link=("tie_rod", "tie_rod_outer"),
    axis_keys=("lower_arm_hinge", "rack", "upper_arm_hinge", "upper_arm_reference"),
    geometry_points=(
        "o1", "o2", "o3", "p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8", "wheel_centre",
    ),
    body_names=(
        "lower_arm", "upper_arm", "knuckle", "wheel", "tie_rod",
        "spring_leg_upper", "spring_leg_lower",
    ),
    bushing_points=("lower_arm_front", "lower_arm_rear", "upper_arm_front", "upper_arm_rear"),
    bushing_mounts=(
        ("lower_arm_front", "lower_arm"),
        ("lower_arm_rear", "lower_arm"),
        ("upper_arm_front", "upper_arm"),
        ("upper_arm_rear", "upper_arm"),
        ("rack", "rack"),
        ("tie_rod_inner", "tie_rod_inner"),  # on the rack: only with [bodies.rack]
    ),
    kingpin_top="p2",
    **blocks.spring_leg_fields("o3", "p7"),
    damper_parts=("chassis", "lower_arm"),
    chain_parent="lower_arm",
    coil_radius=0.05,
    tree_order=(
        "lower_arm_hinge", "lower_ball_joint", "upper_arm_hinge", "spring_mount",
        "spring_slide", "rack", "tie_rod_inner",
    ),
)  # fmt: skip
