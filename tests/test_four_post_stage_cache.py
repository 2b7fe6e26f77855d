"""The four-post record and checks passes read the run's own first stages (StageCache).

Property: a C++ four-post run keeps, per step, what its first RK4 stage computed at the
step's start (acceleration, tyre forces) and what its projection left at the recorded
state (|eta|, |J v|), and its checks pass adds H; the record pass and the checks pass of
that kernel then equal those of a fresh kernel of the same car, which recomputes every
row.  Both are the same arithmetic on the same (q, v) bits; the recorded times (k dt
rounded to dt's decimals) may differ from the run's k dt by an ulp, which moves a road
height by |r'| * 1 ulp (< 1e-15 m here).  Measured (a bump run with wheel hop, 0.2 s at
2 ms): every column equal to the last bit.  Bound: 1e-13 of each column's scale (max
|column| + 1e-6 of its unit), 100 ulps of room and far below any real difference (a
record computed at another state, one step off, moves the accelerations by ~1e-3 of
their scale).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from four_post_road import front_rear_bump

from pinsusp import native
from pinsusp.dynamics.integrators import run
from pinsusp.vehicle import native_ride
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.modes import linearise
from pinsusp.vehicle.ride import FourPostFormulation, records
from pinsusp.vehicle.setup import build_vehicle_model

ROOT = Path(__file__).resolve().parents[1]
#: Relative agreement of the cached and recomputed rows (see the module docstring).
REL = 1e-13

pytestmark = pytest.mark.skipif(not native.enabled(), reason="native loops off")


def _close(a: np.ndarray, b: np.ndarray) -> None:
    scale = np.max(np.abs(b), axis=0) + 1e-6
    assert np.all(np.max(np.abs(a - b), axis=0) <= REL * scale), np.max(np.abs(a - b))


def test_records_from_the_run_equal_recomputed_records():
    """Record and checks passes after a run equal a fresh kernel's, and do not lag a step."""
    vm = build_vehicle_model(load_vehicle(ROOT / "models" / "macpherson_sta_vehicle.toml"))
    lin = linearise(vm)
    road = front_rear_bump(0.06, (1.0, 0.9))
    form = FourPostFormulation(vm, road, q0=lin.q, damper=True, dt=2e-3, duration=0.2)
    if form._kernel is None:
        pytest.skip("the C++ four-post loop does not take this car")
    tr = run(form, duration=0.2, dt=2e-3, every=1)
    n = form.nv
    qs = np.ascontiguousarray(tr.states[:, :n])
    vs = np.ascontiguousarray(tr.states[:, n : 2 * n])
    ts = [float(t) for t in tr.t]
    fresh = native_ride.kernel(form)
    _close(form._kernel.records(qs, vs, 1, ts), fresh.records(qs, vs, 1, ts))
    cached = records(form, tr.t, tr.states)
    form._kernel = fresh
    again = records(form, tr.t, tr.states)
    for name, col in again.items():
        _close(np.asarray(cached[name]), np.asarray(col))
    acc = np.asarray(again["body_z_acceleration"])
    assert np.max(np.abs(acc[1:] - acc[:-1])) > 1e3 * REL * np.max(np.abs(acc))  # can fail
