"""Benchmark design studies: the cost of one variant and a Monte Carlo study on a LocalCluster.

1. Variant cost, single core, best of ``--repeat`` over ``--variants`` samples each:
   ``pinsusp.load`` of the TOML (URDF text written and parsed), the in-place variant
   (:mod:`pinsusp.model.variant`: validation + model update), the static equilibrium, and the
   two 51-point K&C sweeps; the per-sample cost is one study sample end to end
   (variant + equilibrium + both sweeps + row), the issue's target being 10 ms.
2. A ``--samples`` Monte Carlo study of the MPS (±0.5 mm on every linkage hardpoint
   coordinate, both 51-point sweeps) through a LocalCluster of ``--workers`` processes:
   wall time against 1.25 x samples x per-sample cost / workers + the cluster's start-up,
   and the parallel efficiency samples x per-sample cost / (workers x wall).

Timings on a shared machine are upper bounds; the script prints the load average.

Usage: python scripts/benchmark_study.py [--samples 10000] [--workers 2] [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import pinsusp
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.analysis.kc import run_kc
from pinsusp.model.variant import variant_from_document
from pinsusp.study.coords import apply_offsets, model_document
from pinsusp.study.evaluate import KCSettings
from pinsusp.study.runner import run_samples
from pinsusp.study.tolerance import StudySpec, prepare


def _best(f, n: int, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for i in range(n):
            f(i)
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def variant_cost(n: int, repeat: int) -> dict:
    """Per-variant costs (s) of the MPS, single core."""
    spec = StudySpec(model="macpherson", tolerances=[("all", "±0.5mm")], samples=n,
                     settings=KCSettings(steps=51))  # fmt: skip
    ev, coords, _, x = prepare(spec)
    doc, where = model_document("macpherson")
    path = Path(where)
    builder = ev.builder()
    docs = [apply_offsets(doc, coords, x[i]) for i in range(n)]
    variants = [variant_from_document(builder, d) for d in docs]
    out = {
        "load_toml_s": _best(lambda i: pinsusp.load(path), min(n, 20), repeat),
        "variant_s": _best(lambda i: variant_from_document(builder, docs[i]), n, repeat),
        "equilibrium_s": _best(lambda i: static_equilibrium(variants[i]), n, repeat),
        "equilibrium_and_two_51_point_sweeps_s": _best(
            lambda i: run_kc(variants[i], steps=51), n, repeat
        ),
        "per_sample_s": _best(lambda i: ev(x[i]), n, repeat),
    }
    return out


def main(argv=None) -> int:
    """Run both benchmarks and print the numbers."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--variants", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--chunk-size", type=int, default=100)
    ap.add_argument("--out", default=None, help="study folder (default: a temporary one)")
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()} on {os.cpu_count()} cores")
    vc = variant_cost(args.variants, args.repeat)
    for k, v in vc.items():
        print(f"{k:42s} {v * 1e3:8.2f} ms")
    per = vc["per_sample_s"]
    print(f"per-sample cost {per * 1e3:.2f} ms (target 10 ms)")
    if args.samples <= 0:
        return 0
    spec = StudySpec(model="macpherson", tolerances=[("all", "±0.5mm")], samples=args.samples,
                     settings=KCSettings(steps=51), chunk_size=args.chunk_size)  # fmt: skip
    ev, _, _, x = prepare(spec)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="pinsusp-bench-"))
    if out.exists():
        shutil.rmtree(out)
    t0, c0 = time.perf_counter(), time.process_time()
    run = run_samples(ev, x, out, chunk_size=args.chunk_size, workers=args.workers,
                      progress=True)  # fmt: skip
    total, driver_cpu = time.perf_counter() - t0, time.process_time() - c0
    t = run.timings
    bound = 1.25 * args.samples * per / t["workers"] + t["startup_s"]
    eff = args.samples * per / (t["workers"] * t["wall_s"])
    failed = sum(1 for s in run.table.column("status").to_pylist() if s != "ok")
    print(f"study: {args.samples} samples, {failed} failed, {t['workers']} workers, "
          f"chunks of {args.chunk_size}")  # fmt: skip
    print(f"start-up {t['startup_s']:.2f} s, wall {t['wall_s']:.2f} s (total with table "
          f"{total:.2f} s), workers' compute {t['compute_s']:.2f} s")  # fmt: skip
    print(
        f"bound 1.25 x N x per-sample / workers + start-up = {bound:.2f} s: "
        f"{'met' if t['wall_s'] + t['startup_s'] <= bound else 'NOT met'}"
    )
    print(
        f"parallel efficiency {eff:.2f} (per-sample cost measured serially); "
        f"on the workers {t['compute_s'] / args.samples * 1e3:.2f} ms per sample"
    )
    sched = t["compute_s"] / (t["workers"] * t["wall_s"])
    print(
        f"scheduling efficiency {sched:.3f} (workers' compute / (workers x wall): what Dask, "
        "chunking and the driver's Parquet writes cost; the rest is CPU contention)"
    )
    print(f"driver process CPU {driver_cpu:.2f} s over {total:.2f} s (scheduler, results, "
          "Parquet parts and table; it shares the cores with the workers)")  # fmt: skip
    print(f"load average after {os.getloadavg()}")
    if not args.out:
        shutil.rmtree(out, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
