"""The optional parts of a formulation, declared once with their defaults.

:class:`pinsusp.dynamics.integrators.Formulation` is the protocol the driver
(:func:`pinsusp.dynamics.integrators.run`, the recorder, ``simulate``) relies
on.  Three of its members are optional capabilities; :class:`FormulationBase`
declares them with the value meaning "not provided", so that the driver calls
or tests them directly instead of probing with ``getattr``/``hasattr``.  Every
formulation (Pinocchio, Lagrange, ride, bushed) derives from it.

This module sits in the lowest layer (no imports), so that both
:mod:`pinsusp.lagrange` and :mod:`pinsusp.dynamics` can use it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["FormulationBase"]


class FormulationBase:
    """Defaults of the optional members of the Formulation protocol.

    Attributes:
        native_rk4: None (the Python RK4 loop), or a callable
            ``(x0, n_steps, dt, every, first_step) -> (recorded states, their step
            numbers, steps done, error or None)`` running n_steps of the fixed-step
            RK4 loop (with ``end_step``) in compiled code from step ``first_step``
            (the chunk's start: its stage times are (first_step + k) dt, and an
            error's time is the run's); the driver calls it once per chunk, step
            numbers local to the chunk.
        fixed_step: None (the classical RK4 step), or the formulation's own
            fixed step ``(f, t0, x, h) -> x(t0 + h)`` of the Python RK4 loop (before
            ``end_step``), e.g. the ride's step split at a tyre landing.
        coordinate_history: None, or a callable ``(times, states) -> [{"t": t,
            "joints": [...]}, ...]`` naming the independent coordinates in use
            (one entry per change over the given recorded states).
    """

    native_rk4: Callable[..., Any] | None = None
    fixed_step: Callable[..., Any] | None = None
    coordinate_history: Callable[..., list[dict]] | None = None

    def batch_records(self, states, times=None) -> tuple[Any, Callable[[int], Any]] | None:
        """Checks and outputs of a block of recorded states in one pass, or None.

        Args:
            states: the recorded states, one row per state.
            times: their times (s), from the step numbers
                (:func:`pinsusp.dynamics.recorder.step_times`): a formulation whose
                forces depend on time reads them here, never from an integrated clock.

        Returns:
            None (the driver then calls ``checks``/``outputs`` per state), or
            ``(checks, outputs)``: the checks of every state and ``outputs(n)``
            giving (s, y, report q) of the first n, the same values as the
            per-state methods.
        """
        return None
