"""The ``simulate`` command's default RK4 step: the report's 1e-3 s, less where a bushing needs it.

Explicit RK4 is stable for |lambda| h <= 2 sqrt(2) on the imaginary axis; a bushed corner's
fastest mode (241-461 Hz on the shipped bushed files) puts 1e-3 s beyond it, so without
``--dt`` the command takes the longest 1e-3 / n s with omega_max h <= 0.5 (the ride's rule).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _cli(*args: str) -> dict:
    r = subprocess.run([sys.executable, "-m", "pinsusp.cli", *args, "--json"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.mark.parametrize("name", ["double_wishbone_bushed", "macpherson_bushed"])
def test_bushed_default_step_is_the_longest_divisor_inside_the_pole_bound(name):
    """Default dt = 1e-3 / n with omega_max dt <= 0.5 < omega_max 1e-3 / (n - 1); the run is stable.

    omega_max is read from ``pinsusp info`` (the linearised modes about the ride height), an
    independent command; the 0.05 s damped free fall at that step completes with its energy
    balance below 1 % (a diverging bushing mode would reach 1e3 % within a few steps).
    """
    path = str(ROOT / "models" / f"{name}.toml")
    w = _cli("info", path)["modes"]["omega_max"]
    run = _cli("simulate", path, "--damper", "--duration", "0.05")
    dt = run["dt"]
    n = round(1e-3 / dt)
    assert n >= 2 and dt == pytest.approx(1e-3 / n, rel=1e-12)
    assert w * dt <= 0.5 < w * 1e-3 / (n - 1)
    assert run["completed"] and run["max_energy_balance_error_percent"] < 1.0


def test_ideal_corner_keeps_the_reports_step():
    """Without bushings the default step is the report's h = 1e-3 s (its Tables 5.1/5.2)."""
    assert _cli("simulate", "macpherson", "--duration", "0.01")["dt"] == 1e-3
