"""The ``pinsusp`` command line.

Every command accepts ``--json`` and then prints exactly one JSON object on
stdout.  Errors go to stderr as one line ``pinsusp: error: ...`` (no
traceback): exit code 2 for bad input (unknown model, bad numbers, unreachable
(s, y), unwritable paths, malformed files), 1 for a run that failed
(divergence, singularity).  Units are SI (m, s, rad, N, J).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence

import numpy as np

from .errors import InputError, PinsuspError

__all__ = ["build_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str):
        raise InputError(f"{self.prog}: {message}")


def _finite_float(text: str) -> float:
    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(val):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return val


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _pos_int(text: str) -> int:
    try:
        val = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if val < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer: {text!r}")
    return val


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        if math.isfinite(v):
            return v
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _emit(args, payload: dict, text: Callable[[], str]) -> None:
    if args.json:
        sys.stdout.write(json.dumps(_jsonable(payload), allow_nan=False) + "\n")
    else:
        sys.stdout.write(text() + "\n")


# ------------------------------------------------------------------ info
def _cmd_info(args) -> int:
    from .describe import describe, describe_text
    from .model import load

    susp = load(args.model)
    info = describe(susp)
    _emit(args, info, lambda: describe_text(info))
    return 0


# ------------------------------------------------------------ kinematics
def _cmd_kinematics(args) -> int:
    from . import coordinates
    from . import kinematics as kin
    from .model import create_data, load

    susp = load(args.model)
    data = create_data(susp)
    q = kin.solve(susp, data, args.rack, args.travel)
    rq = coordinates.report_q(susp, data, q)
    hps = kin.hardpoints(susp, data, q)
    res = float(np.linalg.norm(kin.constraint_residual(susp, data, q)))
    payload = {
        "model": susp.name,
        "rack": args.rack,
        "travel": args.travel,
        "report_q": rq.tolist(),
        "report_q_names": list(susp.chart.names),
        "hardpoints": {k: v.tolist() for k, v in hps.items()},
        "constraint_residual": res,
        "pinocchio_q": q.tolist(),
        "pinocchio_joint_names": [susp.model.names[j] for j in range(1, susp.model.njoints)],
    }

    def text() -> str:
        lines = [f"{susp.name}: s = {args.rack:g} m, y = {args.travel:g} m", "report coordinates:"]
        lines += [f"  {n:8s} {v: .9f}" for n, v in zip(susp.chart.names, rq, strict=True)]
        lines.append("hardpoints in {0} (m):")
        lines += [f"  {n:13s} {p[0]: .6f} {p[1]: .6f} {p[2]: .6f}" for n, p in hps.items()]
        lines.append(f"constraint residual |eta| = {res:.3g} m")
        return "\n".join(lines)

    _emit(args, payload, text)
    return 0


# -------------------------------------------------------------- simulate
def _cmd_simulate(args) -> int:
    from .simulate import check_writable, simulate, write_csv

    if args.csv:
        check_writable(args.csv)
    if args.plots:
        check_writable(args.plots, directory=True)
    result = simulate(
        args.model,
        damper=args.damper,
        duration=args.duration,
        dt=args.dt,
        s0=args.s0,
        y0=args.y0,
        integrator=args.integrator,
        rtol=args.rtol,
        atol=args.atol,
        stabilisation=args.stabilisation,
        every=args.every,
        loads=args.loads,
        space=args.space,
        formulation=args.formulation,
    )
    summary = result.summary()
    written = {}
    if args.csv and len(result.trajectory.t):
        written["csv"] = str(write_csv(result, args.csv))
    if args.plots and len(result.trajectory.t) > 1:
        from .plots import write_plots

        written["plots"] = [str(p) for p in write_plots(result, args.plots)]
    summary.update(written)

    def text() -> str:
        s = summary
        lines = [
            f"{s['model']} free fall ({'spring + damper' if s['damper'] else 'spring only'}), "
            f"{s['space']} space, {s['formulation']}, {s['integrator']}"
            + (f" dt = {s['dt']:g} s" if s["integrator"] == "rk4" else f" rtol = {s['rtol']:g}"),
            f"  steps {s['steps']}, rhs evaluations {s['rhs_evaluations']}, "
            f"wall time {s['wall_time_s']:.3f} s (+ checks {s['checks_time_s']:.3f} s)",
        ]
        if s.get("max_constraint_residual") is not None:
            lines += [
                f"  max |eta|      = {s['max_constraint_residual']:.3g} m",
                f"  max |J q'|     = {s['max_velocity_residual']:.3g} m/s",
                f"  max |dH|       = {s['max_energy_error_percent']:.3g} % of H(0)",
                f"  max |H+W-H0|   = {s['max_energy_balance_error_percent']:.3g} % of H(0)",
                f"  final t = {s['final_t']:g} s: s = {s['final_s']:.6f} m, "
                f"y = {s['final_y']:.6f} m",
            ]
        for k in ("csv", "plots"):
            if k in written:
                val = written[k]
                lines.append(f"  wrote {', '.join(val) if isinstance(val, list) else val}")
        return "\n".join(lines)

    _emit(args, summary, text)
    if result.error is not None:
        raise result.error
    return 0


# ---------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pinsusp`` (one subcommand per job)."""
    p = _Parser(prog="pinsusp", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def common(sp) -> None:
        sp.add_argument(
            "model", help="macpherson, double_wishbone, or a .toml/.json hardpoint file"
        )
        sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")

    sp = sub.add_parser("info", help="bodies, joints, loops, nq, nv, constraint rows, mobility")
    common(sp)
    sp.set_defaults(func=_cmd_info)

    sp = sub.add_parser("kinematics", help="closed-loop kinematics at rack travel and wheel travel")
    common(sp)
    sp.add_argument("--rack", type=_float, required=True, metavar="S", help="rack travel s (m)")
    sp.add_argument("--travel", type=_float, required=True, metavar="Y",
                    help="wheel travel y: vertical motion of the contact point (m)")  # fmt: skip
    sp.set_defaults(func=_cmd_kinematics)

    sp = sub.add_parser("simulate", help="free fall with its checks (report Sections 3.3-4.8)")
    common(sp)
    sp.add_argument("--damper", action="store_true", help="include strut/leg and tyre dampers")
    sp.add_argument("--duration", type=_float, default=2.0, help="simulated time (s, default 2)")
    sp.add_argument("--dt", type=_float, default=1e-3,
                    help="RK4 step, or adaptive output interval (s, default 1e-3)")  # fmt: skip
    sp.add_argument("--s0", type=_finite_float, default=0.05, help="initial rack travel (m)")
    sp.add_argument("--y0", type=_finite_float, default=0.05, help="initial wheel travel (m)")
    sp.add_argument("--integrator", default="rk4", help="rk4 (default) or adaptive (DOP853)")
    sp.add_argument("--rtol", type=_float, default=1e-8, help="adaptive relative tolerance")
    sp.add_argument("--atol", type=_float, default=1e-10, help="adaptive absolute tolerance")
    sp.add_argument("--stabilisation", default="projection",
                    help="projection (default), baumgarte or none")  # fmt: skip
    sp.add_argument("--every", type=_pos_int, default=1, help="record every N-th step")
    sp.add_argument("--loads", action="store_true", help="record cut-joint forces (N, {0})")
    sp.add_argument("--csv", metavar="FILE", help="write the trajectory as CSV")
    sp.add_argument("--plots", metavar="DIR", help="write the report's figures as PNG")
    sp.add_argument("--space", default="configuration",
                    help="configuration (default), actuator or partitioned")  # fmt: skip
    sp.add_argument("--formulation", default="pinocchio", help="pinocchio (default) or lagrange")
    sp.set_defaults(func=_cmd_simulate)

    for extra in _EXTRA_COMMANDS:
        extra(sub, common)
    return p


def _add_extra_commands() -> list[Callable]:
    """Subcommands provided by other modules (they import Pinocchio lazily)."""
    from .equilibrium import add_equilibrium_command
    from .kc import add_kc_command
    from .viz import add_view_command

    return [add_equilibrium_command, add_kc_command, add_view_command]


#: Hooks that add further subcommands.
_EXTRA_COMMANDS: list[Callable] = _add_extra_commands()


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pinsusp``; returns the exit code (0 ok, 1 failed run, 2 bad input)."""
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except InputError as exc:
        print(f"pinsusp: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except PinsuspError as exc:
        print(f"pinsusp: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pinsusp: error: interrupted", file=sys.stderr)
        return 1


def _one_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
