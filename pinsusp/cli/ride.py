"""``pinsusp ride MODEL --road KIND``: the corner on a post rig over a road profile."""

from __future__ import annotations

import argparse

from pinsusp.cli.common import (
    add_model_arguments,
    emit,
    finite_float,
    non_negative,
    output_folder,
    positive,
    stopped_line,
    stride,
    warn,
)
from pinsusp.cli.corner_load import add_corner_load_argument, apply_corner_load, report_convention
from pinsusp.cli.negative import allow_negative_numbers
from pinsusp.cli.paths import check_distinct
from pinsusp.limits import (
    MAX_PLAUSIBLE_TYRE_DAMPING,
    MAX_STEPS,
    MAX_TYRE_DAMPING,
    MIN_DT_FRACTION,
    RIDE_DEFAULT_TYRE,
    RIDE_MAX_DEFAULT_DT,
    RIDE_MAX_ROWS,
    RIDE_TYRE_DAMPING,
    STEP_POLE_PRODUCT,
    UNILATERAL_STEP_POLE_PRODUCT,
)

__all__ = ["add_rig_arguments", "make_rig", "register", "tyre_damping"]


def tyre_damping(text: str) -> float:
    """A tyre damping ct (N s/m): finite, from 0 to :data:`pinsusp.limits.MAX_TYRE_DAMPING`."""
    val = non_negative(text)
    if val > MAX_TYRE_DAMPING:
        raise argparse.ArgumentTypeError(
            f"at most {MAX_TYRE_DAMPING:g} N s/m, "
            f"{MAX_TYRE_DAMPING / MAX_PLAUSIBLE_TYRE_DAMPING:g} x the "
            f"{MAX_PLAUSIBLE_TYRE_DAMPING:g} N s/m a tyre plausibly has: {text!r}"
        )
    return val


def add_rig_arguments(sp: argparse.ArgumentParser) -> None:
    """The rig options shared by ``ride``, ``modes`` and ``frf``."""
    allow_negative_numbers(sp)
    g = sp.add_argument_group("rig")
    g.add_argument(
        "--sprung-mass",
        type=positive,
        default=None,
        metavar="KG",
        help="sprung mass m_s (default: rig.sprung_mass of the file, else, and always with "
        "--corner-load or --ride-height, m_s g = tyre force - moving weight at the "
        "fixed-chassis equilibrium)",
    )
    add_corner_load_argument(g)
    g.add_argument("--fixed-body", action="store_true", help="keep the chassis fixed")
    g.add_argument(
        "--rack",
        choices=("held", "free"),
        default="held",
        help="rack held (steering locked, default) or free and massless",
    )
    g.add_argument(
        "--rack-position",
        type=finite_float,
        default=0.0,
        metavar="S",
        help="steering coordinate at which it is held (rack m or Pitman arm rad, default 0)",
    )
    g.add_argument(
        "--tyre-damping",
        type=tyre_damping,
        default=None,
        metavar="CT",
        help="tyre damper ct (N s/m; default: rig.tyre_damping of the file, else the model's "
        f"tyre.damping when at most {MAX_PLAUSIBLE_TYRE_DAMPING:g}, else "
        f"{RIDE_TYRE_DAMPING:g}, a real tyre's (the report's MPS 80000 is its free fall's: "
        f"--tyre-damping 80000 for it; above {MAX_PLAUSIBLE_TYRE_DAMPING:g} a warning); "
        "modes and frf use the same",
    )
    g.add_argument(
        "--bump-stop",
        type=positive,
        default=None,
        metavar="L",
        help="bump stop: spring length (the damper's with --stops-on damper) below which a "
        "progressive stop acts (m)",
    )
    g.add_argument(
        "--rebound-stop",
        type=positive,
        default=None,
        metavar="L",
        help="rebound stop: spring length (the damper's with --stops-on damper) above which a "
        "progressive stop acts (m)",
    )
    g.add_argument(
        "--stop-rate",
        type=positive,
        default=None,
        metavar="K",
        help="stop rate k in F = k d^2 (N/m^2, default 1e8)",
    )
    g.add_argument(
        "--stops-on",
        choices=("spring", "damper"),
        default=None,
        help="the line the stops are on: the coil spring's length (default: rig.stops_on of "
        "the file, else spring) or the length of the damper on its own line, eye to eye "
        "(a file's [damper])",
    )


def _sprung_mass(args, filed: dict) -> float | None:
    """--sprung-mass, else None with --corner-load (the rig's default), else the file's."""
    if args.sprung_mass is not None:
        return args.sprung_mass
    if args.corner_load is not None or args.ride_height is not None:
        return None  # m_s g = corner load - moving weight (pinsusp.ride.rig.build_rig)
    return filed.get("sprung_mass")


def make_rig(args):
    """(rig, stops, CornerLoad or None) from the parsed rig options.

    With ``--corner-load`` the corner's spring free length is solved from it
    (:mod:`pinsusp.analysis.corner_load`) and the default sprung mass follows from it.
    """
    from pinsusp.ride.forces import Stops
    from pinsusp.ride.rig import RigParameters, build_rig
    from pinsusp.ride.rigfile import load_corner

    susp, filed = load_corner(args.model)
    susp, info = apply_corner_load(args, susp)
    params = RigParameters(
        sprung_mass=_sprung_mass(args, filed),
        fixed_body=args.fixed_body,
        rack=args.rack,
        rack_position=args.rack_position,
        tyre_damping=args.tyre_damping
        if args.tyre_damping is not None
        else filed.get("tyre_damping"),
    )
    stops = Stops(
        bump_length=args.bump_stop if args.bump_stop is not None else filed.get("bump_stop_length"),
        rebound_length=args.rebound_stop
        if args.rebound_stop is not None
        else filed.get("rebound_stop_length"),
        rate=args.stop_rate or filed.get("stop_rate") or 1e8,
        line=args.stops_on or filed.get("stops_on") or "spring",
    )
    rig = build_rig(susp, params)
    stops = stops if stops.active else None
    if stops is not None:
        stops.on(rig.fm)  # a damper's line the corner lacks: one line, before any work
    return rig, stops, info


def _road(args):
    """The road profile of the parsed road options."""
    from pinsusp.ride.road import make_road

    return make_road(
        args.road,
        height=args.height,
        length=args.length,
        speed=args.speed,
        amplitude=args.amplitude,
        frequency=args.frequency,
        f0=args.f0,
        f1=args.f1,
        sweep_time=args.sweep_time,
        road_class=args.road_class,
        seed=args.seed,
        t0=args.t0,
        rise_time=args.rise_time,
        csv_path=args.profile,
        duration=args.duration,
    )


class _Outputs:
    """A ride's output files as they are written (``files``), for a Ctrl-C's message."""

    def __init__(self) -> None:
        self.files: list[str] = []
        self.doing: str | None = None  # the output being written

    def write(self, args, res) -> None:
        """Write --csv, --plots and --html of the ride ``res``."""
        if args.csv is not None:
            from pinsusp.ride.export import write_ride_csv

            self.doing = f"the CSV {args.csv}"
            self.files.append(str(write_ride_csv(res, args.csv)))
        if args.plots is not None:
            from pinsusp.viz.ride_plots import write_ride_plots

            self.doing = f"the plots in {args.plots}"
            self.files += [str(p) for p in write_ride_plots(res, args.plots)]
        if args.html is not None:
            from pinsusp.viz.ride_viewer import export_ride_html

            self.doing = f"the HTML {args.html}"
            self.files.append(export_ride_html(res, args.html, speed=args.playback)["html"])
        self.doing = None

    def interrupted(self, res, stopped=None):
        """The InterruptedRunError of a Ctrl-C: before the run's end (``res`` None) or after.

        ``stopped``: the run's own interruption, whose kept rows were being written.
        """
        from pinsusp.errors import InterruptedRunError

        if res is None:  # ride() turns a Ctrl-C inside it into its own interruption
            return InterruptedRunError.at(0.0, kept="nothing written")
        return InterruptedRunError.at(float(res.t[-1]), kept=self.written(stopped))

    def written(self, stopped=None) -> str:
        """What a second Ctrl-C (while writing) leaves: the files written, the one in progress."""
        from pinsusp.ride.simulate import RUN_ENDED

        done = f"wrote {', '.join(self.files)}" if self.files else "nothing written"
        kept = ("its kept rows were being written: " if stopped else RUN_ENDED) + done
        if self.doing is not None:
            kept += f"; stopped while writing {self.doing} (no file is half-written)"
        return kept


def _cmd_ride(args) -> int:
    import sys

    from pinsusp.errors import InputError
    from pinsusp.io import check_writable
    from pinsusp.vehicle.file import is_vehicle_file

    if is_vehicle_file(args.model):  # by its content: the car on four posts
        from pinsusp.cli.four_post import run_four_post

        return run_four_post(args)
    if args.rig == "four-post":
        raise InputError(
            f"--rig four-post needs a vehicle file (docs/vehicle.md), not {args.model!r}"
        )
    if getattr(args, "space", "configuration") != "configuration":
        raise InputError(
            f"--space {args.space} applies to --rig four-post, not a corner's post rig"
        )

    # Ctrl-C (or SIGTERM) before the first step: an interruption at t = 0; the run has its own,
    # and ride() says when a Ctrl-C after the run came (nothing written); one while the files
    # are written says which are.  One block: no gap between the stages is a bare Ctrl-C
    res, outputs, stopped = None, _Outputs(), None
    try:
        from pinsusp.errors import InterruptedRunError
        from pinsusp.ride.simulate import RideResult, check_default_duration, check_ride_times, ride
        from pinsusp.ride.text import ride_text, rig_payload

        # before any work (a default step, chosen from the rig's poles, is checked again)
        if args.dt is None:
            check_default_duration(args.duration, args.every)
        else:
            check_ride_times(args.duration, args.dt, args.every)
        check_distinct(csv=args.csv, plots=args.plots, html=args.html)
        if args.csv is not None:
            check_writable(args.csv)
        if args.plots is not None:
            output_folder(args.plots, parents=True)
        if args.html is not None:
            check_writable(args.html)
        road = _road(args)
        rig, stops, info = make_rig(args)
        try:
            res = ride(
                rig,
                road,
                duration=args.duration,
                dt=args.dt,
                damper=args.damper,
                tyre=args.tyre,
                stops=stops,
                initial=args.initial,
                every=args.every,
                progress=not args.json and sys.stderr.isatty(),
            )
        except InterruptedRunError as exc:  # in the stepping loop: its kept rows are written
            if not isinstance(exc.partial, RideResult):
                raise
            stopped, res = exc, exc.partial
        outputs.write(args, res)
    except KeyboardInterrupt:
        raise outputs.interrupted(res, stopped) from None
    files = outputs.files
    t_reached = float(res.t[-1])
    payload = {
        **rig_payload(rig, res.linear),
        "completed": stopped is None,
        "t_reached": t_reached,
        "settings": res.settings,
        "metrics": res.metrics,
        "files": files,
    }
    from pinsusp.ride.linear import rig_force_warnings

    convention = report_convention(payload, rig.base, info)
    warn(payload, rig_force_warnings(rig, res.linear))
    if args.json and args.series:
        payload["t"] = res.t.tolist()
        payload["series"] = {k: v.tolist() for k, v in res.series.items()}

    def text() -> str:
        out = ride_text(res) + f"\n  {convention}"
        if stopped is not None:
            out += f"\n  metrics over {res.metrics['over']}"
        return out + ("".join(f"\n  wrote {f}" for f in files))

    emit(args, payload, text)
    if stopped is not None:
        print(stopped_line(t_reached, files), file=sys.stderr)
        return 1
    return 0


def register(sub) -> None:
    """Add ``pinsusp ride MODEL --road KIND ...``."""
    sp = sub.add_parser(
        "ride",
        help="the corner on a post rig (sprung mass) over a road profile",
        description="The corner on a post rig (sprung mass) over a road profile. A run stops "
        "(exit 1) when its state is no longer finite or its loop residual exceeds 1e-3 m; "
        'Ctrl-C or SIGTERM stops it the same way ("interrupted at t = ...", exit 1), '
        "writing the rows recorded up to then to the outputs asked for (the JSON object "
        'says "completed": false and "t_reached"; its metrics are over those rows); a '
        "progress bar shows on stderr after 2 s (not with --json or when stderr is not a "
        "terminal). An ISO 8608 road has at most 8192 harmonics: a road longer than about "
        "2.9 km repeats.",
    )
    add_model_arguments(sp)
    sp.add_argument(
        "--road",
        required=True,
        metavar="KIND",
        help="flat, step, bump, sine, chirp, iso8608 or csv",
    )
    r = sp.add_argument_group("road profile")
    r.add_argument("--height", type=finite_float, default=None, help="step/bump height (m)")
    r.add_argument("--length", type=positive, default=None, help="bump length (m)")
    r.add_argument(
        "--speed", type=finite_float, default=None, help="speed (m/s; bump, iso8608, csv x)"
    )
    r.add_argument("--amplitude", type=finite_float, default=None, help="sine/chirp amplitude (m)")
    r.add_argument("--frequency", type=finite_float, default=None, help="sine frequency (Hz)")
    r.add_argument("--f0", type=finite_float, default=None, help="chirp start frequency (Hz)")
    r.add_argument("--f1", type=finite_float, default=None, help="chirp end frequency (Hz)")
    r.add_argument("--sweep-time", type=finite_float, default=None, help="chirp sweep time (s)")
    r.add_argument("--class", dest="road_class", default=None, help="ISO 8608 class A-H")
    r.add_argument("--seed", type=int, default=0, help="ISO 8608 phase seed (default 0)")
    r.add_argument(
        "--t0", type=finite_float, default=0.1, help="step/bump start time (s, default 0.1)"
    )
    r.add_argument("--rise-time", type=finite_float, default=0.01, help="step rise time (s)")
    r.add_argument(
        "--side",
        choices=("left", "right", "both"),
        default="left",
        help="four-post bump or step: the side of the car it is under (default left)",
    )
    r.add_argument(
        "--profile",
        default=None,
        metavar="CSV",
        help="csv road: rows t,z (or a header x,z and --speed)",
    )
    add_rig_arguments(sp)
    sp.add_argument(
        "--rig",
        choices=("post", "four-post"),
        default=None,
        help="post (a corner file, default) or four-post (a vehicle file, the default for one: "
        "the car on four posts, roads iso8608 (two tracks), bump/step (--side), flat, csv)",
    )
    sp.add_argument(
        "--duration",
        type=positive,
        default=2.0,
        help=f"duration (s, default 2; at most {MAX_STEPS:.0e} steps of dt and "
        f"{RIDE_MAX_ROWS:.0e} recorded rows)",
    )
    sp.add_argument(
        "--dt",
        type=positive,
        default=None,
        help=f"RK4 step (s; default: {RIDE_MAX_DEFAULT_DT:g} / n, the longest such step with "
        f"|lambda| h <= {STEP_POLE_PRODUCT:g} for the linearised rig's fastest pole lambda "
        f"({UNILATERAL_STEP_POLE_PRODUCT:g} with --tyre unilateral); printed; at least "
        f"duration x {MIN_DT_FRACTION:g})",
    )
    sp.add_argument("--every", type=stride, default=1, metavar="N", help="record every N-th step")
    sp.add_argument(
        "--space",
        default="configuration",
        choices=("configuration", "partitioned", "actuator"),
        help="--rig four-post: integrate q, v (default), 7 joint coordinates (partitioned) or "
        "the body's joints and wheel heights (actuator); Python loop, split at tyre landings",
    )
    sp.add_argument(
        "--damper",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="strut/leg and tyre dampers (default on)",
    )
    sp.add_argument(
        "--tyre",
        choices=("bilateral", "unilateral"),
        default=None,
        help=f"unilateral (one-sided: no pull, lift-off) or bilateral (the report's two-way "
        f"spring-damper); default {RIDE_DEFAULT_TYRE}",
    )
    sp.add_argument(
        "--initial",
        choices=("equilibrium", "free-fall"),
        default="equilibrium",
        help="start at the static equilibrium (default) or the report's free-fall state",
    )
    sp.add_argument("--csv", default=None, metavar="PATH", help="write the time histories as CSV")
    sp.add_argument("--plots", default=None, metavar="DIR", help="write PNG plots into DIR")
    sp.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="write a standalone MeshCat animation of the run (HTML)",
    )
    sp.add_argument(
        "--playback",
        type=positive,
        default=1.0,
        metavar="X",
        help="--html playback speed, factor of real time (default 1)",
    )
    sp.add_argument("--series", action="store_true", help="with --json: include the time histories")
    sp.set_defaults(func=_cmd_ride)
