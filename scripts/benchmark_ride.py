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

- ``--bushed``: the bushed corners' cost per RK4 step per degree of freedom against their
  ideal twins' (``models/macpherson_bushed.toml`` against ``macpherson``, the DWB and the
  Pitman-steered DWB likewise), CPU time (``time.perf_counter`` read as
  ``time.process_time`` in this process, so pinsusp's own stepping timers count CPU
  seconds): a ``--duration`` (0.5 s) free fall with the dampers and a ``--duration`` ISO 8608
  class C road at 20 m/s on the quarter-car rig, both at ``--dt`` (2.5e-4 s, below every
  bushed corner's RK4 limit), least over ``--repeat`` runs; the bushed MPS's free fall also
  in the Python loop (``PINSUSP_NATIVE=0``) and with DOP853 and Radau (whole integration,
  once each: the issue's 1.4 s and 10.7 s); and the RK4 step's convergence on the bushed
  MPS and DWB (damped and spring-only, 4 steps from 5e-4 s halving) against DOP853 at
  rtol 1e-11.

Prints one JSON object: minimum wall times over ``--repeat`` runs; each ride is run
``--repeat`` times and its ``ratio`` is the least wall over (rhs evaluations x the least bare
call) of the runs, with each run's own ratio and the ranges of the wall and the bare call.
``--checks`` prints the property checks instead: the linear FRF against the nonlinear
steady state (1 mm sine, six frequencies), the energy balance of a 1 s bump at three steps,
and the energy balance at ``ride``'s default step (the benchmark's 10 s road and the issue's
50 mm bump over 2 s, both tyre modes).

Usage: PYTHONPATH=. python scripts/benchmark_ride.py [--repeat R] [--duration T] [--checks]
       [--long [--durations T ...]] [--bushed [--dt H]] [MODEL ...]
"""

from __future__ import annotations

import argparse
import json
import math
import os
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


#: (ideal corner, its bushed twin) of ``--bushed``.
BUSHED_PAIRS = (
    ("macpherson", "models/macpherson_bushed.toml"),
    ("double_wishbone", "models/double_wishbone_bushed.toml"),
    ("models/double_wishbone_pitman.toml", "models/double_wishbone_pitman_bushed.toml"),
)


def _step_cost(model: str, *, duration: float, dt: float, repeat: int, python: bool = False,
               integrator: str = "rk4") -> dict:  # fmt: skip
    """Stepping time per step (least of ``repeat``) of a free fall with the dampers, and nv."""
    from pinsusp.dynamics.simulate import simulate

    susp = pinsusp.load(model)
    saved = os.environ.get("PINSUSP_NATIVE")
    if python:
        os.environ["PINSUSP_NATIVE"] = "0"
    try:
        trs = [simulate(susp, duration=duration, dt=dt, damper=True, integrator=integrator,
                        every=max(1, round(duration / dt))).trajectory
               for _ in range(repeat)]  # fmt: skip
    finally:
        if saved is None:
            os.environ.pop("PINSUSP_NATIVE", None)
        else:
            os.environ["PINSUSP_NATIVE"] = saved
    for tr in trs:
        if tr.error is not None:
            raise SystemExit(f"benchmark_ride: {model} free fall failed: {tr.error}")
    best = min(tr.wall_time_s for tr in trs)
    per_step = 1e6 * best / round(duration / dt)  # RK4: steps; adaptive: output intervals
    return {"nv": susp.model.nv, "loop": trs[0].meta["loop"], "run_s": best,
            "us_per_step": per_step, "us_per_step_per_dof": per_step / susp.model.nv,
            "rhs_evaluations": trs[0].rhs_evaluations}  # fmt: skip


def _ride_cost(model: str, *, duration: float, dt: float, repeat: int) -> dict:
    """Ride stepping time per step (least of ``repeat``) on an ISO 8608 class C road, and nv."""
    rig = build_rig(pinsusp.load(model))
    lin = linearise(rig)
    road = make_road("iso8608", road_class="C", speed=20.0, duration=duration)
    runs = [ride(rig, road, duration=duration, dt=dt, lin=lin) for _ in range(repeat)]
    best = min(r.metrics["speed"]["wall_s"] for r in runs)
    nv = rig.susp.model.nv
    steps = round(duration / dt)
    return {"nv": nv, "loop": runs[0].settings["loop"], "tyre": runs[0].settings["tyre"],
            "us_per_step": 1e6 * best / steps, "us_per_step_per_dof": 1e6 * best / steps / nv,
            "energy_balance_relative": runs[0].metrics["energy_balance"]["relative"]}  # fmt: skip


def _convergence(model: str, *, duration: float, damper: bool) -> dict:
    """Largest |q - q_ref| (m, rad) over the 1 ms rows of RK4 runs against DOP853 (C++ loop)."""
    from pinsusp.dynamics.simulate import simulate

    susp = pinsusp.load(model)
    nq = susp.model.nq
    kw = {"duration": duration, "damper": damper}
    ref = simulate(susp, dt=1e-3, integrator="adaptive", rtol=1e-11, atol=1e-13, **kw)
    out = {}
    for h in (5e-4, 2.5e-4, 1.25e-4, 6.25e-5):
        tr = simulate(susp, dt=h, every=round(1e-3 / h), energy_bound=math.inf, **kw).trajectory
        err = np.abs(tr.states[:, :nq] - ref.trajectory.states[:, :nq])
        out[f"{h:g}"] = {"max_q_error": float(err.max()), "loop": tr.meta["loop"]}
    return out


def bushed(*, repeat: int, duration: float, dt: float) -> dict:
    """The bushed corners' cost per step per DOF against their ideal twins' (CPU time)."""
    time.perf_counter = time.process_time  # pinsusp's stepping timers read CPU seconds
    out: dict = {"clock": "cpu", "dt": dt, "duration": duration,
                 "load_average_start": os.getloadavg()[0]}  # fmt: skip
    for ideal, bushed_model in BUSHED_PAIRS:
        row = {}
        for what, f in (("free_fall", _step_cost), ("ride", _ride_cost)):
            a = f(ideal, duration=duration, dt=dt, repeat=repeat)
            b = f(bushed_model, duration=duration, dt=dt, repeat=repeat)
            row[what] = {"ideal": a, "bushed": b,
                         "per_dof_bushed_over_ideal": b["us_per_step_per_dof"]
                         / a["us_per_step_per_dof"]}  # fmt: skip
        out[bushed_model] = row
    mps = BUSHED_PAIRS[0][1]
    out["bushed_mps_free_fall_whole_run"] = {
        "python_rk4": _step_cost(mps, duration=duration, dt=dt, repeat=1, python=True),
        "dop853": _step_cost(mps, duration=duration, dt=1e-3, repeat=1, integrator="adaptive"),
        "radau": _step_cost(mps, duration=duration, dt=1e-3, repeat=1, integrator="radau"),
    }
    out["convergence_against_dop853"] = {
        f"{m} {'damped' if damper else 'spring_only'}": _convergence(m, duration=duration,
                                                                     damper=damper)
        for _, m in BUSHED_PAIRS[:2] for damper in (True, False)
    }  # fmt: skip
    out["load_average_end"] = os.getloadavg()[0]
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
    ap.add_argument(
        "--bushed",
        action="store_true",
        help="bushed corners' cost per step per DOF against the ideal ones'",
    )
    ap.add_argument("--dt", type=float, default=2.5e-4, help="--bushed's RK4 step (s)")
    a = ap.parse_args()
    if a.bushed:
        duration = 0.5 if a.duration == 10.0 else a.duration  # --bushed's default: 0.5 s
        print(json.dumps(bushed(repeat=a.repeat, duration=duration, dt=a.dt), indent=1))
        return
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
