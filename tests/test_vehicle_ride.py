"""The car on its four posts over a road in time (pinsusp/vehicle/ride.py, cli/four_post.py).

Properties: at rest on flat posts nothing moves (the statics' equilibrium is the
dynamics'); the energy balance H + W_damp - W_road = H(0) holds to RK4's order; a bump
under one side mirrors the run with it under the other; the one-sided tyre never pulls;
the command line prints one JSON object, writes its CSV per wheel and refuses corner
options with one line.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from four_post_road import front_rear_bump

from pinsusp.cli import main
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.modes import linearise
from pinsusp.vehicle.multibody import WHEELS
from pinsusp.vehicle.ride import FourPostFormulation, four_post_ride
from pinsusp.vehicle.setup import build_vehicle_model

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "macpherson_sta_vehicle.toml"


@pytest.fixture(scope="module")
def car():
    """(four-post model, its linearisation at rest)."""
    vm = build_vehicle_model(load_vehicle(VEHICLE))
    return vm, linearise(vm)


def test_at_rest_nothing_moves(car):
    """On flat posts the static equilibrium is at rest in the dynamics.

    The accelerations at t = 0 are below 1e-6 (m/s², rad/s²: the statics' residual 1e-10 N
    over masses of 30-1300 kg, through Pinocchio's constraint dynamics) and after 0.1 s
    the configuration has moved less than 1e-9.
    """
    vm, lin = car

    def flat(t):
        return np.zeros((4, *np.shape(t))), np.zeros((4, *np.shape(t)))

    form = FourPostFormulation(vm, flat, q0=lin.q)
    x0 = form.initial_state()
    acc = form.rhs(0.0, x0)[vm.nv : 2 * vm.nv]
    assert np.max(np.abs(acc[:3])) < 1e-6
    res = four_post_ride(vm, lin, flat, duration=0.1, dt=2e-3)
    assert abs(res.columns["body_z_m"][-1] - lin.q[0]) < 1e-9
    assert abs(res.columns["body_pitch_rad"][-1] - lin.q[2]) < 1e-9


def test_energy_balance_converges_at_rk4_order(car):
    """The balance residual max |H + W_damp - W_road - H(0)| falls as h^4.

    A 10 mm bump under the left wheels keeps every tyre on its post (a smooth run); over
    0.16 s from h = 2 ms to 1 ms the residual falls by 15.7 (measured 1.0e-4 -> 6.4e-6 J; at
    4 ms, |lambda| h = 0.35, it is 0.040 J, not yet asymptotic); test: a factor 12-20 and
    below 1e-4 J at 1 ms.
    """
    vm, lin = car
    road = front_rear_bump(0.01)
    err = []
    for h in (2e-3, 1e-3):
        res = four_post_ride(vm, lin, road, duration=0.16, dt=h)
        for w in WHEELS:
            assert min(res.columns[f"{w}_tyre_force_n"]) > 0.0
        err.append(max(abs(e) for e in res.columns["energy_balance_j"]))
    assert err[1] < 1e-4
    assert 12.0 < err[0] / err[1] < 20.0, err


def test_one_side_mirrors_the_other(car):
    """A bump under the right wheels is the mirror of one under the left.

    Roll and its acceleration change sign, left and right tyre forces and travels swap,
    heave and pitch are equal (1e-9 relative to each column's range: the model is
    mirror-symmetric to rounding, 1e-14 rad of roll at rest).
    """
    vm, lin = car
    a = four_post_ride(vm, lin, front_rear_bump(0.02, (1.0, 0.0)), duration=0.2, dt=2e-3).columns
    b = four_post_ride(vm, lin, front_rear_bump(0.02, (0.0, 1.0)), duration=0.2, dt=2e-3).columns

    def close(x, y):
        x, y = np.asarray(x), np.asarray(y)
        scale = max(np.ptp(x), 1e-12)
        return np.max(np.abs(x - y)) < 1e-9 * scale + 1e-12

    assert close(a["body_roll_rad"], -np.asarray(b["body_roll_rad"]))
    assert close(a["body_z_m"], b["body_z_m"]) and close(a["body_pitch_rad"], b["body_pitch_rad"])
    for ax in ("front", "rear"):
        for c in ("tyre_force_n", "travel_m"):
            assert close(a[f"{ax}_left_{c}"], b[f"{ax}_right_{c}"])


def test_lift_off_and_landing_keep_rk4_order(car):
    """A 60 mm, 0.1 s bump under both sides throws the front wheels off their posts.

    Both front tyres leave and land in the same steps (two events per step: the split of
    pinsusp.vehicle.landing); the force is never negative and exactly 0 while airborne,
    left equals right (1e-6 N: measured 3e-9 of ~1e4), and the balance residual still
    falls as h^4: 9.0e-3 -> 5.7e-4 J from 2 to 1 ms (15.8; 15.8 again to 0.5 ms; 0.032 J
    at 2 ms for a one-side bump without the split); test 12-20.
    """
    vm, lin = car
    err = []
    for h in (2e-3, 1e-3):
        res = four_post_ride(vm, lin, front_rear_bump(0.06, (1.0, 1.0)), duration=0.2, dt=h)
        left = np.asarray(res.columns["front_left_tyre_force_n"])
        right = np.asarray(res.columns["front_right_tyre_force_n"])
        assert left.min() == 0.0 and np.all(left >= 0.0)
        assert np.max(np.abs(left - right)) < 1e-6
        assert res.metrics()["wheels"]["front_left"]["airborne_fraction"] > 0.1
        err.append(max(abs(e) for e in res.columns["energy_balance_j"]))
    assert 12.0 < err[0] / err[1] < 20.0, err


def test_cli_json_csv_and_refusals(tmp_path, capsys):
    """The command prints one JSON object, writes a CSV per wheel and refuses corner options.

    ISO 8608 class C at 20 m/s for 0.05 s: the road's two tracks and delay in ``road``;
    ``--rig four-post`` with a corner file and ``--fixed-body`` with a vehicle file are one
    stderr line each, exit 2.
    """
    out_csv = tmp_path / "fp.csv"
    argv = ["ride", str(VEHICLE), "--rig", "four-post", "--road", "iso8608", "--class", "C",
            "--speed", "20", "--duration", "0.05", "--dt", "0.002", "--json", "--csv",
            str(out_csv)]  # fmt: skip
    assert main(argv) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["rig"] == "four-post" and payload["settings"]["steps"] == 25
    assert abs(payload["road"]["rear_delay"] - 2.6 / 20.0) < 1e-12
    with out_csv.open() as fh:
        rows = list(csv.reader(fh))
    assert len(rows) == 27 and "rear_right_tyre_force_n" in rows[0]
    assert main(["ride", "macpherson", "--rig", "four-post", "--road", "flat"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["ride", str(VEHICLE), "--road", "flat", "--speed", "20", "--fixed-body"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--fixed-body" in err[0]


@pytest.mark.parametrize("where", ["run", "records"])
def test_ctrl_c_writes_nothing(tmp_path, capsys, monkeypatch, where):
    """A Ctrl-C in the stepping loop or in the record pass: one line, exit 1, no CSV.

    The KeyboardInterrupt is raised from inside the run (the Python loop's 5th step's end,
    the C++ loop's first chunk call, or the record pass), not by a signal: no timing is
    involved.  The line says when and that nothing was written, as the corner ride's.
    """
    import pinsusp.vehicle.ride as ride_mod

    if where == "run":
        calls = {"n": 0}
        end_step = ride_mod.FourPostFormulation.end_step

        def interrupted(self, t, x):
            calls["n"] += 1
            if calls["n"] == 5:
                raise KeyboardInterrupt
            return end_step(self, t, x)

        def native_interrupted(self, *args, **kwargs):  # the C++ loop's chunk call
            raise KeyboardInterrupt

        monkeypatch.setattr(ride_mod.FourPostFormulation, "end_step", interrupted)
        monkeypatch.setattr(ride_mod.FourPostFormulation, "_native_call", native_interrupted)
    else:

        def interrupted_records(*args, **kwargs):
            raise KeyboardInterrupt

        monkeypatch.setattr(ride_mod, "records", interrupted_records)
    out_csv = tmp_path / "fp.csv"
    argv = ["ride", str(VEHICLE), "--road", "flat", "--speed", "20", "--duration", "0.02",
            "--dt", "0.002", "--csv", str(out_csv)]  # fmt: skip
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "interrupted at t = " in err[0] and "nothing written" in err[0]
    assert not out_csv.exists()
