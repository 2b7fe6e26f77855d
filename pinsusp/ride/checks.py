"""Cross-checks of the ride analyses (used by the tests and ``scripts/benchmark_ride.py``).

:func:`frf_versus_simulation` compares the linear frequency response with the steady state of
the nonlinear simulation (dampers on) driven by a small sine road.
"""

from __future__ import annotations

import numpy as np

from pinsusp.ride.linear import LinearModel, frf, modes
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride

__all__ = ["frf_versus_simulation", "sine_amplitude"]

_PAIRS = (
    ("body_z", "body_displacement"),
    ("travel", "suspension_travel"),
    ("dynamic_tyre_load", "tyre_load"),
)


def sine_amplitude(t: np.ndarray, y: np.ndarray, f: float) -> float:
    """Amplitude of the f (Hz) component of y(t), least squares on [sin, cos, 1]."""
    a = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t), np.ones_like(t)])
    c = np.linalg.lstsq(a, y, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


def frf_versus_simulation(lin: LinearModel, freqs, *, amplitude: float = 1e-3) -> list[dict]:
    """Linear FRF magnitudes against the nonlinear run's steady state, per frequency.

    Each run starts at the static equilibrium, lasts 7 time constants of the slowest pole plus
    max(2, ceil(f / 2)) periods, the last of which are fitted; the step resolves the fastest
    pole (|lambda| h <= 1, at most 1e-3 s, a whole fraction of 1 ms).

    Returns:
        One dict per frequency: ``frequency_hz``, ``dt``, and per output (body_z, travel,
        dynamic_tyre_load) the linear magnitude, the simulated one (per unit road
        displacement) and the relative error.
    """
    rig = lin.rig
    freqs = np.asarray(freqs, dtype=float)
    resp = frf(lin, freqs)
    fast = float(np.max(np.abs(np.linalg.eigvals(lin.state_matrix))))
    dt = 1e-3 / np.ceil(1e-3 / min(1e-3, 1.0 / fast))
    settle = 7.0 / min(-p["real"] for p in modes(lin)["poles"])
    rows = []
    for k, f in enumerate(freqs):
        periods = max(2, int(np.ceil(0.5 * f)))
        dur = round(np.ceil((settle + periods / f) / 1e-3) * 1e-3 / dt) * dt
        road = make_road("sine", amplitude=amplitude, frequency=float(f))
        res = ride(
            rig,
            road,
            duration=dur,
            dt=dt,
            lin=lin,
            every=max(1, round(2e-4 / dt)),
            tyre="bilateral",
        )  # the linear model's tyre (two-way)
        keep = res.t >= dur - periods / f
        row = {"frequency_hz": float(f), "dt": dt}
        for key, rkey in _PAIRS:
            sim = sine_amplitude(res.t[keep], res.series[key][keep], float(f)) / amplitude
            ref = float(abs(resp[rkey][k]))
            row[key] = {"linear": ref, "simulated": sim, "relative_error": (sim - ref) / ref}
        rows.append(row)
    return rows
