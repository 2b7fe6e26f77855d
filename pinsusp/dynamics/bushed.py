"""Free fall of a bushed corner: configuration space from the held static start.

A bushed corner has more coordinates than (s, y): its bushing chains
(:func:`pinsusp.model.held.bushing_coordinates`).  :class:`BushedConfiguration`
is :class:`~pinsusp.dynamics.configuration.PinocchioConfiguration` started at rest
from the held static equilibrium at (s0, y0) (:func:`pinsusp.model.held.held_equilibrium`):
s and y as given, every bushing coordinate at its static deflection for that
pose, the rack mounting commanded to s0.  Its outputs are the report's
coordinates followed by the bushing coordinates (named by their joints).

Fixed-step RK4 runs go through the C++ loop (:func:`pinsusp.native.kernel`: the
bushings are the kernel's ``joint_mount`` elements, each described by
:meth:`pinsusp.model.bushings.MountElement.native`, the rack mounting a spring held at
s0) unless ``PINSUSP_NATIVE=0``; the Python loop is their tested reference
(``tests/test_bushed_native.py``).  The stiff bushing modes bound RK4's step:
below 2 sqrt(2) / omega_max (``pinsusp info``), h = 2.5e-4 s documented as stable
and converged (docs/performance.md, "Bushed corners in C++").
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

    def batch_records(self, states: np.ndarray, times: np.ndarray | None = None):
        """The kernel's checks and outputs of recorded states, with the bushing coordinates.

        As :meth:`PinocchioConfiguration.batch_records`, each output row followed by the
        state's bushing coordinates (as :meth:`outputs`); None without a kernel.
        """
        out = super().batch_records(states, times)
        if out is None:
            return None
        checks, outputs = out
        bush = self._bush_index

        def with_bushings(n: int):
            s, y, rq = outputs(n)
            return s, y, np.hstack((rq, states[:n, bush]))

        return checks, with_bushings

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q followed by the bushing coordinates) at state x."""
        s, y, rq = super().outputs(t, x)  # (s, y) from the rack and p8 without report q
        q, _ = self.split(x)
        return s, y, np.concatenate((rq, q[self._bush_index]))
