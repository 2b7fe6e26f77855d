"""The one KKT assembly (pinsusp.model.statics) as the corner, the axle and the four-post rig use.

The batched closure rows and contracted point Hessians equal the per-cut, per-point sums they
replaced (p_a - p_b, J_a - J_b, sum of point_hessian_dot), and every problem's KKT matrix is
[[H, A^T], [A, 0]] with A its closure (and held) rows.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinsusp.axle.model import load_axle
from pinsusp.axle.statics import AxleStatics
from pinsusp.model import suspension
from pinsusp.model.statics import (
    StaticProblem,
    contracted_hessian,
    kkt_matrix,
    point_hessian_dot,
)
from pinsusp.vehicle.model import load_vehicle
from pinsusp.vehicle.rig_statics import VehicleStatics
from pinsusp.vehicle.setup import build_vehicle_model

#: Relative rounding bound of the batched sums against the per-point ones: each entry sums at
#: most a few hundred products of unit-scale Jacobian entries (eps 2.2e-16 each), far below it.
REL = 1e-12


@pytest.fixture(scope="module", params=["corner", "axle", "rig"])
def problem(request) -> StaticProblem:
    """The corner's, the axle's (ground heave free) and the car's on twisted posts."""
    if request.param == "corner":
        return StaticProblem(suspension.load("macpherson"))
    if request.param == "axle":
        return AxleStatics(load_axle("models/macpherson_axle.toml"), total_force=12000.0)
    vm = build_vehicle_model(load_vehicle("models/macpherson_sta_vehicle.toml"))
    return VehicleStatics(vm, posts=(0.01, -0.01, 0.0, 0.005))


def _state(problem, seed=3):
    """A configuration off the manifold and non-zero multipliers (every term active)."""
    rng = np.random.default_rng(seed)
    x = np.zeros(problem.nv)
    x[: problem.model.nv] = pin.neutral(problem.model) + 0.02 * rng.standard_normal(
        problem.model.nv
    )
    return x, 100.0 * rng.standard_normal(problem.m)


def test_closure_rows_equal_the_per_cut_points(problem):
    """A's and g's closure rows and the cut points' Hessian are the per-cut sums (rel 1e-12)."""
    x, mu = _state(problem)
    q = x[: problem.model.nv]
    pin.computeJointJacobians(problem.model, problem.pd, q)
    nq = problem.model.nv
    a = np.zeros((problem.m, nq))
    g = np.zeros(problem.m)
    pts, j6 = problem.points()
    fk = problem.closure_rows(pts, j6, mu, a, g)
    ncut = len(problem.cuts)
    hess = contracted_hessian(j6[: 2 * ncut], fk)
    a_ref = np.zeros((problem.nc, nq))
    g_ref = np.zeros(problem.nc)
    h_ref = np.zeros((nq, nq))
    for k, (ja, la, jb, lb) in enumerate(problem.cuts):
        pa, jpa = problem.point(ja, la)
        pb, jpb = problem.point(jb, lb)
        a_ref[3 * k : 3 * k + 3] = jpa[:3] - jpb[:3]
        g_ref[3 * k : 3 * k + 3] = pa - pb
        mk = mu[3 * k : 3 * k + 3]
        h_ref += point_hessian_dot(jpa, mk) - point_hessian_dot(jpb, mk)
    assert ncut > 0
    np.testing.assert_allclose(a[: problem.nc], a_ref, rtol=0, atol=REL * np.abs(a_ref).max())
    np.testing.assert_allclose(g[: problem.nc], g_ref, rtol=0, atol=REL * np.abs(g_ref).max())
    np.testing.assert_allclose(hess, h_ref, rtol=0, atol=REL * np.abs(h_ref).max())
    assert np.abs(g_ref).max() > 1e-4  # off the manifold: the rows are really compared


def test_kkt_matrix_blocks(problem):
    """evaluate() gives K = [[H, A^T], [A, 0]], A its ``jacobian``, H symmetric (1e-12 rel)."""
    x, mu = _state(problem)
    r, kkt = problem.evaluate(x, mu)
    nv, a = problem.nv, problem.jacobian
    assert kkt.shape == (nv + problem.m,) * 2 and r.shape == (nv + problem.m,)
    np.testing.assert_array_equal(kkt[nv:, :nv], a)
    np.testing.assert_array_equal(kkt[:nv, nv:], a.T)
    np.testing.assert_array_equal(kkt[nv:, nv:], 0.0)
    np.testing.assert_array_equal(kkt_matrix(kkt[:nv, :nv], a), kkt)
    h = kkt[:nv, :nv]
    assert np.abs(h - h.T).max() <= REL * np.abs(h).max()
    r2, none = problem.evaluate(x, mu, hessian=False)
    assert none is None
    np.testing.assert_array_equal(r2, r)
