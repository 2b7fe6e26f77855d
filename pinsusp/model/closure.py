"""Newton on the square closure system: the iteration kinematics, K&C and actuator space share.

Every closed-loop solve of pinsusp is Newton on a square system

    r(q) = [eta(q); c(q) - c*] = 0,   A = d r / dv  (nv x nv),

whose first rows are the cut joints' position errors (m) and whose last two
rows fix two coordinates c (the actuators (s, y) of
:func:`pinsusp.model.kinematics.closure_system`, or two joint coordinates in
:mod:`pinsusp.dynamics.partition`).  One iteration is q <- q (+) (-A^-1 r), the
step on the configuration manifold being ``pin.integrate`` (any joint) or the
plain difference q - A^-1 r (1-DOF joints, q in R^nv).  A is factored once per iteration
(LU with partial pivoting); the factors at the solution give

- the sign of det A (:func:`det_sign`): along a continuation it changes where
  the linkage folds (a dead centre or a branch flip), so a solve that lands
  with the other sign has jumped to another assembly branch;
- the tangent J_q_theta = A^-1 [0; I2] (:func:`tangent`): joint velocities per
  unit rate of the two coordinates, the Euler predictor of the next target.

Failure is reported, not raised (:func:`newton` returns None): a residual that
is not finite, an exactly singular A or no convergence within the iterations;
the caller knows what it means (an unreachable target, a failed simulation
stage, a fallback to the robust solve).  An A that must be regular raises a
:class:`~pinsusp.errors.SingularityError` (:meth:`LUBackend.require`).

Two LU backends with one interface: :data:`NUMPY_LU` (numpy only: the factors
are A itself and every solve is LAPACK gesv, which keeps scipy out of the
kinematics and so out of the CLI's start-up) and :class:`LapackLU` (scipy's
getrf/getrs wrappers, passed in by the hot loops: the factors are kept, so
the solution's sign and tangent need no new factorisation, and each call
costs less).  Both solve one right-hand side per call (OpenBLAS may thread a
multi-column getrs, which is slow on a busy machine).  The C++ kernel
(pinsusp/native/actuator.cpp, ``Solver::configuration``) runs the same
iteration with Eigen's PartialPivLU.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple, Protocol

import numpy as np
import pinocchio as pin

from pinsusp.errors import SingularityError

__all__ = [
    "NUMPY_LU",
    "Closed",
    "Factors",
    "LUBackend",
    "LapackLU",
    "NumpyLU",
    "det_sign",
    "integrate_back",
    "newton",
    "tangent",
]


class Factors(Protocol):
    """LU factors of a square matrix A (n x n) at one configuration."""

    #: the size n of A.
    n: int

    @property
    def sign(self) -> float:
        """Sign of det A: +1.0 or -1.0."""
        ...

    def solve(self, b: np.ndarray) -> np.ndarray:
        """A^-1 b for one right-hand side b (n)."""
        ...


def det_sign(lu: np.ndarray, piv: np.ndarray) -> float:
    """Sign of det A from LAPACK getrf's factors (0-based pivots, as scipy returns them).

    det A = (-1)^(row swaps) x prod diag(U); a flip of the sign along a
    continuation marks a fold.

    Returns:
        +1.0 or -1.0, and 0.0 if a pivot is exactly zero.
    """
    odd = False
    for i, p in enumerate(piv.tolist()):
        if p != i:
            odd = not odd
    for u in lu.diagonal().tolist():
        if u < 0.0:
            odd = not odd
        elif u == 0.0:
            return 0.0
    return -1.0 if odd else 1.0


class _MatrixFactors:
    """A itself for numpy, which exposes no LU factors: each solve is LAPACK gesv."""

    __slots__ = ("a", "n", "sign")

    def __init__(self, a: np.ndarray, sign: float) -> None:
        self.a, self.n, self.sign = a, a.shape[0], sign

    def solve(self, b: np.ndarray) -> np.ndarray:
        """A^-1 b."""
        return np.linalg.solve(self.a, b)


class _LapackFactors:
    """LAPACK getrf's (lu, piv) with the matching getrs."""

    __slots__ = ("_getrs", "lu", "n", "piv")

    def __init__(self, lu: np.ndarray, piv: np.ndarray, getrs) -> None:
        self.lu, self.piv, self.n, self._getrs = lu, piv, lu.shape[0], getrs

    @property
    def sign(self) -> float:
        """Sign of det A (:func:`det_sign`)."""
        return det_sign(self.lu, self.piv)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """A^-1 b (getrs)."""
        return self._getrs(self.lu, self.piv, b)[0]


class LUBackend:
    """How A is factored: :class:`NumpyLU` or :class:`LapackLU`."""

    def factor(self, a: np.ndarray) -> Factors | None:  # pragma: no cover - abstract
        """Factors of A, or None when A is exactly singular (a zero pivot)."""
        raise NotImplementedError

    def newton_step(self, a: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        """A^-1 r from a fresh factorisation, or None when A is exactly singular."""
        f = self.factor(a)
        return None if f is None else f.solve(r)

    def require(self, a: np.ndarray, message: str) -> Factors:
        """Factors of A that must be regular.

        Raises:
            SingularityError: A is exactly singular (``message``).
        """
        f = self.factor(a)
        if f is None:
            raise SingularityError(message)
        return f


class NumpyLU(LUBackend):
    """The numpy backend: slogdet for the sign (and the singular test), gesv for each solve.

    A Newton step needs no sign: it is one gesv, which raises on an exactly
    singular A; only the solution is factored twice (slogdet, then gesv in
    each later solve).

    The factors keep A by reference: the caller must not change A in place
    while it uses them.
    """

    def factor(self, a: np.ndarray) -> Factors | None:
        """Factors of A, or None when A is exactly singular (slogdet's sign is 0)."""
        sign = float(np.linalg.slogdet(a)[0])
        return None if sign == 0.0 else _MatrixFactors(a, sign)

    def newton_step(self, a: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        """A^-1 r (one gesv, no sign needed), or None when A is exactly singular.

        gesv's factorisation is slogdet's (getrf), so it fails exactly where
        :meth:`factor` returns None.
        """
        try:
            return np.linalg.solve(a, r)
        except np.linalg.LinAlgError:
            return None


class LapackLU(LUBackend):
    """The LAPACK backend: scipy's ``dgetrf``/``dgetrs`` (passed in by the caller).

    Args:
        getrf: ``scipy.linalg.lapack.dgetrf``.
        getrs: ``scipy.linalg.lapack.dgetrs``.
    """

    def __init__(self, getrf: Callable, getrs: Callable) -> None:
        self._getrf, self._getrs = getrf, getrs

    def factor(self, a: np.ndarray) -> Factors | None:
        """Factors of A (a copy), or None when A is exactly singular (getrf's info != 0)."""
        lu, piv, info = self._getrf(a)
        return None if info != 0 else _LapackFactors(lu, piv, self._getrs)

    def newton_step(self, a: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        """A^-1 r (getrf then getrs), or None when A is exactly singular."""
        lu, piv, info = self._getrf(a)
        return None if info != 0 else self._getrs(lu, piv, r)[0]


#: The numpy backend (no scipy import).
NUMPY_LU = NumpyLU()


class Closed(NamedTuple):
    """A converged solve of the closure system.

    Attributes:
        q: the configuration, |r(q)| < tol.
        a: A = d r / dv at q, as ``evaluate`` returned it (the caller's buffer
            if ``evaluate`` fills one in place).
        factors: LU factors of A at q (None with ``factor_solution=False``).
        iterations: Newton steps taken (0: the start had converged).
    """

    q: np.ndarray
    a: np.ndarray
    factors: Factors | None
    iterations: int


def newton(
    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    q: np.ndarray,
    *,
    retract: Callable[[np.ndarray, np.ndarray], np.ndarray],
    lu: LUBackend,
    tol: float,
    max_iter: int,
    first: tuple[np.ndarray, np.ndarray] | None = None,
    factor_solution: bool = True,
) -> Closed | None:
    """Newton on the square system r(q) = 0 from q.

    Evaluates r and A at q; stops when |r| < tol, else steps
    q <- retract(q, A^-1 r) = q (+) (-A^-1 r) and evaluates again, at most ``max_iter`` steps
    (``max_iter + 1`` evaluations).

    Args:
        evaluate: q -> (r, A = d r / dv), r of size nv (m), A nv x nv.
        q: the start (a predictor's guess).
        retract: the manifold step back along a tangent vector, (q, dq) -> q (+) (-dq):
            :func:`integrate_back` for any joint, ``operator.sub`` when q lives in
            R^nv (the same numbers as adding -dq, one array operation less).
        lu: the LU backend (:data:`NUMPY_LU` or a :class:`LapackLU`).
        tol: residual tolerance |r| (m).
        max_iter: Newton steps allowed.
        first: (r, A) already evaluated at q (used instead of the first evaluation).
        factor_solution: factor A at the solution (its sign and tangent); without
            it, an A that is singular at the solution is not detected.

    Returns:
        The solution, or None if r is not finite, A is exactly singular (at a
        step, or at the solution when it is factored) or |r| >= tol after
        ``max_iter`` steps.
    """
    sqrt, isfinite, newton_step = math.sqrt, math.isfinite, lu.newton_step
    for it in range(max_iter + 1):
        r, a = first if (it == 0 and first is not None) else evaluate(q)
        err = sqrt(r @ r)
        if err < tol:
            if not factor_solution:
                return Closed(q, a, None, it)
            f = lu.factor(a)
            return None if f is None else Closed(q, a, f, it)
        if it == max_iter or not isfinite(err):
            return None
        dq = newton_step(a, r)
        if dq is None:
            return None
        q = retract(q, dq)
    return None  # pragma: no cover - the loop returns at it == max_iter


def integrate_back(model) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The retraction (q, dq) -> ``pin.integrate(model, q, -dq)`` for :func:`newton`."""
    integrate = pin.integrate

    def retract(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return integrate(model, q, -dq)

    return retract


def tangent(factors: Factors, out: np.ndarray | None = None) -> np.ndarray:
    """A^-1 [0; I2]: the last two unit columns solved one at a time (n x 2).

    For the closure systems this is J_q_theta, the joint velocities per unit
    rate of the two fixed coordinates on the manifold.

    Args:
        factors: LU factors of A.
        out: an n x 2 array to fill (e.g. a row of a preallocated sweep).
    """
    n = factors.n
    out = np.empty((n, 2)) if out is None else out
    unit = np.zeros(n)
    unit[n - 2] = 1.0
    out[:, 0] = factors.solve(unit)
    unit[n - 2], unit[n - 1] = 0.0, 1.0
    out[:, 1] = factors.solve(unit)
    return out
