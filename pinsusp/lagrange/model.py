"""The Lagrangian model of one suspension: M, C, forces, loop closures in report coordinates.

:class:`LagrangeModel` evaluates the compiled expressions of
:mod:`pinsusp.lagrange.derivation` (mass matrix, Christoffel symbols, generalised
forces, the closures and their Jacobians, energies) and re-centres the knuckle
chart; :func:`build` derives a model once per parameter set and caches it.
"""

from __future__ import annotations

import functools
import math
import time

import numpy as np

from pinsusp.corner import report
from pinsusp.corner.params import (
    DoubleWishboneParams,
    MacPhersonParams,
    SuspensionParams,
)
from pinsusp.errors import InputError, UnreachableError
from pinsusp.lagrange.derivation import derive
from pinsusp.lagrange.rodrigues import (
    C_SLICE,
    EPS_SKEW,
    EYE3,
    S_INDEX,
    Y_INDEX,
    knuckle_angular_velocity_matrix,
)

__all__ = [
    "DEFAULT_MIN_SINGULAR_VALUE",
    "KINDS",
    "RECENTRE_THRESHOLD",
    "STABILISATIONS",
    "LagrangeModel",
    "actuator_sigma_min",
    "build",
]

KINDS = ("macpherson", "double_wishbone")
STABILISATIONS = ("projection", "baumgarte", "none")

#: Threshold on the smallest singular value of [J_eta; ds/dq; dy/dq] below which
#: the actuator-space formulation stops (dimensionless mix of m/m and m/rad).
DEFAULT_MIN_SINGULAR_VALUE = 5e-3

#: |c'| above which the knuckle chart is re-centred between steps.
RECENTRE_THRESHOLD = 1.0


def _as_rref(r_ref) -> np.ndarray:
    return EYE3 if r_ref is None else np.asarray(r_ref, dtype=float).reshape(3, 3)


def _orthonormalise(r: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(r)
    return u @ vt


def _christoffel(dm: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C_ij = 1/2 sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_kj/dq_i) q'_k (Eq. 2.7)."""
    n = qd.shape[0]
    a = dm @ qd  # sum_k dM_ij/dq_k q'_k
    b = (qd @ dm.reshape(n, n * n)).reshape(n, n)  # sum_k dM_ki/dq_j q'_k = sum_k dM_ik/dq_j q'_k
    c = b.T  # sum_k dM_kj/dq_i q'_k
    return 0.5 * (a + b - c)


def _augmented(j_eta: np.ndarray) -> np.ndarray:
    """[J_eta; ds/dq; dy/dq] (n x n)."""
    n = j_eta.shape[1]
    a = np.zeros((n, n))
    a[: n - 2] = j_eta
    a[n - 2, S_INDEX] = 1.0
    a[n - 1, Y_INDEX] = 1.0
    return a


def actuator_sigma_min(j_eta: np.ndarray, c: np.ndarray) -> float:
    """Smallest singular value of [J_eta; ds/dq; dy/dq] in the chart centred at the pose.

    The c' columns are mapped to a chart centred at the current orientation
    (c'' = 0): dc'/dc'' = 2 A(c')^-1 R(c') = I + [c']x + c' c'^T, so the value
    depends on the physical configuration only, not on when the chart was
    last re-centred.
    """
    a = _augmented(j_eta)
    cx = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    a[:, C_SLICE] = a[:, C_SLICE] @ (EYE3 + cx + np.outer(c, c))
    return float(np.linalg.svd(a, compute_uv=False)[-1])


class LagrangeModel:
    """The report's Lagrangian model of one suspension in (re-centred) report coordinates.

    Every method takes the chart coordinates ``q`` (n,), where ``q[2:5]`` are
    Rodrigues parameters c' relative to ``r_ref`` (knuckle rotation
    ``r_ref @ rodrigues(c')``), and optionally ``r_ref`` (3x3, identity if
    None: q then are the report's coordinates).  Units: SI (m, rad, kg, s, N,
    J); velocities ``qd`` in m/s, rad/s and 1/s (for c').  Build instances with
    :func:`build`.

    Attributes:
        kind: ``"macpherson"`` or ``"double_wishbone"``.
        params: the parameter set.
        names: report names of the coordinates.
        n: number of coordinates (11 or 14).
        m: number of constraints (9 or 12).
        design_q: report coordinates at the design pose (r_ref = I).
        actuator_indices: indices of (s, y) in q.
        passive_indices: indices of the passive coordinates phi in q.
        spring_index: index of l2 (MPS) or l8 (DWB) in q.
        constraint_names: names of the 3-row blocks of eta (and of lambda).
        body_names: point masses, in the order of :meth:`positions`.
        rotating_body_names: bodies with rotational inertia, order of ``Jw``.
        generation_time_s: wall time of the symbolic derivation and compilation (s).
        n_expressions: number of compiled non-zero scalar expressions.
    """

    def __init__(self, params: SuspensionParams) -> None:
        t0 = time.perf_counter()
        g = derive(params)
        self.generation_time_s = time.perf_counter() - t0
        self._g = g
        self.params = params
        self.kind = g.kind
        self.names = tuple(g.names)
        self.n = g.n
        self.m = g.m
        self.design_q = np.array(g.q_design, dtype=float)
        self.actuator_indices = (S_INDEX, Y_INDEX)
        self.passive_indices = tuple(i for i in range(self.n) if i not in (S_INDEX, Y_INDEX))
        self.spring_index = g.spring_index
        if self.kind == "macpherson":
            self.constraint_names = ("eta1_strut_top", "eta3_contact_point", "eta4_tie_rod")
        else:
            self.constraint_names = (
                "eta1_upper_ball_joint",
                "eta3_contact_point",
                "eta4_tie_rod",
                "eta5_spring_leg",
            )
        self.body_names = tuple(g.body.names)
        self.rotating_body_names = tuple(g.body.rot_names)
        self.n_expressions = g.n_exprs
        self._masses = g.body.masses
        self._inertia0 = np.array(g.body.inertia0)
        self._carried = tuple(g.carried_index)
        self._ip = np.array(self.passive_indices)
        self._ia = np.array([S_INDEX, Y_INDEX])
        self._mrows = np.repeat(self._masses, 3)

    # -- compiled kinematics -------------------------------------------------------
    def _kin(self, q, r_ref) -> dict:
        q = np.asarray(q, dtype=float)
        c = q[C_SLICE].tolist()
        w = np.array(self._g.rod1(*c, 1.0 / (1.0 + c[0] ** 2 + c[1] ** 2 + c[2] ** 2)))
        w = w.reshape(4, 3, 3)
        if r_ref is not None:
            w = np.asarray(r_ref, dtype=float).reshape(3, 3) @ w
        return self._g.kin(q.tolist() + w.ravel().tolist())

    def _dyn(self, q, qd, r_ref) -> dict:
        q = np.asarray(q, dtype=float)
        c = q[C_SLICE].tolist()
        w = np.array(self._g.rod2(*c, 1.0 / (1.0 + c[0] ** 2 + c[1] ** 2 + c[2] ** 2)))
        w = w.reshape(10, 3, 3)
        if r_ref is not None:
            w = np.asarray(r_ref, dtype=float).reshape(3, 3) @ w
        args = q.tolist() + np.asarray(qd, dtype=float).tolist() + w.ravel().tolist()
        return self._g.dyn(args)

    def _assemble(self, q, qd, d: dict, *, derivative: bool) -> dict:
        """M (Eq. 2.6) and, if asked, dM/dq and C (Eq. 2.7) from the body Jacobians."""
        n = self.n
        iw = self._inertia0.copy()
        for k, b in enumerate(self._carried):
            qk = d["Q"][k]
            iw[b] = qk @ self._inertia0[b] @ qk.T
        jv, jw = d["Jv"], d["Jw"]
        iwj = iw @ jw  # I_world Jw
        rows_a = np.concatenate([jv.reshape(-1, n), jw.reshape(-1, n)])
        rows_b = np.concatenate([self._mrows[:, None] * jv.reshape(-1, n), iwj.reshape(-1, n)])
        mm = rows_a.T @ rows_b
        out = {"M": 0.5 * (mm + mm.T)}
        if derivative:
            hess = np.concatenate([d["Hv"].reshape(-1, n * n), d["dJw"].reshape(-1, n * n)])
            t = (hess.T @ rows_b).reshape(n, n, n)  # [i, k, j]
            dm = t.transpose(0, 2, 1) + t.transpose(2, 0, 1)
            if self._carried:
                # d I_world/dq_k = sum_d Jw[d, k] ([e_d]x I - I [e_d]x): zero if isotropic
                e_rows, w_rows = [], []
                for b in self._carried:
                    dd = EPS_SKEW @ iw[b] - iw[b] @ EPS_SKEW  # (3, 3, 3)
                    e_rows.append(jw[b].T @ dd @ jw[b])  # (3, n, n)
                    w_rows.append(jw[b])
                e_all = np.concatenate(e_rows).reshape(-1, n * n)
                dm += (e_all.T @ np.concatenate(w_rows)).reshape(n, n, n)
            out["dM"] = dm
            out["C"] = _christoffel(dm, np.asarray(qd, dtype=float))
        return out

    def _gravity(self, q, d) -> np.ndarray:
        p = self.params
        g = p.g * (self._masses @ d["Jv"][:, 1, :])
        g[self.spring_index] += p.ks * (q[self.spring_index] - p.l7 - p.l0)
        g[Y_INDEX] += p.kt * (q[Y_INDEX] - p.m5 * p.g / p.kt)
        return g

    def _potential(self, q, d) -> float:
        p = self.params
        vg = p.g * float(self._masses @ d["pos"][:, 1])
        vs = 0.5 * p.ks * (q[self.spring_index] - p.l7 - p.l0) ** 2
        vt = 0.5 * p.kt * (q[Y_INDEX] - p.m5 * p.g / p.kt) ** 2
        return vg + vs + vt

    # -- public API: terms -----------------------------------------------------------
    def terms(self, q, qd, r_ref=None) -> dict:
        """Every dynamic term at (q, q') in one evaluation.

        Returns:
            dict with ``M`` (Eq. 2.6), ``dM`` (dM_ij/dq_k, (n, n, n)), ``C``
            (Eq. 2.7), ``Cqd`` (C q'), ``G`` (Eq. 2.8), ``eta``, ``J_eta``,
            ``drift`` (dJ_eta/dt q'), ``T`` and ``V`` (J).
        """
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        d = self._dyn(q, qd, r_ref)
        out = self._assemble(q, qd, d, derivative=True)
        out["Cqd"] = out["C"] @ qd
        out["G"] = self._gravity(q, d)
        out["eta"] = d["eta"]
        out["J_eta"] = d["J_eta"]
        out["drift"] = d["drift"]
        out["T"] = float(0.5 * qd @ out["M"] @ qd)
        out["V"] = self._potential(q, d)
        return out

    def eta(self, q, r_ref=None) -> np.ndarray:
        """Loop-closure residual (m) in the report's row order (Eqs. 3.2-3.6, 4.4-4.14)."""
        return self._kin(q, r_ref)["eta"]

    def eta_jacobian(self, q, r_ref=None) -> np.ndarray:
        """J_eta = d eta / dq (m x n; m/m and m/rad)."""
        return self._kin(q, r_ref)["J_eta"]

    def eta_drift(self, q, qd, r_ref=None) -> np.ndarray:
        """Drift dJ_eta/dt q' = sum_jk d2eta/(dq_j dq_k) q'_j q'_k (m/s^2)."""
        return self._dyn(q, qd, r_ref)["drift"]

    def positions(self, q, r_ref=None) -> np.ndarray:
        """Centres of mass of the point masses (``body_names``) in {0} (m), (points, 3)."""
        return self._dyn(q, np.zeros(self.n), r_ref)["pos"]

    def mass_matrix(self, q, r_ref=None) -> np.ndarray:
        """Mass matrix M(q) of Eq. 2.6 (n x n; kg, kg m, kg m^2)."""
        d = self._dyn(q, np.zeros(self.n), r_ref)
        return self._assemble(q, None, d, derivative=False)["M"]

    def mass_matrix_derivative(self, q, r_ref=None) -> np.ndarray:
        """dM_ij/dq_k as an (n, n, n) array (exact)."""
        d = self._dyn(q, np.zeros(self.n), r_ref)
        return self._assemble(q, np.zeros(self.n), d, derivative=True)["dM"]

    def coriolis_matrix(self, q, qd, r_ref=None) -> np.ndarray:
        """C(q, q') of Eq. 2.7, from the Christoffel symbols of M (n x n)."""
        d = self._dyn(q, qd, r_ref)
        return self._assemble(q, qd, d, derivative=True)["C"]

    def gravity_vector(self, q, r_ref=None) -> np.ndarray:
        """G = dV/dq (Eq. 2.8), gravity + spring + tyre potentials (n,; N or N m)."""
        q = np.asarray(q, dtype=float)
        return self._gravity(q, self._dyn(q, np.zeros(self.n), r_ref))

    def potential_energy(self, q, r_ref=None) -> float:
        """V = sum m g y_COM + 1/2 ks (L - l0)^2 + 1/2 kt (y - m5 g/kt)^2 (J)."""
        q = np.asarray(q, dtype=float)
        return self._potential(q, self._dyn(q, np.zeros(self.n), r_ref))

    def kinetic_energy(self, q, qd, r_ref=None) -> float:
        """T = 1/2 q'^T M q' (J)."""
        qd = np.asarray(qd, dtype=float)
        return float(0.5 * qd @ self.mass_matrix(q, r_ref) @ qd)

    def energy(self, q, qd, r_ref=None) -> float:
        """Total energy H = T + V (J)."""
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        d = self._dyn(q, qd, r_ref)
        mm = self._assemble(q, qd, d, derivative=False)["M"]
        return float(0.5 * qd @ mm @ qd) + self._potential(q, d)

    def damping_force(self, q, qd, r_ref=None) -> np.ndarray:
        """Generalized damper forces (n,): -cs L' on l2/l8 (dL/dq = e) and -ct y' on y (N)."""
        del q, r_ref
        qd = np.asarray(qd, dtype=float)
        f = np.zeros(self.n)
        f[self.spring_index] = -self.params.cs * qd[self.spring_index]
        f[Y_INDEX] = -self.params.ct * qd[Y_INDEX]
        return f

    def damper_power(self, qd) -> float:
        """Power dissipated by the dampers, cs L'^2 + ct y'^2 (W)."""
        qd = np.asarray(qd, dtype=float)
        return float(
            self.params.cs * qd[self.spring_index] ** 2 + self.params.ct * qd[Y_INDEX] ** 2
        )

    # -- public API: dynamics -----------------------------------------------------------
    def forward_dynamics(
        self,
        q,
        qd,
        r_ref=None,
        *,
        damper: bool = False,
        tau=None,
        baumgarte: tuple[float, float] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Solve Eq. 2.2, M q'' + C q' + G = tau + J_eta^T lambda, with J_eta q'' = -drift.

        Args:
            q: chart coordinates (n,).
            qd: chart velocities (n,).
            r_ref: chart reference rotation (identity if None).
            damper: add the damper forces to tau.
            tau: generalized external force (n,), zero if None (the free fall).
            baumgarte: (Kp, Kd) (1/s^2, 1/s): the acceleration constraint becomes
                J_eta q'' = -drift - Kd J_eta q' - Kp eta.

        Returns:
            (q'' (n,), lambda (m,)); J_eta^T lambda is the generalized constraint
            force, lambda (N, {0} axes) the force of each eta block.
        """
        t = self.terms(q, qd, r_ref)
        return self._kkt(t, q, qd, damper=damper, tau=tau, baumgarte=baumgarte)

    def _kkt(self, t, q, qd, *, damper, tau, baumgarte):
        n, m = self.n, self.m
        qd = np.asarray(qd, dtype=float)
        f = -t["Cqd"] - t["G"]
        if tau is not None:
            f = f + np.asarray(tau, dtype=float)
        if damper:
            f = f + self.damping_force(q, qd)
        j = t["J_eta"]
        gam = -t["drift"]
        if baumgarte is not None:
            kp, kd = baumgarte
            gam = gam - kd * (j @ qd) - kp * t["eta"]
        a = np.zeros((n + m, n + m))
        a[:n, :n] = t["M"]
        a[:n, n:] = -j.T
        a[n:, :n] = j
        sol = np.linalg.solve(a, np.concatenate([f, gam]))
        return sol[:n], sol[n:]

    def actuator_jacobian(self, q, r_ref=None) -> np.ndarray:
        """J_q_theta = [I; J_phi_theta] in report order (n x 2), Eqs. 2.12-2.13."""
        return self._jq(self._kin(q, r_ref)["J_eta"])

    def _jq(self, j_eta: np.ndarray) -> np.ndarray:
        out = np.zeros((self.n, 2))
        out[S_INDEX, 0] = 1.0
        out[Y_INDEX, 1] = 1.0
        out[self._ip] = -np.linalg.solve(j_eta[:, self._ip], j_eta[:, self._ia])
        return out

    def sigma_min(self, q, r_ref=None) -> float:
        """Smallest singular value of [J_eta; ds/dq; dy/dq] (n x n) at q.

        Evaluated in the report's coordinates with the knuckle chart centred at
        the current orientation (c' = 0; see :func:`actuator_sigma_min`), so that it is
        a function of the physical configuration (chart independent).  Mixed
        units (m/m, m/rad).
        """
        q = np.asarray(q, dtype=float)
        return actuator_sigma_min(self._kin(q, r_ref)["J_eta"], q[C_SLICE])

    def actuator_terms(self, q, qd, r_ref=None, *, damper: bool = False, tau=None) -> dict:
        """The actuator-space reduction, Eqs. 2.12-2.18, at a configuration on eta = 0.

        Args:
            q: chart coordinates on the constraint manifold.
            qd: actuator velocities (s', y') (m/s), or a full q' (n,) of which
                only the s and y components are used.
            r_ref: chart reference rotation (identity if None).
            damper: include the damper forces in tau.
            tau: generalized external force (n,), zero if None.

        Returns:
            dict with ``J_qtheta`` (n x 2), ``qd`` (= J_qtheta theta'),
            ``Jdot_thetad`` (dJ_qtheta/dt theta' = [0; -J_eta_phi^-1 drift]),
            ``M_theta`` (2x2), ``velocity_term`` (C_theta theta' =
            J^T (M Jdot theta' + C J theta')), ``G_theta``, ``tau_theta``
            (J^T (tau + damper forces)), ``theta_dd`` ((s'', y''), m/s^2),
            ``min_singular_value`` of [J_eta; ds/dq; dy/dq], ``T`` and ``V`` (J).
        """
        q = np.asarray(q, dtype=float)
        th = np.asarray(qd, dtype=float)
        if th.shape == (self.n,):
            th = th[self._ia]
        j_eta = self._kin(q, r_ref)["J_eta"]
        jq = self._jq(j_eta)
        return self._actuator_from(q, jq @ th, jq, r_ref, damper=damper, tau=tau)

    def _actuator_from(self, q, qd, jq, r_ref, *, damper, tau, sigma=None):
        t = self.terms(q, qd, r_ref)
        j_eta = t["J_eta"]
        jdot = np.zeros(self.n)
        jdot[self._ip] = -np.linalg.solve(j_eta[:, self._ip], t["drift"])
        f = np.zeros(self.n) if tau is None else np.array(tau, dtype=float)
        if damper:
            f = f + self.damping_force(q, qd)
        m_th = jq.T @ t["M"] @ jq
        vel = jq.T @ (t["M"] @ jdot + t["Cqd"])
        g_th = jq.T @ t["G"]
        tau_th = jq.T @ f
        return {
            "J_qtheta": jq,
            "qd": qd,
            "Jdot_thetad": jdot,
            "M_theta": m_th,
            "velocity_term": vel,
            "G_theta": g_th,
            "tau_theta": tau_th,
            "theta_dd": np.linalg.solve(m_th, tau_th - vel - g_th),
            "min_singular_value": actuator_sigma_min(j_eta, q[C_SLICE]) if sigma is None else sigma,
            "T": t["T"],
            "V": t["V"],
        }

    # -- public API: kinematics and charts --------------------------------------------
    def solve_passive(
        self,
        s: float,
        y: float,
        q_guess,
        r_ref=None,
        *,
        tol: float = 1e-12,
        max_iter: int = 30,
        steps: int = 1,
    ) -> np.ndarray:
        """Newton on eta(q) = 0 for the passive coordinates at given (s, y), warm-started.

        Args:
            s: rack travel (m).
            y: vertical travel of the contact point (m).
            q_guess: start configuration (chart coordinates); its passive
                coordinates are the initial guess.
            r_ref: chart reference rotation (identity if None).
            tol: tolerance on |eta| (m).
            max_iter: Newton iterations per continuation step.
            steps: continuation steps from the (s, y) of ``q_guess``.

        Returns:
            q (n,) with q[5] = s, q[7] = y and |eta(q)| <= tol.

        Raises:
            UnreachableError: Newton does not converge (no configuration near
                the guess, or a singular J_eta_phi).
        """
        q = np.array(q_guess, dtype=float)
        s0, y0 = q[S_INDEX], q[Y_INDEX]
        for k in range(1, steps + 1):
            q[S_INDEX] = s0 + (s - s0) * k / steps
            q[Y_INDEX] = y0 + (y - y0) * k / steps
            q, _ = self._newton(q, r_ref, tol=tol, max_iter=max_iter)
        return q

    def _newton(self, q, r_ref, *, tol, max_iter, monotone: bool = False):
        """Newton on the passive coordinates; returns (q, J_eta at q)."""
        ip = self._ip
        res = math.inf
        q = np.array(q, dtype=float)
        for _ in range(max_iter + 1):
            kin = self._kin(q, r_ref)
            prev, res = res, float(np.linalg.norm(kin["eta"]))
            if res <= tol:
                return q, kin["J_eta"]
            if not math.isfinite(res) or (monotone and res >= prev):
                break
            try:
                step = np.linalg.solve(kin["J_eta"][:, ip], kin["eta"])
            except np.linalg.LinAlgError:
                break
            q[ip] -= step
        raise UnreachableError(
            f"loop closure does not converge at s={q[S_INDEX]:.6g} m, y={q[Y_INDEX]:.6g} m "
            f"(|eta| = {res:.3g} m)",
            s=float(q[S_INDEX]),
            y=float(q[Y_INDEX]),
        )

    def initial_configuration(self, s: float = 0.05, y: float = 0.05) -> np.ndarray:
        """Report coordinates on the report's branch at (s, y), by continuation from design."""
        steps = max(1, math.ceil(max(abs(s), abs(y)) / 0.01))
        return self.solve_passive(s, y, self.design_q, steps=steps)

    def to_report_q(self, q, r_ref=None) -> np.ndarray:
        """The report's coordinates of a chart configuration (c may be +-inf, never clipped)."""
        q = np.array(q, dtype=float)
        q[C_SLICE] = report.rodrigues_from_matrix(_as_rref(r_ref) @ report.rodrigues(q[C_SLICE]))
        return q

    def from_report_q(self, q_report, r_ref=None) -> np.ndarray:
        """Chart coordinates relative to r_ref of a (finite) report configuration."""
        q = np.array(q_report, dtype=float)
        q[C_SLICE] = report.rodrigues_from_matrix(_as_rref(r_ref).T @ report.rodrigues(q[C_SLICE]))
        return q

    def knuckle_rotation(self, q, r_ref=None) -> np.ndarray:
        """The knuckle rotation 0_2R = r_ref @ rodrigues(c') (3x3)."""
        return _as_rref(r_ref) @ report.rodrigues(np.asarray(q, dtype=float)[C_SLICE])

    def recentre(
        self, q, qd, r_ref=None, *, threshold: float = RECENTRE_THRESHOLD, force: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Re-centre the knuckle chart at the current orientation when |c'| > threshold.

        The new reference is R_ref R(c') (re-orthonormalised), c' becomes 0 and
        c'_dot is mapped through the knuckle's angular velocity omega
        (c'_dot_new = R_new^T omega / 2).  The physical state is unchanged.

        Args:
            q: chart coordinates (n,).
            qd: chart velocities (n,).
            r_ref: current reference rotation (identity if None).
            threshold: re-centre only when |c'| exceeds this.
            force: re-centre regardless of |c'|.

        Returns:
            (q, qd, r_ref) as new arrays (the same values if no re-centring).
        """
        q = np.array(q, dtype=float)
        qd = np.array(qd, dtype=float)
        rr = np.array(_as_rref(r_ref), dtype=float)
        c = q[C_SLICE]
        if not force and float(np.linalg.norm(c)) <= threshold:
            return q, qd, rr
        omega = knuckle_angular_velocity_matrix(c, rr) @ qd[C_SLICE]
        r_new = _orthonormalise(rr @ report.rodrigues(c))
        q[C_SLICE] = 0.0
        qd[C_SLICE] = 0.5 * (r_new.T @ omega)
        return q, qd, r_new


@functools.lru_cache(maxsize=8)
def _build_cached(params: SuspensionParams) -> LagrangeModel:
    return LagrangeModel(params)


def build(model: str | SuspensionParams = "macpherson") -> LagrangeModel:
    """The Lagrangian model of a suspension (derived once per parameter set, then cached).

    Args:
        model: ``"macpherson"``, ``"double_wishbone"`` or a parameter instance.

    Raises:
        InputError: unknown kind or argument type.
    """
    if isinstance(model, str):
        if model == "macpherson":
            params: SuspensionParams = MacPhersonParams()
        elif model == "double_wishbone":
            params = DoubleWishboneParams()
        else:
            raise InputError(f"unknown suspension kind {model!r}; valid: {', '.join(KINDS)}")
    elif isinstance(model, (MacPhersonParams, DoubleWishboneParams)):
        params = model
    else:
        raise InputError(f"expected a kind or a parameter set, got {type(model).__name__}")
    return _build_cached(params)
