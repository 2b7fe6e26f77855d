"""``pinsusp modes MODEL --json`` in-process after its imports: the command's own time.

The issue's target is 20 ms "after import": this runs ``pinsusp.cli.main`` ten times per
model in one process (the first call imports what the command uses and is not counted)
and prints the median and least wall time of the rest, parser included.

Usage: python scripts/benchmark_modes_cli.py [MODEL ...]
"""

from __future__ import annotations

import contextlib
import io
import os
import statistics
import sys
import time

from pinsusp.cli import main as cli


def bench(model: str, runs: int = 10) -> tuple[float, float]:
    """(median, least) wall time (s) of ``pinsusp modes MODEL --json`` after a warm-up call."""
    times = []
    for k in range(runs + 1):
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            rc = cli(["modes", model, "--json"])
        if rc != 0:
            raise SystemExit(f"pinsusp modes {model} exited {rc}")
        if k:
            times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main(argv: list[str]) -> int:
    """Print one line per model."""
    print(f"1-minute load average {os.getloadavg()[0]:.2f}")
    for model in argv or ["macpherson", "double_wishbone"]:
        med, least = bench(model)
        print(f"{model:16s} median {med * 1e3:6.1f} ms, least {least * 1e3:6.1f} ms (target 20 ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
