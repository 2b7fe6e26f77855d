"""Benchmark the ride analyses against the issue's targets.

- ``ride``: 10 s of an ISO 8608 class C road at 20 m/s, RK4 h = 1e-3 s with projection,
  spring + damper, bilateral and unilateral tyre; wall time of the integration over
  (rhs evaluations x one bare ``pin.constraintDynamics`` call) (target <= 2.0; both tyre
  modes run in the C++ RK4 loop: ``loop`` says which; ``PINSUSP_NATIVE=0`` runs them in
  Python);
- ``modes``: from the model name (load, rig, equilibrium, linearisation, modes, quarter car),
  after import (target <= 20 ms), and from a loaded corner (``pinsusp.load`` alone is timed
  too);
- ``frf``: a 500-point response from the linear model, and with the linearisation (target
  <= 50 ms).

- ``--long``: the cost of long rides against their dynamics: for each ``--durations``
  (default 10, 40, 200 s) an ISO 8608 class C road at 20 m/s with ``ride``'s defaults
  (the one-sided tyre, the rig's tyre damping, the default step), the whole ``ride()``
  call's wall time beside the C++ stepping's (``speed.wall_s``), the road table's and the
  record pass's (targets: a 10 s road at most 2x the stepping's time; wall time per
  simulated second the same at every duration, i.e. linear in duration).

Prints one JSON object: minimum wall times over ``--repeat`` runs; each ride is run
``--repeat`` times and its ``ratio`` is the least wall over (rhs evaluations x the least bare
call) of the runs, with each run's own ratio and the ranges of the wall and the bare call.
``--checks`` prints the property checks instead: the linear FRF against the nonlinear
steady state (1 mm sine, six frequencies), the energy balance of a 1 s bump at three steps,
and the energy balance at ``ride``'s default step (the benchmark's 10 s road and the issue's
50 mm bump over 2 s, both tyre modes).

Usage: PYTHONPATH=. python scripts/benchmark_ride.py [--repeat R] [--duration T] [--checks]
       [--long [--durations T ...]] [MODEL ...]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

import pinsusp
from pinsusp.ride.checks import frf_versus_simulation
from pinsusp.ride.linear import frf, linearise, modes, quarter_car
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride


def _best(f, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def bench(model: str, *, repeat: int, duration: float) -> dict:
    """The ride, modes and FRF timings of one model."""
    out = {}
    for tyre in ("bilateral", "unilateral"):
        rig = build_rig(pinsusp.load(model))
        road = make_road("iso8608", road_class="C", speed=20.0, duration=duration)
        runs = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            # no H(0)-relative divergence bound: the MPS balance error over this road passes
            # 1 % of |H(0)| in the first step (see pinsusp.ride.simulate.ride)
            res = ride(rig, road, duration=duration, dt=1e-3, tyre=tyre, energy_bound=math.inf)
            runs.append((res, time.perf_counter() - t0))
        speeds = [r.metrics["speed"] for r, _ in runs]
        walls = [sp["wall_s"] for sp in speeds]
        bares = [sp["bare_constraint_dynamics_s"] for sp in speeds]
        res, total = runs[int(np.argmin(walls))]
        sp = res.metrics["speed"]
        # least wall over least bare call: each the least disturbed of the repeats (a
        # run's own ratio divides by one bare timing, which swings 2-10x on a shared machine)
        ratio = min(walls) / (sp["rhs_evaluations"] * min(bares))
        out[f"ride_{tyre}"] = {
            **sp,
            "ratio": ratio,
            "run_ratios": [s_["ratio"] for s_ in speeds],
            "wall_range_s": [min(walls), max(walls)],
            "bare_range_s": [min(bares), max(bares)],
            "total_s": total,
            "target_ratio": 2.0,
            "met": ratio <= 2.0,
            "energy_balance_relative": res.metrics["energy_balance"]["relative"],
            "rms_body_acceleration_wk": res.metrics["rms_body_acceleration_wk"],
        }

    base = pinsusp.load(model)

    def all_modes(susp=None):
        lin = linearise(build_rig(susp or pinsusp.load(model)))
        modes(lin)
        quarter_car(lin)

    t_modes = _best(all_modes, repeat)
    t_modes_loaded = _best(lambda: all_modes(base), repeat)
    t_load = _best(lambda: pinsusp.load(model), repeat)
    lin = linearise(build_rig(pinsusp.load(model)))
    f = np.geomspace(0.1, 30.0, 500)
    t_frf = _best(lambda: frf(lin, f), repeat)
    t_frf_lin = _best(lambda: frf(linearise(lin.rig), f), repeat)
    out["modes_s"] = {"wall": t_modes, "from_loaded_corner": t_modes_loaded, "load": t_load,
                      "target": 0.020, "met": t_modes <= 0.020}  # fmt: skip
    out["frf_500_s"] = {"from_linear_model": t_frf, "with_linearisation": t_frf_lin,
                        "target": 0.050, "met": t_frf_lin <= 0.050}  # fmt: skip
    return out


def checks(model: str) -> dict:
    """FRF against simulation at six frequencies; energy balance of a bump at three steps.

    With the report's tyre damping (the figures of docs/ride.md were measured on it, when it
    was the rig's default); ``energy_balance_at_default_step`` has the rig's default too.
    """
    base = pinsusp.load(model)
    lin = linearise(build_rig(base, RigParameters(tyre_damping=base.geometry.forces.ct)))
    lin_default = linearise(build_rig(base))
    rows = frf_versus_simulation(lin, [0.5, 1.2, 3.0, 8.0, 13.0, 20.0])
    bump = make_road("bump", height=0.05, length=0.5, speed=10.0, t0=0.1)
    energy = {}
    for dt in (1e-3, 5e-4, 2.5e-4):
        res = ride(lin.rig, bump, duration=1.0, dt=dt, lin=lin, tyre="bilateral")
        energy[str(dt)] = res.metrics["energy_balance"]["relative"]
    at_default = {}
    for name, road, duration in (
        ("iso8608_C_20mps_10s", make_road("iso8608", road_class="C", speed=20.0,
                                          duration=10.0), 10.0),
        ("bump_50mm_0.5m_10mps_2s", make_road("bump", height=0.05, length=0.5, speed=10.0), 2.0),
    ):  # fmt: skip
        for tyre, damping, lin_ in (("bilateral", "report", lin), ("unilateral", "report", lin),
                                    ("unilateral", "default", lin_default)):  # fmt: skip
            res = ride(lin_.rig, road, duration=duration, tyre=tyre, lin=lin_)
            at_default[f"{name}_{tyre}" + ("_default_damping" if damping == "default" else "")] = {
                "dt": res.settings["dt"],
                "relative": res.metrics["energy_balance"]["relative"],
                "lift_off_s": res.metrics["lift_off"]["duration"],
                "loop": res.settings["loop"],
            }
    worst = max(
        abs(r[k]["relative_error"]) for r in rows for k in ("body_z", "travel", "dynamic_tyre_load")
    )
    return {"frf_vs_simulation": rows, "frf_worst_relative_error": worst,
            "energy_balance_bump_relative": energy,
            "energy_balance_at_default_step": at_default}  # fmt: skip


def long_rides(model: str, durations, repeat: int) -> dict:
    """Whole ``ride()`` wall time against its stepping's, per duration (least of the repeats)."""
    rig = build_rig(pinsusp.load(model))
    lin = linearise(rig)
    out = {}
    for duration in durations:
        road = make_road("iso8608", road_class="C", speed=20.0, duration=duration)
        best = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = ride(rig, road, duration=duration, lin=lin)
            total = time.perf_counter() - t0
            if best is None or total < best[0]:
                best = (total, res)
        total, res = best
        sp = res.metrics["speed"]
        ratio = total / sp["wall_s"]
        out[f"{duration:g}"] = {
            "ride_s": total,
            "dynamics_s": sp["wall_s"],
            "road_table_s": sp["road_table_s"],
            "records_s": sp["records_s"],
            "other_s": total - sp["wall_s"] - sp["road_table_s"] - sp["records_s"],
            "ride_over_dynamics": ratio,
            "ride_s_per_simulated_s": total / duration,
            "dt": res.settings["dt"],
            "tyre": res.settings["tyre"],
            "tyre_damping": res.settings["tyre_damping"],
            "loop": res.settings["loop"],
            "target_ratio": 2.0 if duration == 10 else None,
        }
    per_s = [v["ride_s_per_simulated_s"] for v in out.values()]
    out["per_simulated_s_max_over_min"] = max(per_s) / min(per_s)
    return out


def main() -> None:
    """Run the benchmark and print one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*", default=["macpherson", "double_wishbone"])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--checks", action="store_true", help="print the property checks instead")
    ap.add_argument("--long", action="store_true", help="long rides' cost against their dynamics")
    ap.add_argument("--durations", type=float, nargs="+", default=[10.0, 40.0, 200.0])
    a = ap.parse_args()
    if a.long:
        print(json.dumps({m: long_rides(m, a.durations, a.repeat) for m in a.models}, indent=1))
        return
    if a.checks:
        print(json.dumps({m: checks(m) for m in a.models}, indent=1))
        return
    print(json.dumps({m: bench(m, repeat=a.repeat, duration=a.duration) for m in a.models},
                     indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
