"""The line-stop tests' ride: 0.25 s over a 40 mm bump at 10 m/s (h = 1 ms)."""

from __future__ import annotations

import pytest

from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride

__all__ = ["bump_ride", "bump_rides"]


def bump_ride(rig, stops, monkeypatch, native_on: bool):
    """The bump ride of ``rig`` with ``stops`` (or None) on the C++ or the Python loop."""
    monkeypatch.setenv("PINSUSP_NATIVE", "1" if native_on else "0")
    road = make_road("bump", height=0.04, length=0.5, speed=10, t0=0.05)
    return ride(rig, road, duration=0.25, dt=1e-3, stops=stops)


def bump_rides(rig, stops) -> dict:
    """The bump ride without stops (C++ loop where built), with them on C++ and on Python."""
    mp = pytest.MonkeyPatch()
    try:
        return {
            "free": bump_ride(rig, None, mp, True),
            "native": bump_ride(rig, stops, mp, True),
            "python": bump_ride(rig, stops, mp, False),
        }
    finally:
        mp.undo()
