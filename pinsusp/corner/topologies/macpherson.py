"""The MacPherson strut (``kind = "macpherson"``) as a topology description.

The knuckle hangs on the lower arm's ball joint and slides on the strut, whose
tube turns about the strut-top mount; the tie rod joins the rack to the
steering arm.  The strut axis (the kingpin axis of the report's model) is the
line from ``lower_ball_joint`` to ``strut_top``, fixed in the knuckle.
"""

from __future__ import annotations

from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology

__all__ = ["TOPOLOGY"]

TOPOLOGY = Topology(
    name="macpherson",
    parts=(
        Part("chassis", (), "the car body: every mount, the travel reference"),
        Part("lower_arm", ("lower_arm",), "the lower control arm"),
        Part("strut_tube", ("strut_tube",), "the strut's upper part, turning in the top mount"),
        Part("knuckle", ("knuckle", "wheel"), "the wheel carrier with the strut body and wheel"),
        Part("rack", (), "the steering rack"),
        Part("tie_rod", ("tie_rod",), "the tie rod"),
    ),
    hardpoints=(
        Hardpoint("lower_arm_pivot", "chassis", "a point on the lower-arm hinge axis"),
        Hardpoint("lower_ball_joint", "lower_arm", "the ball joint, pressed into the arm"),
        Hardpoint("strut_top", "chassis", "the strut-top mount in the tower"),
        Hardpoint("tie_rod_inner", "rack", "the inner tie-rod joint at the rack's end"),
        Hardpoint("tie_rod_outer", "knuckle", "the tie-rod end's taper in the steering arm"),
        Hardpoint("steering_arm_root", "knuckle", "visual: the steering arm on the kingpin"),
        Hardpoint("spindle_root", "knuckle", "visual: the spindle on the kingpin"),
        Hardpoint("wheel.centre", "knuckle", "the wheel centre"),
        Hardpoint("wheel.contact_point", "knuckle", "the wheel's lowest point (design pose)"),
        Hardpoint("wheel.travel_reference", "chassis", "the point wheel travel is measured from"),
        Hardpoint("lower_arm_front", "chassis", "front lower-arm bushing (bushed files)"),
        Hardpoint("lower_arm_rear", "chassis", "rear lower-arm bushing (bushed files)"),
    ),
    joints=(
        Joint(
            "lower_arm_hinge",
            "hinge",
            ("chassis", "lower_arm"),
            "lower_arm_pivot",
            Axis(key="lower_arm_hinge"),
        ),
        Joint("lower_ball_joint", "ball", ("lower_arm", "knuckle"), "lower_ball_joint"),
        Joint("strut_mount", "ball", ("chassis", "strut_tube"), "strut_top"),
        Joint(
            "strut_slide",
            "prismatic",
            ("strut_tube", "knuckle"),
            "strut_top",
            Axis(through=("lower_ball_joint", "strut_top")),
        ),
        Joint("rack", "slider", ("chassis", "rack"), "tie_rod_inner", Axis(key="rack")),
        Joint(
            "tie_rod_inner",
            "universal",
            ("rack", "tie_rod"),
            "tie_rod_inner",
            Axis(vector=(0.0, 0.0, 1.0)),
            toward="tie_rod_outer",
        ),
        Joint("tie_rod_outer", "ball", ("tie_rod", "knuckle"), "tie_rod_outer"),
    ),
    wheel_carrier="knuckle",
    toe_link=("tie_rod", "tie_rod_outer"),
)
