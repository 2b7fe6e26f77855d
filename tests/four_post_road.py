"""The four-post tests' road: a (1 - cos) bump under the front wheels, the rear ones later."""

from __future__ import annotations

import numpy as np

from pinsusp.ride.road import make_road

__all__ = ["front_rear_bump"]


def front_rear_bump(height: float, sides=(1.0, 0.0), length_s: float = 0.1,
                    start: float = 0.02, delay: float = 0.13):  # fmt: skip
    """Post heights and rates (WHEELS order) of pinsusp's ``bump`` road crossed in ``length_s``.

    Args:
        height: the bump's height (m).
        sides: the (left, right) wheels' share of it.
        length_s: how long a wheel takes to cross it (s).
        start: when the front wheels reach it (s).
        delay: how much later the rear wheels do (s).
    """
    one = make_road("bump", height=height, length=length_s, speed=1.0, t0=start)
    left, right = sides

    def road(t):
        (zf, df), (zr, dr) = one(t), one(np.asarray(t) - delay)
        return (np.array([left * zf, right * zf, left * zr, right * zr]),
                np.array([left * df, right * df, left * dr, right * dr]))  # fmt: skip

    return road
