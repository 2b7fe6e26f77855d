"""``pinsusp frf MODEL``: frequency responses of the linearised rig to road displacement.

MODEL a corner (its post rig) or a vehicle file, recognised by its content
(:func:`pinsusp.vehicle.file.is_vehicle_file`): the car on four posts, per post input
(:mod:`pinsusp.vehicle.frf_report`).
"""

from __future__ import annotations

import argparse

from pinsusp.cli.common import add_model_arguments, emit, output_folder, pos_int, positive
from pinsusp.cli.corner_load import report_convention
from pinsusp.cli.paths import check_distinct
from pinsusp.cli.ride import add_rig_arguments, make_rig

__all__ = ["FMAX", "FMIN", "MAX_POINTS", "register"]

#: The most frequencies of one response (each is a small complex solve).
MAX_POINTS = 100_000
#: The frequency range a ride model can mean (Hz).
FMIN, FMAX = 1e-6, 1e6


def _points(text: str) -> int:
    """A point count from 2 to :data:`MAX_POINTS`."""
    n = pos_int(text)
    if not 2 <= n <= MAX_POINTS:
        raise argparse.ArgumentTypeError(f"must be from 2 to {MAX_POINTS}: {text!r}")
    return n


def _frequency(text: str) -> float:
    """A frequency (Hz) from :data:`FMIN` to :data:`FMAX`."""
    val = positive(text)
    if not FMIN <= val <= FMAX:
        raise argparse.ArgumentTypeError(f"must be from {FMIN:g} to {FMAX:g} Hz: {text!r}")
    return val


#: Rig options of a corner that the vehicle's four-post rig does not take (their defaults).
_CORNER_ONLY = {
    "sprung_mass": None, "corner_load": None, "fixed_body": False, "rack": "held",
    "rack_position": 0.0, "bump_stop": None, "rebound_stop": None, "stop_rate": None,
    "stops_on": None,
}  # fmt: skip


def _check_outputs(args) -> None:
    """The range and the output paths, before any work (one line, exit 2)."""
    from pinsusp.errors import InputError
    from pinsusp.io import check_writable

    if args.fmax <= args.fmin:
        raise InputError(f"--fmax {args.fmax!r} Hz must exceed --fmin {args.fmin!r} Hz")
    check_distinct(csv=args.csv, plots=args.plots)
    if args.csv is not None:
        check_writable(args.csv)
    if args.plots is not None:
        output_folder(args.plots, parents=True)


def _cmd_vehicle_frf(args) -> int:
    """``pinsusp frf VEHICLE``: the car's responses per post input (docs/vehicle.md)."""
    import numpy as np

    from pinsusp.errors import InputError
    from pinsusp.vehicle import frf_report as rep
    from pinsusp.vehicle.model import load_vehicle

    for key, default in _CORNER_ONLY.items():
        if getattr(args, key, default) != default:
            flag = "--" + key.replace("_", "-")
            raise InputError(f"{flag} applies to a corner's post rig, not to a vehicle file")
    _check_outputs(args)
    vehicle = load_vehicle(args.model)
    f = np.geomspace(args.fmin, args.fmax, args.points)
    lin, resp = rep.vehicle_frf(vehicle, f, damper=args.damper, tyre_damping=args.tyre_damping)
    files = []
    if args.csv is not None:
        files.append(str(rep.write_frf_csv(resp, args.csv)))
    if args.plots is not None:
        from pinsusp.viz.vehicle_frf_plots import write_vehicle_frf_plots

        paths = write_vehicle_frf_plots(vehicle.name, resp, rep.modes_list(lin), args.plots)
        files += [str(p) for p in paths]
    payload = rep.frf_payload(lin, resp, dampers=args.damper)
    payload["files"] = files
    emit(args, payload, lambda: rep.frf_text(lin, resp, files))
    return 0


def _cmd_frf(args) -> int:
    import numpy as np

    from pinsusp.ride.export import write_frf_csv
    from pinsusp.ride.linear import frf, linearise, modes
    from pinsusp.ride.text import frf_payload, linear_tyre_text
    from pinsusp.vehicle.file import is_vehicle_file

    if is_vehicle_file(args.model):  # by its content (pinsusp.vehicle.file)
        return _cmd_vehicle_frf(args)
    _check_outputs(args)
    rig, stops, info = make_rig(args)
    lin = linearise(rig, damper=args.damper, stops=stops)
    md = modes(lin)
    f = np.geomspace(args.fmin, args.fmax, args.points)
    resp = frf(lin, f)
    files = []
    if args.csv is not None:
        files.append(str(write_frf_csv(resp, args.csv)))
    if args.plots is not None:
        from pinsusp.viz.ride_plots import write_frf_plots

        files += [str(p) for p in write_frf_plots(lin, resp, md, args.plots)]
    payload = frf_payload(lin, resp, md)
    payload["files"] = files
    convention = report_convention(payload, rig.base, info)

    def text() -> str:
        lines = [
            f"{rig.base.name}: frequency response per unit road displacement, "
            f"{args.fmin:g}-{args.fmax:g} Hz, {args.points} points (log)",
            f"  {linear_tyre_text(rig)}",
            f"  {convention}",
        ]
        lines.append(
            "  f (Hz)    |body| (m/m)  |body acc| (m/s^2/m)  |travel| (m/m)  |tyre load| (N/m)"
        )
        idx = np.unique(np.linspace(0, len(f) - 1, min(len(f), 12)).round().astype(int))
        for k in idx:
            lines.append(
                f"  {f[k]:8.3f}  {abs(resp['body_displacement'][k]):11.4f}  "
                f"{abs(resp['body_acceleration'][k]):18.3f}  "
                f"{abs(resp['suspension_travel'][k]):14.4f}  {abs(resp['tyre_load'][k]):16.1f}"
            )
        lines.append(
            "  modes (Hz): "
            + ", ".join(
                f"{m['name']} {m['frequency_hz']:.3f}" for m in md["undamped"] if m["stable"]
            )
        )
        lines += [f"  wrote {p}" for p in files]
        return "\n".join(lines)

    emit(args, payload, text)
    return 0


def register(sub) -> None:
    """Add ``pinsusp frf MODEL [--fmin --fmax --points --plots --csv --json]``."""
    sp = sub.add_parser("frf", help="frequency responses of the linear rig to road displacement")
    add_model_arguments(sp)
    add_rig_arguments(sp)
    sp.add_argument(
        "--fmin",
        type=_frequency,
        default=0.1,
        help=f"lowest frequency (Hz, default 0.1; from {FMIN:g} to {FMAX:g})",
    )
    sp.add_argument(
        "--fmax",
        type=_frequency,
        default=30.0,
        help=f"highest frequency (Hz, default 30; from {FMIN:g} to {FMAX:g})",
    )
    sp.add_argument(
        "--points",
        type=_points,
        default=500,
        help=f"frequencies, log spaced (default 500; from 2 to {MAX_POINTS})",
    )
    sp.add_argument(
        "--damper", action=argparse.BooleanOptionalAction, default=True, help="dampers on (default)"
    )
    sp.add_argument("--csv", default=None, metavar="PATH", help="write the responses as CSV")
    sp.add_argument("--plots", default=None, metavar="DIR", help="write Bode plots into DIR")
    sp.set_defaults(func=_cmd_frf)
