"""``pinsusp modes MODEL``: natural frequencies, mode shapes and poles of the rig."""

from __future__ import annotations

import argparse

from pinsusp.cli.common import add_model_arguments, emit, warn
from pinsusp.cli.corner_load import report_convention
from pinsusp.cli.ride import add_rig_arguments, make_rig

__all__ = ["register"]


#: Rig options of a corner that a vehicle file's four-post rig does not take.
_CORNER_ONLY = {
    "sprung_mass": None, "corner_load": None, "fixed_body": False, "rack": "held",
    "rack_position": 0.0, "bump_stop": None, "rebound_stop": None, "stop_rate": None,
    "stops_on": None,
}  # fmt: skip


def _cmd_vehicle_modes(args) -> int:
    from pinsusp.errors import InputError
    from pinsusp.vehicle.model import load_vehicle
    from pinsusp.vehicle.modes_report import modes_text, vehicle_modes

    for key, default in _CORNER_ONLY.items():
        if getattr(args, key, default) != default:
            flag = "--" + key.replace("_", "-")
            raise InputError(f"{flag} applies to a corner's post rig, not to a vehicle file")
    payload = vehicle_modes(
        load_vehicle(args.model), damper=args.damper, tyre_damping=args.tyre_damping
    )
    warn(payload, payload["setup"]["warnings"])
    emit(args, payload, lambda: modes_text(payload))
    return 0


def _cmd_modes(args) -> int:
    from pinsusp.vehicle.file import is_vehicle_file

    if is_vehicle_file(args.model):  # by its content (pinsusp.vehicle.file)
        return _cmd_vehicle_modes(args)
    from pinsusp.ride.linear import linearise, modes, quarter_car, rig_force_warnings
    from pinsusp.ride.text import modes_payload, modes_text

    rig, stops, info = make_rig(args)
    lin = linearise(rig, damper=args.damper, stops=stops)
    md = modes(lin)
    qc = quarter_car(lin)
    payload = modes_payload(lin, md, qc)
    convention = report_convention(payload, rig.base, info)
    warn(payload, rig_force_warnings(rig, lin))
    emit(args, payload, lambda: modes_text(lin, md, qc) + f"\n  {convention}")
    return 0


def register(sub) -> None:
    """Add ``pinsusp modes MODEL [--json]`` (MODEL a corner, or a vehicle file: four posts)."""
    sp = sub.add_parser(
        "modes", help="ride modes: undamped frequencies, shapes, poles, quarter car"
    )
    add_model_arguments(sp)
    add_rig_arguments(sp)
    sp.add_argument(
        "--damper",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="dampers in the poles (default on)",
    )
    sp.set_defaults(func=_cmd_modes)
