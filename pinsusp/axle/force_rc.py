"""The force-based roll centre and the jacking forces, by virtual work (docs/axle.md).

SAE: the point in the transverse plane through the wheel centres at which a lateral force
on the sprung mass produces no suspension roll.  No suspension roll is the contact points
held where they are relative to the body (rigid tyres: wheel pads at the pose), so the
pose does not move and the statics (:class:`~pinsusp.axle.statics.AxleStatics`, both
sides held) are linear in the load.  A lateral ground force F_i (chassis +y, on the tyre:
a left turn for F > 0) is applied at each wheel carrier's material point at its contact
point C_i, split between the tyres in proportion to their vertical loads (``load``,
default), equally (``equal``), or a given fraction on the left; each pad then carries a
vertical force change dP_i (up on the wheel): the **jacking force** of side i.  The net
ground force on the axle (F, J = dP_L + dP_R) and its moment are what the sprung mass must
supply; a lateral force on it at P produces no roll if that moment about P vanishes:

    z_f = (sum_i C_z,i F_i - sum_i (C_y,i - y_P) dP_i) / F

with y_P the centreline (the point's lateral position; its height is reported above the
ground line through the two contact points, at y_P, as the kinematic roll centre's).

Each side's ground force increment (F_i, dP_i) is perpendicular to the velocity v_i of
the carrier point at C_i under that side's wheel travel (virtual work with the pad
holding C_i: dP_i v_z,i + F_i v_y,i = 0), i.e. it lies on the side's kinematic front-view
line through C_i; so the resultant passes through the kinematic roll centre K, and
z_f = z_K - (y_K - y_P) J / F (derived in docs/axle.md; tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle.model import Axle
from pinsusp.axle.statics import AxleStatics, Tyre
from pinsusp.errors import InputError
from pinsusp.model.statics import DeadLoad

__all__ = ["ForceRollCentre", "force_roll_centre", "lateral_split", "sweep_columns"]


@dataclass(frozen=True)
class ForceRollCentre:
    """The force-based roll centre at a pose.

    Attributes:
        y, z: the point (world, m): y the centreline.
        height: z above the ground line through the contact points at y (m).
        lateral: y - centreline (m): 0.
        lateral_forces: (left, right) F_i (N, +y on the tyre).
        jacking: (left, right) dP_i (N, up on the wheel).
        net_jacking: J = dP_L + dP_R (N).
        split: how F was split.
    """

    y: float
    z: float
    height: float
    lateral: float
    lateral_forces: tuple[float, float]
    jacking: tuple[float, float]
    net_jacking: float
    split: str


def lateral_split(split, loads) -> tuple[float, float]:
    """The left and right fractions of the lateral force.

    Args:
        split: ``"load"`` (in proportion to the vertical tyre loads ``loads``), ``"equal"``,
            or a number: the left's fraction.
        loads: (left, right) vertical tyre loads (N).

    Raises:
        InputError: an unknown split, a fraction outside [0, 1], or loads not positive.
    """
    if split == "equal":
        return 0.5, 0.5
    if split == "load":
        total = float(loads[0] + loads[1])
        if not (loads[0] > 0.0 and loads[1] > 0.0):
            raise InputError(
                f"lateral split 'load': the tyre loads ({loads[0]:.6g}, {loads[1]:.6g}) N must be "
                "positive (a wheel lifts off); use --lateral-split equal or a fraction"
            )
        return float(loads[0] / total), float(loads[1] / total)
    try:
        f = float(split)
    except (TypeError, ValueError):
        raise InputError(
            f"lateral split must be 'load', 'equal' or the left's fraction in [0, 1], got {split!r}"
        ) from None
    if not 0.0 <= f <= 1.0:
        raise InputError(f"lateral split fraction must be in [0, 1], got {split!r}")
    return f, 1.0 - f


def _carrier_point(axle: Axle, data, side, c: np.ndarray) -> tuple[int, np.ndarray]:
    joint = int(axle.model.frames[side.wheel_centre].parentJoint)
    oj = data.pin.oMi[joint]
    return joint, oj.rotation.T @ (c - oj.translation)


def force_roll_centre(axle: Axle, data, q: np.ndarray, s: float, pose, loads, *, split="load",
                      lateral_force: float = 1000.0) -> ForceRollCentre:  # fmt: skip
    """The force-based roll centre and jacking forces at the solved pose ``q``.

    Args:
        axle: the axle.
        data: its workspace.
        q: a closed configuration.
        s: the rack travel held (m).
        pose: the kinematic :class:`~pinsusp.axle.kinematics.Pose` at q (contact points).
        loads: (left, right) vertical tyre loads at q (N), for the ``load`` split.
        split: see :func:`lateral_split`.
        lateral_force: the total lateral ground force F (N, + to the left on the tyres).
    """
    if not lateral_force != 0.0 or not np.isfinite(lateral_force):
        raise InputError(f"lateral force must be finite and non-zero, got {lateral_force!r}")
    fl, fr = lateral_split(split, loads)
    fy = (fl * lateral_force, fr * lateral_force)
    pin.forwardKinematics(axle.model, data.pin, q)
    tyres, dead = [], []
    contacts = [m["contact"] for m in pose.sides]
    for side, c, f in zip(axle.sides, contacts, fy, strict=True):
        joint, local = _carrier_point(axle, data, side, c)
        tyres.append(Tyre(joint, local, float(c[2]), 0.0, 1.0))
        dead.append(DeadLoad(joint, local, np.array([0.0, f, 0.0])))
    prob = AxleStatics(axle, rack=s, hold=(True, True), loads=tuple(dead))
    prob.tyres = tuple(tyres)  # the pads hold the carrier points at C (not p8)
    # every coordinate held (s, both contact points): A is square and the pose does not
    # move, so the multipliers' change is linear: A^T d(mu) = load gradient (pads: -mu)
    prob.evaluate(np.array(q, dtype=float), np.zeros(prob.m), 1.0, hessian=False)
    if prob.m + len(axle.held) != prob.nv:
        raise InputError(f"{axle.name}: the force-based roll centre needs mobility 3 (or 2)")
    # A square, or (compliant bar mounts: free coordinates the load does not reach) full row
    # rank with A^T dmu = load gradient consistent: least squares is the exact solution
    dmu = np.linalg.lstsq(prob.jacobian.T, prob.load_gradient, rcond=None)[0]
    rows = prob.nc + (1 if prob.rack_row else 0)
    jack = (-float(dmu[rows]), -float(dmu[rows + 1]))
    yp = axle.centreline_y
    num = sum(c[2] * f - (c[1] - yp) * dp for c, f, dp in zip(contacts, fy, jack, strict=True))
    z = num / lateral_force
    cl, cr = contacts[0][1:], contacts[1][1:]
    ground = cl[1] + (cr[1] - cl[1]) * (yp - cl[0]) / (cr[0] - cl[0])
    name = split if split in ("load", "equal") else f"left fraction {float(split):g}"
    return ForceRollCentre(
        y=float(yp), z=float(z), height=float(z - ground), lateral=0.0,
        lateral_forces=(float(fy[0]), float(fy[1])), jacking=(float(jack[0]), float(jack[1])),
        net_jacking=float(jack[0] + jack[1]), split=name,
    )  # fmt: skip


def sweep_columns(axle: Axle, data, poses, s: float, *, split="equal",
                  lateral_force: float = 1000.0) -> dict[str, list[float]]:  # fmt: skip
    """The force-based roll centre and jacking forces at each pose of a wheel-travel sweep.

    A kinematic sweep has no tyre loads: the split is ``equal`` unless given as a fraction.
    """
    out: dict[str, list[float]] = {}
    for p in poses:
        f = force_roll_centre(axle, data, p.q, s, p, (1.0, 1.0), split=split,
                              lateral_force=lateral_force)  # fmt: skip
        vals = {
            "force_roll_centre_y_m": f.y, "force_roll_centre_z_m": f.z,
            "force_roll_centre_height_m": f.height, "force_roll_centre_lateral_m": f.lateral,
            "left_jacking_force_N": f.jacking[0], "right_jacking_force_N": f.jacking[1],
            "net_jacking_force_N": f.net_jacking,
        }  # fmt: skip
        for k, v in vals.items():
            out.setdefault(k, []).append(float(v))
    return out
