"""The exception hierarchy for user-facing errors.

Every error that a user can cause (a bad model name, an unreachable pose, a
bad time step, a malformed file) or that a run can meet (a diverging
integration) is a :class:`PinsuspError`.  The command line turns
:class:`InputError` subclasses into exit code 2 and every other
:class:`PinsuspError` into exit code 1, each with a one-line message.  An
interruption (Ctrl-C, or SIGTERM, which the command line turns into Ctrl-C) of
a long run is an :class:`InterruptedRunError`: code tests ``isinstance``, never the
message.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

__all__ = [
    "DivergenceError",
    "InputError",
    "InterruptedRunError",
    "ModelFileError",
    "OutputError",
    "PinsuspError",
    "SimulationError",
    "SingularityError",
    "UnknownModelError",
    "UnreachableError",
    "interruption_at",
]


class PinsuspError(Exception):
    """Base class of every error pinsusp raises on purpose."""


class InputError(PinsuspError, ValueError):
    """A value given by the user is invalid (exit code 2 on the command line)."""


class UnknownModelError(InputError, KeyError):
    """A model name is not in the registry and is not a readable hardpoint file."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ModelFileError(InputError):
    """A hardpoint, CSV or URDF file is missing, unreadable or malformed."""


class OutputError(InputError):
    """An output file or folder given by the user cannot be written (exit code 2)."""


class UnreachableError(InputError):
    """No configuration on the assembly branch reaches the requested (s, y)."""

    def __init__(self, message: str, *, s: float, y: float) -> None:
        super().__init__(message)
        self.s = s
        self.y = y


class SimulationError(PinsuspError, RuntimeError):
    """A simulation could not be completed (exit code 1 on the command line).

    Attributes:
        t: simulation time (s) at which the run stopped, if known.
    """

    def __init__(self, message: str, *, t: float | None = None) -> None:
        super().__init__(message)
        self.t = t


class DivergenceError(SimulationError):
    """The state became non-finite or a residual exploded."""


class SingularityError(SimulationError):
    """The actuator coordinates (s, y) stop being coordinates (dead centre)."""


class InterruptedRunError(SimulationError):
    """A long run was stopped by Ctrl-C (or SIGTERM on the command line) and kept its rows.

    The message reads ``interrupted at t = ... s (Ctrl-C); ...`` (see
    :meth:`at`); the command line prints it as one line and exits 1.

    Attributes:
        t: simulation time (s) of the last step done (None: not a time-stepped run).
        rows: rows (records, samples, chunks) kept up to the interruption.
        partial: the partial result, where the driver has it (e.g. a
            :class:`~pinsusp.dynamics.integrators.Trajectory`), else None.
    """

    def __init__(
        self, message: str, *, t: float | None = None, rows: int = 0, partial: object = None
    ) -> None:
        super().__init__(message, t=t)
        self.rows = rows
        self.partial = partial

    @classmethod
    def at(
        cls, t: float, *, kept: str = "the rows up to it are kept", rows: int = 0,
        partial: object = None,
    ) -> InterruptedRunError:  # fmt: skip
        """The interruption at time ``t`` (s): ``interrupted at t = <t> s (Ctrl-C); <kept>``."""
        return cls(f"interrupted at t = {t:.6g} s (Ctrl-C); {kept}", t=t, rows=rows,
                   partial=partial)  # fmt: skip


@contextmanager
def interruption_at(t: float, *, kept: str = "nothing written") -> Iterator[None]:
    """Turn a KeyboardInterrupt (Ctrl-C) inside the block into an :class:`InterruptedRunError`.

    For the work around a run's stepping loop (which stops with its own
    InterruptedRunError at the time reached): preparing a run is ``t = 0``.

    Args:
        t: the simulation time (s) the block stands at.
        kept: what is kept, for the message.
    """
    try:
        yield
    except KeyboardInterrupt:
        raise InterruptedRunError.at(t, kept=kept) from None
