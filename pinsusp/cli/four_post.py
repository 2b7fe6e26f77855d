"""``pinsusp ride VEHICLE --rig four-post --road ...``: the car on four posts over a road.

Called by :mod:`pinsusp.cli.ride` when MODEL is a vehicle file (by its content,
:func:`pinsusp.vehicle.file.is_vehicle_file`).  The four wheel inputs are
:func:`pinsusp.ride.road_tracks.wheel_inputs` (two ISO 8608 tracks with the isotropic
coherence, the rear delayed by wheelbase / speed; a bump or step on one side; a CSV per
wheel); the run is :func:`pinsusp.vehicle.ride.four_post_ride` (RK4 in C++ or Python, one-sided
tyres, from the static equilibrium on flat posts).  ``--html FILE`` writes its MeshCat
animation (:func:`pinsusp.viz.vehicle_viewer.export_four_post_html`), ``--csv`` its records;
a Ctrl-C (or SIGTERM) in the run writes the rows recorded up to it to them, exit 1 (the
corner ride's behaviour); a second one while they are written keeps what the corner ride
keeps (:class:`_Outputs`).
"""

from __future__ import annotations

import csv
import sys

from pinsusp.cli.common import emit, stopped_line, warn

__all__ = ["run_four_post"]

#: Options of the corner's post rig that the four-post rig does not take (their defaults).
_CORNER_ONLY = {
    "sprung_mass": None, "corner_load": None, "fixed_body": False, "rack": "held",
    "rack_position": 0.0, "bump_stop": None, "rebound_stop": None, "stop_rate": None,
    "stops_on": None,
    "initial": "equilibrium", "plots": None, "amplitude": None,
    "frequency": None, "f0": None, "f1": None, "sweep_time": None,
}  # fmt: skip


def _refuse_corner_options(args) -> None:
    from pinsusp.errors import InputError

    if args.rig == "post":
        raise InputError(f"{args.model} is a vehicle file: it rides on --rig four-post")
    if args.tyre == "bilateral":
        raise InputError("--tyre bilateral: the four-post rig's tyres are one-sided")
    if args.speed is None and args.road != "csv":
        raise InputError(
            f"--road {args.road} on the four-post rig needs --speed V (m/s): the rear wheels "
            "see the front's road wheelbase / V later"
        )
    for key, default in _CORNER_ONLY.items():
        if getattr(args, key, default) != default:
            flag = "--" + key.replace("_", "-")
            raise InputError(f"{flag} applies to a corner's post rig, not to --rig four-post")


def _write_csv(columns: dict, path: str):
    from pinsusp.io import atomic_write

    names = list(columns)

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(names)
        w.writerows(zip(*(columns[n] for n in names), strict=True))

    return atomic_write(path, write)


class _Outputs:
    """The run's output files as they are written, for a Ctrl-C's message (the corner's)."""

    def __init__(self) -> None:
        self.files: list[str] = []
        self.doing: str | None = None  # the output being written
        self.animation: dict | None = None

    def write(self, args, vm, res) -> None:
        """Write --csv and --html of the ride ``res``."""
        if args.csv is not None:
            self.doing = f"the CSV {args.csv}"
            self.files.append(str(_write_csv(res.columns, args.csv)))
        if args.html is not None:
            from pinsusp.viz.vehicle_viewer import export_four_post_html

            self.doing = f"the HTML {args.html}"
            self.animation = export_four_post_html(vm, res, args.html, speed=args.playback)
            self.files.append(self.animation["html"])
        self.doing = None

    def interrupted(self, res, stopped=None):
        """The InterruptedRunError of a Ctrl-C after the run's end (``stopped``: its kept rows')."""
        from pinsusp.errors import InterruptedRunError
        from pinsusp.ride.simulate import RUN_ENDED

        done = f"wrote {', '.join(self.files)}" if self.files else "nothing written"
        kept = ("its kept rows were being written: " if stopped else RUN_ENDED) + done
        if self.doing is not None:
            kept += f"; stopped while writing {self.doing} (no file is half-written)"
        return InterruptedRunError.at(res.duration, kept=kept)


def run_four_post(args) -> int:
    """The command (see the module docstring)."""
    from pinsusp.cli.paths import check_distinct
    from pinsusp.errors import InterruptedRunError, interruption_at
    from pinsusp.io import check_writable

    _refuse_corner_options(args)
    with interruption_at(0.0):
        from pinsusp.ride.road_tracks import wheel_inputs
        from pinsusp.ride.simulate import check_default_duration, check_ride_times, kept_rows_label
        from pinsusp.vehicle.model import load_vehicle
        from pinsusp.vehicle.modes import linearise
        from pinsusp.vehicle.modes_report import equilibrium_payload
        from pinsusp.vehicle.ride import FourPostRide, four_post_ride
        from pinsusp.vehicle.setup import build_vehicle_model

        if args.dt is None:  # the default step is RIDE_MAX_DEFAULT_DT or shorter
            check_default_duration(args.duration, args.every)
        else:
            check_ride_times(args.duration, args.dt, args.every)
        check_distinct(csv=args.csv, html=args.html)
        for path in (args.csv, args.html):
            if path is not None:
                check_writable(path)
        vehicle = load_vehicle(args.model)
        contacts = vehicle.design_contacts
        track = 0.5 * sum(abs(c[0][1] - c[1][1]) for c in contacts)
        road = wheel_inputs(
            args.road, wheelbase=vehicle.wheelbase, track=track, speed=args.speed,
            duration=args.duration, road_class=args.road_class, seed=args.seed,
            side=args.side, height=args.height, length=args.length, t0=args.t0,
            rise_time=args.rise_time, csv_path=args.profile,
        )  # fmt: skip
        vm = build_vehicle_model(vehicle, tyre_damping_given=args.tyre_damping)
        warn({}, vm.setup.warnings)
        lin = linearise(vm)
        from pinsusp.ride.road import check_road_resolved
        from pinsusp.vehicle.ride import default_step

        h = default_step(lin) if args.dt is None else args.dt
        for wheel_road in road.roads.values():  # a feature under 2 steps, as the corner ride
            check_road_resolved(wheel_road, h)
        space = getattr(args, "space", "configuration")
        stopped = None
        try:
            if space == "configuration":
                res = four_post_ride(vm, lin, road, duration=args.duration, dt=args.dt,
                                     damper=args.damper, every=args.every)  # fmt: skip
            else:  # the reduced spaces (pinsusp.vehicle.reduced: nothing kept on Ctrl-C)
                from pinsusp.vehicle.reduced import reduced_four_post_ride

                res = reduced_four_post_ride(vm, lin, road, space=space, duration=args.duration,
                                             dt=args.dt, damper=args.damper,
                                             every=args.every)  # fmt: skip
        except InterruptedRunError as exc:  # in the stepping loop: its kept rows are written
            if not isinstance(exc.partial, FourPostRide):
                raise
            stopped, res = exc, exc.partial
    outputs = _Outputs()
    try:
        outputs.write(args, vm, res)
    except KeyboardInterrupt:
        raise outputs.interrupted(res, stopped) from None
    files = outputs.files
    metrics = res.metrics()
    if stopped is not None:
        metrics["over"] = kept_rows_label(len(res.columns["t"]), res.duration, args.duration)
    cpu = sum(res.cpu_s)
    payload = {
        "vehicle": vehicle.name,
        "rig": "four-post",
        "completed": stopped is None,
        "t_reached": res.duration,
        "setup": vm.setup.payload(),
        "road": road.describe(),
        "settings": {
            "dt": res.dt,
            "duration": res.duration,
            "steps": res.steps,
            "every": args.every,
            "tyre": "unilateral",
            "damper": args.damper,
            "loop": res.loop,
            "space": space,
            "tyre_damping_n_s_per_m": {t.name: t.damping for t in vm.tyres},
        },
        "equilibrium": equilibrium_payload(vm, lin),
        "metrics": metrics,
        "cpu_s": {
            "run": res.cpu_s[0],
            "records": res.cpu_s[1],
            "real_time_factor": res.duration / cpu if cpu > 0 else None,
        },
        "files": files,
    }
    if outputs.animation is not None:
        payload["animation"] = {k: v for k, v in outputs.animation.items() if k != "html"}

    def text() -> str:
        loop = "C++" if res.loop == "native" else "Python"
        lines = [
            f"{vehicle.name}: four-post ride, {res.duration:g} s at dt = {res.dt:g} s ({loop} "
            f"RK4, {space} space, one-sided tyres), {cpu:.2f} s CPU "
            f"({payload['cpu_s']['real_time_factor']:.2f} x real time)",
            f"  {vm.setup.text}",
            f"  {'wheel':<12} {'Fz min N':>10} {'Fz max N':>10} {'airborne':>9} "
            f"{'travel min mm':>14} {'max mm':>8}",
        ]
        for w, m in metrics["wheels"].items():
            lines.append(
                f"  {w:<12} {m['tyre_force_min_n']:10.1f} {m['tyre_force_max_n']:10.1f} "
                f"{100 * m['airborne_fraction']:8.1f}% {1e3 * m['travel_min_m']:14.2f} "
                f"{1e3 * m['travel_max_m']:8.2f}"
            )
        lines.append(
            f"  body RMS: heave {metrics['body_z_acceleration_rms']:.3f} m/s^2, roll "
            f"{metrics['body_roll_acceleration_rms']:.3f} rad/s^2, pitch "
            f"{metrics['body_pitch_acceleration_rms']:.3f} rad/s^2; energy balance "
            f"{metrics['energy_balance_max_j']:.2e} J ({metrics['energy_balance_max_percent']:.1e}"
            " % of H(0))"
        )
        if stopped is not None:
            lines.append(f"  metrics over {metrics['over']}")
        return "\n".join(lines + [f"  wrote {f}" for f in files])

    emit(args, payload, text)
    if stopped is not None:
        print(stopped_line(res.duration, files), file=sys.stderr)
        return 1
    return 0
