"""Time integration of a formulation's first-order ODE (no Pinocchio here).

A *formulation* (Pinocchio or Lagrangian, configuration or actuator space)
exposes its state as a flat vector ``x`` in a local chart and implements the
:class:`Formulation` protocol.  Charts are re-centred (and the constraint
manifold re-projected) only between steps, in :meth:`Formulation.end_step`,
so that every Runge-Kutta step runs in one fixed chart: this is what keeps
RK4 4th order on a manifold (quaternions included), unlike adding tangent
vectors from different base points.

:func:`run` drives either fixed-step RK4 or scipy's adaptive DOP853
(``solve_ivp``'s method, used through its step API so that end_step can act
between steps), evaluates the checks after every step, stops with a
:class:`~pinsusp.errors.DivergenceError` when the state stops being finite or
a residual explodes, and returns a :class:`Trajectory`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.integrate import DOP853

from .errors import DivergenceError, InputError, PinsuspError, SimulationError

__all__ = [
    "Formulation",
    "CHECK_NAMES",
    "Trajectory",
    "rk4_step",
    "run",
    "validate_times",
    "INTEGRATORS",
]

INTEGRATORS = ("rk4", "adaptive")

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
        """Stabilise / re-centre after an accepted step; may raise SimulationError."""

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """The quantities of :data:`CHECK_NAMES` at state x."""

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q) at state x."""

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Cut-joint forces (n_cuts x 3, N, {0} axes) at state x."""


@dataclass
class Trajectory:
    """A recorded run.

    Attributes:
        t: recorded times (s).
        s, y: actuator coordinates (m).
        report_q: report coordinates, one row per recorded time.
        checks: :data:`CHECK_NAMES` columns per recorded time.
        loads: cut-joint loads per recorded time (n x cuts x 3, N) or None.
        max_checks: maxima over *every* step (not only recorded ones).
        steps: accepted steps; rhs_evaluations: right-hand-side calls.
        wall_time_s: wall time of the integration loop (s).
        error: the error that stopped the run early, or None.
        meta: formulation description and settings.
    """

    t: np.ndarray
    s: np.ndarray
    y: np.ndarray
    report_q: np.ndarray
    checks: np.ndarray
    loads: np.ndarray | None
    max_checks: dict[str, float]
    steps: int
    rhs_evaluations: int
    wall_time_s: float
    error: PinsuspError | None = None
    meta: dict = field(default_factory=dict)

    @property
    def energy_error_percent(self) -> np.ndarray:
        """dH% = 100 (H(t) - H(0)) / H(0) per recorded time."""
        h = self.checks[:, 2]
        return 100.0 * (h - h[0]) / h[0]

    @property
    def energy_balance_error_percent(self) -> np.ndarray:
        """100 (H(t) + W_dissipated(t) - H(0)) / H(0) per recorded time."""
        h = self.checks[:, 2] + self.checks[:, 3]
        return 100.0 * (h - h[0]) / self.checks[0, 2]


def rk4_step(f, t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge-Kutta step of dx/dt = f(t, x) in a fixed chart."""
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + (0.5 * h) * k1)
    k3 = f(t + 0.5 * h, x + (0.5 * h) * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def validate_times(duration: float, dt: float) -> None:
    """Reject non-positive, non-finite or inconsistent duration and dt (InputError)."""
    for name, val in (("duration", duration), ("dt", dt)):
        if not isinstance(val, (int, float)) or not math.isfinite(val) or val <= 0:
            raise InputError(f"{name} must be a positive finite number of seconds, got {val!r}")
    if dt > duration:
        raise InputError(f"dt={dt!r} s is larger than duration={duration!r} s")


class _Counter:
    def __init__(self, f) -> None:
        self.f = f
        self.n = 0

    def __call__(self, t, x):
        self.n += 1
        return self.f(t, x)


def _diverged(t: float, what: str) -> DivergenceError:
    return DivergenceError(f"run diverged at t = {t:.6g} s: {what}", t=t)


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
) -> Trajectory:
    """Integrate a formulation and record its trajectory and checks.

    Args:
        form: the formulation.
        duration: end time (s).
        dt: RK4 step (s); for ``adaptive``, the output interval (s).
        integrator: ``"rk4"`` or ``"adaptive"`` (DOP853 with rtol/atol).
        rtol: relative tolerance (adaptive).
        atol: absolute tolerance (adaptive).
        every: record every N-th step (RK4) or output time (adaptive).
        with_loads: record the cut-joint loads.
        max_residual: a constraint residual above this (m) is divergence.

    Returns:
        The trajectory; if the run stopped early, ``error`` holds the reason
        and the arrays hold the valid part.
    """
    validate_times(duration, dt)
    if integrator not in INTEGRATORS:
        raise InputError(f"unknown integrator {integrator!r}; valid: {', '.join(INTEGRATORS)}")
    if not isinstance(every, int) or every < 1:
        raise InputError(f"every must be a positive integer, got {every!r}")
    for name, val in (("rtol", rtol), ("atol", atol)):
        if not math.isfinite(val) or val <= 0:
            raise InputError(f"{name} must be a positive finite number, got {val!r}")
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * duration:
        raise InputError(f"duration={duration!r} s is not a whole number of dt={dt!r} s steps")
    f = _Counter(form.rhs)
    rec = _Recorder(form, with_loads)
    maxima = np.zeros(len(CHECK_NAMES))
    h0 = None
    error = None
    t0 = time.perf_counter()
    x = form.initial_state()
    try:
        chk = form.checks(0.0, x)
        h0 = chk[2]
        rec.add(0.0, x, chk)
        maxima = np.maximum(maxima, np.abs(chk))
        max_de = 0.0
        max_bal = 0.0
        for k, t, x, chk in _steps(form, f, x, n_steps, dt, integrator, rtol, atol):
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(chk))):
                raise _diverged(t, "the state is not finite")
            if chk[0] > max_residual:
                raise _diverged(t, f"constraint residual {chk[0]:.3g} m exceeds {max_residual:g} m")
            maxima = np.maximum(maxima, np.abs(chk))
            max_de = max(max_de, abs(chk[2] - h0))
            max_bal = max(max_bal, abs(chk[2] + chk[3] - h0))
            if k % every == 0:
                rec.add(t, x, chk)
    except SimulationError as exc:
        error = exc
    wall = time.perf_counter() - t0
    traj = rec.finish()
    max_checks = {n: float(v) for n, v in zip(CHECK_NAMES, maxima, strict=True)}
    if h0 is not None:
        max_checks["energy_error_percent"] = float(100.0 * max_de / abs(h0)) if error is None or True else 0.0
        max_checks["energy_balance_error_percent"] = float(100.0 * max_bal / abs(h0))
    return Trajectory(
        t=traj["t"],
        s=traj["s"],
        y=traj["y"],
        report_q=traj["q"],
        checks=traj["checks"],
        loads=traj["loads"],
        max_checks=max_checks,
        steps=rec.steps,
        rhs_evaluations=f.n,
        wall_time_s=wall,
        error=error,
        meta={"integrator": integrator, "dt": dt, "duration": duration, "rtol": rtol,
              "atol": atol, "every": every},  # fmt: skip
    )


def _steps(form, f, x, n_steps, dt, integrator, rtol, atol):
    """Yield (step index, t, x, checks) after every accepted step or output time."""
    if integrator == "rk4":
        for k in range(1, n_steps + 1):
            t = k * dt
            x = form.end_step(t, rk4_step(f, t - dt, x, dt))
            yield k, t, x, form.checks(t, x)
        return
    t_end = n_steps * dt
    t = 0.0
    first = None
    k = 0
    while k < n_steps:
        solver = DOP853(f, t, x, t_end, rtol=rtol, atol=atol, first_step=first)
        msg = solver.step()
        if solver.status == "failed" or msg is not None:
            raise _diverged(t, f"adaptive step failed ({msg})")
        dense = solver.dense_output()
        t_new = solver.t
        while k < n_steps and (k + 1) * dt <= t_new + 1e-12 * t_end:
            k += 1
            tk = k * dt
            xk = dense(tk) if tk < t_new else solver.y
            yield k, tk, xk, form.checks(tk, xk)
        first = min(solver.step_size, max(t_end - t_new, 1e-15)) if t_new < t_end else None
        t = t_new
        x = form.end_step(t, solver.y)


class _Recorder:
    def __init__(self, form, with_loads: bool) -> None:
        self.form = form
        self.with_loads = with_loads
        self.rows: list = []
        self.steps = 0

    def add(self, t, x, chk) -> None:
        s, y, q = self.form.outputs(t, x)
        loads = self.form.loads(t, x) if self.with_loads else None
        self.rows.append((t, s, y, q, chk, loads))
        self.steps = max(self.steps, 0)

    def finish(self) -> dict:
        r = self.rows
        return {
            "t": np.array([a[0] for a in r]),
            "s": np.array([a[1] for a in r]),
            "y": np.array([a[2] for a in r]),
            "q": np.array([a[3] for a in r]),
            "checks": np.array([a[4] for a in r]),
            "loads": np.array([a[5] for a in r]) if self.with_loads else None,
        }
