"""A free rack's static equilibrium when Newton from the held pose does not find one.

With ``--rack free`` nothing holds the rack but the weight: on a flat road the tyre has
no lateral force or aligning moment, so the rack rests only where the potential V
(gravity, spring, tyre, stops) is stationary in s with the other coordinates u' (body,
wheel travel, bushings) in equilibrium.  The force on the rack there is
F(s) = -dV/ds along that family of poses.  A front corner's caster and kingpin
inclination lift the car as it steers, which centres the rack; a linkage without that
(e.g. a rear corner whose toe link's mount stands in for the rack) may have no pose
where F vanishes with dF/ds < 0 (a stable rest).

:func:`scan` walks s from the held position in both directions, in steps of
:data:`STEP` up to :data:`REACH` or until the linkage cannot assemble, solving u' at
each s (Newton on the same gradient and stiffness as the rig's).  Its zeros of F are
where a stable rest can be looked for (:meth:`RackScan.stable_starts`), and
:func:`no_equilibrium_message` says in one line why there is none.

A rack with a mass (``[bodies.rack]``, docs/model.md "The rack's mass") needs nothing
here: V is the model's, so the rack's own weight along an inclined rack axis is in F(s)
(it moves the rest by m g a_z / dF/ds), and its inertia is in the rig's mass matrix (the
ride's dynamics and modes), not in the statics this module scans.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pinsusp.errors import PinsuspError

__all__ = ["REACH", "STEP", "RackScan", "no_equilibrium_message", "scan"]

#: Rack travel scanned each side of the held position (m).
REACH = 0.1
#: Step of the scan (m).
STEP = 0.005

Gradient = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Stiffness = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class RackScan:
    """The force on a free rack along the poses with the other coordinates in equilibrium.

    Attributes:
        s: rack positions reached, ascending (m).
        force: F = -dV/ds at each (N; positive pushes the rack towards +s).
        u: the rig coordinates at each (rows).
        q_base: the fixed-chassis configuration at each (rows).
        folds_below, folds_above: the scan stopped on that side because the linkage
            does not assemble (or u' has no equilibrium) at the next step.
    """

    s: np.ndarray
    force: np.ndarray
    u: np.ndarray
    q_base: np.ndarray
    folds_below: bool
    folds_above: bool

    def zeros(self) -> list[tuple[float, float, int]]:
        """(s, dF/ds, index of the scan point nearer it) of each sign change of F."""
        out = []
        for i in range(len(self.s) - 1):
            f0, f1 = self.force[i], self.force[i + 1]
            if f0 == 0.0 or f0 * f1 < 0.0:
                slope = (f1 - f0) / (self.s[i + 1] - self.s[i])
                s = self.s[i] - f0 / slope
                near = i if abs(s - self.s[i]) <= abs(s - self.s[i + 1]) else i + 1
                out.append((float(s), float(slope), near))
        return out

    def stable_starts(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(u, q_base) of the scan point next to each zero where F falls (dF/ds < 0)."""
        return [(self.u[i], self.q_base[i]) for _, slope, i in self.zeros() if slope < 0.0]


def _settle(u, qb, j, gradient: Gradient, stiffness: Stiffness, tol, max_iter):
    """The other coordinates in equilibrium at u[j] fixed: (u, q_base, g), or None."""
    free = np.arange(len(u)) != j
    for _ in range(max_iter):
        g, qb = gradient(u, qb)
        if np.linalg.norm(g[free]) <= tol:
            return u, qb, g
        k = stiffness(u, qb)[np.ix_(free, free)]
        try:
            du = -np.linalg.solve(k, g[free])
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(du)):
            return None
        scale = np.max(np.abs(du)) / 0.02
        u = u.copy()
        u[free] += du / scale if scale > 1 else du
    return None


def scan(
    u0: np.ndarray,
    qb0: np.ndarray,
    j: int,
    gradient: Gradient,
    stiffness: Stiffness,
    *,
    tol: float = 1e-8,
    max_iter: int = 20,
) -> RackScan:
    """The force on the free rack (coordinate ``j`` of u) over its reach from ``u0``.

    Args:
        u0: the rig coordinates to start from (the held pose).
        qb0: its fixed-chassis configuration.
        j: the index of the rack in u.
        gradient: (u, q_base) -> (g = dV/du, q_base at u) (raises a PinsuspError where
            the linkage does not assemble).
        stiffness: (u, q_base) -> dg/du.
        tol: |g| of the other coordinates at which they are in equilibrium (N).
        max_iter: Newton iterations per rack position.
    """
    rows, folds = {}, {}
    for sign in (-1.0, 1.0):
        u, qb, folds[sign] = np.array(u0, dtype=float), qb0, False
        for k in range(0 if sign < 0 else 1, round(REACH / STEP) + 1):
            u = u.copy()
            u[j] = u0[j] + sign * k * STEP
            try:
                got = _settle(u, qb, j, gradient, stiffness, tol, max_iter)
            except (PinsuspError, np.linalg.LinAlgError):
                got = None
            if got is None:
                folds[sign] = True
                break
            u, qb, g = got
            rows[float(u[j])] = (-float(g[j]), u.copy(), np.array(qb))
    s = np.array(sorted(rows))
    return RackScan(
        s=s,
        force=np.array([rows[x][0] for x in s]),
        u=np.array([rows[x][1] for x in s]),
        q_base=np.array([rows[x][2] for x in s]),
        folds_below=folds[-1.0],
        folds_above=folds[1.0],
    )


def no_equilibrium_message(name: str, role: str, s0: float, rack: RackScan) -> str:
    """Why the rig with a free rack has no stable static equilibrium (one line).

    Args:
        name: the corner's name.
        role: what the rack is (the description's role line of the rack part).
        s0: the held rack position the scan started from (m).
        rack: the :func:`scan`.
    """
    i0 = int(np.argmin(np.abs(rack.s - s0)))
    lo, hi = rack.s[0] * 1e3, rack.s[-1] * 1e3
    ends = [f"the linkage does not assemble beyond {x:.0f} mm"
            for x, f in ((lo, rack.folds_below), (hi, rack.folds_above)) if f]  # fmt: skip
    reach = "; ".join([f"{REACH * 1e3:g} mm each side scanned", *ends])
    zeros = rack.zeros()
    if zeros:
        where = ", ".join(
            f"s = {s * 1e3:.0f} mm (dF/ds = {slope:+.3g} N/m, "
            + ("stable, but Newton from there did not converge)" if slope < 0 else "unstable)")
            for s, slope, _ in zeros
        )
        found = f"vanishes only at {where}"
    else:
        found = "never vanishes"
    return (
        f"{name}: no static equilibrium of the rig with the rack free: nothing holds "
        f"{role} but the weight (a flat road gives no tyre side force), and the weight's "
        f"force on it, F = -dV/ds with body and wheel travel in equilibrium, is "
        f"{rack.force[i0]:+.1f} N at s = {rack.s[i0] * 1e3:.0f} mm and over "
        f"s = {lo:.0f}..{hi:.0f} mm ({reach}) {found}; hold the rack (--rack held, the default)"
    )
