"""Run a free fall: choose a formulation, integrate, summarise, write outputs.

:func:`simulate` is what ``pinsusp simulate`` calls.  It builds the requested
formulation (Pinocchio or Lagrangian, configuration or actuator space, or
the Pinocchio coordinate-partitioned reduction of :mod:`pinsusp.dynamics.partition`),
integrates it with :func:`pinsusp.dynamics.integrators.run` and returns a
:class:`SimulationResult`.  :func:`write_csv` writes a trajectory atomically
(a temporary file renamed into place), so an output file is either complete or
absent.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np

from pinsusp.dynamics.integrators import INTEGRATORS, Trajectory, run
from pinsusp.dynamics.recorder import ENERGY_BALANCE_BOUND_PERCENT
from pinsusp.errors import InputError, SimulationError
from pinsusp.io import atomic_write, json_value

__all__ = [
    "FORMULATIONS",
    "SPACES",
    "CsvStream",
    "SimulationResult",
    "csv_columns",
    "free_fall_start",
    "make_formulation",
    "simulate",
    "write_csv",
]

SPACES = ("configuration", "actuator", "partitioned")
FORMULATIONS = ("pinocchio", "lagrange")
#: The report's free-fall start (s0, y0) (m).
FREE_FALL = (0.05, 0.05)


def free_fall_start(susp) -> tuple[float, float]:
    """The report's free-fall start (s0, y0) = (0.05, 0.05) m; s0 = 0 without a rack.

    A corner without steering (no rack: ``susp.rack_index is None``) has s = 0 always.
    """
    s0, y0 = FREE_FALL
    return (s0 if susp.rack_index is not None else 0.0, y0)


@dataclass
class SimulationResult:
    """A finished (or stopped) run and its settings.

    Attributes:
        model: the model name.
        kind: ``"macpherson"`` or ``"double_wishbone"``.
        damper: whether the dampers were on.
        space, formulation, integrator, stabilisation: the method.
        trajectory: the recorded trajectory and its checks.
        mass_matrix_dim: dimension of the mass matrix the method solves.
        load_names: cut joints whose loads were recorded.
    """

    model: str
    kind: str
    damper: bool
    space: str
    formulation: str
    integrator: str
    stabilisation: str
    trajectory: Trajectory
    mass_matrix_dim: int
    load_names: tuple[str, ...]
    report_names: tuple[str, ...]

    @property
    def error(self) -> SimulationError | None:
        """The error that stopped the run early, or None."""
        return self.trajectory.error

    def summary(self) -> dict:
        """The JSON summary of ``pinsusp simulate`` (SI units)."""
        tr = self.trajectory
        meta = tr.meta
        out = {
            "model": self.model,
            "kind": self.kind,
            "damper": self.damper,
            "space": self.space,
            "formulation": self.formulation,
            "integrator": self.integrator,
            "stabilisation": self.stabilisation,
            "duration": meta["duration"],
            "dt": meta["dt"],
            "rtol": meta["rtol"] if self.integrator != "rk4" else None,
            "atol": meta["atol"] if self.integrator != "rk4" else None,
            "steps": tr.steps,
            "rhs_evaluations": tr.rhs_evaluations,
            "wall_time_s": tr.wall_time_s,
            "loop": meta["loop"],
            "checks_time_s": tr.checks_time_s,
            "mass_matrix_dim": self.mass_matrix_dim,
            "recorded_rows": len(tr.t) if tr.rows_total is None else tr.rows_total,
            "completed": tr.error is None,
            "error": None if tr.error is None else str(tr.error),
            "final_t": float(tr.t[-1]) if len(tr.t) else None,
            "final_s": float(tr.s[-1]) if len(tr.t) else None,
            "final_y": float(tr.y[-1]) if len(tr.t) else None,
            "report_q_names": list(self.report_names),
            "final_report_q": [json_value(v) for v in tr.report_q[-1]] if len(tr.t) else None,
        }
        if "independent_coordinates" in meta:
            out["independent_coordinates"] = meta["independent_coordinates"]
        if len(tr.t):
            out.update(tr.summary())
            if not self.damper:
                out["max_energy_balance_error_percent"] = out["max_energy_error_percent"]
        return out


def make_formulation(
    susp, *, damper: bool, s0: float, y0: float, space: str, formulation: str,
    stabilisation: str,
):  # fmt: skip
    """Build the formulation object for :func:`pinsusp.dynamics.integrators.run`.

    Args:
        susp: the loaded suspension (:func:`pinsusp.load`).
        damper: include the dampers.
        s0: initial rack travel (m).
        y0: initial wheel travel (m).
        space: ``"configuration"``, ``"actuator"`` (the driven coordinates: (s, y),
            or y without a rack) or ``"partitioned"`` (m joint coordinates, m the
            mobility, re-chosen as the linkage moves; Pinocchio only).
        formulation: ``"pinocchio"`` or ``"lagrange"``.
        stabilisation: ``"projection"``, ``"baumgarte"`` or ``"none"``
            (configuration space).

    A bushed corner (:mod:`pinsusp.dynamics.bushed`) runs on the Pinocchio model only (each
    space), from its held static equilibrium at (s0, y0).
    """
    if space not in SPACES:
        raise InputError(f"unknown space {space!r}; valid: {', '.join(SPACES)}")
    if formulation not in FORMULATIONS:
        raise InputError(f"unknown formulation {formulation!r}; valid: {', '.join(FORMULATIONS)}")
    for name, val in (("s0", s0), ("y0", y0)):
        if not math.isfinite(val):
            raise InputError(f"{name} must be a finite number of metres, got {val!r}")
    if space == "partitioned" and formulation != "pinocchio":
        raise InputError(
            f"the partitioned space is built on the Pinocchio model only, not {formulation!r}"
        )
    if susp.geometry.bushings:  # more than (s, y): start from the held static equilibrium
        if formulation != "pinocchio":
            raise InputError(
                f"{susp.name} has bushings: its free fall runs on the Pinocchio model only, "
                f"not {formulation}/{space}"
            )
        from pinsusp.dynamics.bushed import BushedConfiguration

        if space == "configuration":
            return BushedConfiguration(susp, damper=damper, s0=s0, y0=y0,
                                       stabilisation=stabilisation)  # fmt: skip
        return _bushed_reduced(susp, space, damper=damper, s0=s0, y0=y0)
    if formulation == "lagrange":
        from pinsusp import lagrange

        if susp.params is None:
            raise InputError(
                f"the Lagrangian formulation needs one of the report's models, not {susp.source!r}"
            )
        lm = lagrange.build(susp.params)
        if space == "configuration":
            return lagrange.LagrangeConfiguration(
                lm, damper=damper, s0=s0, y0=y0, stabilisation=stabilisation
            )
        return lagrange.LagrangeActuator(lm, damper=damper, s0=s0, y0=y0)
    if space == "configuration":
        from pinsusp.dynamics.configuration import PinocchioConfiguration

        return PinocchioConfiguration(
            susp, damper=damper, s0=s0, y0=y0, stabilisation=stabilisation
        )
    if space == "partitioned":
        from pinsusp.dynamics.partition import PinocchioPartitioned

        return PinocchioPartitioned(susp, damper=damper, s0=s0, y0=y0)
    from pinsusp.dynamics.actuator import PinocchioActuator

    return PinocchioActuator(susp, damper=damper, s0=s0, y0=y0)


def _bushed_reduced(susp, space: str, *, damper: bool, s0: float, y0: float):
    """A bushed corner in the actuator or partitioned space, from the held static start.

    The configuration space's model and start (:class:`pinsusp.dynamics.bushed.
    BushedConfiguration`: the rack bushing commanded to s0, the held equilibrium at
    (s0, y0)); the actuator space's coordinates are (s, the bushing chains', y)
    (:func:`pinsusp.dynamics.driven.driven_rows`).
    """
    from pinsusp.model.held import commanded, held_equilibrium

    cmd = commanded(susp, s0)
    q0 = held_equilibrium(cmd, s0, y0).q
    if space == "partitioned":
        from pinsusp.dynamics.partition import PinocchioPartitioned

        return PinocchioPartitioned(cmd, damper=damper, s0=s0, y0=y0, q0=q0)
    from pinsusp.dynamics.actuator import PinocchioActuator

    return PinocchioActuator(cmd, damper=damper, s0=s0, y0=y0, q0=q0)


def simulate(
    model,
    *,
    damper: bool = False,
    duration: float = 2.0,
    dt: float = 1e-3,
    s0: float = 0.05,
    y0: float = 0.05,
    integrator: str = "rk4",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    stabilisation: str = "projection",
    every: int = 1,
    loads: bool = False,
    space: str = "configuration",
    formulation: str = "pinocchio",
    csv_out: IO[str] | None = None,
    keep_rows: int | None = None,
    progress: bool = False,
    chunk_steps: int | None = None,
    energy_bound: float = ENERGY_BALANCE_BOUND_PERCENT,
) -> SimulationResult:
    """Simulate the free fall of a suspension (report Sections 3.3, 4.3).

    Defaults reproduce the report: s(0) = y(0) = 0.05 m, zero velocity, 2 s,
    RK4 with h = 1e-3 s, tau = 0, configuration space.  A bushed corner starts
    at (s0, y0) with its bushing coordinates at their held static deflection
    (:mod:`pinsusp.dynamics.bushed`); its report coordinates are followed by
    the bushing coordinates (``report_names``, CSV columns).  Explicit RK4 is
    stable on it only below 2 sqrt(2)/omega_max (``pinsusp info``); the CLI
    refuses a larger dt.

    Args:
        model: a model name, a hardpoint-file path, or a loaded ``Suspension``.
        damper: include the strut/leg and tyre dampers.
        duration: simulated time (s).
        dt: RK4 step, or the adaptive integrator's output interval (s).
        s0: initial rack travel (m).
        y0: initial wheel travel (m).
        integrator: ``"rk4"``, ``"adaptive"`` (DOP853) or ``"radau"`` (implicit
            Radau IIA, order 5: stiff bushing modes).
        rtol: adaptive relative tolerance.
        atol: adaptive absolute tolerance.
        stabilisation: ``"projection"`` (default), ``"baumgarte"`` or ``"none"``.
        every: record every N-th step.
        loads: record the cut-joint forces (Pinocchio configuration space).
        space: ``"configuration"``, ``"actuator"`` or ``"partitioned"``.
        formulation: ``"pinocchio"`` or ``"lagrange"``.
        csv_out: an open text file (``newline=""``): the rows of :func:`write_csv`
            are streamed into it as the run goes (header first).
        keep_rows: keep about this many evenly spaced rows in the result
            (None: all); the summary and the CSV stream cover every row.
        progress: a tqdm progress bar on stderr for runs longer than ~2 s.
        chunk_steps: fixed chunk size in steps (see
            :func:`pinsusp.dynamics.integrators.run`).
        energy_bound: a recorded state whose energy balance error exceeds this
            percentage of |H(0)| ends the run as diverged (``math.inf``: no bound).

    Raises:
        InputError: invalid settings (checked before anything runs).
    """
    from pinsusp.dynamics.integrators import validate_times
    from pinsusp.model.suspension import Suspension, load

    validate_times(duration, dt)
    if integrator not in INTEGRATORS:
        raise InputError(f"unknown integrator {integrator!r}; valid: {', '.join(INTEGRATORS)}")
    susp = model if isinstance(model, Suspension) else load(model)
    form = make_formulation(
        susp, damper=damper, s0=s0, y0=y0, space=space, formulation=formulation,
        stabilisation=stabilisation,
    )  # fmt: skip
    if loads and (space, formulation) != ("configuration", "pinocchio"):
        raise InputError(
            f"loads (cut-joint forces) come from the Pinocchio configuration space, not "
            f"{formulation}/{space}"
        )
    history = None if form.coordinate_history is None else _CoordinateHistory(form)
    stream = None
    if csv_out is not None:
        stream = CsvStream(csv_out, _columns(form.report_names, form.load_names if loads else ()))
    sinks = [f for f in (history, stream) if f is not None]

    def sink(block) -> None:
        for f in sinks:
            f(block)

    traj = run(
        form, duration=duration, dt=dt, integrator=integrator, rtol=rtol, atol=atol,
        every=every, with_loads=loads, sink=sink if sinks else None, keep_rows=keep_rows,
        progress=progress, chunk_steps=chunk_steps, energy_bound=energy_bound,
    )  # fmt: skip
    if history is not None:  # the partitioned reduction
        traj.meta["independent_coordinates"] = history.changes
    return SimulationResult(
        model=susp.name,
        kind=susp.kind,
        damper=bool(damper),
        space=space,
        formulation=formulation,
        integrator=integrator,
        stabilisation=stabilisation if space == "configuration" else "kinematics",
        trajectory=traj,
        mass_matrix_dim=form.mass_matrix_dim,
        load_names=tuple(form.load_names) if loads else (),  # Pinocchio cut joints
        report_names=tuple(form.report_names),
    )


class _CoordinateHistory:
    """The partitioned run's coordinate changes over every row (a sink)."""

    def __init__(self, form) -> None:
        self.form = form
        self.changes: list[dict] = []

    def __call__(self, block) -> None:
        for entry in self.form.coordinate_history(block.t, block.states):
            if not self.changes or self.changes[-1]["joints"] != entry["joints"]:
                self.changes.append(entry)


def _columns(report_names, load_names) -> list[str]:
    cols = ["t", "s", "y", *report_names]
    cols += ["constraint_residual", "velocity_residual", "energy", "energy_error_percent"]
    cols += ["dissipated_work", "energy_balance_error_percent"]
    for name in load_names:
        cols += [f"load_{name}_x", f"load_{name}_y", f"load_{name}_z"]
    return cols


def csv_columns(result: SimulationResult) -> list[str]:
    """Column names of :func:`write_csv` (units in the README)."""
    return _columns(result.report_names, result.load_names)


class CsvStream:
    """Writes the rows of :func:`write_csv` as blocks of them arrive (a run's sink).

    The energy columns are relative to the first row's H(0) and W(0). Values
    are written with ``repr`` (shortest round-trip form; ``inf``/``-inf`` for
    the infinite Rodrigues parameters at a half turn), one CSV line per row.

    Args:
        fh: an open text file.
        columns: the header (:func:`csv_columns`).
    """

    def __init__(self, fh: IO[str], columns: list[str]) -> None:
        self.fh = fh
        self.h0: float | None = None
        self.hw0 = 0.0
        fh.write(",".join(columns) + "\r\n")

    def __call__(self, block) -> None:
        """Write a :class:`~pinsusp.dynamics.recorder.Block` of rows."""
        c = block.checks
        if self.h0 is None:
            self.h0 = float(c[0, 2])
            self.hw0 = float(c[0, 2] + c[0, 3])
        h = c[:, 2]
        de = 100.0 * (h - self.h0) / self.h0
        bal = 100.0 * ((h + c[:, 3]) - self.hw0) / self.h0
        parts = [block.t[:, None], block.s[:, None], block.y[:, None], block.report_q, c[:, :3],
                 de[:, None], c[:, 3:4], bal[:, None]]  # fmt: skip
        if block.loads is not None:
            parts.append(np.asarray(block.loads).reshape(len(block.t), -1))
        table = np.hstack([np.asarray(p, dtype=float) for p in parts]).tolist()
        self.fh.write("".join(",".join(map(repr, row)) + "\r\n" for row in table))


def write_csv(result: SimulationResult, path: str | os.PathLike) -> Path:
    """Write the recorded trajectory as CSV (atomically); see :func:`csv_columns`.

    Report coordinates that are infinite (the Rodrigues parameters at a
    180-degree knuckle rotation) are written as ``inf`` / ``-inf``.  The rows are
    those the result kept (all of them unless the run was given ``keep_rows``);
    ``pinsusp simulate --csv`` streams every row as the run goes (``csv_out``).
    """
    from pinsusp.dynamics.recorder import Block

    tr = result.trajectory
    cols = csv_columns(result)
    block = Block(t=tr.t, s=tr.s, y=tr.y, report_q=tr.report_q, checks=tr.checks,
                  loads=tr.loads if result.load_names else None, states=tr.states)  # fmt: skip

    def write(fh) -> None:
        stream = CsvStream(fh, cols)
        if len(tr.t):
            stream(block)

    return atomic_write(path, write)
