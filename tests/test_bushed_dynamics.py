"""Free fall of bushed corners through ``simulate()`` and ``pinsusp simulate``.

The run starts at (s0, y0) with the bushing coordinates at their held static deflection
(:mod:`pinsusp.model.held`), zero velocity; configuration space, the C++ RK4 loop (the
Python one with ``PINSUSP_NATIVE=0``; tests/test_bushed_native.py compares them).  Without
``damper`` the bushings' damping is off too.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.analysis.modes import linear_modes
from pinsusp.cli import main
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.dynamics.simulate import simulate
from pinsusp.errors import InputError
from pinsusp.model.held import bushing_coordinates, commanded, held_residual
from pinsusp.model.suspension import build

ROOT = Path(__file__).resolve().parents[1]

FILES = ("macpherson_bushed.toml", "double_wishbone_bushed.toml")
S0 = Y0 = 0.05


@pytest.fixture(scope="module", params=FILES)
def susp(request):
    """A shipped bushed corner."""
    return pinsusp.load(str(ROOT / "models" / request.param))


def test_free_fall_starts_at_rest_in_held_bushing_equilibrium(susp):
    """The start is the held static equilibrium at (s0, y0), at rest.

    Held: loop closures, the rack joint at s0 (its mounting commanded to s0) and the contact
    point at travel y0.  Property: the net generalised force of gravity, spring and bushings
    along an orthonormal basis of the motions left free by the held rows, N^T grad V, is
    below 1e-9 (N or N m per unit basis vector) at the recorded t = 0 state (bushing
    coordinates moved by 1e-5 leave more than 1 N); the recorded s, y are s0, y0 to
    1e-12 m and the kinetic energy is zero.
    """
    res = simulate(susp, duration=2e-4, dt=1e-4, s0=S0, y0=Y0)
    tr = res.trajectory
    held = commanded(susp, S0)
    nq = susp.model.nq
    q0 = tr.states[0, :nq]
    r = held_residual(held, q0, S0, Y0)
    assert r.size == susp.mobility - 2
    assert np.max(np.abs(r)) < 1e-9, r
    assert abs(tr.s[0] - S0) < 1e-12 and abs(tr.y[0] - Y0) < 1e-12
    assert tr.checks[0, 4] == 0.0
    # the check can fail: bushing coordinates 10 um off their deflection leave > 1 N unbalanced
    _, index = bushing_coordinates(susp)
    q_off = q0.copy()
    q_off[index] += 1e-5
    assert np.max(np.abs(held_residual(held, q_off, S0, Y0))) > 1.0


def test_outputs_name_the_bushing_coordinates(susp):
    """Report coordinates are followed by the bushing coordinates, named by their joints.

    The extra columns equal the joint values of the recorded state (exactly); s and y are
    the report chart's s and y columns.
    """
    res = simulate(susp, duration=1e-3, dt=1e-4)
    names, index = bushing_coordinates(susp)
    k = len(susp.chart.names)
    assert res.report_names == tuple(susp.chart.names) + names
    assert len(names) == susp.mobility - 2
    tr = res.trajectory
    np.testing.assert_array_equal(tr.report_q[:, k:], tr.states[:, index])
    np.testing.assert_array_equal(tr.s, tr.report_q[:, 5])


def test_energy_converges_at_fourth_order_through_simulate(susp, fourth_order):
    """Spring-only energy error converges at 4th order or better through simulate().

    Bushing damping off: the max |H(t) - H(0)| over 0.05 s falls >= 12 x when the RK4 step
    halves from 1e-4 s to 5e-5 s (steps below 0.3/omega_max; RK4's asymptotic ratio is 16, an
    oscillation's energy error converges one order faster), and the final states' difference
    to h = 2.5e-5 s falls >= 12 x too.
    """
    assert 0.3 / linear_modes(susp)["omega_max"] > 1e-4
    trs = {h: simulate(susp, duration=0.05, dt=h).trajectory for h in (1e-4, 5e-5, 2.5e-5)}
    for tr in trs.values():
        assert tr.error is None
    fourth_order(trs)


def test_adaptive_radau_and_rk4_agree(susp):
    """DOP853, Radau and RK4 reach the same state.

    Over 0.02 s: RK4 (h = 2.5e-5 s, its error ~1e-10) and DOP853 (rtol 1e-10, atol 1e-12)
    agree on every recorded s, y and report/bushing coordinate to 1e-7; Radau (rtol 1e-8,
    atol 1e-10) to 1e-6.  Energy is conserved by each to 1e-6 of |H(0)|.
    """
    kw = dict(duration=0.02, dt=1e-3)
    rk = simulate(susp, duration=0.02, dt=2.5e-5, every=40).trajectory
    ad = simulate(susp, integrator="adaptive", rtol=1e-10, atol=1e-12, **kw).trajectory
    ra = simulate(susp, integrator="radau", **kw).trajectory
    for tr in (rk, ad, ra):
        assert tr.error is None
        assert np.max(np.abs(tr.checks[:, 2] - tr.checks[0, 2])) <= 1e-6 * abs(tr.checks[0, 2])
    np.testing.assert_allclose(rk.t, ad.t, atol=1e-15)
    for other, tol in ((ad, 1e-7), (ra, 1e-6)):
        assert np.max(np.abs(other.report_q - rk.report_q)) < tol
        assert np.max(np.abs(other.y - rk.y)) < tol


def test_bushed_model_runs_only_on_the_pinocchio_model(susp):
    """The Lagrangian formulation needs mobility 2: InputError; every Pinocchio space runs.

    The actuator space in (s, the bushing coordinates, y) and the partitioned space start
    from the configuration space's held start (tests/test_actuator_driven_rows.py).
    """
    with pytest.raises(InputError, match="bushings"):
        simulate(susp, duration=1e-3, dt=1e-4, space="configuration", formulation="lagrange")
    y = [simulate(susp, duration=1e-3, dt=1e-4, space=space).trajectory.y[-1]
         for space in ("configuration", "actuator", "partitioned")]  # fmt: skip
    assert max(y) - min(y) < 1e-9, y


def _stiff_without_rack_mount(kind: str, scale: float):
    """The shipped bushed corner, every constraining bushing direction ``scale`` x stiffer.

    The rubber in parallel with an ideal rotation (arm torsion, top-mount conical) off and
    the rack mounting removed, so that the limit is the ideal linkage with a free rack (the
    ideal free fall's rack has no force on it).  Returns (suspension, smallest rate N/m).
    """
    doc = tomllib.loads((ROOT / "models" / f"{kind}_bushed.toml").read_text())
    del doc["bushings"]["rack"]
    k_min = math.inf
    for name, b in doc["bushings"].items():
        k = [v * scale for v in b["stiffness"]]
        if name == "strut_top":
            k[3] = k[4] = 0.0
        else:
            k[5] = 0.0
        b["stiffness"] = k
        k_min = min(k_min, *k[:3])
    geom, _ = geometry_from_document(doc, where=kind, stem=f"{kind}_stiff")
    return build(geom, name=f"{kind}_stiff"), k_min


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["macpherson", "double_wishbone"])
def test_stiff_bushings_reproduce_the_ideal_free_fall(kind):
    """With bushings 1e6 x stiffer the free fall equals the ideal model's.

    Bound (elastic deflection): a bushing of rate k_min under the largest cut-joint force
    F_max of the ideal run deflects delta = F_max / k_min (~1e-8 m); points of the linkage
    move by the bushing deflections times lever ratios of order one, and the fast bushing
    oscillation set off at release has the same amplitude.  So s, y and the contact-point
    x, z must agree with the ideal run to 10 delta at every 1e-4 s over 0.05 s (RK4 at 0.75 x
    the stable step on the stiff model, 1e-4 s on the ideal one, whose own error is below
    1e-10 m).
    """
    stiff, k_min = _stiff_without_rack_mount(kind, 1e6)
    h = linear_modes(stiff)["h_max_rk4"]
    n = math.ceil(1e-4 / (0.75 * h))
    bushed = simulate(stiff, duration=0.05, dt=1e-4 / n, every=n).trajectory
    ideal = simulate(kind, duration=0.05, dt=1e-4, loads=True).trajectory
    assert bushed.error is None and ideal.error is None
    np.testing.assert_allclose(bushed.t, ideal.t, atol=1e-12)
    delta = float(np.max(np.linalg.norm(ideal.loads, axis=-1))) / k_min
    assert 1e-10 < delta < 1e-6
    k = ideal.report_q.shape[1]
    for col in (5, 6, 7, 8):  # s, x, y, z (m)
        err = np.max(np.abs(bushed.report_q[:, col] - ideal.report_q[:, col]))
        assert err <= 10 * delta, (col, err, delta)
    assert bushed.report_q.shape[1] > k


def test_cli_simulate_bushed_json_and_csv(tmp_path, capsys):
    """`pinsusp simulate models/macpherson_bushed.toml --duration 0.05 --dt 2e-4 --json` works.

    Exit 0, one JSON object, completed, energy error below 1e-4 %; the CSV header is the
    ideal model's columns with the bushing coordinates after the report's.
    """
    model = str(ROOT / "models" / "macpherson_bushed.toml")
    csv = tmp_path / "fall.csv"
    assert main(["simulate", model, "--duration", "0.05", "--dt", "2e-4", "--json",
                 "--csv", str(csv)]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert out["completed"] and out["max_energy_error_percent"] < 1e-4
    header = csv.read_text().splitlines()[0].split(",")
    susp = pinsusp.load(model)
    names, _ = bushing_coordinates(susp)
    k = len(susp.chart.names)
    assert header[3 : 3 + k + len(names)] == [*susp.chart.names, *names]
    assert header[3 + k + len(names)] == "constraint_residual"


def test_cli_refuses_an_rk4_step_above_the_stable_limit(capsys):
    """An RK4 dt above 2 sqrt(2)/omega_max on a bushed model: exit 2, one line naming dt.

    The DWB bushed limit is 0.98 ms, so an explicit dt = 1e-3 s (the default of the
    ideal corners) is refused; the same dt with the adaptive integrator is accepted (exit 0).
    """
    model = str(ROOT / "models" / "double_wishbone_bushed.toml")
    assert main(["simulate", model, "--duration", "0.002", "--dt", "1e-3"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "dt=0.001" in err and "largest stable RK4 step" in err
    assert main(["simulate", model, "--duration", "0.002", "--integrator", "adaptive",
                 "--json"]) == 0  # fmt: skip


def test_view_replays_a_bushed_csv_to_the_simulated_configurations(susp, tmp_path):
    """A bushed run's CSV replays to the configurations that were simulated.

    The CSV rows (report and bushing coordinates, repr round-trip) are mapped back to
    Pinocchio q and projected onto the loop closures; every key equals the recorded state's
    q to 1e-9 (rad, m).  An ideal-joint model refuses the bushed CSV (ModelFileError).
    """
    from pinsusp.dynamics.simulate import write_csv
    from pinsusp.errors import ModelFileError
    from pinsusp.viz.viewer import keyframes_from_result, read_csv_keyframes

    res = simulate(susp, duration=0.05, dt=2e-4)
    path = write_csv(res, tmp_path / "fall.csv")
    keys = read_csv_keyframes(susp, path)
    tr = res.trajectory
    rows = np.searchsorted(tr.t, keys.t)
    np.testing.assert_allclose(keys.t, tr.t[rows], atol=0)
    assert np.max(np.abs(keys.q - tr.states[rows, : susp.model.nq])) < 1e-9
    assert len(keyframes_from_result(res, susp)) == len(keys)
    with pytest.raises(ModelFileError, match="bushed"):
        read_csv_keyframes(pinsusp.load(susp.kind), path)


# ------------------------------------------------------------------ ride rig, modes
def test_bushed_rig_modes_equal_the_fixed_corner_kkt_modes(susp):
    """Two formulations of the bushed corner's small oscillations agree.

    The post rig with the chassis fixed and the rack free on its mounting, linearised in the
    chart (travel, rack, bushing coordinates) by central differences of the exact gradient,
    has the natural frequencies of the fixed corner's KKT linearisation on the constraint
    manifold (:func:`pinsusp.analysis.modes.linear_modes`, analytic Hessian), all of them, to
    1e-7 relative.
    """
    from pinsusp.ride.linear import linearise, modes
    from pinsusp.ride.rig import RigParameters, build_rig

    rig = build_rig(susp, RigParameters(fixed_body=True, rack="free"))
    assert rig.coordinate_names[2:] == bushing_coordinates(susp)[0]
    md = modes(linearise(rig, damper=False))
    got = np.array([m["frequency_hz"] for m in md["undamped"]])
    ref = np.array(linear_modes(susp)["frequency_hz"])
    np.testing.assert_allclose(got, ref, rtol=1e-7)


def test_bushed_rig_modes_are_named_by_their_dominant_coordinate(susp):
    """Modes are named by the coordinate with the largest kinetic-energy share.

    On the default rig (body on its slide, rack held) the slowest mode is body bounce, a
    wheel hop exists, and every other mode is named "<mount> bushing <direction>"; the
    fastest mode's frequency equals `pinsusp info`'s fastest (237 Hz MPS, 461 Hz DWB) to 1 %.
    """
    from pinsusp.ride.linear import linearise, modes
    from pinsusp.ride.rig import build_rig

    md = modes(linearise(build_rig(susp), damper=False))
    names = [m["name"] for m in md["undamped"]]
    assert names[0] == "body bounce" and "wheel hop" in names
    assert all(n in ("body bounce", "wheel hop") or " bushing " in n for n in names)
    fastest = md["undamped"][-1]["frequency_hz"]
    ref = linear_modes(susp)["omega_max"] / (2 * math.pi)
    assert abs(fastest - ref) <= 0.01 * ref


def test_cli_ride_on_a_bushed_corner(capsys):
    """`pinsusp ride` on a bushed corner: runs below the RK4 limit, refuses a dt above it.

    A 20 mm step over 0.3 s at h = 2e-4 s: exit 0 and the run's energy balance (the ride's
    own check: |H - H0 - W_road + W_damp| over the work scale) below 1e-4; the DWB at an
    explicit dt = 1e-3 s (its rig's limit 0.996 ms): exit 2, one line naming dt (the
    default step, chosen from the fastest pole, is below the limit).
    """
    mps = str(ROOT / "models" / "macpherson_bushed.toml")
    args = ["ride", mps, "--road", "step", "--height", "0.02", "--duration", "0.3"]
    assert main([*args, "--dt", "2e-4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["metrics"]["energy_balance"]["relative"] < 1e-4, out["metrics"]["energy_balance"]
    dwb = str(ROOT / "models" / "double_wishbone_bushed.toml")
    dwb_args = ["ride", dwb, "--road", "step", "--height", "0.02", "--duration", "0.3"]
    assert main([*dwb_args, "--dt", "1e-3"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "dt=0.001" in err and "largest stable RK4 step" in err
