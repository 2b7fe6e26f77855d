"""A car whose front dampers are on their own lines (a corner file's ``[damper]``) on four posts.

models/double_wishbone_separate_damper_vehicle.toml: its front corners carry the spring on
the spring leg and the damper between a chassis point and a lower-arm point.  Properties:

- each front damper is a rate-0 line element of the axle model whose ends, at the design
  pose, are the corner file's ``[damper]`` points (left) and their mirror image in the
  axle's centreline plane (right);
- the ride-height spring setup is the one of the same car with the damper on the spring
  leg (models/double_wishbone.toml: the same springs and masses): a damper has no static
  force, so the setup must not see it;
- linearised, the damper adds c g g^T to the damping matrix in the rig's coordinates u, g =
  dL/du of its line's length (here by central differences along the tangent, not the
  Jacobians the model uses);
- a damped bump run (tyre damping 0, so the dampers are the only dissipators) keeps the
  energy balance H + W_damp - W_road = H(0); at every recorded state the loop's dissipated
  power equals sum c L'^2 with L' evaluated here by central differences of the lines'
  lengths along v; the recorded W_damp is the integral of that power;
- the C++ loop (its element list from pinsusp/vehicle/native_ride.py) gives every recorded
  column of the Python loop; ``pinsusp modes/frf/ride`` run on the car (no refusal).
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from four_post_road import front_rear_bump

from pinsusp import native
from pinsusp.cli import main
from pinsusp.dynamics.integrators import run
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.modes import linearise
from pinsusp.vehicle.ride import FourPostFormulation, four_post_ride, records
from pinsusp.vehicle.setup import build_vehicle_model

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "double_wishbone_separate_damper_vehicle.toml"
CORNER = ROOT / "models" / "double_wishbone_separate_damper.toml"
#: Central differences of a length (m) along a step of EPS (times v or a tangent column):
#: truncation ~EPS^2 |L'''| (< 1e-12 here), rounding ~1e-16 m / EPS = 1e-10 m/s.
EPS = 1e-6


@pytest.fixture(scope="module")
def car():
    """(four-post model, its linearisation) with the file's tyre damping."""
    vm = build_vehicle_model(load_vehicle(VEHICLE))
    return vm, linearise(vm)


def _front_lines(vm):
    return [line for _, _, line, _ in vm.slots[0].damping_lines if line is not None]


def _length(slot, line, qa: np.ndarray) -> float:
    """|p_b - p_a| of a line on its axle's model at qa (forward kinematics only)."""
    model = slot.axle.model
    data = model.createData()
    pin.forwardKinematics(model, data, qa)
    pa = data.oMi[line.joint_a].act(line.point_a)
    pb = data.oMi[line.joint_b].act(line.point_b)
    return float(np.linalg.norm(pb - pa))


def _rate(slot, index, line, q: np.ndarray, v: np.ndarray) -> float:
    """L' of a damper at (q, v) of the vehicle: a slide's v, a line's central difference."""
    if line is None:
        return float(v[slot.start + list(slot.kept).index(index)])
    qa, va = slot.axle_q(q), np.zeros(slot.axle.model.nv)
    va[slot.kept] = v[slot.start : slot.stop]
    model = slot.axle.model
    up, down = pin.integrate(model, qa, EPS * va), pin.integrate(model, qa, -EPS * va)
    return (_length(slot, line, up) - _length(slot, line, down)) / (2.0 * EPS)


def _damper_power(vm, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """(sum c L'^2 of every damper, of the front dampers on their own lines) (W)."""
    total = front = 0.0
    for slot in vm.slots:
        for _, index, line, cs in slot.damping_lines:
            p = cs * _rate(slot, index, line, q, v) ** 2
            total += p
            front += p if slot is vm.slots[0] and line is not None else 0.0
    return total, front


def test_damper_lines_are_the_files_points(car):
    """Both front dampers: rate 0, the file's c, ends at the file's points (mirrored right).

    The corner's origin (lower_arm_pivot) is the ISO origin, so the left ends are the
    file's ISO ``top`` (chassis) and ``bottom`` (lower arm) and the right ends the same with
    y mirrored about the centreline plane; bound 1e-12 m (one mirror map of ~1 m points).
    """
    vm, _ = car
    spec = tomllib.loads(CORNER.read_text())["damper"]
    slot = vm.slots[0]
    model, data = slot.axle.model, slot.axle.model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    lines = _front_lines(vm)
    assert len(lines) == 2
    c = slot.axle.centreline_y
    for line, flip in zip(lines, (False, True), strict=True):
        assert line.rate == 0.0 and line.damping == spec["damping"]
        assert model.names[line.joint_a] == "universe"  # the chassis: the body on the rig
        for end, joint, point in (("top", line.joint_a, line.point_a),
                                  ("bottom", line.joint_b, line.point_b)):  # fmt: skip
            want = np.array(spec[end], dtype=float)
            if flip:
                want[1] = 2.0 * c - want[1]
            assert np.max(np.abs(data.oMi[joint].act(point) - want)) <= 1e-12, end


def test_spring_setup_ignores_the_damper(car, tmp_path):
    """ride_height solves the same loads and free lengths as with the damper on the leg.

    The comparison car's front corner is models/double_wishbone.toml (identical springs,
    masses and hardpoints; its damper on the spring leg).  Bound 1e-9 relative: the same
    statics; a damper force in them would move the loads by its c times nothing (rest), a
    damper wrongly given a rate by ~1e-1.
    """
    vm, _ = car
    text = VEHICLE.read_text()
    for old, new in (("double_wishbone_separate_damper_axle", "double_wishbone_axle"),
                     ("semi_trailing_arm_axle", "semi_trailing_arm_axle")):  # fmt: skip
        text = text.replace(f'"{old}.toml"', f'"{ROOT / "models" / new}.toml"')
    (tmp_path / "leg.toml").write_text(text)
    leg = build_vehicle_model(load_vehicle(tmp_path / "leg.toml"))
    for a, b in zip(vm.setup.corners, leg.setup.corners, strict=True):
        assert abs(a.load - b.load) <= 1e-9 * b.load, a.wheel
        assert abs(a.free_length - b.free_length) <= 1e-9 * b.free_length, a.wheel
        assert abs(a.spring_force - b.spring_force) <= 1e-9 * b.spring_force, a.wheel


def test_damping_matrix_gains_c_g_g_transposed(car):
    """C(with) - C(without the front line dampers) = sum c g g^T, g = dL/du by differences.

    g_i = (L(q + EPS X e_i) - L(q - EPS X e_i)) / (2 EPS): X's columns are tangent to the
    loops, so the step leaves them at O(EPS^2), which the central difference cancels.
    Bound 1e-7 of max |C difference| (rounding 1e-10 m/s per g entry, see EPS); dropping a
    damper or a wrong end moves it by O(1).
    """
    vm, lin = car
    slot = vm.slots[0]
    keep = tuple(d for d in slot.damping_lines if d[2] is None)  # the rear's and none
    bare = replace(vm, slots=(replace(slot, damping_lines=keep), vm.slots[1]))
    delta = lin.C - linearise(bare, q0=lin.q).C
    want = np.zeros_like(delta)
    for line in _front_lines(vm):
        g = np.empty(lin.X.shape[1])
        for i in range(len(g)):
            step = EPS * lin.X[:, i]
            lengths = [_length(slot, line, slot.axle_q(lin.q + s * step)) for s in (1.0, -1.0)]
            g[i] = (lengths[0] - lengths[1]) / (2.0 * EPS)
        want += line.damping * np.outer(g, g)
    scale = np.max(np.abs(want))
    assert scale > 1e3  # the dampers are there: c ~ 1e4 N s/m, g ~ 0.8 on the front wheels
    assert np.max(np.abs(delta - want)) <= 1e-7 * scale


def test_damped_run_balance_and_damper_power(car):
    """A 30 mm bump, tyre damping 0: H + W_damp - W_road = H(0), W_damp = ∫ sum c L'^2 dt.

    Pointwise, the loop's power (the kernel's when native, else Python's) at every recorded
    state equals sum c L'^2 with L' by central differences (bound 1e-7 of the run's largest
    power: 1e-10 m/s on L' ~ 0.1 m/s times c ~ 1e4). The recorded W_damp (RK4 of that
    power) equals the trapezoid of the independent power over the recorded states to 2e-3
    of its end value (the trapezoid's error (w h)^2 / 12 ~ 7e-4 at the wheel hop, w ~ 90
    1/s, h = 1 ms).  Energy balance within 1e-6 of H(0) (RK4 at h = 1 ms, measured 1e-8;
    dropping the dampers' power would leave ~1e2 J, 1e-2 of H(0)).
    """
    vm0, _ = car
    vm = build_vehicle_model(vm0.vehicle, tyre_damping_given=0.0)
    lin = linearise(vm)
    form = FourPostFormulation(vm, front_rear_bump(0.03, (1.0, 0.9)), q0=lin.q, dt=1e-3,
                               duration=0.3)  # fmt: skip
    tr = run(form, duration=0.3, dt=1e-3)
    assert tr.error is None
    n = vm.nv
    power = np.empty(len(tr.t))
    front = np.empty(len(tr.t))
    loop = np.empty(len(tr.t))
    for k, (t, x) in enumerate(zip(tr.t, tr.states, strict=True)):
        q, v = x[:n], x[n : 2 * n]
        power[k], front[k] = _damper_power(vm, q, v)
        if form._kernel is not None:
            loop[k] = form._kernel.forces(q, v, float(t), True)[1]
        else:
            loop[k] = form.forces(float(t), q, v)[1]
    assert np.max(np.abs(loop - power)) <= 1e-7 * np.max(power)
    w_damp = tr.states[:, 2 * n] - tr.states[0, 2 * n]
    trapezoid = np.concatenate(([0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(tr.t))))
    assert np.max(np.abs(w_damp - trapezoid)) <= 2e-3 * w_damp[-1]
    share = np.trapezoid(front, tr.t) / np.trapezoid(power, tr.t)
    assert share > 0.3  # the front line dampers do a real part of the work
    cols = records(form, tr.t, tr.states)
    balance = np.asarray(cols["energy_balance_j"])
    assert np.max(np.abs(balance)) <= 1e-6 * abs(cols["energy_j"][0])


@pytest.mark.skipif(not native.enabled(), reason="native loops off")
def test_cpp_run_equals_python(car, monkeypatch):
    """A 60 mm bump (both front wheels leave their posts): every column as the Python loop's.

    Tolerance as tests/test_four_post_native.py: 1e-9 of each column's scale (the energy
    balance's: H's), the same RK4 steps and element arithmetic differing by ulps and their
    growth over the run; the same airborne rows.  A missing damper element in the kernel
    moves the accelerations by O(1) of their scale.
    """
    vm, lin = car
    road = front_rear_bump(0.06, (1.0, 0.9))
    nat = four_post_ride(vm, lin, road, duration=0.2, dt=2e-3)
    with monkeypatch.context() as m:
        m.setenv("PINSUSP_NATIVE", "0")
        py = four_post_ride(vm, lin, road, duration=0.2, dt=2e-3)
    assert (nat.loop, py.loop) == ("native", "python")
    assert nat.metrics()["wheels"]["front_left"]["airborne_fraction"] > 0.05
    for name, col in py.columns.items():
        a, b = np.asarray(nat.columns[name]), np.asarray(col)
        ref = py.columns["energy_j"] if name == "energy_balance_j" else b
        scale = float(np.max(np.abs(ref))) + 1e-6
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, (name, np.max(np.abs(a - b)), scale)
        if name.endswith("_tyre_force_n"):
            assert np.array_equal(a == 0.0, b == 0.0), name


RIDE = ["--rig", "four-post", "--road", "bump", "--height", "0.02", "--length", "0.5",
        "--speed", "10", "--duration", "0.05"]  # fmt: skip


@pytest.mark.parametrize("argv", [["modes"], ["frf"], ["ride", *RIDE]])
def test_commands_accept_the_car(argv, capsys):
    """``pinsusp modes/frf/ride VEHICLE --json``: exit 0, one JSON object (no refusal)."""
    code = main([argv[0], str(VEHICLE), *argv[1:], "--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert json.loads(out)["vehicle"] == "double_wishbone_separate_damper_vehicle"
