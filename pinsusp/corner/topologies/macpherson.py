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
        Hardpoint("lower_arm_pivot", "chassis", "a point on the lower-arm hinge axis", "o1"),
        Hardpoint("lower_ball_joint", "lower_arm", "the ball joint, pressed into the arm", "p1"),
        Hardpoint("strut_top", "chassis", "the strut-top mount in the tower", "o2"),
        Hardpoint("tie_rod_inner", "rack", "the inner tie-rod joint at the rack's end", "p5"),
        Hardpoint("tie_rod_outer", "knuckle", "the tie-rod end's taper in the steering arm", "p4"),
        Hardpoint("steering_arm_root", "knuckle", "visual: the steering arm on the kingpin", "p3"),
        Hardpoint("spindle_root", "knuckle", "visual: the spindle on the kingpin", "p6"),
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
    ),
    kingpin_top="o2",
    slide_name="strut",
    spring_joint="strut_l2",
    spring_points=("o2", "p1"),
    spring_sites=("o2", "p1"),
    chain_parent="chassis",
    coil_radius=0.06,
    tree_joints=(
        "lower_arm_theta", "strut_tilt_a", "strut_tilt_b", "strut_spin", "strut_l2",
        "rack_s", "tie_rod_beta", "tie_rod_gamma",
    ),
    cuts=(("p1", ("p1", "lower_arm_p1")), ("p4", ("p4", "tie_rod_p4"))),
)  # fmt: skip
