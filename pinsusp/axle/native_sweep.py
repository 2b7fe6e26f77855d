"""The axle's sweeps in the C++ kernel: :func:`pinsusp.axle.kinematics.sweep`'s fast path.

The continuation (``Kernel.chart_sweep``, ``pinsusp/native/axle_sweep.cpp``) is
:func:`pinsusp.axle.kinematics.follow`'s, step by step: the same start, steps of at
most 10 mm in the targets' norm, Euler predictor, Newton to the tolerance, a step
halved where sign(det A) differs from the start's, and the same failures (Python
words them: the same class and message).  The kernel is generic over joints and
cuts: the axle hands it its linkage, one driven row per coordinate (the rack
travel s when there is a rack, then each side's contact-point height above its
travel reference) and the frames to record (the two wheel centres).  Per target it
returns q, the tangent columns A^-1 e of each driven row, |eta| and each wheel
centre's placement and LOCAL_WORLD_ALIGNED Jacobian; the metrics of
:func:`pinsusp.axle.kinematics.side_metrics` and
:func:`~pinsusp.axle.kinematics.roll_centre` are evaluated here on all points at
once (the same formulas, array by array), into the fields of the same
:class:`~pinsusp.axle.kinematics.Pose` objects (which that module builds: this one does
not import it).

The kernel is built once per :class:`~pinsusp.axle.model.Axle` (its model is not
changed after :func:`~pinsusp.axle.model.load_axle`).  None of this runs when
:func:`pinsusp.native.enabled` is false (``PINSUSP_NATIVE=0``, no extension) or the
kernel cannot rebuild the model: :func:`sweep` returns None and the Python loop runs.
"""

from __future__ import annotations

import weakref

import numpy as np
import pinocchio as pin

from pinsusp import native
from pinsusp.axle import side_kc
from pinsusp.axle.model import Axle, Side
from pinsusp.errors import InputError, UnreachableError
from pinsusp.model.elements import frame_spec

__all__ = ["drivers", "frames", "kernel", "sweep", "unreachable"]

#: per axle: (kernel, drivers, frames), or False where the kernel does not serve it
_KERNELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_MAX_STEP, _MAX_ITER = 0.01, 8  # kinematics.sweep's continuation


def kernel(axle: Axle):
    """The axle's C++ kernel (built at the first call), or None: the Python loop runs."""
    entry = _entry(axle)
    return entry[0] if entry else None


def _entry(axle: Axle):
    """(kernel, drivers, frames) of the axle, or None."""
    if not native.enabled():
        return None
    entry = _KERNELS.get(axle)
    if entry is None:
        kern = native.chart_kernel(axle)
        if kern is not None and kern.nv != axle.n_constraints + axle.driven + len(axle.held):
            kern = None  # not square: the Python loop reports it
        entry = (kern, drivers(axle), frames(axle)) if kern is not None else False
        _KERNELS[axle] = entry
    return entry or None


def drivers(axle: Axle) -> list[tuple]:
    """The kernel's driven rows of :func:`pinsusp.axle.kinematics.closure_system`, in its order.

    ``(0, q index)`` of the rack travel s (with a rack), then per side
    ``(1, p8 frame, travel reference z)``: y = z(p8) - reference, then ``(0, q index)`` of
    each held coordinate (the bar's mount chains, target 0: :attr:`Axle.held`).
    """
    out = [] if axle.rack_index is None else [(0, int(axle.rack_index))]
    for side in axle.sides:
        out.append((1, frame_spec(axle.model, side.p8), float(side.p8_height)))
    out += [(0, int(i)) for i in axle.held]
    return out


def frames(axle: Axle) -> list[tuple]:
    """The frames the kernel records at every point.

    Each side's wheel centre, then per side the frames its K&C metrics read
    (:func:`pinsusp.axle.side_kc.extra_frames`: spring points, p8).
    """
    ids = [s.wheel_centre for s in axle.sides]
    ids += [f for i in range(len(axle.sides)) for f in side_kc.extra_frames(axle, i)]
    return [frame_spec(axle.model, f) for f in ids]


def unreachable(axle: Axle, target, here) -> UnreachableError:
    """The error of a target (s, y_left, y_right) the branch cannot reach, folded near ``here``.

    Both in m on a rack axle; s in its own unit (rad: a Pitman arm) otherwise.
    """
    t, h = target, here
    if axle.steering_unit in ("m", ""):
        text = (f"unreachable (s, y_left, y_right) = ({t[0]:.6g}, {t[1]:.6g}, {t[2]:.6g}) m: "
                f"the linkage folds near ({h[0]:.6g}, {h[1]:.6g}, {h[2]:.6g}) m")  # fmt: skip
    else:
        u = axle.steering_unit
        text = (f"unreachable (s, y_left, y_right) = ({t[0]:.6g} {u}, {t[1]:.6g} m, "
                f"{t[2]:.6g} m): the linkage folds near ({h[0]:.6g} {u}, {h[1]:.6g} m, "
                f"{h[2]:.6g} m)")  # fmt: skip
    return UnreachableError(text, s=float(t[0]), y=float(t[1]))


def sweep(axle: Axle, targets, q0, *, tol: float, check) -> list[tuple] | None:
    """:func:`pinsusp.axle.kinematics.sweep` in the kernel, or None where it does not run.

    Args:
        axle: the axle.
        targets: (s, y_left, y_right) per point (m).
        q0: the start configuration, or None: the design pose.
        tol: Newton's residual tolerance (m).
        check: ``check(axle, target)`` -> the target as 3 floats, or raises InputError
            (:func:`pinsusp.axle.kinematics.check_target`).

    Returns:
        Per target (q, (left, right) side dicts, roll centre (y, z, height, lateral,
        reason), |eta|), the fields of :class:`~pinsusp.axle.kinematics.Pose`.

    Raises:
        InputError: a target is not 3 finite numbers, or s != 0 without a rack (at the
            first such target, after the targets before it, as the Python loop).
        UnreachableError: the start does not close, or a target cannot be reached.
    """
    entry = _entry(axle)
    if entry is None:
        return None
    kern, rows_driven, recorded = entry
    checked, bad = _checked(axle, targets, check)
    model, d, nh = axle.model, axle.driven, len(axle.held)
    n, nv, nf = len(checked), model.nv, len(recorded)
    grid = np.hstack([checked[:, 3 - d :], np.zeros((len(checked), nh))])  # held rows at 0
    start = pin.neutral(model) if q0 is None else np.array(q0, dtype=float)
    rows = (np.empty((n, model.nq)), np.empty((n, nv * (d + nh))), np.empty(n),
            np.empty((n, 16 * nf)), np.empty((n, 6 * nv * nf)))  # fmt: skip
    status, k, here = native.chart_sweep(
        kern, rows_driven, recorded, grid, start, from_q0=q0 is not None, tol=tol,
        max_step=_MAX_STEP, max_iter=_MAX_ITER, rows=rows,
    )  # fmt: skip
    if status == "start_failed":
        raise UnreachableError("the start configuration does not close the loops", s=0.0, y=0.0)
    if status == "unreachable":
        raise unreachable(axle, checked[k], np.concatenate([np.zeros(3 - d), here[:d]]))
    if bad is not None:
        raise bad
    q, x, residual, pose, jac = rows
    x = x.reshape(n, nv, d + nh)[:, :, :d]
    pose, jac = pose.reshape(n, nf, 4, 4), jac.reshape(n, nf, 6, nv)
    twist = jac @ x[:, None]  # each frame's twist per unit driven rate: n x f x 6 x d
    sides = [
        _side_arrays(
            side, pose[:, i], twist[:, i, :, d - 2 + i], twist[:, i, :, 0] if d == 3 else None
        )
        for i, side in enumerate(axle.sides)
    ]
    first = len(axle.sides)
    for i, m in enumerate(sides):  # the corner's K&C columns: twists per unit (s', y_i')
        k = len(side_kc.extra_frames(axle, i))
        cols = [np.zeros((n, nf, 6)) if d == 2 else twist[..., 0], twist[..., d - 2 + i]]
        tw = np.stack(cols, axis=-1)
        m["kc"] = side_kc.metrics(
            axle, i, pose[:, i], tw[:, i], pose[:, first : first + k], tw[:, first : first + k]
        )
        first += k
    centres = _roll_centres(axle, *sides)
    per_point = zip(*(_side_dicts(s) for s in sides), strict=True)
    return list(zip(list(q), per_point, centres, residual.tolist(), strict=True))


def _checked(axle: Axle, targets, check) -> tuple[np.ndarray, InputError | None]:
    """The targets up to the first bad one (N x 3), and its error (None: all good)."""
    try:
        grid = np.array(targets, dtype=float).reshape(len(targets), 3)
    except (TypeError, ValueError):
        grid = None
    good = grid is not None and np.isfinite(grid).all()
    if good and (axle.rack_index is not None or not grid[:, 0].any()):
        return grid, None
    checked = []
    for t in targets:  # the first bad target's own message
        try:
            checked.append(check(axle, t))
        except InputError as exc:
            return np.array(checked, dtype=float).reshape(len(checked), 3), exc
    return np.array(checked), None  # pragma: no cover - the fast check passes these


def _side_arrays(side: Side, pose: np.ndarray, twist: np.ndarray, steer_twist) -> dict:
    """:func:`pinsusp.axle.kinematics.side_metrics` on N points (arrays with N rows)."""
    a = pose[:, :3, :3] @ side.spin_axis
    w = pose[:, :3, 3]
    up = np.array([0.0, 0.0, 1.0]) - a[:, 2:3] * a
    contact = w - side.radius * up / np.linalg.norm(up, axis=1)[:, None]
    omega = twist[:, 3:]
    v_c = twist[:, :3] + _cross(omega, contact - w)
    finite = np.abs(omega[:, 0]) > 1e-12
    wx = np.where(finite, omega[:, 0], 1.0)
    ic = np.column_stack((contact[:, 1] - v_c[:, 2] / wx, contact[:, 2] + v_c[:, 1] / wx))
    toe = np.arctan2(a[:, 0], side.outboard * a[:, 1])
    out = {
        "camber": np.arcsin(np.clip(-a[:, 2], -1.0, 1.0)),
        "toe": toe,
        "steer": -side.outboard * toe,
        "wheel_centre": w,
        "contact": contact,
        "contact_velocity": v_c[:, 1:],
        "instant_centre": np.where(finite[:, None], ic, np.nan),
        "finite": finite,
        "steer_rate": None,
        "steer_twist": steer_twist,
    }
    if steer_twist is not None:
        adot = _cross(steer_twist[:, 3:], a)  # d a / ds
        num = a[:, 1] * adot[:, 0] - a[:, 0] * adot[:, 1]
        out["steer_rate"] = -num / (a[:, 0] ** 2 + a[:, 1] ** 2)
    return out


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise u x v of two N x 3 arrays (np.cross's products, without its axis handling)."""
    return np.column_stack((
        u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1],
        u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
        u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0],
    ))  # fmt: skip


def _side_dicts(m: dict) -> list[dict]:
    """Per point, :func:`_side_arrays` as :func:`~pinsusp.axle.kinematics.side_metrics` gives it."""
    n = len(m["toe"])
    rate, twist = m["steer_rate"], m["steer_twist"]
    rates = [None] * n if rate is None else rate.tolist()
    twists = [None] * n if twist is None else list(twist.copy())
    ics = [
        tuple(ic) if ok else None
        for ic, ok in zip(m["instant_centre"].tolist(), m["finite"], strict=True)
    ]
    keys = ("camber", "toe", "steer", "wheel_centre", "contact", "contact_velocity",
            "instant_centre", "steer_rate", "steer_twist", *m["kc"])  # fmt: skip
    cols = (m["camber"].tolist(), m["toe"].tolist(), m["steer"].tolist(),
            list(m["wheel_centre"].copy()), list(m["contact"].copy()),
            list(m["contact_velocity"].copy()), ics, rates, twists,
            *(v.tolist() for v in m["kc"].values()))  # fmt: skip
    return [dict(zip(keys, vals, strict=True)) for vals in zip(*cols, strict=True)]


def _roll_centres(axle: Axle, left: dict, right: dict) -> list[tuple]:
    """:func:`pinsusp.axle.kinematics.roll_centre` on N points."""
    vl, vr = left["contact_velocity"], right["contact_velocity"]
    cl, cr = left["contact"][:, 1:], right["contact"][:, 1:]
    mat = np.stack((vl, vr), axis=1)
    det = np.linalg.det(mat)
    meet = np.abs(det) > 1e-12 * np.linalg.norm(vl, axis=1) * np.linalg.norm(vr, axis=1)
    rhs = np.column_stack((np.einsum("ij,ij->i", vl, cl), np.einsum("ij,ij->i", vr, cr)))
    safe = np.where(meet[:, None, None], mat, np.eye(2))
    yz = np.linalg.solve(safe, rhs[:, :, None])[:, :, 0]
    y, z = yz[:, 0], yz[:, 1]
    ground = cl[:, 1] + (cr[:, 1] - cl[:, 1]) * (y - cl[:, 0]) / (cr[:, 0] - cl[:, 0])
    at_inf = (None, None, None, None, "the two lines are parallel: at infinity")
    return [
        (float(y[j]), float(z[j]), float(z[j] - ground[j]), float(y[j] - axle.centreline_y), "")
        if meet[j]
        else at_inf
        for j in range(len(det))
    ]
