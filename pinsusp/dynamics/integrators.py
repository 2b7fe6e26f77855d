"""Time integration of a formulation's first-order ODE (no Pinocchio here).

A *formulation* (Pinocchio or Lagrangian, configuration or actuator space)
exposes its state as a flat vector ``x`` in a local chart and implements the
:class:`Formulation` protocol.  Charts are re-centred (and the state projected
back onto the constraint manifold) only between steps, in
:meth:`Formulation.end_step`, so that every Runge-Kutta step runs in one fixed
chart: this is what keeps RK4 4th order on a manifold (quaternions included),
unlike adding tangent vectors from different base points.

:func:`run` drives fixed-step RK4, scipy's adaptive DOP853 or its implicit
Radau (through their step API, so that ``end_step`` acts between steps) in chunks of about
:data:`CHUNK_WALL_S` of wall time (the C++ RK4 loop of :mod:`pinsusp.native`
is called once per chunk with the last state; the recorded states are
bit-identical to one call).  Between chunks the checks of report Section 2.4
(|eta|, |J q'|, energy) are evaluated on the chunk's recorded states
(:class:`~pinsusp.dynamics.recorder.Recorder`); a run whose state stops being
finite, whose residual explodes or whose energy balance error exceeds
:data:`~pinsusp.dynamics.recorder.ENERGY_BALANCE_BOUND_PERCENT` stops with a
:class:`~pinsusp.errors.DivergenceError` and keeps the valid part of its
trajectory; the valid rows can be streamed (``sink``), a tqdm bar shows the
progress, and Ctrl-C stops the run at the next chunk with its rows kept.  A
run may have at most :data:`MAX_STEPS` steps.  ``wall_time_s`` is the
integration (steps, stabilisation); the checks and output conversion are timed
separately (``checks_time_s``).  Recorded times are k dt rounded to the
decimals of dt (:func:`~pinsusp.dynamics.recorder.step_times`).
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from tqdm import tqdm

from pinsusp.dynamics.recorder import ENERGY_BALANCE_BOUND_PERCENT, Recorder, step_times
from pinsusp.errors import (
    DivergenceError,
    InputError,
    InterruptedRunError,
    SimulationError,
    SingularityError,
)
from pinsusp.limits import MAX_EVERY, MAX_STEPS, MIN_DT_FRACTION

__all__ = [
    "ADAPTIVE_SOLVERS",
    "CHECK_NAMES",
    "CHUNK_WALL_S",
    "INTEGRATORS",
    "MAX_EVERY",
    "MAX_STEPS",
    "MIN_DT_FRACTION",
    "MIN_RTOL",
    "Formulation",
    "Trajectory",
    "rk4_step",
    "run",
    "validate_default_duration",
    "validate_times",
]

INTEGRATORS = ("rk4", "adaptive", "radau")

#: The step-controlled integrators: name -> scipy OdeSolver class (DOP853 explicit,
#: order 8; Radau IIA implicit, order 5, its Jacobian by finite differences: stiff modes).
ADAPTIVE_SOLVERS = {"adaptive": "DOP853", "radau": "Radau"}  # scipy.integrate class names

# MAX_STEPS (the most steps or adaptive output intervals of a run), MIN_DT_FRACTION (dt
# below duration x this is refused) and MAX_EVERY (the largest recording stride) are
# pinsusp.limits' (one definition, which the command line's help reads too).
#: The least rtol of the step-controlled integrators (scipy raises a smaller one to it).
MIN_RTOL = 100 * float(np.finfo(float).eps)
#: Wall time of one chunk of steps (s): Ctrl-C, progress and streaming act between chunks.
CHUNK_WALL_S = 0.25

#: Columns of :meth:`Formulation.checks`.
CHECK_NAMES = (
    "constraint_residual",  # |eta(q)| (m)
    "velocity_residual",  # |J_eta q'| (m/s)
    "energy",  # H = T + V (J)
    "dissipated",  # work done by the dampers up to t (J)
    "kinetic",  # T (J)
)


class Formulation(Protocol):
    """What :func:`run` needs from a formulation.

    Attributes:
        kind: ``"macpherson"`` or ``"double_wishbone"``.
        space: ``"configuration"`` or ``"actuator"``.
        formulation: ``"pinocchio"`` or ``"lagrange"``.
        report_names: names of the report coordinates :meth:`outputs` returns.
        mass_matrix_dim: dimension of the mass matrix that is solved.
        load_names: names of the cut joints whose loads :meth:`loads` returns
            (empty if the formulation does not provide loads).
    """

    kind: str
    space: str
    formulation: str
    report_names: tuple[str, ...]
    mass_matrix_dim: int
    load_names: tuple[str, ...]

    def initial_state(self) -> np.ndarray:
        """The state at t = 0 (chart coordinates, dissipated work last)."""

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt in the current chart."""

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Stabilise / re-centre after an accepted step; raises SimulationError on failure."""

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """The quantities of :data:`CHECK_NAMES` at state x."""

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q) at state x."""

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Cut-joint forces (n_cuts x 3, N, {0} axes) at state x."""

    # The optional capabilities, declared with their defaults by
    # :class:`pinsusp.formulation.FormulationBase` (every formulation derives from it).
    native_rk4: Callable[..., Any] | None
    fixed_step: Callable[..., Any] | None
    coordinate_history: Callable[..., list[dict]] | None

    def batch_records(
        self, states: np.ndarray, times: np.ndarray | None = None
    ) -> tuple[Any, Callable[[int], Any]] | None:
        """(checks of every state, outputs(n)) of recorded states at ``times``, or None."""


@dataclass
class Trajectory:
    """A recorded run.

    Attributes:
        t: recorded times (s).
        s, y: actuator coordinates (m).
        report_q: report coordinates, one row per recorded time.
        checks: :data:`CHECK_NAMES` columns per recorded time.
        loads: cut-joint loads per recorded time (n x cuts x 3, N) or None.
        states: the formulation's state vectors per recorded time.
        steps: accepted steps; rhs_evaluations: right-hand-side evaluations.
        wall_time_s: wall time of the integration (s).
        checks_time_s: wall time of the checks and output conversion (s).
        error: the error that stopped the run early, or None.
        rows_total: valid rows recorded (all streamed; the arrays may hold an
            evenly thinned subset of them, see :func:`run`'s ``keep_rows``).
        extrema: running maxima over every valid row of |eta|, |J v|,
            |H - H0|, |H + W - H0 - W0| and T (None: computed from the arrays).
        meta: settings of the run (``loop`` is ``"native"`` when the RK4 loop
            ran in C++, :mod:`pinsusp.native`, else ``"python"``).
    """

    t: np.ndarray
    s: np.ndarray
    y: np.ndarray
    report_q: np.ndarray
    checks: np.ndarray
    loads: np.ndarray | None
    states: np.ndarray
    steps: int
    rhs_evaluations: int
    wall_time_s: float
    checks_time_s: float
    error: SimulationError | None = None
    meta: dict = field(default_factory=dict)
    rows_total: int | None = None
    extrema: np.ndarray | None = None

    @property
    def energy_error_percent(self) -> np.ndarray:
        """dH% = 100 (H(t) - H(0)) / H(0) per recorded time."""
        h = self.checks[:, 2]
        return 100.0 * (h - h[0]) / h[0]

    @property
    def energy_balance_error_percent(self) -> np.ndarray:
        """100 (H(t) + W(t) - H(0)) / H(0): the energy balance with dampers."""
        h = self.checks[:, 2] + self.checks[:, 3]
        return 100.0 * (h - h[0]) / self.checks[0, 2]

    def summary(self) -> dict[str, float]:
        """Maxima of the checks over the recorded states.

        Keys: ``max_constraint_residual`` (m), ``max_velocity_residual`` (m/s),
        ``max_energy_error_percent``, ``max_energy_balance_error_percent``,
        ``max_energy_error_over_kinetic`` (|H - H0| / max T).
        """
        c = self.checks
        h = c[:, 2]
        h0 = h[0]
        if self.extrema is not None and self.rows_total not in (None, len(self.t)):
            ext = self.extrema  # rows were thinned: the maxima of every row
            return {
                "max_constraint_residual": float(ext[0]),
                "max_velocity_residual": float(ext[1]),
                "max_energy_error_percent": float(100.0 * ext[2] / abs(h0)),
                "max_energy_balance_error_percent": float(100.0 * ext[3] / abs(h0)),
                "max_energy_error_over_kinetic": float(ext[2] / ext[4]) if ext[4] > 0 else 0.0,
            }
        max_t = float(np.max(c[:, 4]))
        return {
            "max_constraint_residual": float(np.max(c[:, 0])),
            "max_velocity_residual": float(np.max(c[:, 1])),
            "max_energy_error_percent": float(np.max(np.abs(self.energy_error_percent))),
            "max_energy_balance_error_percent": float(
                np.max(np.abs(self.energy_balance_error_percent))
            ),
            "max_energy_error_over_kinetic": (
                float(np.max(np.abs(h - h0)) / max_t) if max_t > 0 else 0.0
            ),
        }


def _solver_class(integrator: str):
    """The scipy OdeSolver class of a step-controlled integrator (scipy imported only here)."""
    import scipy.integrate

    return getattr(scipy.integrate, ADAPTIVE_SOLVERS[integrator])


def rk4_step(f, t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge-Kutta step of dx/dt = f(t, x) in a fixed chart.

    ``f`` must return a new array each call.
    """
    hh = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + hh, x + hh * k1)
    k3 = f(t + hh, x + hh * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def _positive(name: str, val) -> float:
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise InputError(f"{name} must be a number, got {val!r}")
    if not math.isfinite(val) or val <= 0:
        raise InputError(f"{name} must be a positive finite number, got {val!r}")
    return float(val)


def validate_default_duration(duration: float, longest_dt: float, shorter_on: str) -> None:
    """Refuse, before any work, a duration that no default step can run.

    For a run without a given step: its default is ``longest_dt`` (s) or shorter, so more
    than :data:`MAX_STEPS` of it is refused whatever the model.

    Args:
        duration: the run's duration (s).
        longest_dt: the longest default step (s).
        shorter_on: where the default is shorter, for the message (``a bushed model``).

    Raises:
        InputError: ``duration`` not positive, or more than MAX_STEPS steps of ``longest_dt``
            (one line naming it as the bound).
    """
    if not duration > 0:
        validate_times(duration, longest_dt)  # names the duration
    if duration / longest_dt > MAX_STEPS * (1 + 1e-9):
        raise InputError(
            f"duration={duration!r} s is {duration / longest_dt:.3g} steps of the longest "
            f"default step ({longest_dt:g} s; shorter on {shorter_on}), more than the limit "
            f"of {MAX_STEPS:.0e}; give a shorter --duration"
        )


def validate_times(duration: float, dt: float) -> int:
    """Validate duration and dt (s); return the number of steps.

    Raises:
        InputError: non-positive, NaN or infinite values, dt > duration, dt
            below duration x :data:`MIN_DT_FRACTION`, more than :data:`MAX_STEPS`
            steps, or a duration that is not a whole number of steps.
    """
    duration = _positive("duration", duration)
    dt = _positive("dt", dt)
    if dt > duration:
        raise InputError(f"dt={dt!r} s is larger than duration={duration!r} s")
    ratio = duration / dt
    if dt < duration * MIN_DT_FRACTION:  # both: say each (a huge duration or a tiny dt)
        raise InputError(
            f"dt={dt!r} s is below duration x {MIN_DT_FRACTION:g} = "
            f"{duration * MIN_DT_FRACTION:g} s: duration={duration!r} s would be {ratio:.3g} "
            f"steps, more than the limit of {MAX_STEPS:.0e}"
        )
    if ratio > MAX_STEPS * (1 + 1e-9):
        raise InputError(
            f"duration={duration!r} s at dt={dt!r} s is {ratio:.3g} steps, more than the "
            f"limit of {MAX_STEPS:.0e}"
        )
    n_steps = round(ratio)
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise InputError(f"duration={duration!r} s is not a whole number of dt={dt!r} s steps")
    return n_steps


class _Counter:
    def __init__(self, f) -> None:
        self.f = f
        self.n = 0

    def __call__(self, t, x):
        self.n += 1
        return self.f(t, x)


#: What an interruption that came after the last step keeps (:func:`run`).
_LAST_STEP_DONE = "the run had done its last step: every row is kept"


class _Stop:
    """Ctrl-C (SIGINT) as a flag the stepping loops poll between chunks.

    Installed only in the main thread (elsewhere Python delivers no signals).  The
    command line turns SIGTERM into the SIGINT handler's call
    (:func:`pinsusp.cli.main`), so a SIGTERM stops a run here the same way.  It is
    installed for the whole of :func:`run` (the trajectory built too), and
    :meth:`take` marks the signals so far as taken (they stopped the run, or it
    stopped anyway); one that comes after is delivered again to the handler
    outside (a KeyboardInterrupt on the command line) once that is back: no
    Ctrl-C is lost.
    """

    def __init__(self) -> None:
        self.flag = False
        self._count = 0  # signals received
        self._taken = 0  # of which the run took account
        self._old = None

    def _handler(self, signum, frame) -> None:
        self._count += 1
        self.flag = True

    def take(self) -> int:
        """Mark the signals received so far as the run's; how many they are."""
        self._taken = self._count
        return self._taken

    def __enter__(self) -> _Stop:
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            if self._count > self._taken:
                signal.raise_signal(signal.SIGINT)


class _Progress:
    """Steps so far and their time (survive an exception in a loop); the tqdm bar."""

    def __init__(self, bar) -> None:
        self.steps = 0  # accepted steps
        self.k = 0  # output intervals done (RK4: steps)
        self.t = 0.0
        self.bar = bar

    def advance(self, k: int) -> None:
        if self.bar is not None and k > self.k:
            self.bar.update(k - self.k)
        self.k = k


class _Chunks:
    """Chunk sizes (steps, a multiple of ``every``) that last about ``target_s`` of wall."""

    def __init__(self, every: int, fixed: int | None, target_s: float = CHUNK_WALL_S) -> None:
        self.every = every
        self.fixed = fixed
        self.target = target_s
        self.size = fixed if fixed is not None else every * max(1, -(-16 // every))

    def next(self, remaining: int) -> int:
        return min(self.size, remaining)

    def measured(self, n: int, wall: float) -> None:
        if self.fixed is not None or n <= 0:
            return
        per_step = max(wall, 1e-6) / n
        want = min(8 * self.size, int(self.target / per_step), 2**30)
        self.size = max(self.every, want - want % self.every)


def _rk4_chunks(form, x0, n_steps, dt, every, progress, stop, chunks):
    """Fixed-step RK4 in chunks; yields (times, states) of each chunk's recorded steps.

    The native loop (``form.native_rk4``) is called once per chunk with the
    last state and the chunk's first step number k0; a chunk is a multiple of
    ``every`` steps, so the recorded steps are those of one call over the whole
    run, and the states are bit-identical.  Both loops take step k from
    (k - 1) dt to k dt, these times formed from the step number (so a
    time-dependent force, the ride's road, reads the same times in both loops
    and in every chunking), and a native error's time is the run's.
    """
    native_run = form.native_rk4
    f, end = form.rhs, form.end_step
    step = form.fixed_step or rk4_step
    x, k0 = x0, 0
    while k0 < n_steps:
        if stop.flag:
            raise InterruptedRunError.at(progress.t)
        n = chunks.next(n_steps - k0)
        w0 = time.perf_counter()
        err = None
        if native_run is not None:
            recorded, ks, done, err = native_run(x, n, dt, every, k0)
            ks = [k0 + k for k in ks]
            recorded = list(recorded)
        else:
            recorded, ks, done = [], [], 0
            try:
                for k in range(1, n + 1):
                    t = (k0 + k) * dt  # the C++ loop's (first_step + k) * dt, bit for bit
                    x = end(t, step(f, (k0 + k - 1) * dt, x, dt))
                    done = k
                    if k % every == 0 or k == n:
                        recorded.append(x)
                        ks.append(k0 + k)
            except SimulationError as exc:
                err = exc
        chunks.measured(done, time.perf_counter() - w0)
        progress.steps = k0 + done
        progress.t = float(step_times([k0 + done], dt)[0])
        progress.advance(k0 + done)
        yield step_times(ks, dt), recorded
        if err is not None:
            raise err
        x = recorded[-1]
        k0 += n


def _adaptive_chunks(form, f, x0, n_steps, dt, every, rtol, atol, progress, stop, target_s,
                     solver_class=None):  # fmt: skip
    """DOP853 (or Radau) through scipy's step API; restarted only when end_step changed the state.

    Yields (times, states) of the output times reached, about every ``target_s``
    of wall time (recording does not change the steps).
    """
    t_end = n_steps * dt
    t = 0.0
    x = x0
    solver = solver_class(f, t, x, t_end, rtol=rtol, atol=atol)
    k = 0
    times, states = [], []
    w0 = time.perf_counter()
    try:
        while k < n_steps:
            if stop.flag:
                raise InterruptedRunError.at(progress.t)
            msg = solver.step()
            if solver.status == "failed":
                raise DivergenceError(
                    f"run diverged at t = {t:.6g} s: adaptive step failed ({msg})", t=t
                )
            progress.steps += 1
            t = solver.t
            dense = None
            while k < n_steps and (k + 1) * dt <= t * (1 + 1e-12):
                k += 1
                if k % every == 0 or k == n_steps:
                    tk = float(step_times([k], dt)[0])
                    if dense is None:
                        dense = solver.dense_output()
                    times.append(tk)
                    states.append(solver.y.copy() if tk >= t else dense(tk))
            x = form.end_step(t, solver.y)
            progress.t = t
            progress.advance(k)
            if k < n_steps and not np.array_equal(x, solver.y):
                # the state was projected or re-charted: restart from it, keeping the step size
                # the controller proposed (``h_abs``; the last step's size would never grow)
                h_next = min(getattr(solver, "h_abs", solver.step_size), t_end - t)
                solver = solver_class(f, t, x, t_end, rtol=rtol, atol=atol, first_step=h_next)
            if times and time.perf_counter() - w0 > target_s:
                yield times, states
                times, states = [], []
                w0 = time.perf_counter()
    except SimulationError:
        if times:
            yield times, states
        raise
    if times:
        yield times, states


def _as_simulation_error(exc: Exception, t: float) -> SimulationError:
    """A failure during the integration (never exit 2: no user target failed)."""
    if isinstance(exc, np.linalg.LinAlgError):
        return SingularityError(f"run stopped at t = {t:.6g} s: {exc}", t=t)
    return SimulationError(f"run stopped at t = {t:.6g} s: {exc}", t=t)


def run(
    form: Formulation,
    *,
    duration: float,
    dt: float,
    integrator: str = "rk4",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    every: int = 1,
    with_loads: bool = False,
    max_residual: float = 1e-3,
    sink=None,
    keep_rows: int | None = None,
    progress: bool = False,
    chunk_steps: int | None = None,
    energy_bound: float = ENERGY_BALANCE_BOUND_PERCENT,
) -> Trajectory:
    """Integrate a formulation and record its trajectory and checks.

    The run goes in chunks (about :data:`CHUNK_WALL_S` of wall time each, or
    ``chunk_steps`` steps); between chunks the recorded states are checked
    (:func:`pinsusp.dynamics.recorder.divergence`: not finite, constraint
    residual above ``max_residual``, energy balance error above
    :data:`~pinsusp.dynamics.recorder.ENERGY_BALANCE_BOUND_PERCENT`), handed to
    ``sink`` and kept, and Ctrl-C is honoured (the run stops with an
    :class:`~pinsusp.errors.InterruptedRunError` "interrupted at t = ..." in
    ``error``, its valid rows kept, counted in ``rows`` and the trajectory in ``partial``;
    a Ctrl-C during the last chunk too, though its steps are all done: the message then
    says so, and the caller stops as asked; one after the run is the caller's own).

    Args:
        form: the formulation.
        duration: end time (s).
        dt: RK4 step (s); for ``adaptive`` and ``radau``, the output interval (s).
        integrator: ``"rk4"``, ``"adaptive"`` (DOP853 with rtol/atol) or
            ``"radau"`` (scipy's implicit Radau IIA with rtol/atol, the same
            recording and projection between steps).
        rtol: relative tolerance (adaptive).
        atol: absolute tolerance (adaptive).
        every: record every N-th step (RK4) or output time (adaptive); the
            last state is always recorded.
        with_loads: record the cut-joint loads.
        max_residual: a constraint residual above this (m) counts as divergence.
        sink: called with each :class:`~pinsusp.dynamics.recorder.Block` of
            valid rows in order (streaming output).
        keep_rows: keep at most about this many rows in the trajectory, evenly
            thinned (None: every recorded row); the summary covers all rows.
        progress: show a tqdm bar on stderr if the run lasts more than ~2 s.
        chunk_steps: fixed chunk size in steps (a multiple of ``every``; for
            tests), instead of sizes timed to the wall clock.
        energy_bound: the energy balance bound (percent of |H(0)|; ``inf``:
            none), see :func:`pinsusp.dynamics.recorder.divergence`.

    Returns:
        The trajectory; if the run stopped early, ``error`` holds the reason
        and the arrays hold the valid part.

    Raises:
        InputError: invalid settings.
    """
    n_steps, rtol, atol = _check_settings(
        duration, dt, integrator, every, chunk_steps, rtol, atol, energy_bound
    )
    rec = Recorder(form, max_residual=max_residual, with_loads=with_loads, sink=sink,
                   keep_rows=keep_rows, balance_bound=energy_bound)  # fmt: skip
    x0 = form.initial_state()
    counter = _Counter(form.rhs)
    bar = tqdm(total=n_steps, unit="step", delay=2.0, file=sys.stderr, leave=False,
               dynamic_ncols=True, disable=not progress)  # fmt: skip
    prog = _Progress(bar)
    t0 = time.perf_counter()
    with _Stop() as stop:
        with bar:
            rec.add([0.0], [x0])
            if integrator == "rk4":
                chunks = _rk4_chunks(form, x0, n_steps, dt, every, prog, stop,
                                     _Chunks(every, chunk_steps))  # fmt: skip
            else:
                chunks = _adaptive_chunks(form, counter, x0, n_steps, dt, every, rtol, atol,
                                          prog, stop, CHUNK_WALL_S,
                                          _solver_class(integrator))  # fmt: skip
            error = _record(chunks, rec, prog)
        wall = time.perf_counter() - t0 - rec.seconds
        meta = {
            "integrator": integrator,
            "dt": dt,
            "duration": duration,
            "rtol": rtol,
            "atol": atol,
            "every": every,
            "loop": "native" if integrator == "rk4" and form.native_rk4 is not None else "python",
        }
        n_rhs = 4 * prog.steps if integrator == "rk4" else counter.n
        tr = _trajectory(rec, len(x0), with_loads, prog.steps, n_rhs, wall, rec.error or error,
                         meta)  # fmt: skip
        # a Ctrl-C in the last chunk, or since, still stops the run; one after take() is the
        # caller's (delivered again when the handler is restored)
        if stop.take() and tr.error is None:
            done = prog.k >= n_steps
            tr.error = InterruptedRunError.at(prog.t, **({"kept": _LAST_STEP_DONE} if done else {}))
        if isinstance(tr.error, InterruptedRunError):  # the rows kept, on the error too
            tr.error.rows, tr.error.partial = tr.rows_total, tr
    return tr


def _check_settings(duration, dt, integrator, every, chunk_steps, rtol, atol, energy_bound):
    """(steps, rtol, atol) of valid settings of :func:`run`; InputError otherwise."""
    n_steps = validate_times(duration, dt)
    if integrator not in INTEGRATORS:
        raise InputError(f"unknown integrator {integrator!r}; valid: {', '.join(INTEGRATORS)}")
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise InputError(f"every must be a positive integer, got {every!r}")
    if every > MAX_EVERY:
        raise InputError(f"every={every!r} is above the limit of {MAX_EVERY:.0e} steps")
    if chunk_steps is not None and (chunk_steps < 1 or chunk_steps % every):
        raise InputError(f"chunk_steps must be a positive multiple of every, got {chunk_steps!r}")
    rtol = _positive("rtol", rtol)
    atol = _positive("atol", atol)
    if integrator in ADAPTIVE_SOLVERS and rtol < MIN_RTOL:  # scipy would warn and raise it
        raise InputError(
            f"rtol={rtol!r} is below {MIN_RTOL:.3g} (100 x the double's epsilon, the least "
            "relative tolerance scipy's DOP853 and Radau take)"
        )
    if not energy_bound > 0:  # also refuses NaN
        raise InputError(f"energy bound must be a positive percentage, got {energy_bound!r}")
    return n_steps, rtol, atol


def _record(chunks, rec: Recorder, prog: _Progress) -> SimulationError | None:
    """Hand each chunk of the stepping loop to the recorder; the error that stopped it.

    A failure that is not a SimulationError (a singular matrix, a formulation's
    InputError during the run) is reworded as one at the time reached: no user
    value failed, so it is never exit code 2.
    """
    try:
        for times, states in chunks:
            if not rec.add(times, states):
                break
    except SimulationError as exc:
        return exc
    except (InputError, np.linalg.LinAlgError) as exc:
        return _as_simulation_error(exc, prog.t)
    finally:
        chunks.close()
    return None


def _trajectory(rec: Recorder, nq, with_loads, steps, n_rhs, wall, error, meta) -> Trajectory:
    """The :class:`Trajectory` of the recorder's kept rows."""
    rows = rec.rows()
    return Trajectory(
        t=np.array([r[1] for r in rows]),
        s=np.array([r[2] for r in rows]),
        y=np.array([r[3] for r in rows]),
        report_q=np.array([r[4] for r in rows]),
        checks=np.array([r[5] for r in rows]).reshape(-1, len(CHECK_NAMES)),
        loads=np.array([r[6] for r in rows]) if with_loads else None,
        states=np.array([r[7] for r in rows]).reshape(-1, nq),
        steps=steps,
        rhs_evaluations=n_rhs,
        wall_time_s=wall,
        checks_time_s=rec.seconds,
        error=error,
        meta=meta,
        rows_total=rec.rows_total,
        extrema=rec.extrema.copy(),
    )
