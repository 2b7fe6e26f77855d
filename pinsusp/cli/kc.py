"""``pinsusp kc MODEL``: K&C sweeps (parallel wheel travel, rack travel)."""

from __future__ import annotations

from pinsusp.cli.common import (
    MAX_POINTS,
    RACK_DEFAULT,
    TRAVEL_DEFAULT,
    add_model_arguments,
    add_rack_argument,
    add_steps_argument,
    add_travel_argument,
    emit,
    finite_float,
    output_folder,
    warn,
)
from pinsusp.cli.corner_load import add_corner_load_argument, apply_corner_load, report_convention
from pinsusp.cli.negative import allow_negative_numbers
from pinsusp.cli.paths import check_distinct

__all__ = ["MAX_POINTS", "register"]


def _cmd_kc(args) -> int:
    from pinsusp.analysis.kc import run_kc, summary_text, write_csv
    from pinsusp.io import check_writable
    from pinsusp.model.forces import force_warnings
    from pinsusp.model.suspension import load
    from pinsusp.viz.kc_plots import write_plots

    check_distinct(csv=args.csv, plots=args.plots)
    if args.csv is not None:
        check_writable(args.csv)
    if args.plots is not None:
        output_folder(args.plots)
    susp, info = apply_corner_load(args, load(args.model))
    result = run_kc(
        susp,
        travel=tuple(args.travel),
        rack=None if args.rack is None else tuple(args.rack),
        steps=args.steps,
        start=args.start,
        half_track=args.half_track,
        fy=args.fy,
        fx=args.fx,
    )
    written = {}
    sheet_warnings = []
    if args.csv is not None:
        written["csv"] = str(write_csv(result, args.csv))
    if args.plots is not None:
        from pinsusp.analysis.compliance import run_compliance
        from pinsusp.errors import UnreachableError
        from pinsusp.viz.kc_sheet import write_sheet

        try:
            comp = run_compliance(susp, loads=("fy", "fx_brake", "mz"), points=21)
        except UnreachableError as exc:  # a load in the default range folds the linkage
            comp = None
            sheet_warnings.append(
                f"the K&C sheet's compliance row is empty: {exc}; pinsusp compliance "
                "--load L --range MIN MAX runs a narrower sweep"
            )
        written["plots"] = [str(p) for p in write_plots(result, args.plots)]
        written["sheet"] = [str(p) for p in write_sheet(result, args.plots, comp)]
    payload = result.as_dict()
    payload.update(written)
    eq = result.equilibrium
    convention = report_convention(payload, susp, info)
    tyre_force = None if eq is None else eq.tyre_force
    warn(
        payload,
        force_warnings(susp, static_tyre_force=tyre_force, corner_load=args.corner_load)
        + sheet_warnings,
    )

    def text() -> str:
        out = summary_text(result) + f"\n{convention}"
        for k, v in written.items():
            out += f"\nwrote {k}: " + (
                f"{len(v)} files in {args.plots}"
                if k == "plots"
                else ", ".join(v)
                if isinstance(v, list)
                else v
            )
        return out

    emit(args, payload, text)
    return 0


def register(sub) -> None:
    """Add ``pinsusp kc MODEL [--travel MIN MAX] [--rack MIN MAX] [--steps N] ...``."""
    sp = sub.add_parser(
        "kc", help="K&C sweeps: parallel wheel travel and rack travel, kinematic curves"
    )
    allow_negative_numbers(sp)
    add_model_arguments(sp)
    add_travel_argument(
        sp, "wheel travel from the start pose (m, default {:g} {:g})".format(*TRAVEL_DEFAULT)
    )
    add_rack_argument(
        sp,
        "steering range s: rack travel (m, default {:g} {:g}) or, for a Pitman arm, its angle "
        "(rad, default the description's steering_range)".format(*RACK_DEFAULT),
        default=None,
    )
    add_steps_argument(sp, f"points per sweep (default 201, at most {MAX_POINTS})", default=201)
    sp.add_argument(
        "--start",
        choices=("equilibrium", "design"),
        default="equilibrium",
        help="start pose of both sweeps (default: static equilibrium)",
    )
    add_corner_load_argument(sp)
    sp.add_argument(
        "--half-track",
        type=finite_float,
        default=None,
        metavar="M",
        help="centreline to design contact point (m; default from the file, "
        "else the contact point's lateral distance from o1)",
    )
    sp.add_argument(
        "--fy", type=finite_float, default=0.0, metavar="N",
        help="constant lateral force at the contact patch along the sweeps (N, +y outboard)",
    )  # fmt: skip
    sp.add_argument(
        "--fx", type=finite_float, default=0.0, metavar="N",
        help="constant longitudinal force at the contact patch along the sweeps (N, +x forward)",
    )  # fmt: skip
    sp.add_argument("--csv", metavar="FILE", help="write both sweeps as CSV (SI units)")
    sp.add_argument(
        "--plots", metavar="DIR",
        help="write one PNG per curve (mm, degrees) and the K&C sheet (PNG and PDF)",
    )  # fmt: skip
    sp.set_defaults(func=_cmd_kc)
