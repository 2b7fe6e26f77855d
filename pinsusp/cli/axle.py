"""``pinsusp axle FILE --test parallel|opposite|single|steer``: axle rig tests (docs/axle.md)."""

from __future__ import annotations

from pathlib import Path

from pinsusp.cli.common import (
    add_steps_argument,
    add_travel_argument,
    emit,
    finite_float,
    output_folder,
)
from pinsusp.cli.paths import check_distinct, output_path

__all__ = ["register"]

_TESTS = ("parallel", "opposite", "single", "steer", "roll", "static")


def _check_options(args) -> None:
    """Options that belong to another test: one line, exit 2."""
    from pinsusp.errors import InputError

    steer = args.test == "steer"
    roll = args.test == "roll"
    wrong = [
        (args.roll is not None and not roll, "--roll", "--test roll"),
        (args.lateral_split is not None and not roll, "--lateral-split", "--test roll"),
        (args.lateral_force is not None and not roll, "--lateral-force", "--test roll"),
        (args.travel is not None and roll, "--travel", "the wheel-travel tests (--roll)"),
        (args.fx is not None and args.test != "static", "--fx", "--test static"),
        (args.fy is not None and args.test != "static", "--fy", "--test static"),
        (args.load_at is not None and args.test != "static", "--load-at", "--test static"),
        (args.travel is not None and args.test == "static", "--travel", "the wheel-travel tests"),
        (args.side is not None and args.test != "single", "--side", "--test single"),
        (args.travel is not None and steer, "--travel", "the wheel-travel tests"),
        (args.rack is not None and steer, "--rack", "the wheel-travel tests (--rack-travel)"),
        (args.rack_travel is not None and not steer, "--rack-travel", "--test steer"),
        (args.hand_wheel is not None and not steer, "--hand-wheel", "--test steer"),
        (args.ackermann_track is not None and not steer, "--ackermann-track", "--test steer"),
        (args.rack_travel is not None and args.hand_wheel is not None, "--hand-wheel",
         "--test steer without --rack-travel (give one range)"),
    ]  # fmt: skip
    for bad, flag, where in wrong:
        if bad:
            raise InputError(f"axle: {flag} applies to {where} only")


def _cmd_axle(args) -> int:
    from pinsusp.axle import load_axle
    from pinsusp.io import check_writable

    _check_options(args)
    check_distinct(csv=args.csv, plots=args.plots, html=args.html)
    if args.csv is not None:
        check_writable(args.csv)
    if args.plots is not None:
        output_folder(args.plots, parents=True)
    if args.html is not None:
        check_writable(args.html)
    axle = load_axle(args.model)
    if args.steps is None:
        args.steps = 13 if args.test == "roll" else 21
    if args.test == "static":
        from pinsusp.axle import static_load as rep

        run = rep.run_static(
            axle, tuple(args.fx or (0.0, 0.0)), tuple(args.fy or (0.0, 0.0)),
            (args.load_at or "contact").replace("-", "_"), args.rack or 0.0,
        )  # fmt: skip
    elif args.test == "roll":
        from pinsusp.axle import roll_report as rep
        from pinsusp.axle.roll import run_roll

        run = run_roll(
            axle, tuple(args.roll or (-3.0, 3.0)), args.steps, args.rack or 0.0,
            split=args.lateral_split or "load",
            lateral_force=1000.0 if args.lateral_force is None else args.lateral_force,
        )  # fmt: skip
    elif args.test == "steer":
        from pinsusp.axle import steer_report as rep
        from pinsusp.axle.steer import run_steer

        run = run_steer(
            axle, None if args.rack_travel is None else tuple(args.rack_travel), args.steps,
            hand_wheel=None if args.hand_wheel is None else tuple(args.hand_wheel),
            track=args.ackermann_track or "kingpin",
        )  # fmt: skip
    else:
        from pinsusp.axle import rig as rep

        run = rep.run_test(
            axle, args.test, tuple(args.travel or (-0.05, 0.05)), args.steps,
            args.rack or 0.0, args.side or "left",
        )  # fmt: skip
    out = rep.payload(run)
    note = ""
    if axle.bushings is not None:  # said in the conventions: the sweeps' static solves
        from pinsusp.axle.compliant import NOTE, with_note

        out["conventions"] = with_note(out.get("conventions"))
        note = f"\n  {NOTE}"
    written = _write(args, axle, run, rep, out)
    if written:
        out["written"] = written
    emit(args, out, lambda: rep.summary_text(run) + note + "".join(_wrote(written)))
    return 0


def _write(args, axle, run, rep, out: dict) -> dict:
    """The CSV, the figures (--plots) and the animation (--html) of a test: what was written."""
    written: dict = {}
    if args.csv is not None:
        written["csv"] = str(rep.write_csv(run, args.csv))
    if args.plots is not None:
        from pinsusp.io import json_value
        from pinsusp.viz.axle_plots import write_axle_figures

        written.update(write_axle_figures([json_value(out)], args.plots))
    if args.html is not None:
        from pinsusp.viz.axle_viewer import export_axle_html

        info = export_axle_html(axle, _configurations(run), args.html,
                                title=f"{axle.name}: {args.test}")  # fmt: skip
        written["html"] = info.pop("html")
        out["animation"] = info
    return written


def _configurations(run) -> list:
    """The solved configurations of a test, in order.

    Its poses; a roll test's points hold theirs; a static-load test has its unloaded and
    loaded states.
    """
    if hasattr(run, "poses"):
        return [p.q for p in run.poses]
    if hasattr(run, "points"):
        return [p.pose.q for p in run.points]
    return [run.unloaded.q, run.loaded.q]


def _wrote(written: dict):
    """The text's lines naming the files written."""
    for key, v in written.items():
        where = v if isinstance(v, str) else f"{len(v)} files in {Path(v[0]).parent}"
        yield f"\nwrote {key}: {where}"


def register(sub) -> None:
    """Add ``pinsusp axle FILE --test parallel|opposite|single|steer [--json --csv FILE]``."""
    sp = sub.add_parser(
        "axle", help="axle rig: parallel / opposite / single wheel travel, steering (Ackermann)"
    )
    sp.add_argument("model", metavar="FILE", help="an axle file (.toml, docs/axle.md)")
    sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sp.add_argument(
        "--test", choices=_TESTS, default="parallel",
        help="parallel (y_R = y_L), opposite (y_R = -y_L), single (one wheel, the other held "
        "at its design height) wheel travel, steer (rack sweep at the design heights: "
        "steer angles, Ackermann, steering ratio, turning circle), or roll (body roll with the "
        "total tyre force held: roll stiffness, roll centres, jacking), or static (loads per "
        "side: displacements, angle changes, compliance matrix); default parallel",
    )  # fmt: skip
    add_travel_argument(
        sp, "the swept wheel's travel (m, default -0.05 0.05; wheel-travel tests)", default=None
    )
    add_steps_argument(sp, "points (default 21; --test roll 13)", default=None)
    sp.add_argument(
        "--rack", type=finite_float, default=None, metavar="S",
        help="rack travel s held during a wheel-travel test (m, + to the vehicle's left; "
        "a Pitman-and-idler axle: the Pitman arm angle, rad; default 0)",
    )  # fmt: skip
    sp.add_argument(
        "--side", choices=("left", "right"), default=None,
        help="--test single: the moving wheel (default left; the other is held)",
    )  # fmt: skip
    sp.add_argument(
        "--rack-travel", type=finite_float, nargs=2, default=None, metavar=("MIN", "MAX"),
        help="--test steer: the rack travel range (m, default -0.05 0.05; a Pitman-and-idler "
        "axle: the Pitman arm angle range, rad, default -0.35 0.35)",
    )  # fmt: skip
    sp.add_argument(
        "--hand-wheel", type=finite_float, nargs=2, default=None, metavar=("MIN", "MAX"),
        help="--test steer: the hand-wheel angle range instead (deg, + steers left; needs "
        "[steering] rack_ratio, or box_ratio with a Pitman linkage)",
    )  # fmt: skip
    sp.add_argument(
        "--ackermann-track", choices=("kingpin", "contact"), default=None,
        help="--test steer: the track T of the Ackermann ideal, between the kingpin ground "
        "points (default) or the contact points, at the design pose",
    )  # fmt: skip
    sp.add_argument(
        "--roll", type=finite_float, nargs=2, default=None, metavar=("MIN", "MAX"),
        help="--test roll: the body roll range (deg, + left side up, ISO; default -3 3)",
    )  # fmt: skip
    sp.add_argument(
        "--fx", type=finite_float, nargs=2, default=None, metavar=("LEFT", "RIGHT"),
        help="--test static: longitudinal load per side (N, + forward, chassis axes)",
    )  # fmt: skip
    sp.add_argument(
        "--fy", type=finite_float, nargs=2, default=None, metavar=("LEFT", "RIGHT"),
        help="--test static: lateral load per side (N, + to the left, chassis axes)",
    )  # fmt: skip
    sp.add_argument(
        "--load-at", choices=("contact", "wheel-centre"), default=None,
        help="--test static: the loads act at the contact point (default) or the wheel centre",
    )  # fmt: skip
    sp.add_argument(
        "--lateral-split", default=None, metavar="load|equal|F",
        help="--test roll: how the force-based roll centre's lateral force splits between "
        "the tyres: in proportion to their vertical loads (default), equally, or the left's "
        "fraction F",
    )  # fmt: skip
    sp.add_argument(
        "--lateral-force", type=finite_float, default=None, metavar="N",
        help="--test roll: the total lateral ground force of the jacking forces (N, + to the "
        "left on the tyres; default 1000)",
    )  # fmt: skip
    sp.add_argument("--csv", metavar="FILE", help="write the sweep as CSV (SI units)")
    sp.add_argument(
        "--plots", type=output_path, metavar="DIR",
        help="write the axle sheet (PDF, a page per test, and PNG), one PNG per panel and "
        "the roll centre's front view into DIR",
    )  # fmt: skip
    sp.add_argument(
        "--html", type=output_path, metavar="FILE",
        help="write a standalone MeshCat animation of the axle over the test (plays offline)",
    )  # fmt: skip
    sp.set_defaults(func=_cmd_axle)
