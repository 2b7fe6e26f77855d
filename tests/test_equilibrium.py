"""Static equilibrium with the chassis fixed: stationarity, forces and cut-joint loads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.model import kinematics
from pinsusp.model.forces import force_model, potential_energy

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module", params=("macpherson", "double_wishbone"))
def case(request):
    """(suspension, workspace, equilibrium at rack 0)."""
    susp = pinsusp.load(request.param)
    data = pinsusp.create_data(susp)
    return susp, data, static_equilibrium(susp, data)


def _potential(susp, data, s, y, q0):
    q = kinematics.solve(susp, data, s, y, q0)
    return potential_energy(susp, force_model(susp), data, q)


def test_equilibrium_is_a_minimum_of_the_potential(case):
    """dV/dy by central differences along the manifold vanishes (atol 1e-4 N) and V'' > 0."""
    susp, data, eq = case
    h = 1e-5
    v = [_potential(susp, data, 0.0, eq.travel + k * h, eq.q) for k in (-1, 0, 1)]
    assert abs((v[2] - v[0]) / (2 * h)) < 1e-4
    stiffness = (v[2] - 2 * v[1] + v[0]) / h**2
    assert stiffness > susp.geometry.forces.kt  # tyre plus spring: stiffer than the tyre alone
    assert eq.residual_force < 1e-6


def test_rack_holding_force_is_dv_ds(case):
    """The rack force equals dV/ds at fixed y by central differences (rtol 1e-6, atol 1e-4 N)."""
    susp, data, eq = case
    h = 1e-5
    vp = _potential(susp, data, h, eq.travel, eq.q)
    vm = _potential(susp, data, -h, eq.travel, eq.q)
    np.testing.assert_allclose(eq.rack_force, (vp - vm) / (2 * h), rtol=1e-6, atol=1e-4)


def test_spring_and_tyre_from_hardpoints(case):
    """Spring length, spring and tyre forces follow from the hardpoints.

    Lengths agree to 1e-12 m, so forces to 1e-12 m times the stiffness (atol 1e-6 N).
    """
    susp, data, eq = case
    fe = susp.geometry.forces
    hp = kinematics.hardpoints(susp, data, eq.q)
    a, b = ("o2", "p1") if susp.kind == "macpherson" else ("o3", "p7")
    length = np.linalg.norm(hp[a] - hp[b]) - fe.l7
    np.testing.assert_allclose(eq.spring_length, length, rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq.spring_force, fe.ks * (fe.l0 - length), rtol=0, atol=1e-6)
    y = hp["p8"][1] - susp.chart.p8_reference[1]
    np.testing.assert_allclose(eq.travel, y, rtol=0, atol=1e-12)
    deflection = fe.tyre_preload_mass * fe.g / fe.kt - y
    np.testing.assert_allclose(eq.tyre_deflection, deflection, rtol=0, atol=1e-12)
    np.testing.assert_allclose(eq.tyre_force, fe.kt * deflection, rtol=0, atol=1e-6)
    assert eq.spring_force > 0 and eq.tyre_force > 0  # both compressed at rest


def test_static_loads_balance_the_tie_rod_and_rack(case):
    """Cut loads at p4 balance the tie rod about its U-joint and, with the rack force, the rack.

    The tie rod (mass m4, COM at the middle of p5-p4) is loaded by gravity and by minus the
    p4 cut load; the 2-DOF joint at p5 carries no moment about its axes z and rod x z, and
    the massless rack takes the rod's force along the rack axis from the holding force
    (tolerance 1e-6 N m and 1e-6 N against loads of hundreds of N).
    """
    susp, data, eq = case
    hp = {k: susp.to_world(v) for k, v in kinematics.hardpoints(susp, data, eq.q).items()}
    m4 = susp.geometry.bodies["tie_rod"].mass
    gravity = np.array([0.0, 0.0, -susp.geometry.forces.g * m4])
    f_rod = -eq.cut_loads_iso["p4"]
    rod = hp["p4"] - hp["p5"]
    moment = np.cross(rod, f_rod) + np.cross(0.5 * rod, gravity)
    z = np.array([0.0, 0.0, 1.0])
    a2 = np.cross(rod, z) / np.linalg.norm(np.cross(rod, z))
    assert abs(moment @ z) < 1e-6 and abs(moment @ a2) < 1e-6
    rack_axis = susp.to_world(np.array(susp.geometry.rack_axis))
    np.testing.assert_allclose((f_rod + gravity) @ rack_axis + eq.rack_force, 0.0, atol=1e-6)


def test_accelerations_vanish_at_the_equilibrium(case):
    """With the rack force applied, the constrained dynamics at v = 0 is at rest (|a| < 1e-6)."""
    _, _, eq = case
    assert eq.max_acceleration < 1e-6


def test_ride_height_values(case):
    """Regression: the equilibrium wheel travel of the report models (atol 1e-6 m)."""
    susp, _, eq = case
    expected = {"macpherson": -0.033261, "double_wishbone": -0.020064}[susp.kind]
    np.testing.assert_allclose(eq.travel, expected, rtol=0, atol=1e-6)


def test_rack_held_elsewhere():
    """At rack s = 0.02 m the equilibrium holds the rack there and is stationary (1e-4 N)."""
    susp = pinsusp.load("macpherson")
    data = pinsusp.create_data(susp)
    eq = static_equilibrium(susp, data, rack=0.02)
    assert eq.q[susp.joint_q["rack_s"]] == pytest.approx(0.02, abs=1e-12)
    h = 1e-5
    v = [_potential(susp, data, 0.02, eq.travel + k * h, eq.q) for k in (-1, 1)]
    assert abs((v[1] - v[0]) / (2 * h)) < 1e-4


def test_shipped_file_gives_the_same_equilibrium():
    """models/double_wishbone.toml rests at the registry model's equilibrium (atol 1e-12)."""
    a = static_equilibrium(pinsusp.load("double_wishbone"))
    b = static_equilibrium(pinsusp.load(ROOT / "models" / "double_wishbone.toml"))
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.tyre_force, a.tyre_force, rtol=1e-12, atol=1e-9)


def test_cli_json_and_errors(cli):
    """``pinsusp equilibrium --json`` prints one JSON object; a bad rack exits 2 on one line."""
    out = cli("equilibrium", "macpherson", "--rack", "0.01", "--json")
    assert out.returncode == 0, out.stderr
    payload = json.loads(out.stdout)
    assert payload["rack"] == 0.01
    assert set(payload["cut_loads_iso"]) == {"p1", "p4"}
    for key in ("travel", "spring_force", "tyre_force", "rack_force", "pinocchio_q"):
        assert key in payload
    out = cli("equilibrium", "macpherson", "--rack", "nan")
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
    out = cli("equilibrium", "double_wishbone")
    assert out.returncode == 0 and "tyre force" in out.stdout
