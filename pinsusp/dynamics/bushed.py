"""Free fall of a bushed corner: configuration space from the held static start.

A bushed corner has more coordinates than (s, y): its bushing chains
(:func:`pinsusp.model.held.bushing_coordinates`).  :class:`BushedConfiguration`
is :class:`~pinsusp.dynamics.configuration.PinocchioConfiguration` (Python
loop: the C++ kernel declines models whose mobility is not 2) started at rest
from the held static equilibrium at (s0, y0) (:func:`pinsusp.model.held.held_equilibrium`):
s and y as given, every bushing coordinate at its static deflection for that
pose, the rack mounting commanded to s0.  Its outputs are the report's
coordinates followed by the bushing coordinates (named by their joints).
"""

from __future__ import annotations

import numpy as np

from pinsusp.dynamics.configuration import PinocchioConfiguration
from pinsusp.model.held import bushing_coordinates, commanded, held_equilibrium

__all__ = ["BushedConfiguration", "is_bushed"]


def is_bushed(susp) -> bool:
    """True for a corner with bushings (its mobility exceeds 2)."""
    return bool(susp.geometry.bushings)


class BushedConfiguration(PinocchioConfiguration):
    """Pinocchio configuration space on a bushed corner, from the held static start.

    Args:
        susp: the bushed suspension.
        damper: include the strut/leg and tyre dampers and the bushings' damping.
        s0, y0: rack and wheel travel at t = 0 (m); the bushing coordinates at
            their held static deflection; zero velocity.
        stabilisation: as :class:`PinocchioConfiguration`.

    Attributes:
        held: the held static state at t = 0 (``q``, the multipliers ``mu``).
        bushing_names: the bushing coordinates appended to the report's.
    """

    def __init__(self, susp, *, damper: bool = False, s0: float = 0.05, y0: float = 0.05,
                 stabilisation: str = "projection") -> None:  # fmt: skip
        cmd = commanded(susp, s0)
        self.held = held_equilibrium(cmd, s0, y0)
        super().__init__(cmd, damper=damper, q0=self.held.q, stabilisation=stabilisation)
        names, self._bush_index = bushing_coordinates(cmd)
        self.bushing_names = names
        self.report_names = tuple(cmd.chart.names) + names

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q followed by the bushing coordinates) at state x."""
        s, y, rq = super().outputs(t, x)  # (s, y) from the rack and p8 without report q
        q, _ = self.split(x)
        return s, y, np.concatenate((rq, q[self._bush_index]))
