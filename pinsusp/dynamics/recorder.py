"""The recorded rows of a run: checks, divergence criteria, streaming and thinning.

:class:`Recorder` receives the states a stepping loop recorded, block by block
(a chunk of steps), evaluates their checks and outputs (in one kernel call
when the formulation has ``batch_records``), stops at the first row that is
not physically valid (:func:`divergence`), hands every valid row to an
optional sink (the CSV stream of ``pinsusp simulate``) and keeps a bounded
number of them in memory (``keep_rows``: when more arrive, every other kept
row is dropped, so the kept rows stay evenly spaced and memory does not grow
with the duration).  Running maxima of the checks cover every row, kept or
not.  No Pinocchio here.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal

import numpy as np

from pinsusp.errors import DivergenceError, SimulationError
from pinsusp.limits import ENERGY_BALANCE_BOUND_PERCENT as _BOUND

__all__ = [
    "ENERGY_BALANCE_BOUND_PERCENT",
    "Block",
    "Recorder",
    "divergence",
    "step_times",
]

#: A recorded state whose energy balance error |H + W - H(0) - W(0)| exceeds this
#: percentage of |H(0)| ends the run as diverged (:func:`divergence`).  The normal
#: runs stay far below it: at most 0.14 % over 2 s (MPS, dampers, RK4 h = 1e-3,
#: no stabilisation), 0.072 % with projection, ~1e-3 % without dampers; RK4 at
#: h = 2e-3 on the damped MPS (unstable) is at 6.5 % after its first step.  RK4's
#: slow drift on very long runs reaches it too (spring-only MPS at h = 1e-3 after
#: about 4500 s): ``simulate(energy_bound=...)`` / ``--energy-bound`` moves it.
#: (Defined in :mod:`pinsusp.limits`, which the command line's help reads too.)
ENERGY_BALANCE_BOUND_PERCENT = _BOUND


def step_times(ks, dt: float) -> np.ndarray:
    """Times k dt (s) of step numbers ``ks``, rounded to the decimals of dt.

    ``72 * 0.001`` is 0.07200000000000001 in floating point; the time of step
    72 at dt = 0.001 s is written 0.072.  The rounding is to the decimal places
    of ``repr(dt)`` (what the user typed), so it moves a time by at most an ulp
    or two, and the same on every loop.
    """
    t = np.asarray(ks, dtype=np.int64) * float(dt)
    places = -Decimal(repr(float(dt))).as_tuple().exponent
    if 0 < places <= 15:
        rounded = np.round(t, places)
        t = np.where(np.isfinite(rounded), rounded, t)
    return t


def divergence(
    t: float, chk: np.ndarray, max_residual: float, h0: float, hw0: float,
    balance_bound: float = ENERGY_BALANCE_BOUND_PERCENT,
) -> DivergenceError | None:  # fmt: skip
    """The error of a recorded state that is not physically valid, else None.

    A state is invalid when its checks are not finite, its constraint residual
    exceeds ``max_residual`` (m), or its energy balance error exceeds
    ``balance_bound`` percent of |H(0)|.

    Args:
        t: the state's time (s).
        chk: its checks (:data:`pinsusp.dynamics.integrators.CHECK_NAMES`).
        max_residual: largest constraint residual (m).
        h0: H(0) (J).
        hw0: H(0) + W(0) (J).
        balance_bound: percent of |H(0)|.
    """
    if not np.all(np.isfinite(chk)):
        return DivergenceError(f"run diverged at t = {t:.6g} s: the state is not finite", t=t)
    if chk[0] > max_residual:
        return DivergenceError(
            f"run diverged at t = {t:.6g} s: constraint residual {chk[0]:.3g} m exceeds "
            f"{max_residual:g} m",
            t=t,
        )
    balance = abs(chk[2] + chk[3] - hw0)
    if balance > 0.01 * balance_bound * abs(h0):
        pct = 100.0 * balance / abs(h0) if h0 else math.inf
        return DivergenceError(
            f"run diverged at t = {t:.6g} s: energy balance error {pct:.4g} % of H(0) "
            f"exceeds the {balance_bound:g} % bound (the integration no longer keeps the "
            f"energy: take a smaller dt, or raise --energy-bound)",
            t=t,
        )
    return None


def _first_doubtful(
    checks: np.ndarray, max_residual: float, h0: float, hw0: float, balance_bound: float
) -> int:
    """The first row that :func:`divergence` may refuse (array-wise; len(checks) if none).

    Every row before it passes each of :func:`divergence`'s tests, so that the
    recorder calls it from this row on only (a Python call per row was a tenth of a
    long ride's wall time).
    """
    c = np.asarray(checks, dtype=float)
    if not len(c):
        return 0
    with np.errstate(invalid="ignore", over="ignore"):
        ok = (
            np.all(np.isfinite(c), axis=1)
            & (c[:, 0] <= max_residual)
            & (np.abs(c[:, 2] + c[:, 3] - hw0) <= 0.01 * balance_bound * abs(h0))
        )
    return len(c) if ok.all() else int(np.argmin(ok))


@dataclass
class Block:
    """Valid recorded rows (one entry per row), as handed to a sink."""

    t: np.ndarray
    s: np.ndarray
    y: np.ndarray
    report_q: np.ndarray
    checks: np.ndarray
    loads: np.ndarray | None
    states: np.ndarray

    def __len__(self) -> int:
        return len(self.t)


class Recorder:
    """Checks, validates, streams and keeps the recorded rows of one run.

    Args:
        form: the formulation (``checks``, ``outputs``, ``loads``, optional
            ``batch_records``).
        max_residual: constraint residual (m) beyond which a state is invalid.
        with_loads: record the cut-joint loads (per-state path).
        sink: called with each :class:`Block` of valid rows, in order.
        keep_rows: at most this many rows kept in memory (None: all).
        balance_bound: energy balance bound (percent of |H(0)|).
    """

    def __init__(
        self, form, *, max_residual: float, with_loads: bool,
        sink: Callable[[Block], None] | None = None, keep_rows: int | None = None,
        balance_bound: float = ENERGY_BALANCE_BOUND_PERCENT,
    ) -> None:  # fmt: skip
        if keep_rows is not None and keep_rows < 2:
            raise ValueError("keep_rows must be at least 2")
        self.form = form
        self.max_residual = max_residual
        self.with_loads = with_loads
        self.sink = sink
        self.keep_rows = keep_rows
        self.balance_bound = balance_bound
        self._batch = None if with_loads else form.batch_records
        self.h0 = self.hw0 = None
        self.rows_total = 0
        self.stride = 1
        self._kept: list[tuple] = []  # (row number, t, s, y, rq, checks, loads, state)
        self._last: tuple | None = None
        #: running maxima: |eta|, |J v|, |H - H0|, |H + W - H0 - W0|, T
        self.extrema = np.zeros(5)
        self.error: SimulationError | None = None
        #: wall time spent in the checks and outputs (s)
        self.seconds = 0.0

    # -- evaluation ---------------------------------------------------------------
    def _evaluate(self, times, states: list[np.ndarray]):
        """(checks, outputs(n), loads(n)) of a block of states."""
        batch = None if self._batch is None else self._batch(np.array(states), np.asarray(times))
        if batch is not None:
            checks, outputs = batch
            return checks, outputs, None
        form = self.form
        checks, outs, loads = [], [], []
        try:
            for t, x in zip(times, states, strict=True):
                checks.append(form.checks(t, x))
                outs.append(form.outputs(t, x))
                if self.with_loads:
                    loads.append(form.loads(t, x))
        except SimulationError as exc:  # a state whose configuration cannot be solved
            self.error = self.error or exc
        n_ok = len(loads) if self.with_loads else len(outs)
        checks, outs = checks[:n_ok], outs[:n_ok]

        def outputs(n: int):
            return (np.array([o[0] for o in outs[:n]]), np.array([o[1] for o in outs[:n]]),
                    np.array([o[2] for o in outs[:n]]))  # fmt: skip

        chk = np.array(checks) if checks else np.zeros((0, 5))
        return chk, outputs, (np.array(loads) if self.with_loads else None)

    def add(self, times, states: list[np.ndarray]) -> bool:
        """Record a block; False once a row was invalid (``error`` says why; later rows dropped)."""
        t0 = time.perf_counter()
        try:
            return self._add(times, states)
        finally:
            self.seconds += time.perf_counter() - t0

    def _add(self, times, states: list[np.ndarray]) -> bool:
        if self.error is not None:
            return False
        if not len(times):
            return self.error is None
        checks, outputs, loads = self._evaluate(times, states)
        n = len(checks)
        if n and self.h0 is None:
            self.h0 = float(checks[0, 2])
            self.hw0 = float(checks[0, 2] + checks[0, 3])
        for k in range(_first_doubtful(checks[:n], self.max_residual, self.h0, self.hw0,
                                       self.balance_bound), n):  # fmt: skip
            bad = divergence(times[k], checks[k], self.max_residual, self.h0, self.hw0,
                             self.balance_bound)  # fmt: skip
            if bad is not None:
                self.error = bad
                n = k
                break
        if n == 0:
            return self.error is None
        s, y, rq = outputs(n)
        block = Block(
            t=np.asarray(times[:n], dtype=float), s=np.asarray(s), y=np.asarray(y),
            report_q=np.asarray(rq), checks=np.asarray(checks[:n]),
            loads=None if loads is None else loads[:n], states=np.array(states[:n]),
        )  # fmt: skip
        self._account(block)
        if self.sink is not None:
            self.sink(block)
        return self.error is None

    def _account(self, b: Block) -> None:
        c = b.checks
        h = c[:, 2]
        np.maximum(self.extrema, [
            np.max(c[:, 0]), np.max(c[:, 1]), np.max(np.abs(h - self.h0)),
            np.max(np.abs(h + c[:, 3] - self.hw0)), np.max(c[:, 4]),
        ], out=self.extrema)  # fmt: skip
        n = len(b)
        first = self.rows_total
        self.rows_total += n
        self._last = self._row(b, n - 1, first + n - 1)
        # the rows the stride may keep, copied at once (views of the whole block would keep
        # its arrays alive; one copy per row was a tenth of a long ride's wall time)
        keep = np.flatnonzero((first + np.arange(n - 1)) % self.stride == 0)
        rq, ck, st = b.report_q[keep], b.checks[keep], b.states[keep]
        lo = None if b.loads is None else np.asarray(b.loads)[keep]
        for j, k in enumerate(keep.tolist()):
            number = first + k
            if number % self.stride:  # the stride doubled within this block
                continue
            self._kept.append((number, float(b.t[k]), float(b.s[k]), float(b.y[k]), rq[j],
                               ck[j], None if lo is None else lo[j], st[j]))  # fmt: skip
            self._thin()
        if (first + n - 1) % self.stride == 0:
            self._kept.append(self._last)
            self._thin()

    def _thin(self) -> None:
        """Double the stride (dropping rows) when more than ``keep_rows`` rows are kept."""
        if self.keep_rows is not None and len(self._kept) > self.keep_rows:
            self.stride *= 2
            self._kept = [r for r in self._kept if r[0] % self.stride == 0]

    @staticmethod
    def _row(b: Block, k: int, number: int) -> tuple:
        return (number, float(b.t[k]), float(b.s[k]), float(b.y[k]), b.report_q[k].copy(),
                b.checks[k].copy(), None if b.loads is None else np.array(b.loads[k]),
                b.states[k].copy())  # fmt: skip

    # -- result -------------------------------------------------------------------
    def rows(self) -> list[tuple]:
        """The kept rows, the last valid row always included."""
        kept = list(self._kept)
        if self._last is not None and (not kept or kept[-1][0] != self._last[0]):
            kept.append(self._last)
        return kept
