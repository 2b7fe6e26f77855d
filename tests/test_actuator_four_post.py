"""The four-post rig in the reduced spaces across a tyre's lift-off and landing; its CLI entry.

:class:`pinsusp.vehicle.reduced.ReducedFourPost` integrates the ride's car, forces and
road in 7 coordinates (partitioned: joint coordinates; actuator: body z, roll, pitch and
the contact heights), its RK4 step split at every tyre landing or lift-off as the
configuration space's (:func:`pinsusp.vehicle.landing.split_step`).  The start (level
posts, the body lifted 10 mm and rolled 4 mrad from the design pose, damped) has the
rear left tyre off its post; it lands within the first 13 ms of the 0.1 s run.

Properties: the reduced q equals the configuration space's (C++ ``FourPostFormulation``)
to their step-halving error, and the gap falls at RK4's order across the landing (without
the split it does not: measured 7.9e-7 -> 4.7e-6 m from h = 2 to 1 ms); the states close the
loops; the energy balance falls at RK4's order; ``pinsusp ride VEHICLE --rig four-post
--space partitioned`` reports the configuration space's metrics.  Measured figures:
docs/model.md, "Actuator spaces for any mobility".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp.cli import main
from pinsusp.dynamics.integrators import run
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.reduced import ReducedFourPost
from pinsusp.vehicle.ride import FourPostFormulation
from pinsusp.vehicle.setup import build_vehicle_model

VEHICLE = Path(__file__).resolve().parents[1] / "models" / "macpherson_sta_vehicle.toml"
DURATION, STEPS, ROW = 0.1, (2e-3, 1e-3), 1e-2
#: RK4's global error falls 16x per halving; 2^3.5 allows the pre-asymptotic range.
ORDER = 2**3.5


def _level(t):
    """Level posts: z = z' = 0 at every time."""
    shape = (4, *np.shape(t))
    return np.zeros(shape), np.zeros(shape)


@pytest.fixture(scope="module")
def runs():
    """Configuration (both steps), partitioned (both steps) and actuator (the finer) runs."""
    vm = build_vehicle_model(load_vehicle(VEHICLE))
    q0 = pin.neutral(vm.model)
    q0[:3] += (0.010, 0.004, 0.0)  # body z, roll: the rear left tyre leaves its post

    def ride(h):
        return FourPostFormulation(vm, _level, q0=q0, damper=True, dt=h, duration=DURATION)

    out = {"nq": vm.nv}
    for h in STEPS:
        form = ride(h)
        tr = run(form, duration=DURATION, dt=h, every=round(ROW / h))
        rows = zip(tr.t, tr.states, strict=True)
        d = np.array([form.deflections(x, t) for t, x in rows])
        out["configuration", h] = (tr, tr.states[:, : vm.nv], d)
        out["partitioned", h] = _reduced(ride(h), "partitioned", h)
    out["ride"] = ride
    return out


def _reduced(ride, space, h):
    """(trajectory, q per row, formulation) of the ride in a reduced space at step h."""
    red = ReducedFourPost(ride, space)
    tr = run(red, duration=DURATION, dt=h, every=round(ROW / h))
    rows = zip(tr.t, tr.states, strict=True)
    return tr, np.array([red.inner.configuration(t, x[:-2])[0] for t, x in rows]), red


def test_a_tyre_lands(runs):
    """The start exercises the split: a tyre off its post at t = 0 is on it at the end.

    Property: some tyre's deflection d = z_p8 - r - free height is > 0 (airborne) at t = 0
    and < 0 (on its post) at the last rows, so some step holds its landing; measured: the
    rear left, d(0) = +0.78 mm, airborne for the first 13 ms (h = 1 ms, a row per step).
    """
    d = runs["configuration", STEPS[1]][2]
    landed = (d[0] > 0.0) & np.all(d[-3:] < 0.0, axis=0)
    assert np.any(landed), (d[0], d[-1])


@pytest.mark.parametrize("space", ["partitioned", pytest.param("actuator", marks=pytest.mark.slow)])
def test_reduced_equals_the_configuration_space_across_the_events(runs, space):
    """The reduced q equals the configuration space's to their step-halving error.

    Property: RK4 on one system in two coordinate sets, each step split at the same events
    (each found to the root finder's tolerance, below RK4's error), so at h = 1 ms their q
    differ by at most the sum of their global errors (each 1/15 of the halving difference;
    factor 2 x 16/15, as tests/test_actuator_driven_rows.py) plus 1e-9 m for the
    kinematics; the partitioned gap falls > 2^3.5x per halving (fourth order across the
    landing).  Measured: partitioned 7.1e-9 -> 4.2e-10 m (17.1x),
    actuator 2.4e-10 m at 1 ms.
    """
    h1, h2 = STEPS
    if (space, h2) not in runs:
        runs[space, h2] = _reduced(runs["ride"](h2), space, h2)
    est = np.abs(runs["configuration", h1][1] - runs["configuration", h2][1])
    est += np.abs(runs["partitioned", h1][1] - runs["partitioned", h2][1])
    bound = 2 * 16 / 15 * est.max() + 1e-9
    gap = np.abs(runs[space, h2][1] - runs["configuration", h2][1]).max()
    assert runs[space, h2][0].error is None and gap <= bound, (gap, bound)
    if space == "partitioned":
        coarse = np.abs(runs[space, h1][1] - runs["configuration", h1][1]).max()
        assert coarse / gap > ORDER, (coarse, gap)


def test_closure_and_energy_balance(runs):
    """|eta|, |J v| < 1e-12 at every row; H + W_damp - W_road - H(0) falls at RK4's order.

    Property (partitioned): the Newton tolerance 1e-12 m bounds |eta|, v = A^-1 [0; I] theta' makes
    J v vanish to rounding; the balance is exact for the ODE (W_road = 0 on level posts),
    so its error falls > 2^3.5x per halving and is below 1e-6 of H(0) at 1 ms.  Measured:
    1.1e-3 -> 7.0e-5 J (15.6x) of H(0) = 8568 J.
    """
    errs = []
    for h in STEPS:
        c = runs["partitioned", h][0].checks
        assert np.all(c[:, 0] < 1e-12) and np.all(c[:, 1] < 1e-12), c[:, :2].max(0)
        errs.append(np.max(np.abs(c[:, 2] + c[:, 3] - c[0, 2] - c[0, 3])))
    assert errs[0] / errs[1] > ORDER and errs[1] < 1e-6 * abs(c[0, 2]), errs


def test_cli_partitioned_reports_the_configuration_space_metrics(capsys):
    """``ride VEHICLE --rig four-post --space partitioned`` equals the configuration run.

    Property: the same car over the same bump in two coordinate sets, RK4 at h = 2 ms:
    every wheel's tyre force and travel extremes agree to 1e-4 relative + 1e-6 (a q gap
    of ~1e-8 m times the tyre rate ~2e5 N/m is 2e-3 N of ~3e3 N), and the body RMS
    accelerations to 1e-4 relative; the JSON names the space and the Python loop.  A
    corner's ride with --space partitioned is one stderr line, exit 2.
    """
    argv = ["ride", str(VEHICLE), "--rig", "four-post", "--road", "bump", "--height", "0.02",
            "--length", "0.5", "--speed", "10", "--duration", "0.02", "--dt", "0.002",
            "--json"]  # fmt: skip
    out = {}
    for space in ("configuration", "partitioned"):
        assert main([*argv, "--space", space]) == 0
        out[space] = json.loads(capsys.readouterr().out)
    red, cfg = out["partitioned"], out["configuration"]
    assert red["settings"]["space"] == "partitioned" and red["settings"]["loop"] == "python"
    for wheel, m in cfg["metrics"]["wheels"].items():
        for key in ("tyre_force_min_n", "tyre_force_max_n", "travel_min_m", "travel_max_m"):
            assert red["metrics"]["wheels"][wheel][key] == pytest.approx(m[key], rel=1e-4, abs=1e-6)
    for key in ("body_z_acceleration_rms", "body_roll_acceleration_rms"):
        assert red["metrics"][key] == pytest.approx(cfg["metrics"][key], rel=1e-4)
    assert main(["ride", "macpherson", "--road", "flat", "--space", "partitioned"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--space partitioned" in err[0]
