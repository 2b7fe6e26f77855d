"""The MacPherson strut (``kind = "macpherson"``) as a topology description.

The knuckle hangs on the lower arm's ball joint and slides on the strut, whose
tube turns about the strut-top mount; the tie rod joins the rack to the
steering arm.  The strut axis (the kingpin axis of the report's model) is the
line from ``lower_ball_joint`` to ``strut_top``, fixed in the knuckle.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology, Visual

__all__ = ["TOPOLOGY"]

_LOWER = blocks.arm_hinge("lower_arm", "o1", "lower_arm_theta", mount="lower_arm")
_STEER = blocks.rack_and_tie_rod("knuckle", inner_mount="tie_rod_inner")

TOPOLOGY = Topology(
    name="macpherson",
    parts=(
        blocks.chassis(blocks.hinge_frame("o1", "lower_arm", 0.025, 0.12),
                       blocks.mount_frame("o2", 0.035)),
        Part(
            "lower_arm", ("lower_arm",), "the lower control arm",
            frames=(blocks.ball_frame("lower_arm_p1", "p1", 0.03),),
            visuals=(Visual("lower_arm", "segment", ("o1", "p1"), "lower_arm", 0.018),),
        ),
        Part(
            "strut_tube", ("strut_tube",), "the strut's upper part, turning in the top mount",
            visuals=(Visual("strut_tube", "line", ("o2",), "strut_tube", 0.035, axis="spring",
                            end=(0.0, 0.0, -0.55)),),
        ),
        Part(
            "knuckle", ("knuckle", "wheel"), "the wheel carrier with the strut body and wheel",
            origin="p1",
            frames=blocks.point_frames("p1", "knuckle_top", "p3", "p4", "p6", "p8"),
            visuals=(
                Visual("knuckle", "segment", ("p1", "knuckle_top"), "knuckle", 0.028),
                Visual("steering_arm", "segment", ("p3", "p4"), "steering_arm", 0.014),
                Visual("spindle", "segment", ("p6", "wheel_centre"), "knuckle", 0.02),
                Visual("strut_rod", "line", ("knuckle_top",), "strut_rod", 0.014, axis="spring",
                       end=(0.0, 0.0, 0.6)),
            ),
        ),
        *_STEER.parts,
    ),
    hardpoints=(
        *_LOWER.hardpoints,
        Hardpoint("lower_ball_joint", "lower_arm", "the ball joint, pressed into the arm", "p1"),
        Hardpoint("strut_top", "chassis", "the strut-top mount in the tower", "o2"),
        *_STEER.hardpoints,
        *blocks.kingpin_visual_hardpoints(),
        *blocks.wheel_hardpoints("knuckle"),
        *blocks.bushing_hardpoints("lower_arm"),
    ),
    joints=(
        *_LOWER.joints,
        Joint("lower_ball_joint", "ball", ("lower_arm", "knuckle"), "lower_ball_joint", cut=True),
        Joint(
            "strut_mount", "ball", ("chassis", "strut_tube"), "strut_top",
            coordinates=("strut_tilt_a", "strut_tilt_b", "strut_spin"),
            axes=("strut_tilt_a", "strut_tilt_b", "strut_spin"), mount="strut_top",
        ),
        Joint(
            "strut_slide", "prismatic", ("strut_tube", "knuckle"), "strut_top",
            Axis(through=("lower_ball_joint", "strut_top")),
            coordinates=("strut_l2",), axes=("strut_slide",),
        ),
        *_STEER.joints,
    ),
    wheel_carrier="knuckle",
    toe_link=("tie_rod", "tie_rod_outer"),
    axis_keys=("lower_arm_hinge", "rack"),
    geometry_points=(
        "o1", "o2", "p1", "knuckle_top", "p3", "p4", "p5", "p6", "p8", "wheel_centre",
    ),
    body_names=("lower_arm", "knuckle", "wheel", "tie_rod", "strut_tube"),
    bushing_points=("lower_arm_front", "lower_arm_rear"),
    bushing_mounts=(
        ("lower_arm_front", "lower_arm"),
        ("lower_arm_rear", "lower_arm"),
        ("strut_top", "strut_top"),
        ("rack", "rack"),
        ("tie_rod_inner", "tie_rod_inner"),  # on the rack: only with [bodies.rack]
    ),
    kingpin_top="o2",
    slide_name="strut",
    spring_joint="strut_l2",
    spring_points=("o2", "p1"),
    spring_sites=("o2", "p1"),
    damper_parts=("chassis", "knuckle"),
    chain_parent="chassis",
    coil_radius=0.06,
)  # fmt: skip
