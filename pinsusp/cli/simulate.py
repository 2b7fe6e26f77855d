"""``pinsusp simulate MODEL``: the report's free fall with its checks."""

from __future__ import annotations

from pinsusp.cli.common import (
    add_model_arguments,
    emit,
    finite_float,
    output_folder,
    report_q_absent,
    stride,
)
from pinsusp.limits import (
    ENERGY_BALANCE_BOUND_PERCENT,
    MAX_STEPS,
    MIN_DT_FRACTION,
)
from pinsusp.limits import SIMULATE_KEEP_ROWS as KEEP_ROWS

__all__ = ["FORMULATIONS", "INTEGRATORS", "SPACES", "STABILISATIONS", "register"]

#: The choices --help lists (the domain's constants, which tests/test_cli.py checks
#: these against, import numpy and scipy: too slow for --help).
INTEGRATORS = ("rk4", "adaptive", "radau")
STABILISATIONS = ("projection", "baumgarte", "none")
SPACES = ("configuration", "actuator", "partitioned")
FORMULATIONS = ("pinocchio", "lagrange")


def _percent(text: str) -> float:
    """A percentage > 0; ``inf`` allowed (no bound)."""
    import argparse

    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not val > 0:
        raise argparse.ArgumentTypeError(f"must be a positive percentage or inf: {text!r}")
    return val


#: The report's RK4 step (s), the default of every model without bushings.
_REPORT_DT = 1e-3


def _check_default_duration(duration: float) -> None:
    """Refuse, before any work, a duration no default step can run (it is 1e-3 s or shorter).

    Raises:
        InputError: ``duration`` not positive, or more than MAX_STEPS steps of 1e-3 s.
    """
    from pinsusp.dynamics.integrators import validate_default_duration

    validate_default_duration(duration, _REPORT_DT, "a bushed model")


def _check_rk4_step(args):
    """The model to simulate, its step set; a bushed model's RK4 step above its limit is refused.

    Explicit RK4 is stable only for dt <= 2 sqrt(2) / omega_max (the fastest linearised
    mode about the ride height, ``pinsusp info``); beyond it a bushing mode blows up.
    Without ``--dt`` the step is the report's 1e-3 s, or on a bushed model the longest
    1e-3 / n s with omega_max dt <= 0.5 (the ride's rule, :func:`pinsusp.limits.step_for_pole`).
    """
    from pinsusp.dynamics.integrators import validate_times
    from pinsusp.errors import InputError
    from pinsusp.limits import STEP_POLE_PRODUCT, step_for_pole
    from pinsusp.model.suspension import load

    if args.dt is None:  # before any work: the default step is 1e-3 s or shorter
        _check_default_duration(args.duration)
    else:
        validate_times(args.duration, args.dt)
    susp = load(args.model)
    if (args.integrator, args.formulation) != ("rk4", "pinocchio") or (
        not susp.geometry.bushings
    ):  # other integrators and formulations: simulate() refuses bushings itself
        if args.dt is None:
            args.dt = _REPORT_DT
            validate_times(args.duration, args.dt)
        return susp
    from pinsusp.analysis.modes import linear_modes

    lm = linear_modes(susp)
    if args.dt is None:
        args.dt = step_for_pole(lm["omega_max"], STEP_POLE_PRODUCT, _REPORT_DT)
        try:
            validate_times(args.duration, args.dt)
        except InputError as exc:  # name the step as the default it is
            raise InputError(
                f"{exc} (dt={args.dt:.3g} s: the default RK4 step of {susp.name}, 1e-3 / n s with "
                "omega_max dt <= 0.5; give --dt or another --duration)"
            ) from None
    if args.dt > lm["h_max_rk4"]:
        raise InputError(
            f"dt={args.dt:g} s is above the largest stable RK4 step {lm['h_max_rk4']:.3g} s of "
            f"{susp.name} (fastest mode {lm['omega_max'] / (2 * 3.141592653589793):.0f} Hz, "
            "2 sqrt(2)/omega_max); use a smaller --dt or --integrator adaptive"
        )
    return susp


def _conventions(model, damper: bool) -> str:
    """The frame and tyre of the free fall, in one sentence (text and JSON ``conventions``)."""
    from pinsusp.model.forces import force_model

    fm = force_model(model)
    damping = f"ct {fm.ct:g} N s/m" if damper else "no damper"
    return (
        "frame: the report's {0} (docs/model.md#frames); tyre: two-way (the report's law), "
        f"kt {fm.kt:g} N/m, {damping}, from the model's data (the ride's rig uses its own)"
    )


def _cmd_simulate(args) -> int:
    import sys

    from pinsusp.dynamics.simulate import free_fall_start, simulate
    from pinsusp.io import atomic_write, check_writable

    if args.csv is not None:
        check_writable(args.csv)
    if args.plots is not None:
        output_folder(args.plots)
    model = _check_rk4_step(args)
    s0 = args.s0
    if s0 is None:  # the report's 0.05 m; a corner without a rack (no steering) has s = 0
        s0 = free_fall_start(model)[0]
    kwargs = dict(
        damper=args.damper,
        duration=args.duration,
        dt=args.dt,
        s0=s0,
        y0=args.y0,
        integrator=args.integrator,
        rtol=args.rtol,
        atol=args.atol,
        stabilisation=args.stabilisation,
        every=args.every,
        energy_bound=args.energy_bound,
        loads=args.loads,
        space=args.space,
        formulation=args.formulation,
        keep_rows=KEEP_ROWS,
        progress=not args.json and sys.stderr.isatty(),
    )
    written = {}
    if args.csv is not None:
        box = []

        def write(fh) -> None:
            box.append(simulate(model, csv_out=fh, **kwargs))

        written["csv"] = str(atomic_write(args.csv, write))
        result = box[0]
    else:
        result = simulate(model, **kwargs)
    summary = result.summary()
    if args.plots is not None and len(result.trajectory.t) > 1:
        from pinsusp.viz.plots import write_plots

        written["plots"] = [str(p) for p in write_plots(result, args.plots)]
    summary.update(written)
    summary["conventions"] = _conventions(model, args.damper)
    report_q_absent(summary, model.kind, ("final_report_q",))

    def text() -> str:
        s = summary
        lines = [
            f"{s['model']} free fall ({'spring + damper' if s['damper'] else 'spring only'}), "
            f"{s['space']} space, {s['formulation']}, {s['integrator']}"
            + (f" dt = {s['dt']:g} s" if s["integrator"] == "rk4" else f" rtol = {s['rtol']:g}"),
            f"  {s['conventions']}",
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

    emit(args, summary, text)
    if result.error is not None:
        raise result.error
    return 0


def register(sub) -> None:
    """Add ``pinsusp simulate MODEL [options]``."""
    sp = sub.add_parser(
        "simulate",
        help="free fall with its checks (report Sections 3.3-4.8)",
        description=(
            "Free fall with its checks (report Sections 3.3-4.8). A run stops as diverged (exit 1, "
            "the valid rows kept) at the first recorded state that is not finite, whose loop "
            "residual exceeds 1e-3 m, or whose energy balance error |H + W - H(0)| exceeds "
            f"--energy-bound (default {ENERGY_BALANCE_BOUND_PERCENT:g}) % of |H(0)|. Ctrl-C "
            "stops it the same way "
            "(\"interrupted at t = ...\"); a progress bar shows on stderr after 2 s (not with "
            "--json or when stderr is not a terminal)."
        ),
    )  # fmt: skip
    add_model_arguments(sp)
    sp.add_argument("--damper", action="store_true", help="include strut/leg and tyre dampers")
    sp.add_argument(
        "--duration", type=finite_float, default=2.0,
        help=f"simulated time (s, default 2; at most {MAX_STEPS:.0e} steps of dt)",
    )  # fmt: skip
    sp.add_argument("--dt", type=finite_float, default=None,
                    help="RK4 step, or adaptive/radau output interval (s, default 1e-3, the "
                         "report's; on a bushed model with RK4 the longest 1e-3 / n with "
                         "omega_max dt <= 0.5; at least "
                         f"duration x {MIN_DT_FRACTION:g})")  # fmt: skip
    sp.add_argument("--s0", type=finite_float, default=None,
                    help="initial rack travel (m; default 0.05, 0 without a rack)")  # fmt: skip
    sp.add_argument("--y0", type=finite_float, default=0.05, help="initial wheel travel (m)")
    sp.add_argument("--integrator", default="rk4", choices=INTEGRATORS,
                    help="rk4 (default), adaptive (DOP853) or radau (implicit Radau IIA); on a "
                         "bushed model an RK4 dt above 2 sqrt(2)/omega_max (pinsusp info) is "
                         "refused")  # fmt: skip
    sp.add_argument("--rtol", type=finite_float, default=1e-8, help="adaptive relative tolerance")
    sp.add_argument("--atol", type=finite_float, default=1e-10, help="adaptive absolute tolerance")
    sp.add_argument("--stabilisation", default="projection", choices=STABILISATIONS,
                    help="projection (default), baumgarte or none")  # fmt: skip
    sp.add_argument("--every", type=stride, default=1, metavar="N", help="record every N-th step")
    sp.add_argument(
        "--energy-bound",
        type=_percent,
        default=ENERGY_BALANCE_BOUND_PERCENT,
        metavar="PCT",
        help="energy balance error (percent of |H(0)|) that ends the run as diverged "
        f"(default {ENERGY_BALANCE_BOUND_PERCENT:g}; inf: none, for very long runs)",
    )
    sp.add_argument("--loads", action="store_true", help="record cut-joint forces (N, {0})")
    sp.add_argument(
        "--csv",
        metavar="FILE",
        help="write the trajectory as CSV (every row, streamed as the run goes)",
    )
    sp.add_argument("--plots", metavar="DIR",
                    help=f"write the report's figures as PNG (at most ~{KEEP_ROWS} rows, "
                         "evenly thinned)")  # fmt: skip
    sp.add_argument("--space", default="configuration", choices=SPACES,
                    help="configuration (default), actuator or partitioned")  # fmt: skip
    sp.add_argument("--formulation", default="pinocchio", choices=FORMULATIONS,
                    help="pinocchio (default) or lagrange")  # fmt: skip
    sp.set_defaults(func=_cmd_simulate)
