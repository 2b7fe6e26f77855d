"""The one Newton on the closure system (pinsusp.model.closure) and its callers."""

from __future__ import annotations

import itertools
import math
import operator

import numpy as np
import pytest
from scipy.linalg.lapack import dgetrf, dgetrs

from pinsusp.dynamics.configuration import PinocchioConfiguration
from pinsusp.dynamics.integrators import run
from pinsusp.errors import SimulationError, SingularityError
from pinsusp.model import closure, kinematics
from pinsusp.model.suspension import create_data

LAPACK_LU = closure.LapackLU(dgetrf, dgetrs)
BACKENDS = {"numpy": closure.NUMPY_LU, "lapack": LAPACK_LU}


def _newton_errors(susp, data, q, target, *, frozen: bool = False) -> list[float]:
    """|r| at every iterate of closure.newton on [eta; s - s*; y - y*] (tol 0: 6 steps).

    ``frozen``: the Jacobian of the start is kept (the chord method), a
    linearly converging iteration the quadratic bound must reject.
    """
    errs: list[float] = []
    a0 = kinematics.closure_system(susp, data, q, *target)[1]

    def evaluate(qq):
        r, a = kinematics.closure_system(susp, data, qq, *target)
        errs.append(math.sqrt(r @ r))
        return r, (a0 if frozen else a)

    res = closure.newton(
        evaluate, q, retract=closure.integrate_back(susp.model), lu=closure.NUMPY_LU,
        tol=0.0, max_iter=6,
    )  # fmt: skip
    assert res is None  # tol 0 is never met: every step is taken
    return errs


def _quadratic_constants(errs: list[float], floor: float = 2e-15) -> list[float]:
    """e_(k+1) / e_k^2 (1/m) over the iterates whose next error is above rounding."""
    return [b / (a * a) for a, b in itertools.pairwise(errs) if b > floor]


def test_newton_converges_quadratically_on_the_mps_closure(mps):
    """Newton on the MPS closure system converges quadratically.

    Property: from the exact pose at (s, y) = (0.05, 0.05) m perturbed by
    1e-2 rad/m per joint (seeded signs), |r_(k+1)| <= 3 |r_k|^2 (1/m) for every
    step that ends above the rounding floor (2e-15 m, ten times the residual's
    rounding; there are at least 3 such steps, measured constants 0.4-1.3
    1/m), and |r| < 1e-14 m after 3 steps.
    The bound can fail: the chord method (the start's Jacobian frozen)
    converges only linearly and breaks it.
    """
    data = create_data(mps)
    q = kinematics.solve(mps, data, 0.05, 0.05)
    start = q + 1e-2 * np.random.default_rng(3).choice([-1.0, 1.0], size=q.size)
    errs = _newton_errors(mps, data, start, (0.05, 0.05))
    consts = _quadratic_constants(errs)
    assert len(consts) >= 3 and max(consts) <= 3.0, errs
    assert errs[3] < 1e-14, errs
    chord = _quadratic_constants(_newton_errors(mps, data, start, (0.05, 0.05), frozen=True))
    assert max(chord) > 3.0


def _free_fall_poses(mps, data):
    """(t, q, sign of det A, sigma_min of A) along the MPS spring-only free fall to 0.2 s."""
    form = PinocchioConfiguration(mps)
    tr = run(form, duration=0.2, dt=1e-3, every=10)
    out = []
    for t, x in zip(tr.t, tr.states, strict=True):
        q, _ = form.split(x)
        _, a = kinematics.closure_system(mps, data, q, 0.0, 0.0)
        out.append((float(t), q, LAPACK_LU.factor(a).sign, np.linalg.svd(a, compute_uv=False)[-1]))
    return out


def test_det_sign_flips_across_the_mps_steering_fold(mps):
    """The sign of det A changes where the MPS free fall crosses the (s, y) dead centre.

    Property: along the configuration-space free fall (RK4 h = 1e-3, sampled
    every 10 ms) det A of [eta; s - s*; y - y*] is positive up to t = 0.15 s
    and negative from t = 0.16 s on, the smallest singular value of A being
    smallest (< 1e-2) at the two samples beside the change; both backends give
    the same sign.  At the (s, y) of the state at t = 0.2 s the branch solve
    from the design pose (sign-checked continuation) finds a different
    configuration (|dq| > 1e-2) with the design's sign, while Newton started at
    the free-fall state converges there with the other sign: the sign tells the
    two assembly branches apart.
    """
    data = create_data(mps)
    poses = _free_fall_poses(mps, data)
    signs = [sign for _, _, sign, _ in poses]
    times = [t for t, _, _, _ in poses]
    k = next(i for i, sign in enumerate(signs) if sign < 0)
    assert times[k - 1] == pytest.approx(0.15) and times[k] == pytest.approx(0.16)
    assert set(signs[:k]) == {1.0} and set(signs[k:]) == {-1.0}
    sigmas = [sv for _, _, _, sv in poses]
    assert max(sigmas[k - 1], sigmas[k]) < 1e-2 < min(sigmas[: k - 1] + sigmas[k + 1 :])
    for _, q, sign, _ in poses:
        _, a = kinematics.closure_system(mps, data, q, 0.0, 0.0)
        assert closure.NUMPY_LU.factor(a).sign == sign
    q_fall = poses[-1][1]
    s, y = kinematics.actuators(mps, data, q_fall)
    q_branch = kinematics.solve(mps, data, s, y)
    assert np.linalg.norm(q_branch - q_fall) > 1e-2
    res = closure.newton(
        lambda qq: kinematics.closure_system(mps, data, qq, s, y), q_fall,
        retract=closure.integrate_back(mps.model), lu=closure.NUMPY_LU, tol=1e-12, max_iter=8,
    )  # fmt: skip
    assert res is not None and res.factors.sign == -1.0
    _, a = kinematics.closure_system(mps, data, q_branch, s, y)
    assert closure.NUMPY_LU.factor(a).sign == 1.0


def test_det_sign_matches_the_determinant():
    """det_sign from LAPACK getrf's factors is the sign of det A, and 0.0 at a zero pivot.

    Property: on 200 seeded random 8 x 8 matrices det_sign equals
    sign(numpy.linalg.det); a matrix with a zero row (an exactly zero pivot:
    getrf's info > 0) gives 0.0.
    """
    rng = np.random.default_rng(11)
    for _ in range(200):
        a = rng.standard_normal((8, 8))
        lu, piv, _ = dgetrf(a)
        assert closure.det_sign(lu, piv) == np.sign(np.linalg.det(a))
    a = rng.standard_normal((8, 8))
    a[5] = 0.0
    lu, piv, info = dgetrf(a)
    assert info > 0 and closure.det_sign(lu, piv) == 0.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_tangent_solves_the_last_unit_columns(susp, data, backend):
    """tangent(A's factors) is A^-1 [0; I2]: A X = [0; I2] to 1e-12, for both backends.

    Property: at the exact pose at (0.05, 0.05) m, A @ tangent has zeros in the
    closure rows and the identity in the last two (atol 1e-12), the numpy and
    LAPACK backends agree to 1e-13, and it is kinematics.actuator_jacobian.
    """
    q = kinematics.solve(susp, data, 0.05, 0.05)
    _, a = kinematics.closure_system(susp, data, q, 0.05, 0.05)
    x = closure.tangent(BACKENDS[backend].factor(a))
    expect = np.zeros((a.shape[0], 2))
    expect[-2:] = np.eye(2)
    np.testing.assert_allclose(a @ x, expect, rtol=0, atol=1e-12)
    other_backend = LAPACK_LU if backend == "numpy" else closure.NUMPY_LU
    other = closure.tangent(other_backend.factor(a))
    np.testing.assert_allclose(x, other, rtol=0, atol=1e-13)
    np.testing.assert_allclose(x, kinematics.actuator_jacobian(susp, data, q), rtol=0, atol=1e-13)


def test_follow_with_jumps_stays_on_the_design_branch(susp, data):
    """kinematics.follow reaches every target on the design branch, jumps included.

    Property: over a 41-point wheel travel sweep and a 21-point rack sweep (the jump from
    the last travel point to the first rack point is larger than the continuation step),
    every configuration closes the loops (|cut error| < 1e-12 m), sits at its (s, y) to
    1e-12 m, and equals the Pinocchio-free solve of the report's equations continued from
    the design pose (:func:`pinsusp.corner.report.solve`, another Newton on other
    coordinates) to 1e-9 in every report coordinate.
    """
    from pinsusp.corner import report
    from pinsusp.model import coordinates

    targets = [(0.0, y) for y in np.linspace(-0.08, 0.08, 41)]
    targets += [(s, 0.02) for s in np.linspace(-0.05, 0.05, 21)]
    qd = report.design_q(susp.params)
    for (s, y), q in zip(targets, kinematics.follow(susp, data, targets), strict=True):
        assert np.linalg.norm(kinematics.constraint_residual(susp, data, q)) < 1e-12
        np.testing.assert_allclose(kinematics.actuators(susp, data, q), (s, y), rtol=0, atol=1e-12)
        ref = report.solve(susp.params, s, y, qd, steps=10)
        np.testing.assert_allclose(coordinates.report_q(susp, data, q), ref, rtol=0, atol=1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_singular_or_non_finite_system_fails_clearly(mps, backend):
    """A singular or non-finite closure system is a reported failure, never NaN.

    Property: with the rack row of A zeroed (A exactly singular) newton
    returns None at the first step and at a converged start when the solution
    is factored, while ``require`` raises a SingularityError (a SimulationError:
    exit 1) carrying its message; a residual that is not finite returns None
    after one evaluation; kinematics.actuator_jacobian raises the same class
    on a singular A.
    """
    lu = BACKENDS[backend]
    data = create_data(mps)
    q = kinematics.solve(mps, data, 0.05, 0.05)
    nc = mps.n_constraints
    calls = []

    def singular(qq, target=0.06):
        r, a = kinematics.closure_system(mps, data, qq, 0.05, target)
        a[nc] = 0.0
        calls.append(1)
        return r, a

    kw = {"retract": operator.sub, "lu": lu, "tol": 1e-12, "max_iter": 8}
    assert closure.newton(singular, q, **kw) is None and len(calls) == 1
    assert closure.newton(lambda qq: singular(qq, 0.05), q, **kw) is None
    res = closure.newton(lambda qq: singular(qq, 0.05), q, factor_solution=False, **kw)
    assert res is not None and res.factors is None and res.iterations == 0
    _, a = singular(q)
    with pytest.raises(SingularityError, match="A is singular here") as info:
        lu.require(a, "A is singular here")
    assert isinstance(info.value, SimulationError)

    def not_finite(qq):
        r, a = kinematics.closure_system(mps, data, qq, 0.05, 0.05)
        calls.append(1)
        return r + np.nan, a

    calls.clear()
    assert closure.newton(not_finite, q, **kw) is None and len(calls) == 1


def test_actuator_jacobian_raises_singularity_error_on_a_singular_a(mps, monkeypatch):
    """kinematics.actuator_jacobian raises SingularityError (not NaN) when A is singular.

    Property: with closure_system returning an A whose y row is zero the call
    raises SingularityError naming the closure matrix; the unpatched call at
    the same q returns finite values.
    """
    data = create_data(mps)
    q = kinematics.solve(mps, data, 0.05, 0.05)
    assert np.all(np.isfinite(kinematics.actuator_jacobian(mps, data, q)))
    real = kinematics.closure_system

    def zero_y_row(*args):
        r, a = real(*args)
        a[-1] = 0.0
        return r, a

    monkeypatch.setattr(kinematics, "closure_system", zero_y_row)
    with pytest.raises(SingularityError, match=r"closure matrix A = \[J_eta; ds/dq; dy/dq\]"):
        kinematics.actuator_jacobian(mps, data, q)
