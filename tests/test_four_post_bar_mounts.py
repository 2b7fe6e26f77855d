"""A car whose anti-roll bar sits on bushed mounts, on four posts (docs/vehicle.md).

models/macpherson_sta_bushed_bar_vehicle.toml: the front axle's bar on mount bushings
(``mount_radial_n_per_m``, ``mount_axial_n_per_m``; pinsusp/axle/bar_mounts.py).  The
vehicle frees the mounts' chains (the axle's kinematics hold them) and gives the bar halves
a rod's mass (pinsusp/vehicle/multibody.py).  Properties:

- the C++ loop (the mounts as ``joint_mount`` elements) gives every column of the Python
  loop over a one-sided bump;
- the energy balance H + W_damp - W_road = H(0) of a bump run converges at RK4's order at
  the default step and half of it (the default step is stable with the mount poles);
- stiff-mount limit: the static equilibrium and the roll-mode frequency approach the
  rigid-mount car's (the same bar mass) at first order in 1/k: 10x stiffer, ~10x closer;
- the roll-mode frequency falls with softer mounts (the modes see the compliance), and
  ``pinsusp modes/ride`` run on the shipped car.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from four_post_road import front_rear_bump

from pinsusp import native
from pinsusp.cli import main
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.modes import chain_rows, linearise, rig_modes
from pinsusp.vehicle.multibody import WHEELS, build_rig_model
from pinsusp.vehicle.ride import default_step, four_post_ride
from pinsusp.vehicle.setup import build_vehicle_model

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
VEHICLE = MODELS / "macpherson_sta_bushed_bar_vehicle.toml"


def _vehicle(tmp: Path, radial: float | None):
    """The shipped car with its front bar's mount rates (radial, axial radial/2; None: rigid)."""
    axle = (MODELS / "macpherson_bushed_bar_axle.toml").read_text()
    axle = axle.replace('corner = "macpherson.toml"', f'corner = "{MODELS / "macpherson.toml"}"')
    lines = [ln for ln in axle.splitlines() if not ln.startswith("mount_")]
    if radial is not None:
        lines += [f"mount_radial_n_per_m = {radial:g}", f"mount_axial_n_per_m = {radial / 2:g}"]
    name = f"k{radial:g}" if radial is not None else "rigid"
    (tmp / f"{name}_axle.toml").write_text("\n".join(lines) + "\n")
    text = VEHICLE.read_text()
    text = text.replace('axle = "macpherson_bushed_bar_axle.toml"',
                        f'axle = "{tmp / f"{name}_axle.toml"}"')  # fmt: skip
    text = text.replace('axle = "semi_trailing_arm_axle.toml"',
                        f'axle = "{MODELS / "semi_trailing_arm_axle.toml"}"')  # fmt: skip
    (tmp / f"{name}.toml").write_text(text)
    return load_vehicle(tmp / f"{name}.toml")


@pytest.fixture(scope="module")
def car():
    """(four-post model, its linearisation) of the shipped car."""
    vm = build_vehicle_model(load_vehicle(VEHICLE))
    return vm, linearise(vm)


@pytest.mark.skipif(not native.enabled(), reason="native loops off")
def test_cpp_run_equals_python(car, monkeypatch):
    """A 20 mm bump under the left wheels: every column as the Python loop's.

    Tolerance as tests/test_four_post_native.py: 1e-9 of each column's scale (the energy
    balance's: H's): the same RK4 steps, the element arithmetic differing by ulps and their
    growth over 0.05 s.  A missing mount element moves the chains' accelerations by O(1).
    """
    vm, lin = car
    road = front_rear_bump(0.02, (1.0, 0.0), length_s=0.04, start=0.002)
    h = default_step(lin)
    nat = four_post_ride(vm, lin, road, duration=0.05, dt=h)
    with monkeypatch.context() as m:
        m.setenv("PINSUSP_NATIVE", "0")
        py = four_post_ride(vm, lin, road, duration=0.05, dt=h)
    assert (nat.loop, py.loop) == ("native", "python")
    for name, col in py.columns.items():
        a, b = np.asarray(nat.columns[name]), np.asarray(col)
        ref = py.columns["energy_j"] if name == "energy_balance_j" else b
        scale = float(np.max(np.abs(ref))) + 1e-6
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, (name, np.max(np.abs(a - b)), scale)
    q_nat, q_py = np.asarray(nat.q), np.asarray(py.q)
    chains = chain_rows(vm)
    assert np.max(np.abs(q_py[:, chains] - q_py[0, chains])) > 1e-7  # the mounts move
    assert np.max(np.abs(q_nat[:, chains] - q_py[:, chains])) <= 1e-9 * np.max(np.abs(q_py))


def test_energy_balance_at_rk4_order(car):
    """The balance residual max |H + W_damp - W_road - H(0)| of a 10 mm bump falls as h^4.

    At the default step h0 (the step rule on the fastest pole, the mounts' included) and
    h0/2 (h0 = 1/7 ms): a factor 16 at RK4's order; test 10-22 and below 1e-8 J at h0/2
    (H = 8.5e3 J).  Measured over 0.1 s: 1.0e-8 -> 6.5e-10 -> 4.4e-11 J at h0, h0/2, h0/4
    (15.4, 15.0).  An unstable default step (the mount poles missed) diverges.
    """
    vm, lin = car
    road = front_rear_bump(0.01, (1.0, 0.0), length_s=0.04, start=0.005)
    h0 = default_step(lin)
    err = []
    for h in (h0, 0.5 * h0):
        res = four_post_ride(vm, lin, road, duration=0.05, dt=h)
        for w in WHEELS:
            assert min(res.columns[f"{w}_tyre_force_n"]) > 0.0
        err.append(max(abs(e) for e in res.columns["energy_balance_j"]))
    assert err[1] < 1e-8, err
    assert 10.0 < err[0] / err[1] < 22.0, err


def test_stiff_mounts_approach_rigid(tmp_path):
    """Equilibrium and roll frequency: |x(k) - x_rigid| ~ 1/k (10x stiffer, 10x closer).

    The same car with rigid mounts and the same bar mass (``bar_mass=True``), springs as in
    the files.  Measured (radial 2e6 -> 2e7 N/m): equilibrium (every common coordinate)
    1.494e-5 -> 1.494e-6, roll frequency 5.45e-3 -> 5.53e-4 Hz; test ratios 9-11.
    """
    out = {}
    for k in (None, 2e6, 2e7):
        vm = build_rig_model(_vehicle(tmp_path, k), bar_mass=True)
        lin = linearise(vm)
        common = [i for i in range(vm.nv) if i not in chain_rows(vm)]
        out[k] = (lin.q[common], rig_modes(lin).frequency_of("body_roll"))
    dq = [np.max(np.abs(out[k][0] - out[None][0])) for k in (2e6, 2e7)]
    df = [abs(out[k][1] - out[None][1]) for k in (2e6, 2e7)]
    assert 9.0 < dq[0] / dq[1] < 11.0, dq
    assert 9.0 < df[0] / df[1] < 11.0, df


def test_roll_frequency_falls_with_softer_mounts(tmp_path):
    """The roll mode (bar and mounts in series) softens with the mounts; the poles see them.

    Measured: 1.882, 1.923, 1.928 Hz at radial 2e5, 2e6, rigid; the fastest pole 566 and
    1653 rad/s with the mounts, 86 rad/s rigid (the mount modes, 90-260 Hz).
    """
    f, fastest = [], []
    for k in (2e5, 2e6, None):
        lin = linearise(build_rig_model(_vehicle(tmp_path, k), bar_mass=True))
        md = rig_modes(lin)
        f.append(md.frequency_of("body_roll"))
        fastest.append(float(np.max(np.abs(md.poles))))
    assert f[0] < f[1] < f[2], f
    assert fastest[1] > fastest[0] > 4.0 * fastest[2], fastest


RIDE = ["ride", "--rig", "four-post", "--road", "iso8608", "--class", "C", "--speed", "20",
        "--duration", "0.05"]  # fmt: skip


@pytest.mark.parametrize("argv", [["modes"], RIDE])
def test_commands_accept_the_car(argv, capsys):
    """``pinsusp modes/ride VEHICLE --json``: exit 0, one JSON object (no refusal)."""
    code = main([argv[0], str(VEHICLE), *argv[1:], "--json"])
    out = capsys.readouterr().out
    assert code == 0
    json.loads(out)
