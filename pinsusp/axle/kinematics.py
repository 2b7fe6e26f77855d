"""Closed-loop kinematics of an axle: (s, y_left, y_right), per-side metrics, the roll centre.

The square system is a corner's (:func:`pinsusp.model.kinematics.closure_system`)
with one more wheel row: [eta; s - s*; y_L - y_L*; y_R - y_R*] (no s row without
a rack), y of a side being the height of its contact point p8 above its travel
reference, as a corner's.  :func:`follow` continues along the assembly branch as
:func:`pinsusp.model.kinematics.follow` does (Euler predictor, Newton by
:func:`pinsusp.model.closure.newton`, a step halved when det A changes sign).

Per side (:func:`side_metrics`, docs/axle.md): camber = asin(-a_z) with a the
outboard spin axis (positive with the wheel's top outboard, both sides); toe =
atan2(a_x, a_y) on the left and atan2(a_x, -a_y) on the right (positive toe-in
on both sides, so a mirrored pose has equal camber and equal toe); the wheel
centre and the contact point C = W - R u (world, origin the left o1).  The
front-view instant centre of a side is where the wheel carrier's velocity field
under that side's wheel travel (s and the other side held), projected on the
y-z plane through C, vanishes; the kinematic roll centre is where the two lines
from each C through its instant centre meet (:func:`roll_centre`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle import native_sweep, side_kc
from pinsusp.axle.model import Axle, Side
from pinsusp.errors import InputError, UnreachableError
from pinsusp.model.closure import NUMPY_LU, integrate_back, newton
from pinsusp.model.kinematics import closure_error
from pinsusp.model.suspension import create_data

__all__ = [
    "Pose",
    "RollCentre",
    "check_target",
    "closure_system",
    "create_data",
    "follow",
    "pose",
    "pose_at",
    "roll_centre",
    "side_metrics",
    "solve",
    "sweep",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def closure_system(axle: Axle, data, q: np.ndarray, target) -> tuple[np.ndarray, np.ndarray]:
    """Residual and Jacobian of [eta; s - s*; y_L - y_L*; y_R - y_R*; t] (A = d r / dv).

    t: the bar's mount-chain coordinates (:attr:`~pinsusp.axle.model.Axle.held`), held at
    0 (none with rigid mounts or no bar).

    Args:
        axle: the axle.
        data: its workspace (:func:`create_data`).
        q: the configuration.
        target: (s, y_left, y_right) (m); s is unused without a rack.
    """
    model, pd = axle.model, data.pin
    e, jac = closure_error(axle, data, q)
    nc = axle.n_constraints
    a = np.empty((model.nv, model.nv))
    r = np.empty(model.nv)
    a[:nc], r[:nc] = jac, -e
    row = nc
    if axle.rack_index is not None:
        a[row] = 0.0
        a[row, axle.rack_index] = 1.0
        r[row] = q[axle.rack_index] - target[0]
        row += 1
    for side, y in zip(axle.sides, target[1:], strict=True):
        a[row] = pin.getFrameJacobian(model, pd, side.p8, _LWA)[2]
        pin.updateFramePlacement(model, pd, side.p8)
        r[row] = pd.oMf[side.p8].translation[2] - side.p8_height - y
        row += 1
    for i in axle.held:  # the bar's mount chains: rigid in the kinematics (bar_mounts)
        a[row] = 0.0
        a[row, i] = 1.0
        r[row] = q[i]
        row += 1
    return r, a


def check_target(axle: Axle, target) -> np.ndarray:
    """The target as a float array (s, y_left, y_right).

    Raises:
        InputError: not 3 finite numbers, or s != 0 without a rack.
    """
    t = np.array(target, dtype=float)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise InputError(
            f"an axle target is (s, y_left, y_right), 3 finite metres; got {tuple(target)!r}"
        )
    if axle.rack_index is None and t[0] != 0.0:
        raise InputError(f"{axle.name} has no steering (no rack): s must be 0, got {float(t[0])!r}")
    return t


def _follow(axle, data, targets, q0, tol, max_step, max_iter):
    """Yields (q, LU factors of A) at each target; see :func:`follow`."""
    model = axle.model
    retract = integrate_back(model)

    def solve_at(q, t, first=None, it=max_iter):
        return newton(
            lambda qq: closure_system(axle, data, qq, t), q, retract=retract, lu=NUMPY_LU,
            tol=tol, max_iter=it, first=first,
        )  # fmt: skip

    q = pin.neutral(model) if q0 is None else np.array(q0, dtype=float)
    nc = axle.n_constraints
    r, a = closure_system(axle, data, q, (0.0, 0.0, 0.0))
    here = np.zeros(3)
    lo = 3 - axle.driven  # the target entries the system holds
    driven = slice(nc, nc + axle.driven)
    if q0 is not None:
        here[lo:] = r[driven]
        r[driven] = 0.0
    res = solve_at(q, here.copy(), (r, a), 3 * max_iter)
    if res is None:
        raise UnreachableError("the start configuration does not close the loops", s=0.0, y=0.0)
    q, factors = res.q, res.factors
    sign0 = factors.sign
    rhs = np.zeros(model.nv)
    for target in targets:
        t = check_target(axle, target)
        step = max_step
        while True:
            gap = t - here
            dist = float(np.linalg.norm(gap))
            if dist == 0.0:
                break
            h = min(step, dist)
            nxt = t if h == dist else here + gap * (h / dist)
            rhs[driven] = (nxt - here)[lo:]
            ok = solve_at(pin.integrate(model, q, factors.solve(rhs)), nxt)
            if ok is not None and ok.factors.sign == sign0:
                q, factors, here = ok.q, ok.factors, nxt
                step = min(max_step, 2 * step)
                continue
            step = 0.5 * h
            if step < 1e-7:
                raise native_sweep.unreachable(axle, t, here)
        yield q, factors


def follow(axle: Axle, data, targets, q0=None, *, tol=1e-12, max_step=0.01, max_iter=8):
    """Follow the assembly branch through (s, y_left, y_right) targets (m); yields q.

    As :func:`pinsusp.model.kinematics.follow`: from ``q0`` closed at its own targets,
    or the design pose; steps of at most ``max_step`` in the targets' Euclidean norm.

    Raises:
        InputError: a target is not 3 finite numbers, or s != 0 without a rack.
        UnreachableError: a target cannot be reached on the branch.
    """
    for q, _ in _follow(axle, data, targets, q0, tol, max_step, max_iter):
        yield q


def solve(axle: Axle, data, target, q0=None, *, tol: float = 1e-12) -> np.ndarray:
    """The configuration at (s, y_left, y_right) (m), continued from ``q0`` or the design pose."""
    check_target(axle, target)
    (q,) = follow(axle, data, [target], q0, tol=tol)
    return q


@dataclass(frozen=True)
class RollCentre:
    """The kinematic roll centre (front view), or why there is none.

    Attributes:
        y: world y (m), or NaN-free ``None`` when the lines are parallel.
        z: world z (m), or ``None``.
        height: above the ground line through the two contact points, at ``y`` (m).
        lateral: y minus the centreline's y (m, + left).
        reason: ``""``, or why there is no point (parallel lines: at infinity).
    """

    y: float | None
    z: float | None
    height: float | None
    lateral: float | None
    reason: str = ""


@dataclass(frozen=True)
class Pose:
    """One solved axle configuration and its metrics.

    Attributes:
        target: (s, y_left, y_right) (m).
        q: the configuration.
        sides: per side (left, right) the :func:`side_metrics` dict.
        roll_centre: :func:`roll_centre`.
        closure_residual: |eta(q)|, the cut joints' position errors (m).
    """

    target: tuple[float, float, float]
    q: np.ndarray
    sides: tuple[dict, dict]
    roll_centre: RollCentre
    closure_residual: float


def side_metrics(
    axle: Axle, data, side: Side, travel_rate: np.ndarray, rack_rate: np.ndarray | None = None
) -> dict:
    """Camber, toe, steer, wheel centre, contact point and front-view instant centre of a side.

    Needs the kinematics at q done (:func:`closure_system` or
    ``pin.computeJointJacobians``).

    Args:
        axle: the axle.
        data: its workspace, at q.
        side: the side.
        travel_rate: dq/dy of this side (s and the other side's y held), nv.
        rack_rate: dq/ds (both y held), nv, or ``None``: no rack.

    Returns:
        SI values: ``camber``, ``toe`` (rad), ``steer`` (rad: the wheel heading's
        angle about +z, ISO positive to the left: -toe on the left, +toe on the
        right), ``wheel_centre``, ``contact`` (world 3-vectors, m),
        ``contact_velocity`` (the carrier point at C per unit y, y-z),
        ``instant_centre`` (world (y, z), m, or ``None`` if the front-view rotation
        rate is below 1e-12 rad/m: at infinity), ``steer_rate`` (d steer / ds,
        rad/m) and ``steer_twist`` (the wheel-centre frame's twist per unit s:
        velocity of the wheel centre, then angular velocity, world axes), both
        ``None`` without a rack; and the corner's K&C columns of the side by their
        corner names (:func:`pinsusp.axle.side_kc.metrics`: ``caster``, ``travel``, ...;
        ``steer`` is the same ISO angle).
    """
    model, pd = axle.model, data.pin
    m = pin.updateFramePlacement(model, pd, side.wheel_centre)
    a = m.rotation @ side.spin_axis
    w = m.translation.copy()
    up = np.array([0.0, 0.0, 1.0]) - a[2] * a
    contact = w - side.radius * up / np.linalg.norm(up)
    jac = pin.getFrameJacobian(model, pd, side.wheel_centre, _LWA)
    twist = jac @ travel_rate
    omega = twist[3:]
    v_c = twist[:3] + np.cross(omega, contact - w)
    ic = None
    if abs(omega[0]) > 1e-12:
        ic = (contact[1] - v_c[2] / omega[0], contact[2] + v_c[1] / omega[0])
    toe = math.atan2(a[0], side.outboard * a[1])
    steer_twist = steer_rate = None
    if rack_rate is not None:
        steer_twist = jac @ rack_rate
        adot = np.cross(steer_twist[3:], a)  # d a / ds
        steer_rate = float(-(a[1] * adot[0] - a[0] * adot[1]) / (a[0] ** 2 + a[1] ** 2))
    i = 0 if side is axle.sides[0] else 1
    rates = np.column_stack((np.zeros(model.nv) if rack_rate is None else rack_rate, travel_rate))
    extra = side_kc.frame_records(axle, data, side_kc.extra_frames(axle, i), rates)
    kc = side_kc.metrics(
        axle, i, m.homogeneous[None], (jac @ rates)[None], *(e[None] for e in extra)
    )
    return {
        "camber": math.asin(max(-1.0, min(1.0, -a[2]))),
        "toe": toe,
        "steer": -side.outboard * toe,
        "wheel_centre": w,
        "contact": contact,
        "contact_velocity": v_c[1:].copy(),
        "instant_centre": ic,
        "steer_rate": steer_rate,
        "steer_twist": steer_twist,
        **{k: float(v[0]) for k, v in kc.items()},
    }


def roll_centre(axle: Axle, left: dict, right: dict) -> RollCentre:
    """Where the two front-view lines from each contact point through its instant centre meet.

    Each line is the line through C perpendicular to the carrier point's velocity at
    C (y-z plane): it passes through the instant centre, and is defined even when
    that is at infinity.  Parallel lines (|det| below 1e-12 of the product of the
    speeds) have no roll centre (``reason`` says so).
    """
    vl, vr = left["contact_velocity"], right["contact_velocity"]
    cl, cr = left["contact"][1:], right["contact"][1:]
    mat = np.array([vl, vr])
    det = float(np.linalg.det(mat))
    if not abs(det) > 1e-12 * np.linalg.norm(vl) * np.linalg.norm(vr):
        return RollCentre(None, None, None, None, "the two lines are parallel: at infinity")
    y, z = np.linalg.solve(mat, np.array([vl @ cl, vr @ cr]))
    ground = cl[1] + (cr[1] - cl[1]) * (y - cl[0]) / (cr[0] - cl[0])
    return RollCentre(float(y), float(z), float(z - ground), float(y - axle.centreline_y))


def pose(axle: Axle, data, q: np.ndarray, factors, target) -> Pose:
    """The metrics of a solved configuration (``factors``: LU of A at q)."""
    nc = axle.n_constraints
    e, _ = closure_error(axle, data, q)  # also the kinematics and joint Jacobians at q
    rates = []
    first = nc + axle.driven - 2
    for i in range(2):
        unit = np.zeros(axle.model.nv)
        unit[first + i] = 1.0
        rates.append(factors.solve(unit))
    rack_rate = None
    if axle.rack_index is not None:
        unit = np.zeros(axle.model.nv)
        unit[nc] = 1.0
        rack_rate = factors.solve(unit)
    sides = tuple(
        side_metrics(axle, data, s, r, rack_rate) for s, r in zip(axle.sides, rates, strict=True)
    )
    return Pose(
        tuple(float(x) for x in target),
        q.copy(),
        sides,
        roll_centre(axle, *sides),
        float(np.linalg.norm(e)),
    )


def pose_at(axle: Axle, data, q: np.ndarray) -> Pose:
    """The :class:`Pose` of a closed configuration at its own targets (an equilibrium's q)."""
    r, a = closure_system(axle, data, q, (0.0, 0.0, 0.0))
    t = np.zeros(3)
    t[3 - axle.driven :] = r[axle.n_constraints : axle.n_constraints + axle.driven]
    return pose(axle, data, q, NUMPY_LU.factor(a), (float(t[0]), float(t[1]), float(t[2])))


def sweep(axle: Axle, data, targets, q0=None, *, tol: float = 1e-12) -> list[Pose]:
    """Solve every (s, y_left, y_right) target in turn and evaluate each :class:`Pose`.

    In the C++ kernel when :func:`pinsusp.native.enabled` (:mod:`pinsusp.axle.native_sweep`:
    the same continuation, metrics and errors), else in Python (``PINSUSP_NATIVE=0``).  With
    bushed corners each rigid pose is then settled to its static equilibrium, in Python
    (:func:`pinsusp.axle.compliant.settle`).
    """
    targets = [tuple(t) for t in targets]
    if q0 is not None and axle.bushings is not None:  # continue from the rigid pose of q0
        q0 = np.array(q0, dtype=float)
        q0[list(axle.bushed)] = 0.0
    fast = native_sweep.sweep(axle, targets, q0, tol=tol, check=check_target)
    if fast is not None:
        out = [
            Pose(tuple(float(x) for x in t), q, sides, RollCentre(*rc), e)
            for t, (q, sides, rc, e) in zip(targets, fast, strict=True)
        ]
    else:
        out = [
            pose(axle, data, q, factors, t)
            for t, (q, factors) in zip(
                targets, _follow(axle, data, targets, q0, tol, 0.01, 8), strict=True
            )
        ]
    if axle.bushings is None:
        return out
    from pinsusp.axle.compliant import settle  # the statics import this module's users

    return settle(axle, data, out, pose)
