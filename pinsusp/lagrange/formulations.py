"""The report's two formulations on :class:`~pinsusp.lagrange.model.LagrangeModel`.

:class:`LagrangeConfiguration` (Eq. 2.2 solved for q'' and lambda) and
:class:`LagrangeActuator` (Eqs. 2.12-2.18, the report's Method 2 with the
passive coordinates solved at every Runge-Kutta stage), both for
:func:`pinsusp.dynamics.integrators.run`.
"""

from __future__ import annotations

import math

import numpy as np

from pinsusp.errors import DivergenceError, InputError, SingularityError, UnreachableError
from pinsusp.formulation import FormulationBase
from pinsusp.lagrange.model import (
    DEFAULT_MIN_SINGULAR_VALUE,
    RECENTRE_THRESHOLD,
    STABILISATIONS,
    LagrangeModel,
    actuator_sigma_min,
)
from pinsusp.lagrange.rodrigues import C_SLICE, S_INDEX, Y_INDEX

__all__ = [
    "LagrangeActuator",
    "LagrangeConfiguration",
]


def _check_finite(t: float, *arrays) -> None:
    for a in arrays:
        if not np.all(np.isfinite(a)):
            raise DivergenceError(f"run diverged at t = {t:.6g} s: the state is not finite", t=t)


class LagrangeConfiguration(FormulationBase):
    """The report's configuration-space formulation (Eq. 2.2) for :func:`integrators.run`.

    State ``x = [q (n), q' (n), R_ref (9, row-major), W]``: chart coordinates
    and velocities, the chart's reference rotation (zero derivative; changed
    only in :meth:`end_step`) and the work W dissipated by the dampers (J).

    Args:
        lm: the model (:func:`build`).
        damper: include the strut/leg and tyre dampers.
        s0: initial rack travel (m).
        y0: initial wheel travel (m); passive coordinates from the closed-loop
            kinematics, zero velocities.
        q0: explicit initial report configuration instead of (s0, y0).
        qd0: explicit initial report velocities (zero if None).
        stabilisation: ``"projection"`` (after every step: Newton with
            minimum-norm steps onto eta = 0 while |eta| > position_tol, then q'
            projected onto J_eta q' = 0), ``"baumgarte"`` (J_eta q'' = -drift
            - Kd J_eta q' - Kp eta) or ``"none"``.
        baumgarte: (Kp, Kd) (1/s^2, 1/s).
        position_tol: projection tolerance on |eta| (m).
        recentre_threshold: re-centre the knuckle chart when |c'| exceeds this.
    """

    space = "configuration"
    formulation = "lagrange"

    def __init__(
        self,
        lm: LagrangeModel,
        *,
        damper: bool = False,
        s0: float = 0.05,
        y0: float = 0.05,
        q0=None,
        qd0=None,
        stabilisation: str = "projection",
        baumgarte: tuple[float, float] = (1e4, 200.0),
        position_tol: float = 1e-12,
        recentre_threshold: float = RECENTRE_THRESHOLD,
    ) -> None:
        if stabilisation not in STABILISATIONS:
            raise InputError(
                f"unknown stabilisation {stabilisation!r}; valid: {', '.join(STABILISATIONS)}"
            )
        self.lm = lm
        self.kind = lm.kind
        self.damper = bool(damper)
        self.stabilisation = stabilisation
        self.baumgarte = tuple(baumgarte) if stabilisation == "baumgarte" else None
        self.position_tol = float(position_tol)
        self.recentre_threshold = float(recentre_threshold)
        self.report_names = lm.names
        self.mass_matrix_dim = lm.n
        self.load_names = lm.constraint_names
        q0 = lm.initial_configuration(s0, y0) if q0 is None else np.array(q0, dtype=float)
        qd0 = np.zeros(lm.n) if qd0 is None else np.array(qd0, dtype=float)
        self.q0, self.qd0 = q0, qd0

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q', R_ref) of a state vector."""
        n = self.lm.n
        return x[:n], x[n : 2 * n], x[2 * n : 2 * n + 9].reshape(3, 3)

    def pack(self, q, qd, r_ref, work: float) -> np.ndarray:
        """State vector from its parts."""
        return np.concatenate([q, qd, np.asarray(r_ref, dtype=float).ravel(), [work]])

    def initial_state(self) -> np.ndarray:
        """The state at t = 0, in a chart centred at the initial knuckle orientation."""
        q, qd, rr = self.lm.recentre(self.q0, self.qd0, None, threshold=self.recentre_threshold)
        return self.pack(q, qd, rr, 0.0)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt = [q', q'', 0, damper power]."""
        q, qd, rr = self.split(x)
        qdd, _ = self.lm.forward_dynamics(q, qd, rr, damper=self.damper, baumgarte=self.baumgarte)
        out = np.zeros_like(x)
        n = self.lm.n
        out[:n] = qd
        out[n : 2 * n] = qdd
        out[-1] = self.lm.damper_power(qd) if self.damper else 0.0
        return out

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Project (``"projection"``), then re-centre the chart when |c'| is large."""
        q, qd, rr = self.split(x)
        _check_finite(t, x)
        q, qd = q.copy(), qd.copy()
        if self.stabilisation == "projection":
            lm = self.lm
            for _ in range(20):
                kin = lm._kin(q, rr)
                j = kin["J_eta"]
                if float(np.linalg.norm(kin["eta"])) <= self.position_tol:
                    break
                q -= j.T @ np.linalg.solve(j @ j.T, kin["eta"])
            else:
                raise DivergenceError(f"run diverged at t = {t:.6g} s: projection failed", t=t)
            qd -= j.T @ np.linalg.solve(j @ j.T, j @ qd)
        q, qd, rr = self.lm.recentre(q, qd, rr, threshold=self.recentre_threshold)
        return self.pack(q, qd, rr, x[-1])

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta| (m), |J_eta q'| (m/s), H (J), W (J), T (J)] at state x."""
        q, qd, rr = self.split(x)
        d = self.lm._dyn(q, qd, rr)
        mm = self.lm._assemble(q, qd, d, derivative=False)["M"]
        kin = 0.5 * float(qd @ mm @ qd)
        h = kin + self.lm._potential(q, d)
        return np.array([np.linalg.norm(d["eta"]), np.linalg.norm(d["J_eta"] @ qd), h, x[-1], kin])

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q) at state x."""
        q, _, rr = self.split(x)
        rq = self.lm.to_report_q(q, rr)
        return float(rq[S_INDEX]), float(rq[Y_INDEX]), rq

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Multipliers lambda per eta block ((m/3) x 3, N, {0} axes), see ``load_names``."""
        q, qd, rr = self.split(x)
        _, lam = self.lm.forward_dynamics(q, qd, rr, damper=self.damper, baumgarte=self.baumgarte)
        return lam.reshape(-1, 3)


class LagrangeActuator(FormulationBase):
    """The report's actuator-space formulation (Eqs. 2.12-2.18, Method 2) for integrators.run.

    Integrates theta = (s, y) and theta'; the passive coordinates are solved
    (Newton on eta = 0) at every Runge-Kutta stage, warm-started from the
    passive coordinates of the last accepted step, which the state carries.
    State ``x = [s, y, s', y', q_last (n), R_ref (9), W]``: q_last is the chart
    configuration of the last accepted step and R_ref the chart (both with
    zero derivative, refreshed in :meth:`end_step`), W the dissipated work (J).

    Stops with :class:`~pinsusp.errors.SingularityError` when the smallest
    singular value of [J_eta; ds/dq; dy/dq] (chart coordinates) falls below
    ``min_singular_value`` at any stage or accepted step, or when the stage
    solve does not converge monotonically within ``max_newton`` iterations or
    moves a passive coordinate by more than ``max_passive_step`` from the last
    accepted step: it never continues on another assembly branch.

    Args:
        lm: the model (:func:`build`).
        damper: include the dampers.
        s0: initial rack travel (m).
        y0: initial wheel travel (m); zero initial velocities.
        min_singular_value: singularity threshold.
        newton_tol: |eta| tolerance of the stage solves (m).
        max_newton: Newton iterations per stage solve.
        max_passive_step: largest change of a passive coordinate within one
            step (m or rad) accepted as the same branch.
        recentre_threshold: re-centre the knuckle chart when |c'| exceeds this.
    """

    space = "actuator"
    formulation = "lagrange"
    mass_matrix_dim = 2

    def __init__(
        self,
        lm: LagrangeModel,
        *,
        damper: bool = False,
        s0: float = 0.05,
        y0: float = 0.05,
        min_singular_value: float = DEFAULT_MIN_SINGULAR_VALUE,
        newton_tol: float = 1e-12,
        max_newton: int = 12,
        max_passive_step: float = 0.2,
        recentre_threshold: float = RECENTRE_THRESHOLD,
    ) -> None:
        if not (math.isfinite(min_singular_value) and min_singular_value >= 0):
            raise InputError(f"min_singular_value must be >= 0, got {min_singular_value!r}")
        self.lm = lm
        self.kind = lm.kind
        self.damper = bool(damper)
        self.min_singular_value = float(min_singular_value)
        self.newton_tol = float(newton_tol)
        self.max_newton = int(max_newton)
        self.max_passive_step = float(max_passive_step)
        self.recentre_threshold = float(recentre_threshold)
        self.report_names = lm.names
        self.load_names = lm.constraint_names
        self.s0, self.y0 = float(s0), float(y0)
        self.q0 = lm.initial_configuration(s0, y0)

    # -- state layout -------------------------------------------------------------
    def split(self, x: np.ndarray):
        """(theta (2,), theta' (2,), q_last (n,), R_ref (3x3)) of a state vector."""
        n = self.lm.n
        return x[0:2], x[2:4], x[4 : 4 + n], x[4 + n : 13 + n].reshape(3, 3)

    def pack(self, theta, thetad, q_last, r_ref, work: float) -> np.ndarray:
        """State vector from its parts."""
        return np.concatenate(
            [theta, thetad, q_last, np.asarray(r_ref, dtype=float).ravel(), [work]]
        )

    def _configuration(self, t: float, x: np.ndarray, *, guard: bool = True):
        """The passive solve at the state's (s, y) from q_last, with the branch guards.

        With ``guard=False`` (checks and outputs of recorded states, which
        :meth:`end_step` already accepted) nothing is raised; a failed solve
        returns NaN coordinates.
        """
        th, _, q_last, rr = self.split(x)
        q = q_last.copy()
        q[S_INDEX], q[Y_INDEX] = th
        if guard:
            _check_finite(t, x)
        try:
            q, j_eta = self.lm._newton(
                q, rr, tol=self.newton_tol, max_iter=self.max_newton, monotone=guard
            )
        except UnreachableError as exc:
            if not guard:
                return np.full(self.lm.n, np.nan), np.full((self.lm.m, self.lm.n), np.nan), rr, 0.0
            raise SingularityError(
                f"actuator space lost the branch at t = {t:.6g} s: s = {th[0]:.6g} m, "
                f"y = {th[1]:.6g} m ({exc})",
                t=t,
            ) from None
        if not guard:
            return q, j_eta, rr, math.nan
        sig = actuator_sigma_min(j_eta, q[C_SLICE])
        jump = float(np.max(np.abs(q - q_last)[self.lm._ip]))
        if jump > self.max_passive_step:
            raise SingularityError(
                f"actuator space lost the branch at t = {t:.6g} s: s = {th[0]:.6g} m, "
                f"y = {th[1]:.6g} m (passive coordinates moved by {jump:.3g} in one step)",
                t=t,
            )
        if sig < self.min_singular_value:
            raise SingularityError(
                f"actuator coordinates singular at t = {t:.6g} s: s = {th[0]:.6g} m, "
                f"y = {th[1]:.6g} m, smallest singular value of [J_eta; ds/dq; dy/dq] = "
                f"{sig:.3g} < {self.min_singular_value:.3g}",
                t=t,
            )
        return q, j_eta, rr, sig

    # -- Formulation protocol ---------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """The state at t = 0 (chart centred at the initial knuckle orientation)."""
        q, _, rr = self.lm.recentre(
            self.q0, np.zeros(self.lm.n), None, threshold=self.recentre_threshold
        )
        return self.pack(q[[S_INDEX, Y_INDEX]], np.zeros(2), q, rr, 0.0)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt = [theta', theta'' (Eq. 2.18), 0, 0, damper power]."""
        q, j_eta, rr, sig = self._configuration(t, x)
        thd = x[2:4]
        jq = self.lm._jq(j_eta)
        at = self.lm._actuator_from(q, jq @ thd, jq, rr, damper=self.damper, tau=None, sigma=sig)
        out = np.zeros_like(x)
        out[0:2] = thd
        out[2:4] = at["theta_dd"]
        out[-1] = self.lm.damper_power(at["qd"]) if self.damper else 0.0
        return out

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Solve the passive coordinates of the accepted step, store them, re-centre."""
        q, _, rr, _ = self._configuration(t, x)
        q, _, rr = self.lm.recentre(q, np.zeros(self.lm.n), rr, threshold=self.recentre_threshold)
        return self.pack(x[0:2], x[2:4], q, rr, x[-1])

    def _state(self, t, x):
        q, j_eta, rr, sig = self._configuration(t, x, guard=False)
        if not np.all(np.isfinite(q)):
            return q, np.full(self.lm.n, np.nan), rr, j_eta, sig
        jq = self.lm._jq(j_eta)
        return q, jq @ x[2:4], rr, j_eta, sig

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta| (m), |J_eta q'| (m/s), H (J), W (J), T (J)] with q' = J_q_theta theta'."""
        q, qd, rr, _, _ = self._state(t, x)
        d = self.lm._dyn(q, qd, rr)
        mm = self.lm._assemble(q, qd, d, derivative=False)["M"]
        kin = 0.5 * float(qd @ mm @ qd)
        h = kin + self.lm._potential(q, d)
        return np.array([np.linalg.norm(d["eta"]), np.linalg.norm(d["J_eta"] @ qd), h, x[-1], kin])

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, y, report q) at state x."""
        q, _, rr, _, _ = self._state(t, x)
        rq = self.lm.to_report_q(q, rr)
        return float(x[0]), float(x[1]), rq

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Multipliers lambda per eta block ((m/3) x 3, N), Eq. 2.2 at (q, J_q_theta theta')."""
        q, qd, rr, _, _ = self._state(t, x)
        _, lam = self.lm.forward_dynamics(q, qd, rr, damper=self.damper)
        return lam.reshape(-1, 3)

    def sigma_min(self, t: float, x: np.ndarray) -> float:
        """Smallest singular value of [J_eta; ds/dq; dy/dq] at state x (see LagrangeModel)."""
        q, _, _, j_eta, _ = self._state(t, x)
        return actuator_sigma_min(j_eta, q[C_SLICE])
