"""What a run's error means for a ride, which keeps its rows on an interruption.

A ride (the corner's rig, the four-post) interrupted in its stepping loop (Ctrl-C,
SIGTERM) keeps the rows recorded up to the interruption (:func:`kept_interruption`);
any other error, or a run that keeps no partial result, is raised as the ride's
(:func:`raise_unkept_run_error`), saying when.
"""

from __future__ import annotations

from pinsusp.dynamics.integrators import Trajectory
from pinsusp.errors import InterruptedRunError

__all__ = ["kept_interruption", "raise_unkept_run_error"]


def raise_unkept_run_error(tr: Trajectory) -> None:
    """Raise ``tr``'s error, if any, for a run that keeps no partial result (a ride).

    An interruption says "nothing written" instead of "the rows are kept"; an error the
    driver passed on without a time says when: after the last valid row's time (s).
    """
    err = tr.error
    if err is None:
        return
    if isinstance(err, InterruptedRunError):
        raise InterruptedRunError.at(
            err.t, kept="nothing written", rows=err.rows, partial=err.partial
        ) from None
    if err.t is None and len(tr.t):
        t_last = float(tr.t[-1])
        raise type(err)(f"run stopped after t = {t_last:.6g} s: {err}", t=t_last) from None
    raise err


def kept_interruption(tr: Trajectory) -> InterruptedRunError | None:
    """``tr``'s interruption, for a run that keeps its rows (a ride); any other error raised.

    A ride interrupted in its stepping loop (Ctrl-C, SIGTERM) keeps the rows recorded up
    to the interruption: the caller computes its record pass and outputs for them and
    raises the interruption again with its partial result (its ``t`` is the time reached).
    Other errors are raised as :func:`raise_unkept_run_error` raises them.

    Returns:
        The :class:`~pinsusp.errors.InterruptedRunError`, or None (the run completed).
    """
    if isinstance(tr.error, InterruptedRunError):
        return tr.error
    raise_unkept_run_error(tr)
    return None
