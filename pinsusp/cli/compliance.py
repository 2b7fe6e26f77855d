"""``pinsusp compliance MODEL``: static compliance tests and the compliance matrix."""

from __future__ import annotations

from pinsusp.cli.common import add_model_arguments, emit, finite_float, output_folder, pos_int, warn
from pinsusp.cli.corner_load import add_corner_load_argument, apply_corner_load, report_convention
from pinsusp.cli.negative import allow_negative_numbers
from pinsusp.cli.paths import check_distinct
from pinsusp.limits import COMPLIANCE_FRICTION, COMPLIANCE_TRAIL

__all__ = ["MAX_POINTS", "register"]

#: The most points of one load sweep (each is a loaded equilibrium, about 1 ms).
MAX_POINTS = 10_000


def _points(text: str) -> int:
    """A point count from 2 to :data:`MAX_POINTS`."""
    import argparse

    n = pos_int(text)
    if not 2 <= n <= MAX_POINTS:
        raise argparse.ArgumentTypeError(f"must be from 2 to {MAX_POINTS}: {text!r}")
    return n


_LOADS = ("fy", "fx_brake", "fx_drive", "mz")


def _cmd_compliance(args) -> int:
    from pinsusp.analysis.compliance import compliance_text, run_compliance, write_csv
    from pinsusp.errors import InputError
    from pinsusp.io import check_writable
    from pinsusp.model.suspension import load

    check_distinct(csv=args.csv, plots=args.plots)
    if args.csv is not None:
        check_writable(args.csv)
    if args.plots is not None:
        output_folder(args.plots)
    loads = tuple(args.load) if args.load else _LOADS
    if args.range is not None and len(loads) != 1:
        raise InputError("--range needs exactly one --load (its unit is the load's: N or N m)")
    ranges = {loads[0]: tuple(args.range)} if args.range is not None else None
    if args.points < 2:
        raise InputError(f"--points must be at least 2, got {args.points}")
    susp, info = apply_corner_load(args, load(args.model))
    res = run_compliance(susp, loads=loads, ranges=ranges, points=args.points, rack=args.rack)
    written = {}
    if args.csv is not None:
        written["csv"] = str(write_csv(res, args.csv))
    if args.plots is not None:
        from pinsusp.viz.compliance_plots import write_plots

        written["plots"] = [str(p) for p in write_plots(res, args.plots)]
    payload = res.as_dict()
    payload.update(written)
    from pinsusp.model.forces import force_warnings

    convention = report_convention(payload, susp, info)
    warn(
        payload,
        force_warnings(susp, static_tyre_force=res.pad_force, corner_load=args.corner_load),
    )

    def text() -> str:
        out = compliance_text(res) + f"\n{convention}"
        for k, v in written.items():
            out += f"\nwrote {k}: " + (f"{len(v)} files in {args.plots}" if k == "plots" else v)
        return out

    emit(args, payload, text)
    return 0


def register(sub) -> None:
    """Add ``pinsusp compliance MODEL [--load L] [--range MIN MAX] [--points N] ...``."""
    sp = sub.add_parser(
        "compliance",
        help="static compliance tests (lateral/longitudinal force, aligning torque) and the "
        "wheel-centre compliance matrix",
    )
    allow_negative_numbers(sp)
    add_model_arguments(sp)
    sp.add_argument(
        "--load",
        choices=_LOADS,
        action="append",
        help="load case (repeatable; default all): fy = lateral force at the contact patch, "
        "fx_brake = longitudinal force there, fx_drive = longitudinal force at the wheel "
        "centre, mz = aligning torque",
    )
    sp.add_argument(
        "--range",
        type=finite_float,
        nargs=2,
        metavar=("MIN", "MAX"),
        help="load range (N, or N m for mz; default what the tyre can pass on a dry "
        f"road: +-mu F_z, F_z the static tyre force, mu = {COMPLIANCE_FRICTION:g}, and mz "
        f"+-mu F_z x {COMPLIANCE_TRAIL * 1e3:g} mm of pneumatic trail)",
    )
    sp.add_argument(
        "--points",
        type=_points,
        default=41,
        metavar="N",
        help=f"points per load sweep (default 41, from 2 to {MAX_POINTS})",
    )
    sp.add_argument(
        "--rack",
        type=finite_float,
        default=0.0,
        metavar="S",
        help="steering coordinate held: rack travel (m) or a Pitman arm's angle (rad), the "
        "model's own unit (default 0; the corner load is at the design pose, s = 0)",
    )
    add_corner_load_argument(sp)
    sp.add_argument("--csv", metavar="FILE", help="write every load sweep as CSV (SI units)")
    sp.add_argument("--plots", metavar="DIR", help="write one PNG page per load")
    sp.set_defaults(func=_cmd_compliance)
