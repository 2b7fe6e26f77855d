"""CSV files of ride runs and frequency responses (atomic writes)."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from pinsusp.io import atomic_write

__all__ = ["write_frf_csv", "write_ride_csv"]

#: Rows converted to text at a time.
_BLOCK = 65_536

_RIDE_COLUMNS = (
    "road",
    "road_rate",
    "body_z",
    "body_acceleration",
    "travel",
    "rack",
    "tyre_force",
    "dynamic_tyre_load",
    "stop_force",
    "energy",
    "dissipated",
    "road_work",
)


def write_ride_csv(res, path: str | os.PathLike) -> Path:
    """The ride run's time histories: t (s) then the series of :class:`RideResult` (SI)."""

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(("t", *_RIDE_COLUMNS))
        arrays = [res.t] + [res.series[c] for c in _RIDE_COLUMNS]
        for a in range(0, len(res.t), _BLOCK):  # bounded memory on long runs
            w.writerows(np.column_stack([c[a : a + _BLOCK] for c in arrays]).tolist())

    return atomic_write(path, write)


def write_frf_csv(resp: dict, path: str | os.PathLike) -> Path:
    """Magnitude and phase (deg) of each response per unit road displacement."""
    keys = ("body_displacement", "body_acceleration", "suspension_travel", "tyre_load")

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(
            ["frequency_hz"] + [f"{k}_{p}" for k in keys for p in ("magnitude", "phase_deg")]
        )
        cols = [resp["frequency_hz"]]
        for k in keys:
            cols += [np.abs(resp[k]), np.degrees(np.angle(resp[k]))]
        w.writerows(np.column_stack(cols).tolist())

    return atomic_write(path, write)
