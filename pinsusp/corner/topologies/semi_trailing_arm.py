"""The semi-trailing arm (``kind = "semi_trailing_arm"``) as a topology description.

One arm turns on the chassis about a skewed hinge axis, the line through its two
chassis pivots (``inner_pivot``, the model's origin ``o1``, and ``outer_pivot``);
the wheel carrier is the arm itself (the hub is rigidly on it), so the arm makes
no loop and there is no kingpin and no rack: the corner does not steer.  The
spring leg is the double wishbone's: a universal joint at ``spring_top`` on the
chassis, a slide, a ball joint at ``spring_lower`` on the arm (the one loop cut);
it carries the spring and damper and constrains nothing.  Mobility 1: the wheel
travel.  A bushed file frees the hinge with two bushings on its axis, at the two
pivots (``[bushings.inner_pivot]``, ``[bushings.outer_pivot]``), as an A-arm's.

Internal names: the file keys themselves, except ``inner_pivot`` (``o1``) and the
wheel's ``p8``/``wheel_centre``.
"""

from __future__ import annotations

from pinsusp.corner.topologies import blocks
from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology, Visual

__all__ = ["TOPOLOGY"]

_LEG = blocks.spring_leg("arm", "spring_top", "spring_lower", where=" on the arm")

TOPOLOGY = Topology(
    name="semi_trailing_arm",
    parts=(
        blocks.chassis(
            *(blocks.mount_frame(p, 0.03) for p in ("o1", "outer_pivot", "spring_top")),
            role="the car body: the arm's pivots, the spring top, the travel reference",
        ),
        Part(
            "arm", ("arm", "wheel"), "the semi-trailing arm with the hub and the wheel",
            frames=(
                blocks.ball_frame("spring_lower", "spring_lower", 0.025),
                *blocks.point_frames("p8"),
            ),
            visuals=(
                Visual("arm_inner", "segment", ("o1", "wheel_centre"), "lower_arm", 0.022),
                Visual("arm_outer", "segment", ("outer_pivot", "wheel_centre"), "lower_arm",
                       0.022),
                Visual("arm_hinge", "segment", ("o1", "outer_pivot"), "lower_arm", 0.018),
            ),
        ),
        *_LEG.parts,
    ),
    hardpoints=(
        Hardpoint("inner_pivot", "chassis", "the arm's inner chassis pivot, on the hinge axis",
                  "o1"),
        Hardpoint("outer_pivot", "chassis", "the arm's outer chassis pivot, on the hinge axis",
                  "outer_pivot"),
        *_LEG.hardpoints,
        *blocks.wheel_hardpoints("arm"),
    ),
    joints=(
        Joint(
            "arm_hinge", "hinge", ("chassis", "arm"), "inner_pivot",
            Axis(through=("inner_pivot", "outer_pivot")),
            coordinates=("arm_theta",), axes=("arm",), mount="arm",
        ),
        *_LEG.joints,
    ),
    wheel_carrier="arm",
    toe_link=None,
    axis_keys=(),
    geometry_points=("o1", "outer_pivot", "spring_top", "spring_lower", "p8", "wheel_centre"),
    body_names=("arm", "wheel", "spring_leg_upper", "spring_leg_lower"),
    bushing_mounts=(("inner_pivot", "arm"), ("outer_pivot", "arm")),
    kingpin_top="",
    **blocks.spring_leg_fields("spring_top", "spring_lower"),
    chain_parent="chassis",
    coil_radius=0.05,
)  # fmt: skip
