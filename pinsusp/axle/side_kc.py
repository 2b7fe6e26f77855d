"""Each side's K&C metrics: a corner's ``pinsusp kc`` columns, by the corner's own functions.

Per side and pose the wheel carrier's pose and twist (the ``<side>_wheel_centre``
frame: rotation, position, LOCAL_WORLD_ALIGNED velocity of its origin and angular
velocity per unit (s', y'), y' the side's own wheel travel with s and the other
side held) go through :func:`pinsusp.model.wheel_metrics.corner_metrics` (the
function ``pinsusp kc`` evaluates) with the side's constants expressed in that
frame (:func:`side_constants`).  The right side is first mirrored in the
centreline plane y = c (points p -> M p + 2c e_y, M = diag(1, -1, 1); rotations
R -> M R M; velocities v -> M v; angular velocities w -> -M w), so that its
values are the left-hand corner's of its mirror image: a mirrored pose has equal
values on both sides (camber top outboard +, toe-in +, KPI top inboard +, scrub
radius + with the kingpin's ground point inboard of C, kingpin offset + inboard,
half-track change and wheel-centre lateral + outboard, ...).  Two columns are the
ISO 8855 ones on both sides instead: ``steer`` (the heading angle, + to the left:
-toe on the left, +toe on the right) and ``steering_ratio`` = d steer / ds, s the
axle's one rack travel.  The changes (``travel``, ``wheel_centre_travel``,
``_recession``, ``_lateral``, ``half_track_change``) are from the design pose.

The spring's length is the statics' (:class:`pinsusp.axle.statics.LineSpring`): L =
|top - bottom| - l7 between the side's spring-point frames, its motion ratio -dL/dy.
Without a kingpin (no rack and no physical kingpin: the virtual kingpin needs rack
travel) or without a rack, the columns the corner leaves out are absent with the
corner's reasons (:func:`absent`).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle.model import Axle
from pinsusp.corner.topologies import topology
from pinsusp.model.forces import force_model
from pinsusp.model.steering_columns import steering_metrics
from pinsusp.model.wheel_metrics import (
    KingpinSource,
    absent_metrics,
    corner_metrics,
    kingpin_source_of,
    pose_changes,
)

__all__ = [
    "METRICS",
    "SideConstants",
    "absent",
    "column_name",
    "columns_of",
    "extra_frames",
    "frame_records",
    "metrics",
    "side_constants",
]

#: The per-side columns, in output order (the corner's names; camber, toe and the
#: world wheel-centre and contact-point coordinates are the axle's own columns).
METRICS = (
    "travel", "wheel_centre_travel", "steer", "caster", "kingpin_inclination",
    "scrub_radius", "trail", "kingpin_offset", "wheel_centre_recession",
    "wheel_centre_lateral", "half_track_change", "bump_steer", "camber_gain",
    "spring_length", "motion_ratio", "spring_rate_at_wheel", "roll_centre_height",
    "steering_ratio",
)  # fmt: skip

_SUFFIX = {
    "m": "_m", "rad": "_rad", "rad/m": "_rad_per_m", "rad/rad": "_rad_per_rad",
    "N/m": "_N_per_m", "1": "",
}  # fmt: skip
_M = np.diag([1.0, -1.0, 1.0])
_MV = np.diag(_M)
_MM = np.outer(_MV, _MV)
_MT = np.concatenate((_MV, -_MV))[:, None]
_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def column_name(side: str, name: str, s_unit: str = "m") -> str:
    """``<side>_<metric>_<SI unit>`` (``left_caster_rad``, ``right_motion_ratio``).

    ``s_unit``: the steering coordinate's unit (``m`` a rack, ``rad`` a Pitman arm), which
    is the ``steering_ratio``'s denominator (``_rad_per_m``, ``_rad_per_rad``).
    """
    unit = next(m.unit for m in steering_metrics(s_unit) if m.name == name)
    return f"{side}_{name}{_SUFFIX[unit]}"


def columns_of(side: str, m: dict, s_unit: str = "m") -> dict[str, float]:
    """The :data:`METRICS` a pose's side dict ``m`` has, by :func:`column_name`."""
    return {column_name(side, k, s_unit): float(m[k]) for k in METRICS if k in m}


@dataclass(frozen=True)
class SideConstants:
    """A side's carrier constants in its (mirrored, for the right) wheel-centre frame.

    The attributes :func:`~pinsusp.model.wheel_metrics.corner_metrics` reads (as a
    corner's :class:`~pinsusp.analysis.kc_constants.KCConstants`), plus:

    Attributes:
        mirror: the right side (its poses are mirrored first).
        centre: the centreline's world y (m).
        spring: (top, bottom) spring-point frame ids, or ``None``: no spring line.
        l7: the non-spring length (m): L = |top - bottom| - l7.
        reference: the design pose's ``y``, ``wheel_centre_x/y/z`` and ``contact_y``.
        absent: the columns the side cannot have -> why (:func:`absent`).
    """

    p1: np.ndarray | None
    kingpin: np.ndarray | None
    wheel_centre: np.ndarray
    spin_axis: np.ndarray
    radius: float
    centreline_y: float
    ks: float
    spring_offset: float
    rack_index: int | None
    kingpin_source: KingpinSource
    mirror: bool
    centre: float
    spring: tuple[int, int] | None
    l7: float
    reference: dict
    absent: dict


def extra_frames(axle: Axle, i: int) -> list[int]:
    """The frames a side's metrics read besides its wheel centre: spring points, then p8."""
    c = side_constants(axle)[i]
    return [*(c.spring or ()), axle.sides[i].p8]


def _mirror(c: SideConstants, rot, trans, twist):
    """The poses and twists of the mirror image (the right side), or as given (left)."""
    if not c.mirror:
        return rot, trans, twist
    rot = rot * _MM  # M R M, M diagonal: entry (i, j) times m_i m_j
    trans = trans * _MV
    trans[:, 1] += 2.0 * c.centre
    twist = twist * _MT  # (M v, -M w) per column
    return rot, trans, twist


def side_constants(axle: Axle) -> tuple[SideConstants, SideConstants]:
    """Both sides' :class:`SideConstants` (computed once per axle, at the design pose)."""
    got = _CACHE.get(axle)
    if got is None:
        got = tuple(_constants(axle, i) for i in range(2))
        _CACHE[axle] = got
    return got


def _constants(axle: Axle, i: int) -> SideConstants:
    side, model = axle.sides[i], axle.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    mirror = side.name == "right"
    c = axle.centreline_y

    def world(fid: int) -> np.ndarray:
        p = data.oMf[fid].translation.copy()
        return np.array([p[0], 2.0 * c - p[1], p[2]]) if mirror else p

    m0 = data.oMf[side.wheel_centre]
    rot0, t0 = m0.rotation.copy(), m0.translation.copy()
    if mirror:
        rot0, t0 = _M @ rot0 @ _M, np.array([t0[0], 2.0 * c - t0[1], t0[2]])
    topo = topology(side.corner.kind)
    source = kingpin_source_of(topo.kingpin_top, axle.rack_index is not None)
    p1 = k = None
    if source.kind == "physical":
        lo = world(axle.frames[f"{side.name}_p1"])
        hi = world(axle.frames[f"{side.name}_{topo.kingpin_top}"])
        k = rot0.T @ ((hi - lo) / np.linalg.norm(hi - lo))
        p1 = rot0.T @ (lo - t0)
    spring = side.spring
    fm = force_model(side.corner)
    out = SideConstants(
        p1=p1, kingpin=k, wheel_centre=np.zeros(3),
        spin_axis=(_M @ side.spin_axis) if mirror else side.spin_axis.copy(),
        radius=side.radius, centreline_y=c, ks=float(fm.ks), spring_offset=0.0,
        rack_index=axle.rack_index, kingpin_source=source, mirror=mirror, centre=c,
        spring=spring, l7=float(side.corner.geometry.forces.l7), reference={}, absent={},
    )  # fmt: skip
    zero = np.zeros((1, 6, 2)), np.zeros(1), np.zeros((1, 2))
    if axle.bushings is not None:  # changes from the settled design pose, as the corner's
        pin.framesForwardKinematics(model, data, _settled_design(axle))
        m0 = data.oMf[side.wheel_centre]
        rot0, t0 = m0.rotation.copy(), m0.translation.copy()
        if mirror:
            rot0, t0 = _M @ rot0 @ _M, np.array([t0[0], 2.0 * c - t0[1], t0[2]])
    ref = corner_metrics(out, rot0[None], t0[None], *zero)
    out.reference["y"] = float(data.oMf[side.p8].translation[2] - side.p8_height)
    for key in ("wheel_centre_x", "wheel_centre_y", "wheel_centre_z", "contact_y"):
        out.reference[key] = float(ref[key][0])
    out.absent.update(absent_metrics(out))
    if spring is None:
        why = "no spring line (the description has no spring points)"
        out.absent.update(
            dict.fromkeys(("spring_length", "motion_ratio", "spring_rate_at_wheel"), why)
        )
    return out


def _settled_design(axle: Axle) -> np.ndarray:
    """A bushed axle's design pose: the equilibrium with the pads at the neutral travels.

    The rack at its neutral s: the corner's compliant K&C reference
    (:func:`pinsusp.analysis.kc_compliant.run_kc_compliant` with ``start="design"``).
    """
    from pinsusp.axle.statics import AxleStatics, equilibrium  # the statics import this module

    model = axle.model
    q0 = pin.neutral(model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q0)
    ys = [float(data.oMf[s.p8].translation[2] - s.p8_height) for s in axle.sides]
    s0 = 0.0 if axle.rack_index is None else float(q0[axle.rack_index])
    prob = AxleStatics(axle, ground=ys, rack=s0, hold=(True, True))
    return equilibrium(prob, q0, what="bushed axle design pose").q


def metrics(axle: Axle, i: int, pose: np.ndarray, twist: np.ndarray, extra_pose, extra_twist):
    """The :data:`METRICS` of side ``i`` at N poses (SI arrays; absent ones left out).

    Args:
        axle: the axle.
        i: 0 (left) or 1 (right).
        pose: N x 4 x 4 wheel-centre frame placements (world).
        twist: N x 6 x 2 its LOCAL_WORLD_ALIGNED twist per unit (s', y') (s' zeros
            without a rack).
        extra_pose: N x k x 4 x 4 placements of :func:`extra_frames`.
        extra_twist: N x k x 6 x 2 their twists per unit (s', y').

    Returns:
        name -> N values.
    """
    c = side_constants(axle)[i]
    rot, trans, tw = _mirror(c, pose[:, :3, :3], pose[:, :3, 3].copy(), twist)
    if c.spring is None:
        length, rate = np.zeros(len(pose)), np.zeros((len(pose), 2))
    else:
        d = extra_pose[:, 0, :3, 3] - extra_pose[:, 1, :3, 3]
        norm = np.linalg.norm(d, axis=1)
        u = d / norm[:, None]
        length = norm - c.l7
        rate = (u[:, :, None] * (extra_twist[:, 0, :3] - extra_twist[:, 1, :3])).sum(axis=1)
    cols = corner_metrics(c, rot, trans, tw, length, rate)
    y = extra_pose[:, -1, 2, 3] - axle.sides[i].p8_height
    cols.update(pose_changes(cols, y, c.reference))
    if c.mirror:  # ISO steer (+ left) on both sides, and its rate per unit of the one rack
        cols["steer"] = -cols["steer"]
        if "steering_ratio" in cols:
            cols["steering_ratio"] = -cols["steering_ratio"]
    return {k: cols[k] for k in METRICS if k in cols and k not in c.absent}


def absent(axle: Axle) -> dict[str, str]:
    """The per-side columns the axle cannot have, each with the corner's reason."""
    return dict(side_constants(axle)[0].absent)


def frame_records(axle: Axle, data, frames, rates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Placements (k x 4 x 4) and twists per unit (s', y') (k x 6 x 2) of frames at q.

    Needs the joint Jacobians at q (:func:`pinsusp.axle.kinematics.closure_system`).
    ``rates``: nv x 2, the tangents dq/ds and dq/dy of the side.
    """
    model, pd = axle.model, data.pin
    pose = np.empty((len(frames), 4, 4))
    twist = np.empty((len(frames), 6, 2))
    for k, fid in enumerate(frames):
        pose[k] = pin.updateFramePlacement(model, pd, fid).homogeneous
        twist[k] = pin.getFrameJacobian(model, pd, fid, _LWA) @ rates
    return pose, twist
