"""A background thread that runs only the latest request (drag events coalesce).

A drag sends tens of pose updates per second; evaluating each in turn would
queue work behind the pointer.  :class:`LatestWorker` keeps one pending request:
a new one replaces it, so after each evaluation the next one is the newest
edit.  ``min_interval`` spaces the jobs' starts: a browser that draws a few
updates per second is not sent more than it can draw (a backlog of stale
designs would be drawn one by one), and the newest request is taken when the
interval has passed.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable

__all__ = ["LatestWorker"]


class LatestWorker:
    """Runs ``job(request)`` on a daemon thread for the latest submitted request.

    Args:
        job: the work; exceptions it raises are passed to ``on_error``.
        on_error: called with the exception (default: print the traceback to stderr).
        name: the thread's name.
        min_interval: least time between the starts of two jobs (s).
    """

    def __init__(
        self,
        job: Callable[[object], None],
        *,
        on_error: Callable[[BaseException], None] | None = None,
        name: str = "workbench",
        min_interval: float = 0.0,
    ) -> None:
        self._job, self._on_error = job, on_error
        self._min_interval = float(min_interval)
        self._last_start = -float("inf")
        self._cv = threading.Condition()
        self._pending: object = None
        self._has_pending = False
        self._busy = False
        self._closed = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, request: object) -> None:
        """Make ``request`` the next one to run (it replaces any still waiting)."""
        with self._cv:
            self._pending, self._has_pending = request, True
            self._cv.notify()

    def has_pending(self) -> bool:
        """Whether a newer request waits (a job may then stop early)."""
        with self._cv:
            return self._has_pending

    def idle(self, timeout: float | None = None) -> bool:
        """Wait until nothing is pending or running; whether that happened in ``timeout``."""
        with self._cv:
            return self._cv.wait_for(lambda: not (self._has_pending or self._busy), timeout)

    def close(self) -> None:
        """Stop after the running job (pending ones are dropped)."""
        with self._cv:
            self._closed = True
            self._cv.notify_all()

    def _run(self) -> None:
        while True:
            with self._cv:
                self._cv.wait_for(lambda: self._has_pending or self._closed)
                while (
                    not self._closed
                    and (left := self._last_start + self._min_interval - time.monotonic()) > 0
                ):
                    self._cv.wait(left)  # newer requests replace the pending one meanwhile
                if self._closed:
                    return
                self._last_start = time.monotonic()
                request, self._pending, self._has_pending = self._pending, None, False
                self._busy = True
            try:
                self._job(request)
            except Exception as exc:  # a bug must not kill the tab's worker
                if self._on_error is not None:
                    self._on_error(exc)
                else:  # pragma: no cover - the session installs a handler
                    traceback.print_exc()
            finally:
                with self._cv:
                    self._busy = False
                    self._cv.notify_all()
