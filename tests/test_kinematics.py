"""Closed-loop kinematics on the Pinocchio model, against the report's equations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.corner import report
from pinsusp.errors import InputError, UnreachableError
from pinsusp.model import coordinates, kinematics


def test_exact_configuration_at_005(susp, data):
    """At s = y = 0.05 m the solve gives docs/model.md's exact pose (6 decimals: atol 1e-6)."""
    q = kinematics.solve(susp, data, 0.05, 0.05)
    rq = coordinates.report_q(susp, data, q)
    np.testing.assert_allclose(rq, report.EXACT_Q[susp.kind], rtol=0, atol=1e-6)


def test_printed_configuration_at_005(susp, data):
    """The report's printed q (Sections 3.3, 4.3) to its rounding: c within 0.015, rest 0.003."""
    rq = coordinates.report_q(susp, data, kinematics.solve(susp, data, 0.05, 0.05))
    printed = np.array(report.PRINTED_Q[susp.kind])
    np.testing.assert_allclose(rq[2:5], printed[2:5], rtol=0, atol=0.015)
    rest = [i for i in range(len(printed)) if i not in (2, 3, 4)]
    np.testing.assert_allclose(rq[rest], printed[rest], rtol=0, atol=0.003)


def test_agrees_with_report_equations_at_random_points(susp, data):
    """report_q from Pinocchio equals a solve of Appendix A to 1e-9 at random (s, y)."""
    rng = np.random.default_rng(2)
    for s, y in rng.uniform(-0.06, 0.06, size=(6, 2)):
        rq = coordinates.report_q(susp, data, kinematics.solve(susp, data, s, y))
        ref = report.solve(susp.params, s, y, report.design_q(susp.params), steps=8)
        assert np.linalg.norm(report.eta(susp.params, rq)) < 1e-11
        np.testing.assert_allclose(rq, ref, rtol=0, atol=1e-9)


def test_loop_residual_along_sweep(susp, data):
    """|eta| < 1e-12 m at every point of a 9 x 9 sweep of (s, y) over [-0.06, 0.06]^2."""
    grid = np.linspace(-0.06, 0.06, 9)
    pts = [(s, y) for i, s in enumerate(grid) for y in (grid if i % 2 == 0 else grid[::-1])]
    q0 = kinematics.solve(susp, data, *pts[0])
    for (s, y), q in zip(pts, kinematics.follow(susp, data, pts, q0), strict=True):
        assert np.linalg.norm(kinematics.constraint_residual(susp, data, q)) < 1e-12
        np.testing.assert_allclose(kinematics.actuators(susp, data, q), (s, y), rtol=0, atol=1e-12)


def _random_manifold_points(susp, data, n, seed):
    rng = np.random.default_rng(seed)
    q = kinematics.solve(susp, data, 0.0, 0.0)
    out = []
    for s, y in rng.uniform(-0.05, 0.05, size=(n, 2)):
        q = kinematics.solve(susp, data, s, y, q)
        out.append(q)
    return out


def test_constraint_jacobian_finite_differences(susp, data):
    """D eta/dv equals central differences of eta along random directions (rtol 1e-6, atol 1e-9)."""
    rng = np.random.default_rng(3)
    h = 1e-6
    for q in _random_manifold_points(susp, data, 4, seed=4):
        jac = kinematics.constraint_jacobian(susp, data, q)
        for _ in range(3):
            d = rng.normal(size=susp.model.nv)
            fd = (kinematics.constraint_residual(susp, data, pin.integrate(susp.model, q, h * d))
                  - kinematics.constraint_residual(susp, data, pin.integrate(susp.model, q, -h * d))
                  ) / (2 * h)  # fmt: skip
            np.testing.assert_allclose(jac @ d, fd, rtol=1e-6, atol=1e-9)


def test_closure_system_jacobian_finite_differences(susp, data):
    """The square system's A = d[eta; s; y]/dv matches central differences (atol 1e-8)."""
    rng = np.random.default_rng(5)
    h = 1e-6
    for q in _random_manifold_points(susp, data, 3, seed=6):
        _, a = kinematics.closure_system(susp, data, q, 0.0, 0.0)
        d = rng.normal(size=susp.model.nv)
        rp, _ = kinematics.closure_system(susp, data, pin.integrate(susp.model, q, h * d), 0, 0)
        rm, _ = kinematics.closure_system(susp, data, pin.integrate(susp.model, q, -h * d), 0, 0)
        np.testing.assert_allclose(a @ d, (rp - rm) / (2 * h), rtol=1e-6, atol=1e-8)


def test_actuator_jacobian_finite_differences(susp, data):
    """J_q_theta maps (s', y') to joint velocities: matches differences of solve() (atol 1e-6)."""
    h = 1e-6
    q = kinematics.solve(susp, data, 0.02, -0.01)
    jqt = kinematics.actuator_jacobian(susp, data, q)
    for k, (ds, dy) in enumerate(((h, 0.0), (0.0, h))):
        qp = kinematics.solve(susp, data, 0.02 + ds, -0.01 + dy, q)
        qm = kinematics.solve(susp, data, 0.02 - ds, -0.01 - dy, q)
        np.testing.assert_allclose(jqt[:, k], (qp - qm) / (2 * h), rtol=1e-6, atol=1e-6)


def test_report_coordinates_round_trip(susp, data):
    """pin_q(report_q(q)) == q and report_q is consistent with the report's eta (atol 1e-12)."""
    for q in _random_manifold_points(susp, data, 5, seed=7):
        rq = coordinates.report_q(susp, data, q)
        np.testing.assert_allclose(coordinates.pin_q(susp, rq, q), q, rtol=0, atol=1e-12)
        assert np.linalg.norm(report.eta(susp.params, rq)) < 1e-11


def test_warm_start_follows_the_start(susp, data):
    """A warm start continues from its own configuration: the same point as the cold solve."""
    q_cold = kinematics.solve(susp, data, 0.03, -0.04)
    q_near = kinematics.solve(susp, data, 0.01, 0.02)
    q_warm = kinematics.solve(susp, data, 0.03, -0.04, q_near)
    np.testing.assert_allclose(q_warm, q_cold, rtol=0, atol=1e-10)
    # a perturbed start (off the manifold) is first closed, then continued
    q_pert = q_near + 1e-4 * np.random.default_rng(8).normal(size=q_near.size)
    q_warm2 = kinematics.solve(susp, data, 0.03, -0.04, q_pert)
    np.testing.assert_allclose(q_warm2, q_cold, rtol=0, atol=1e-10)


@pytest.mark.parametrize("s,y", [(1.0, 0.0), (0.0, 1.5), (-0.4, -0.4)])
def test_unreachable_raises_naming_s_and_y(susp, data, s, y):
    """An unreachable (s, y) raises UnreachableError whose message names s and y."""
    with pytest.raises(UnreachableError) as exc:
        kinematics.solve(susp, data, s, y)
    assert f"({s:.6g}, {y:.6g})" in str(exc.value)
    assert (exc.value.s, exc.value.y) == (s, y)


@pytest.mark.parametrize("s,y", [(float("nan"), 0.0), (0.0, float("inf"))])
def test_non_finite_targets_rejected(susp, data, s, y):
    """NaN or infinite (s, y) raise InputError instead of iterating."""
    with pytest.raises(InputError):
        kinematics.solve(susp, data, s, y)


def _chain_tilt(susp, q):
    """The middle (tilt b) angle of the knuckle's 3-revolute chain (rad); lock at +-pi/2."""
    return q[susp.joint_q[susp.chart.chain_joints[1]]]


def test_chains_stay_away_from_gimbal_lock_on_sweep(susp, data):
    """Over [-0.06, 0.06]^2 the ball-joint chain's middle angle stays below 30 degrees."""
    grid = np.linspace(-0.06, 0.06, 5)
    pts = [(s, y) for s in grid for y in grid]
    for q in kinematics.follow(susp, data, pts, None):
        assert abs(_chain_tilt(susp, q)) < np.radians(30)


def test_mps_free_fall_range_and_half_turn(mps):
    """The kinematics and the ball-joint chains work along the MPS free fall (1 s).

    The knuckle turns through ~180 deg, s and y span the report's range, the chain's middle
    angle stays below 30 deg, and a perturbed warm start re-solves every state (atol 1e-8).
    """
    from pinsusp.dynamics.simulate import simulate

    res = simulate(mps, duration=1.0, every=10)
    tr = res.trajectory
    assert tr.error is None
    assert tr.s.min() < -0.10 and tr.s.max() > 0.13 and tr.y.min() < -0.11
    data = pinsusp.create_data(mps)
    r2d = mps.chart.r2_design
    angles, c_norms = [], []
    for x in tr.states:
        q = x[: mps.model.nq]
        r2 = coordinates.knuckle_rotation(mps, data, q)
        angles.append(np.degrees(np.arccos(np.clip((np.trace(r2 @ r2d.T) - 1) / 2, -1, 1))))
        c_norms.append(np.linalg.norm(report.rodrigues_from_matrix(r2)))
        assert abs(_chain_tilt(mps, q)) < np.radians(30)
        s, y = kinematics.actuators(mps, data, q)
        start = q + 1e-6 * np.ones_like(q)
        q2 = kinematics.solve(mps, data, s, y, start)
        np.testing.assert_allclose(q2, q, rtol=0, atol=1e-8)
    assert max(angles) > 150.0
    assert max(c_norms) > 50.0


def test_report_design_pose_is_the_root_scipy_finds(susp):
    """The report's design pose is the root of Appendix A that scipy finds.

    report.design_q (chord Newton, reused difference Jacobians) closes the loops to
    rounding (|eta| < 1e-14 m) and equals, to 1e-12 in every coordinate, the root
    scipy.optimize.root (MINPACK hybrd, its own Jacobian) finds from 1e-3 off it.
    """
    from scipy.optimize import root

    p = susp.params
    qd = report.design_q(p)
    assert np.linalg.norm(report.eta(p, qd)) < 1e-14
    ip = list(report.passive_indices(susp.kind))
    start = qd.copy()
    start[ip] += 1e-3  # 1 mm / 1 mrad off the design pose, the actuators held at 0

    def residual(x):
        q = start.copy()
        q[ip] = x
        return report.eta(p, q)

    sol = root(residual, start[ip], method="hybr", options={"xtol": 1e-13})
    assert np.linalg.norm(residual(sol.x)) < 1e-13, sol.message
    np.testing.assert_allclose(sol.x, qd[ip], rtol=0, atol=1e-12)
