"""The optional ``[rig]`` table of a hardpoint file (the ride rig's data).

``pinsusp.corner.hardpoint_file`` rejects unknown keys, so this module reads
the raw document, takes the ``rig`` table out and builds the corner from the
rest with the hardpoint file's own validation.  Keys (SI units, all optional):

- ``sprung_mass`` (kg): m_s of the rig;
- ``tyre_damping`` (N s/m): the tyre damper ct used on the rig;
- ``bump_stop_length``, ``rebound_stop_length`` (m), ``stop_rate`` (N/m^2):
  travel stops on the spring length (:class:`pinsusp.ride.forces.Stops`);
- ``stops_on`` (``"spring"``, the default, or ``"damper"``): the line the stops are on;
  with ``"damper"`` their lengths are the length of the damper on its own line (the
  file's ``[damper]``, eye to eye).
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

from pinsusp.errors import ModelFileError
from pinsusp.io import read_input
from pinsusp.ride.forces import STOP_LINES

__all__ = ["RIG_KEYS", "load_corner"]

RIG_KEYS = ("sprung_mass", "tyre_damping", "bump_stop_length", "rebound_stop_length", "stop_rate",
            "stops_on")  # fmt: skip


def _rig_table(doc: dict, where: str) -> dict:
    table = doc.get("rig", {})
    if not isinstance(table, dict):
        raise ModelFileError(f"{where}: rig must be a table")
    out = {}
    for key, val in table.items():
        if key not in RIG_KEYS:
            raise ModelFileError(
                f"{where}: rig.{key}: unknown key (valid here: {', '.join(RIG_KEYS)})"
            )
        if key == "stops_on":
            if val not in STOP_LINES:
                raise ModelFileError(
                    f"{where}: rig.stops_on: must be one of {', '.join(map(repr, STOP_LINES))}, "
                    f"got {val!r}"
                )
            out[key] = val
            continue
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise ModelFileError(f"{where}: rig.{key}: must be a finite number, got {val!r}")
        if val < 0 or (val == 0 and key != "tyre_damping"):
            raise ModelFileError(f"{where}: rig.{key}: must be positive, got {val!r}")
        out[key] = float(val)
    return out


def load_corner(name: str):
    """A suspension and its rig data: (Suspension, rig dict).

    Registered names and files without a ``rig`` table load with
    :func:`pinsusp.load`; a file with one is validated without it.

    Raises:
        UnknownModelError, ModelFileError: as :func:`pinsusp.load`; a bad rig key.
    """
    from pinsusp.model.suspension import build, check_assembly, load

    path = Path(str(name))
    if path.suffix.lower() not in (".toml", ".json") or not path.is_file():
        return load(name), {}
    try:
        raw = read_input(path).decode("utf-8")
        doc = json.loads(raw) if path.suffix.lower() == ".json" else tomllib.loads(raw)
    except (OSError, UnicodeDecodeError, ValueError):
        return load(name), {}  # let the hardpoint reader report the problem
    if not isinstance(doc, dict) or "rig" not in doc:
        return load(name), {}
    rig = _rig_table(doc, str(path))
    from pinsusp.corner import hardpoint_file as hf

    rest = {k: v for k, v in doc.items() if k != "rig"}
    geometry, info = hf.geometry_from_document(rest, where=str(path), stem=path.stem)
    params = hf.report_params(geometry, info) if info.report_model else None
    susp = build(geometry, name=info.name, params=params, source=str(path))
    check_assembly(susp, info.path)
    return susp, rig
