"""The car on its four posts linearised about its static equilibrium (``pinsusp modes VEHICLE``).

Independent coordinates u (7 for two two-wheel axles with the racks held): the body's
heave z, roll φ and pitch θ (its joints, :data:`~pinsusp.vehicle.multibody.BODY_JOINTS`)
and each wheel's contact-point height z_w (world, m).  Along the closed-loop manifold
q = q(u) with X = dq/du (from [A; E] X = [0; I], A the constraint Jacobian, E the rows
of u):

- mass M = X^T M_q X (``pin.crba``);
- stiffness K = X^T L X with L the KKT Hessian of
  :class:`~pinsusp.vehicle.rig_statics.VehicleStatics` (potential plus multipliers
  times constraint Hessians): at an equilibrium this is d²V(q(u))/du², geometric
  terms of gravity and of the preloaded springs included;
- damping C = X^T D X, D the Hessian of the dampers' Rayleigh function (each corner's
  strut or spring-line damper cs on its length, each tyre's ct on its contact point's
  height).

With bushed anti-roll bar mounts (:mod:`pinsusp.axle.bar_mounts`) the mounts' chain
coordinates c (:func:`chain_rows`) are independent too: M, K, C are first formed in
(u, c) (:attr:`LinearVehicle.full`), then c is condensed statically, c = -K_cc^-1 K_cu u
(X, M, K, C in u alone: the mounts' compliance in every mode, their inertia, the bar halves'
and drop links', left to the mount modes, hundreds of Hz).  :attr:`VehicleModes.poles`
are the poles of the full (u, c) system, so the ride's step rule sees the mount modes.

Undamped modes: K φ = ω² M φ (``scipy.linalg.eigh``, φ M-normalised), each named by the
coordinate with the largest share of its kinetic energy, M_ii φ_i² (body heave, roll,
pitch or a wheel's hop).  Damped: the eigenvalues λ of the first-order system; ζ = -Re λ
/ |λ|, f_d = |Im λ| / 2π; each pole is matched to the undamped mode whose shape it
resembles most (the modal assurance criterion of its displacement part).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import eig, eigh

from pinsusp.vehicle.multibody import BODY_JOINTS, WHEELS, VehicleModel
from pinsusp.vehicle.rig_statics import VehicleStatics, rig_equilibrium

__all__ = [
    "COORDINATES",
    "LinearVehicle",
    "VehicleModes",
    "chain_rows",
    "linearise",
    "mode_label",
    "mode_name",
    "rig_modes",
    "tangent",
]

#: A wheel-hop mode whose other wheel on the same axle has at least this share of the
#: kinetic energy is named for the axle, in phase or anti-phase (a symmetric axle's pair).
PAIR_SHARE = 0.25

#: The independent coordinates, in u order.
COORDINATES = (*BODY_JOINTS, *(f"{w}_wheel_z" for w in WHEELS))
_LABELS = {"body_z": "heave", "body_roll": "roll", "body_pitch": "pitch"}


def mode_label(coordinate: str) -> str:
    """The mode named by its dominant coordinate: heave, roll, pitch, '<wheel> wheel hop'."""
    if coordinate in _LABELS:
        return _LABELS[coordinate]
    return coordinate.removesuffix("_wheel_z").replace("_", " ") + " wheel hop"


def mode_name(modes: VehicleModes, i: int) -> str:
    """Mode ``i``'s name: its dominant coordinate's label, or an axle's wheel pair's.

    A wheel-hop mode whose partner wheel (the same axle's other side) holds at least
    :data:`PAIR_SHARE` of its kinetic energy is ``front wheel hop, in phase`` or
    ``..., anti-phase`` by the sign of the two wheels' displacements.
    """
    dom = modes.dominant[i]
    if not dom.endswith("_wheel_z"):
        return mode_label(dom)
    k = COORDINATES.index(dom)
    partner = k + 1 if (k - 3) % 2 == 0 else k - 1
    share = modes.shares[partner, i]
    if share < PAIR_SHARE:
        return mode_label(dom)
    same = modes.shapes[k, i] * modes.shapes[partner, i] > 0.0
    axle = dom.split("_")[0]
    return f"{axle} wheel hop, {'in phase' if same else 'anti-phase'}"


@dataclass(frozen=True)
class LinearVehicle:
    """The linearised car on its posts.

    Attributes:
        q: the equilibrium configuration.
        tyre_forces: the static tyre forces (N, :data:`WHEELS` order).
        X: dq/du (nv x 7).
        M, K, C: mass (kg, kg m², ...), stiffness and damping matrices in u.
        residual: |grad V + A^T mu| at the equilibrium (N).
        problem: the statics (its elements: with or without the bar).
        full: (M, K, C) in u and the bar mounts' chain coordinates before their
            condensation, or ``None`` (rigid mounts).
    """

    q: np.ndarray
    tyre_forces: np.ndarray
    X: np.ndarray
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    residual: float
    problem: VehicleStatics
    full: tuple | None = None


@dataclass(frozen=True)
class VehicleModes:
    """Modes of the linearised car.

    Attributes:
        omega: undamped circular frequencies (rad/s, ascending).
        shapes: M-normalised shapes (columns, u coordinates).
        dominant: per mode its dominant coordinate (:data:`COORDINATES`).
        energy_share: per mode that coordinate's share of M_ii φ_i².
        shares: every coordinate's share per mode (7 x 7, columns modes).
        damped_frequency: per undamped mode the matched pole's |Im λ| / 2π (Hz).
        damping_ratio: its ζ (1 or more: an overdamped mode, ``math.inf`` frequency 0).
        poles: every pole λ (complex, rad/s), the bar mounts' (:attr:`LinearVehicle.full`)
            included.
    """

    omega: np.ndarray
    shapes: np.ndarray
    dominant: tuple[str, ...]
    energy_share: np.ndarray
    shares: np.ndarray
    damped_frequency: np.ndarray
    damping_ratio: np.ndarray
    poles: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """Undamped natural frequencies (Hz)."""
        return self.omega / (2.0 * math.pi)

    def frequency_of(self, coordinate: str) -> float:
        """The undamped frequency (Hz) of the mode dominated by ``coordinate``."""
        return float(self.frequency_hz[self.dominant.index(coordinate)])


def chain_rows(vm: VehicleModel) -> list[int]:
    """The vehicle model's v indices of the axles' held chain coordinates (both axles).

    Every chain the axle's rigid kinematics hold at 0 (:attr:`pinsusp.axle.model.Axle.held`):
    the bar mounts' and a bushed corner's bushing chains, all condensed as the module says.
    """
    return [s.start + list(s.kept).index(int(i)) for s in vm.slots for i in s.axle.held]


def tangent(problem: VehicleStatics, q: np.ndarray) -> np.ndarray:
    """X = dq/d(u, c): [A; E] X = [0; I].

    A is the constraint Jacobian at q, E the rows of u and of the bar mounts' chain
    coordinates c (:func:`chain_rows`), in that order.
    """
    vm = problem.vm
    problem.evaluate(q, np.zeros(problem.m), hessian=False)
    a = problem.jacobian
    chains = chain_rows(vm)
    e = np.zeros((len(COORDINATES) + len(chains), problem.nv))
    for i, name in enumerate(BODY_JOINTS):
        e[i, vm.model.joints[vm.model.getJointId(name)].idx_v] = 1.0
    for k, t in enumerate(vm.tyres):
        e[3 + k] = problem.point(t.joint, t.point)[1][2]
    for k, i in enumerate(chains):
        e[len(COORDINATES) + k, i] = 1.0
    rhs = np.zeros((problem.nv, len(e)))
    rhs[problem.m :] = np.eye(len(e))
    return np.linalg.solve(np.vstack([a, e]), rhs)


def _damping(problem: VehicleStatics, q: np.ndarray) -> np.ndarray:
    """D: the Rayleigh function's Hessian in q (tyres' ct, the corners' dampers)."""
    nv = problem.nv
    d = np.zeros((nv, nv))
    for t in problem.vm.tyres:
        jz = problem.point(t.joint, t.point)[1][2]
        d += t.damping * np.outer(jz, jz)
    for slot in problem.vm.slots:
        ctx, sl, kept = slot.context, slice(slot.start, slot.stop), slot.kept
        pin.computeJointJacobians(ctx.model, ctx.pd, slot.axle_q(q))
        for _, index, line, cs in slot.damping_lines:
            g = np.zeros(slot.axle.model.nv)
            if line is None:
                g[index] = 1.0
            else:
                (pa, ja), (pb, jb) = (
                    ctx.point(j, p) for j, p in ((line.joint_a, line.point_a),
                                                  (line.joint_b, line.point_b))
                )  # fmt: skip
                u = (pb - pa) / np.linalg.norm(pb - pa)
                g = (jb[:3] - ja[:3]).T @ u
            d[sl, sl] += cs * np.outer(g[kept], g[kept])
    return d


def linearise(vm: VehicleModel, *, drop_groups=(), q0: np.ndarray | None = None) -> LinearVehicle:
    """The car's static equilibrium on flat posts and its M, K, C there.

    Args:
        vm: the vehicle model.
        drop_groups: element groups left out (``("bar",)``: without the anti-roll bars).
        q0: a start for Newton (default the design pose).

    Raises:
        FoldError: no stable equilibrium.
        UnreachableError: a tyre pulls at rest.
    """
    problem = VehicleStatics(vm, drop_groups=drop_groups)
    st = rig_equilibrium(problem, q0)
    q = st.q
    _, kkt = problem.evaluate(q, st.mu)
    x = tangent(problem, q)
    mq = pin.crba(vm.model, problem.pd, q)
    mq = np.triu(mq) + np.triu(mq, 1).T
    sym = lambda m: 0.5 * (m + m.T)  # noqa: E731
    mf = sym(x.T @ mq @ x)
    kf = sym(x.T @ kkt[: problem.nv, : problem.nv] @ x)
    cf = sym(x.T @ _damping(problem, q) @ x)
    n = len(COORDINATES)
    if x.shape[1] == n:
        return LinearVehicle(q, problem.tyre_forces(q), x, mf, kf, cf, float(st.residual), problem)
    t = np.vstack([np.eye(n), -np.linalg.solve(kf[n:, n:], kf[n:, :n])])  # c = -K_cc^-1 K_cu u
    m, k, c = (sym(t.T @ a @ t) for a in (mf, kf, cf))
    return LinearVehicle(q, problem.tyre_forces(q), x @ t, m, k, c, float(st.residual), problem,
                         full=(mf, kf, cf))  # fmt: skip


def rig_modes(lin: LinearVehicle) -> VehicleModes:
    """Undamped modes, named, and the damped poles matched to them."""
    w2, phi = eigh(lin.K, lin.M)
    omega = np.sqrt(np.clip(w2, 0.0, None))
    energy = np.diag(lin.M)[:, None] * phi**2
    share = energy / energy.sum(axis=0)
    dom = tuple(COORDINATES[int(i)] for i in np.argmax(share, axis=0))
    n = len(omega)
    minv = np.linalg.inv(lin.M)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ lin.K, -minv @ lin.C]])
    lam, vec = eig(a)
    fd, zeta = np.full(n, math.nan), np.full(n, math.nan)
    order = np.argsort(np.abs(lam))
    free = list(range(n))
    for k in order:
        if lam[k].imag < 0.0 or not free:
            continue
        shape = vec[:n, k]
        mac = [abs(np.vdot(phi[:, i], lin.M @ shape)) ** 2
               / (np.real(np.vdot(shape, lin.M @ shape)) + 1e-300) for i in free]  # fmt: skip
        i = free.pop(int(np.argmax(mac)))
        fd[i] = abs(lam[k].imag) / (2.0 * math.pi)
        zeta[i] = -lam[k].real / abs(lam[k])
    top = share[np.argmax(share, axis=0), range(n)]
    if lin.full is not None:  # every pole: the bar mounts' too
        lam = _poles(*lin.full)
    return VehicleModes(omega, phi, dom, top, share, fd, zeta, lam)


def _poles(m: np.ndarray, k: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The eigenvalues of the first-order system of M x'' + C x' + K x = 0."""
    n = len(m)
    minv = np.linalg.inv(m)
    return eig(np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]]))[0]
