"""The pullrod double wishbone with a rocker (``kind = "pullrod_rocker"``).

The pushrod corner's description (:func:`~pinsusp.corner.topologies.pushrod_rocker.
rocker_topology`) with the rod on the **upper** arm: the **pullrod**, a two-ball link,
runs from ``pullrod_outer`` near the upper ball joint down and inboard to
``pullrod_inner`` on a rocker that turns low on the chassis about the line
``rocker_pivot`` -> ``rocker_pivot_rear``; the coil-over runs from the rocker
(``spring_lower``) to the chassis (``spring_top``).  In bump the upper arm rises and
the rod, in tension, pulls the rocker round, compressing the coil-over.  Everything
else (bodies, joints, cuts, mobility 2, the K&C points) is the pushrod corner's; the
rod's part, ``[bodies]`` key, hardpoints and joint coordinates are named ``pullrod``.
Example: ``models/pullrod_rocker.toml`` (illustrative numbers).
"""

from __future__ import annotations

from pinsusp.corner.topologies.pushrod_rocker import rocker_topology

__all__ = ["TOPOLOGY"]

TOPOLOGY = rocker_topology("pullrod_rocker", rod="pullrod", rod_arm="upper_arm")
