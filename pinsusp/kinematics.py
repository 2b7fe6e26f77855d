"""Closed-loop kinematics on the Pinocchio model.

The loop-closure residual eta(q) is the stacked position error of the cut
ball joints (side-1 point minus side-2 point, {0} axes, m).  The actuator
coordinates are the rack travel ``s`` (the rack joint) and the wheel travel
``y`` (the Y0 coordinate of the contact point p8 minus the table value).
:func:`solve` finds q on the constraint manifold for a given (s, y) by Newton
on the square system [eta(q); s(q) - s*; y(q) - y*] with ``pin.integrate``,
continuing along the assembly branch in small steps.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .errors import InputError, UnreachableError

__all__ = [
    "constraint_residual",
    "constraint_jacobian",
    "velocity_residual",
    "actuators",
    "closure_system",
    "solve",
    "hardpoints",
    "actuator_jacobian",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _cut_points(susp, data) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for fa, fb in susp.cut_frames:
        pin.updateFramePlacement(susp.model, data.pin, fa)
        pin.updateFramePlacement(susp.model, data.pin, fb)
        out.append((data.pin.oMf[fa].translation, data.pin.oMf[fb].translation))
    return out


def constraint_residual(susp, data, q: np.ndarray) -> np.ndarray:
    """Loop-closure residual eta(q): the cut joints' position errors (m, {0} axes).

    Args:
        susp: the suspension.
        data: its workspace.
        q: Pinocchio configuration.

    Returns:
        Array of 3 x (number of cuts), side 1 minus side 2, in {0} axes.
    """
    pin.forwardKinematics(susp.model, data.pin, q)
    return np.concatenate([susp.to_frame0(a - b) for a, b in _cut_points(susp, data)])


def _jacobian_rows(susp, data, fid: int) -> np.ndarray:
    return pin.getFrameJacobian(susp.model, data.pin, fid, _LWA)[:3]


def constraint_jacobian(susp, data, q: np.ndarray) -> np.ndarray:
    """d eta / dv: Jacobian of the loop-closure residual ({0} axes, m per unit v).

    Args:
        susp: the suspension.
        data: its workspace.
        q: Pinocchio configuration.
    """
    pin.computeJointJacobians(susp.model, data.pin, q)
    return _stacked_jacobian(susp, data)


def _stacked_jacobian(susp, data) -> np.ndarray:
    rows = []
    for fa, fb in susp.cut_frames:
        rows.append(_jacobian_rows(susp, data, fa) - _jacobian_rows(susp, data, fb))
    return _to_frame0_rows(susp, np.vstack(rows))


def _to_frame0_rows(susp, rows: np.ndarray) -> np.ndarray:
    """Rotate stacked 3-row blocks from world to {0} axes."""
    n = rows.shape[0] // 3
    r = susp.iso_R_frame0.T
    return np.einsum("ij,kjn->kin", r, rows.reshape(n, 3, -1)).reshape(rows.shape)


def velocity_residual(susp, data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """J_eta v: the cut joints' relative velocities (m/s, {0} axes)."""
    return constraint_jacobian(susp, data, q) @ v


def actuators(susp, data, q: np.ndarray) -> tuple[float, float]:
    """Actuator coordinates (s, y) of a configuration (m).

    s is the rack joint; y is the Y0 coordinate of p8 minus the table value.
    """
    pin.forwardKinematics(susp.model, data.pin, q)
    return _actuators_after_fk(susp, data, q)


def _actuators_after_fk(susp, data, q) -> tuple[float, float]:
    fid = susp.frames["p8"]
    pin.updateFramePlacement(susp.model, data.pin, fid)
    p8 = susp.to_frame0(data.pin.oMf[fid].translation)
    return float(q[susp.joint_q["rack_s"]]), float(p8[1] - susp.chart.p8_reference[1])


def closure_system(
    susp, data, q: np.ndarray, s_target: float, y_target: float
) -> tuple[np.ndarray, np.ndarray]:
    """Residual and Jacobian of the square system [eta; s - s*; y - y*].

    Returns:
        (r, A) with r of size nv (m) and A = d r / dv (nv x nv).
    """
    model = susp.model
    pin.computeJointJacobians(model, data.pin, q)
    eta = np.concatenate([susp.to_frame0(a - b) for a, b in _cut_points(susp, data)])
    s, y = _actuators_after_fk(susp, data, q)
    jac = np.empty((model.nv, model.nv))
    nc = susp.n_constraints
    jac[:nc] = _stacked_jacobian(susp, data)
    jac[nc] = 0.0
    jac[nc, susp.joint_q["rack_s"]] = 1.0
    jac[nc + 1] = (susp.iso_R_frame0.T @ _jacobian_rows(susp, data, susp.frames["p8"]))[1]
    r = np.concatenate([eta, [s - s_target, y - y_target]])
    return r, jac


def actuator_jacobian(susp, data, q: np.ndarray) -> np.ndarray:
    """J_q_theta: joint velocities per unit (s', y') on the manifold (nv x 2)."""
    _, a = closure_system(susp, data, q, 0.0, 0.0)
    rhs = np.zeros((susp.model.nv, 2))
    rhs[-2:] = np.eye(2)
    return np.linalg.solve(a, rhs)


def _newton(susp, data, q, s, y, tol, max_iter):
    """Newton on the square closure system; returns (q, A, iterations) or None."""
    for it in range(max_iter + 1):
        r, a = closure_system(susp, data, q, s, y)
        err = float(np.linalg.norm(r))
        if not math.isfinite(err):
            return None
        if err < tol:
            return q, a, it
        if it == max_iter:
            return None
        try:
            dq = np.linalg.solve(a, -r)
        except np.linalg.LinAlgError:
            return None
        q = pin.integrate(susp.model, q, dq)
    return None


def _check_target(s: float, y: float) -> None:
    for name, val in (("s", s), ("y", y)):
        if not math.isfinite(val):
            raise InputError(f"{name} must be a finite number of metres, got {val!r}")


def solve(
    susp,
    data,
    s: float,
    y: float,
    q0: np.ndarray | None = None,
    *,
    tol: float = 1e-12,
    max_step: float = 0.01,
    max_iter: int = 8,
) -> np.ndarray:
    """Configuration on the constraint manifold at actuator coordinates (s, y).

    With ``q0`` the solve follows that start (warm start): q0 is first closed
    at its own (s, y), then continued in steps of at most ``max_step`` to the
    target.  Without ``q0`` it continues from the design pose along the
    report's assembly branch.  Each step is an Euler predictor along the
    manifold and a Newton corrector; a step that does not converge within
    ``max_iter`` iterations, or that changes the sign of det A (a fold: the
    linkage passed its dead centre or flipped branch), is halved.

    Args:
        susp: the suspension.
        data: its workspace.
        s: rack travel (m).
        y: wheel travel, vertical displacement of the contact point (m).
        q0: start configuration (Pinocchio q), or ``None``.
        tol: residual tolerance |[eta; s - s*; y - y*]| (m).
        max_step: largest continuation step in (s, y) (m).
        max_iter: Newton iterations allowed per step.

    Returns:
        q with |eta(q)| < tol, s(q) = s and y(q) = y.

    Raises:
        InputError: s or y is not finite.
        UnreachableError: (s, y) cannot be reached on the branch.
    """
    _check_target(s, y)
    model = susp.model
    q = pin.neutral(model) if q0 is None else np.array(q0, dtype=float)
    if q.shape != (model.nq,) or not np.all(np.isfinite(q)):
        raise InputError(f"start configuration must be {model.nq} finite numbers")
    if q0 is None:
        s0, y0 = 0.0, 0.0
    else:
        s0, y0 = actuators(susp, data, q)
    res = _newton(susp, data, q, s0, y0, tol, 3 * max_iter)
    if res is None:
        raise UnreachableError(
            f"unreachable (s, y) = ({s:.6g}, {y:.6g}) m: the start configuration does not close",
            s=s,
            y=y,
        )
    q, a, _ = res
    sign0 = np.sign(np.linalg.det(a))
    here = np.array([s0, y0])
    target = np.array([s, y])
    step = max_step
    rhs = np.zeros(model.nv)
    while True:
        gap = target - here
        dist = float(np.linalg.norm(gap))
        if dist == 0.0:
            return q
        h = min(step, dist)
        nxt = target if h == dist else here + gap * (h / dist)
        rhs[-2:] = nxt - here
        ok = None
        try:
            q_pred = pin.integrate(model, q, np.linalg.solve(a, rhs))
            ok = _newton(susp, data, q_pred, nxt[0], nxt[1], tol, max_iter)
        except np.linalg.LinAlgError:
            ok = None
        if ok is not None and np.sign(np.linalg.det(ok[1])) == sign0:
            q, a, _ = ok
            here = nxt
            step = min(max_step, 2 * step)
            continue
        step = 0.5 * h
        if step < 1e-7:
            sv = np.linalg.svd(a, compute_uv=False)
            raise UnreachableError(
                f"unreachable (s, y) = ({s:.6g}, {y:.6g}) m: the linkage folds near "
                f"(s, y) = ({here[0]:.6g}, {here[1]:.6g}) m (smallest singular value "
                f"{sv[-1]:.3g}); no configuration on the assembly branch",
                s=s,
                y=y,
            )


def hardpoints(susp, data, q: np.ndarray) -> dict[str, np.ndarray]:
    """Every named hardpoint at configuration q (m, {0}).

    Returns:
        name -> position in {0}; names as ``susp.frames``.
    """
    pin.forwardKinematics(susp.model, data.pin, q)
    out = {}
    for name, fid in susp.frames.items():
        pin.updateFramePlacement(susp.model, data.pin, fid)
        out[name] = susp.to_frame0(data.pin.oMf[fid].translation)
    return out
