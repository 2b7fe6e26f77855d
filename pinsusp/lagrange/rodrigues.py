"""The Rodrigues map of the knuckle chart and its exact derivatives (numerical).

``rodrigues(c) = I + 2 ([c]x + [c]x^2) / (1 + c.c)`` (:func:`pinsusp.corner.report.rodrigues`);
here its first and second derivatives with respect to c, and the matrix that maps
c' (chart Rodrigues rates) to the knuckle's angular velocity in {0}.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "C_SLICE",
    "EPS_SKEW",
    "EYE3",
    "SYM_PAIRS",
    "S_INDEX",
    "Y_INDEX",
    "knuckle_angular_velocity_matrix",
    "rodrigues_derivatives",
]

#: The Rodrigues parameters c' in the report coordinates q (both suspensions).
C_SLICE = slice(2, 5)
#: The actuator coordinates s (rack) and y (wheel travel) in q.
S_INDEX, Y_INDEX = 5, 7
#: The 3 x 3 identity.
EYE3 = np.eye(3)
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0
#: The cross-product matrix as a tensor: [v]x[a, c] = sum_d EPS_SKEW[d, a, c] v_d.
EPS_SKEW = _EPS.transpose(1, 0, 2)
#: The index pairs (k, l), k <= l, of a symmetric 3 x 3 second derivative.
SYM_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
_PAIR_K = np.array([k for k, _ in SYM_PAIRS])
_PAIR_L = np.array([m for _, m in SYM_PAIRS])
# d2N/(dc_k dc_l) = -2 delta_kl I + 2 (e_k e_l^T + e_l e_k^T), a constant
_D2N = -2.0 * EYE3[:, :, None, None] * EYE3 + 2.0 * (
    EYE3[:, None, :, None] * EYE3[None, :, None, :]
    + EYE3[None, :, :, None] * EYE3[:, None, None, :]
)


def rodrigues_derivatives(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rodrigues rotation R(c) and its exact first and second derivatives.

    R = N(c) / (1 + c.c) with N = (1 - c.c) I + 2 c c^T + 2 [c]x (docs/model.md,
    "Coordinates").

    Args:
        c: Rodrigues parameters (3,), dimensionless.

    Returns:
        ``(R, dR, d2R)`` with shapes (3, 3), (3, 3, 3) and (3, 3, 3, 3):
        ``dR[k] = dR/dc_k`` and ``d2R[k, l] = d2R/(dc_k dc_l)``.
    """
    c = np.asarray(c, dtype=float)
    u, n, dn = _rodrigues_parts(c)
    du = -2.0 * c * u * u
    d2u = -2.0 * u * u * EYE3 + 8.0 * u**3 * np.outer(c, c)
    r = u * n
    dr = u * dn + du[:, None, None] * n
    d2r = (
        u * _D2N
        + du[None, :, None, None] * dn[:, None]
        + du[:, None, None, None] * dn[None, :]
        + d2u[:, :, None, None] * n
    )
    return r, dr, d2r


def _rodrigues_parts(c: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The factor 1 / (1 + c.c), N(c) and dN/dc_k (shared by the Rodrigues derivatives)."""
    cc = float(c @ c)
    u = 1.0 / (1.0 + cc)
    cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    n = (1.0 - cc) * EYE3 + 2.0 * np.outer(c, c) + 2.0 * cx
    # dN/dc_k = -2 c_k I + 2 (e_k c^T + c e_k^T) + 2 [e_k]x, with [e_k]x = -eps[k]
    dn = (
        -2.0 * c[:, None, None] * EYE3
        + 2.0 * (EYE3[:, :, None] * c[None, None, :] + c[None, :, None] * EYE3[:, None, :])
        - 2.0 * _EPS
    )
    return u, n, dn


def knuckle_angular_velocity_matrix(c: np.ndarray, r_ref: np.ndarray | None = None) -> np.ndarray:
    """The 3x3 map from c'_dot to the knuckle's angular velocity in {0}.

    omega = R_ref 2 (I + [c']x) c'_dot / (1 + c'.c') (rad/s per 1/s).

    Args:
        c: Rodrigues parameters c' of the chart.
        r_ref: the chart's reference rotation (identity if None).
    """
    c = np.asarray(c, dtype=float)
    cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    a = 2.0 * (EYE3 + cx) / (1.0 + float(c @ c))
    return a if r_ref is None else np.asarray(r_ref, dtype=float) @ a
