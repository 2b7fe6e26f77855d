"""The axle's roll test: body roll with the total vertical tyre force held (docs/axle.md).

The chassis is fixed (the world is its ISO 8855 frame); a body roll phi (ISO: about +x,
the left side up) is the ground rolled by -phi under it: the ground under each tyre is at
g_side = h - a_side tan(phi) above the corner's road, a_side = C_y(design) - y_c the side's
design contact point from the centreline (+ left), h the heave, solved (an unknown of the
statics, :class:`~pinsusp.axle.statics.AxleStatics`) so that the vertical tyre forces sum
to their total at phi = 0.  The tyres are the corners' vertical (chassis z) tyre springs.

Per roll angle (:func:`roll_point`): tyre forces, wheel travel, camber and toe relative to
the ground (the spin axis in the ground's axes, R_x(phi) a), their rates per degree of
roll, track change, the kinematic roll centre (:mod:`pinsusp.axle.kinematics`), the
force-based roll centre and jacking forces (:mod:`pinsusp.axle.force_rc`) and the roll
stiffnesses:

- ``total``: dM/dphi, M = dV*/dphi = sum_side F_side g_side'(phi) the roll moment that
  holds the body at phi (envelope theorem), by a central difference of two solved
  equilibria at phi +- 1e-4 rad (tyres in series, heave solved);
- per element group (``springs``, ``gravity``, ``bar``, ...) with rigid tyres:
  d2 V_group / dphi2 along the kinematic roll path through the pose (the contact points
  following the ground, y_side' = g_side', rack and heave held), by a central difference
  of M_group = grad V_group . dq/dphi at phi +- 1e-4 rad;
- ``suspension``: the sum of the groups; ``tyres``: d2 V_tyres / dphi2 at the pose held,
  sum kt (g'^2 - d g'') with d the tyre's deflection (sum kt a^2 at phi = 0);
- ``series``: 1 / (1/suspension + 1/tyres).

All in N m/rad in the arrays; the JSON columns are N m/deg (``..._Nm_per_deg``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle import kinematics as ak
from pinsusp.axle.force_rc import ForceRollCentre, force_roll_centre, lateral_split
from pinsusp.axle.model import Axle
from pinsusp.axle.statics import AxleState, AxleStatics, equilibrium
from pinsusp.errors import InputError, SimulationError
from pinsusp.model.closure import NUMPY_LU
from pinsusp.model.statics import FoldError

__all__ = ["RollPoint", "RollRun", "ground", "rigid_tyre_roll_stiffness", "roll_point", "run_roll"]

#: The roll step of the stiffness and rate differences (rad).
DELTA = 1e-4


@dataclass
class RollPoint:
    """The axle at one body roll angle.

    Attributes:
        phi: body roll (rad, ISO about +x: the left side up).
        state: the solved statics (heave solved).
        pose: the kinematic :class:`~pinsusp.axle.kinematics.Pose` at the state.
        camber_ground, toe_ground: per side relative to the ground (rad).
        roll_camber, roll_steer: per side d camber_ground / d phi and d steer / d phi (rad/rad).
        track: the contact points' distance along the ground (m).
        stiffness: roll stiffness per name (N m/rad).
        force_rc: the force-based roll centre and jacking forces.
    """

    phi: float
    state: AxleState
    pose: ak.Pose
    camber_ground: tuple[float, float]
    toe_ground: tuple[float, float]
    roll_camber: tuple[float, float]
    roll_steer: tuple[float, float]
    track: float
    stiffness: dict
    force_rc: ForceRollCentre


@dataclass
class RollRun:
    """A roll test: the points, the design contact offsets and the held total force."""

    axle: Axle
    s: float
    points: list
    arms: np.ndarray
    total_force: float
    split: str
    lateral_force: float


def ground(arms: np.ndarray, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g, g', g'') per side at roll phi: g = -a tan(phi) (m, m/rad, m/rad^2)."""
    t = math.tan(phi)
    c2 = 1.0 + t * t
    return -arms * t, -arms * c2, -arms * 2.0 * t * c2


def _ground_axes(phi: float, v: np.ndarray) -> np.ndarray:
    """A chassis vector in the ground's axes: R_x(phi) v."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]])


def _angles(axle: Axle, data, pose: ak.Pose, phi: float) -> tuple[list, list, list]:
    """Per side camber and toe relative to the ground, and the contact points in its axes."""
    pin.framesForwardKinematics(axle.model, data.pin, pose.q)
    cam, toe, contact = [], [], []
    for side, m in zip(axle.sides, pose.sides, strict=True):
        a = _ground_axes(phi, data.pin.oMf[side.wheel_centre].rotation @ side.spin_axis)
        cam.append(math.asin(max(-1.0, min(1.0, -a[2]))))
        toe.append(math.atan2(a[0], side.outboard * a[1]))
        contact.append(_ground_axes(phi, m["contact"]))
    return cam, toe, contact


def _solve(axle, s, arms, total, phi, x0, mu0, what):
    g, _, _ = ground(arms, phi)
    prob = AxleStatics(axle, ground=g, rack=s, total_force=total)
    return equilibrium(prob, x0, mu0, what=what)


def _moment(st: AxleState, arms: np.ndarray, phi: float) -> float:
    _, g1, _ = ground(arms, phi)
    return float(np.dot(st.tyre_forces, g1))


def _kinematic_pose(axle: Axle, data, q: np.ndarray, s: float) -> ak.Pose:
    """The :class:`~pinsusp.axle.kinematics.Pose` of a closed q (its own targets)."""
    r, a = ak.closure_system(axle, data, q, (0.0, 0.0, 0.0))
    nc = axle.n_constraints
    t = np.zeros(3)
    t[3 - axle.driven :] = r[nc : nc + axle.driven]
    return ak.pose(axle, data, q, NUMPY_LU.factor(a), (float(t[0]), float(t[1]), float(t[2])))


def _group_moments(prob: AxleStatics, axle, data, q, g1) -> dict:
    """The moments grad V_group . dq/dphi along the kinematic roll path (rigid tyres)."""
    _, a = ak.closure_system(axle, data, q, (0.0, 0.0, 0.0))
    rhs = np.zeros(axle.model.nv)
    nd = axle.n_constraints + axle.driven
    rhs[nd - 2 : nd] = g1
    t = np.linalg.solve(a, rhs)
    pin.computeJointJacobians(axle.model, prob.pd, q)
    out: dict = {}
    for e in prob.elements:
        grad, _ = e.terms(prob, q, False)
        out[e.group] = out.get(e.group, 0.0) + float(grad @ t)
    return out


def _held_moments(axle, pads, q, s, g1, x0, mu0) -> dict:
    """The group moments along the pads' roll path when the bar's mounts are compliant.

    Both contact points held by pads at ``pads`` (rack at s): the corners' pose is fixed
    and only the mount chains move, to their equilibrium; the tangent dq/dphi is the KKT
    system's, d[x; mu]/dg_i = K^-1 e_(pad row i) times g_i'.
    """
    prob = AxleStatics(axle, ground=pads, rack=s, hold=(True, True))
    st = equilibrium(prob, x0, mu0, tol=1e-10, what="roll stiffness (rigid tyres)")
    _, kkt = prob.evaluate(st.state.q, st.state.mu, hessian=True)
    rhs = np.zeros(kkt.shape[0])
    first = prob.nv + prob.nc + (1 if prob.rack_row else 0)
    rhs[first : first + 2] = g1
    t = np.linalg.solve(kkt, rhs)[: prob.nv]
    pin.computeJointJacobians(axle.model, prob.pd, st.q)
    out: dict = {}
    for e in prob.elements:
        grad, _ = e.terms(prob, st.q, False)
        out[e.group] = out.get(e.group, 0.0) + float(grad @ t)
    return out


def rigid_tyre_roll_stiffness(prob, axle, data, q, s, arms, phi) -> dict:
    """d2 V_group / dphi2 along the rigid-tyre roll path through q (N m/rad).

    With compliant bar mounts (:mod:`pinsusp.axle.bar_mounts`) the path is solved by the
    statics with both pads held (the mounts at their equilibrium: the bar in series with
    its mounts), else by the kinematics.
    """
    r, _ = ak.closure_system(axle, data, q, (0.0, 0.0, 0.0))
    y = r[axle.n_constraints + axle.driven - 2 : axle.n_constraints + axle.driven]
    g0 = ground(arms, phi)[0]
    moments = []
    for d in (-DELTA, DELTA):
        g, g1, _ = ground(arms, phi + d)
        yt = y + g - g0
        if axle.held:
            moments.append(_held_moments(axle, yt, q, s, g1, q, None))
            continue
        qd = ak.solve(axle, data, (s, float(yt[0]), float(yt[1])), q0=q, tol=1e-13)
        moments.append(_group_moments(prob, axle, data, qd, g1))
    return {k: (moments[1][k] - moments[0][k]) / (2 * DELTA) for k in moments[0]}


def roll_point(axle: Axle, data, s, arms, total, phi, x0=None, mu0=None, *, split="load",
               lateral_force=1000.0) -> RollPoint:  # fmt: skip
    """Solve the axle at roll ``phi`` (rad) and evaluate every output (see the module)."""
    what = f"roll test at phi = {math.degrees(phi):.6g} deg"
    st = _solve(axle, s, arms, total, phi, x0, mu0, what)
    x, mu = st.state.q, st.state.mu
    near = [_solve(axle, s, arms, total, phi + d, x, mu, what) for d in (-DELTA, DELTA)]
    k_total = (_moment(near[1], arms, phi + DELTA) - _moment(near[0], arms, phi - DELTA)) / (
        2 * DELTA
    )
    pose = _kinematic_pose(axle, data, st.q, s)
    cam, toe, contact = _angles(axle, data, pose, phi)
    rates_c, rates_t = [], []
    nposes = [_kinematic_pose(axle, data, n.q, s) for n in near]
    ang = [_angles(axle, data, p, phi + d) for p, d in zip(nposes, (-DELTA, DELTA), strict=True)]
    for i in range(2):
        rates_c.append((ang[1][0][i] - ang[0][0][i]) / (2 * DELTA))
        steer = [-axle.sides[i].outboard * a[1][i] for a in ang]
        rates_t.append((steer[1] - steer[0]) / (2 * DELTA))
    prob = st.problem
    groups = rigid_tyre_roll_stiffness(prob, axle, data, st.q, s, arms, phi)
    _, g1, g2 = ground(arms, phi)
    k_tyres = 0.0
    for i, t in enumerate(prob.tyres):
        dev = -st.tyre_forces[i] / t.rate
        k_tyres += t.rate * (g1[i] ** 2 - dev * g2[i])
    k_susp = sum(groups.values())
    stiffness = {
        **groups,
        "suspension": k_susp,
        "tyres": k_tyres,
        "series": 1.0 / (1.0 / k_susp + 1.0 / k_tyres),
        "total": k_total,
    }
    frc = force_roll_centre(axle, data, st.q, s, pose, st.tyre_forces, split=split,
                            lateral_force=lateral_force)  # fmt: skip
    return RollPoint(
        phi=float(phi), state=st, pose=pose, camber_ground=tuple(cam), toe_ground=tuple(toe),
        roll_camber=tuple(rates_c), roll_steer=tuple(rates_t),
        track=float(contact[0][1] - contact[1][1]), stiffness=stiffness, force_rc=frc,
    )  # fmt: skip


def run_roll(axle: Axle, roll=(-3.0, 3.0), steps: int = 13, s: float = 0.0, *, split="load",
             lateral_force: float = 1000.0) -> RollRun:  # fmt: skip
    """The roll test over ``roll`` (deg, MIN MAX) in ``steps`` points, from phi = 0 outwards.

    Raises:
        InputError: a bad range or count.
        SimulationError: no stable equilibrium at a roll angle (the message names it).
    """
    lo, hi = (float(v) for v in roll)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and max(-lo, hi) < 30.0):
        raise InputError(f"roll range must be MIN < MAX within +-30 deg, got {lo!r} {hi!r}")
    if not 2 <= steps <= 201:
        raise InputError(f"steps must be 2 to 201 for --test roll, got {steps!r}")
    lateral_split(split, (1.0, 1.0))  # a bad split or force: before any solve
    if not (math.isfinite(lateral_force) and lateral_force != 0.0):
        raise InputError(f"lateral force must be finite and non-zero, got {lateral_force!r}")
    data = ak.create_data(axle)
    design = ak.sweep(axle, data, [(s, 0.0, 0.0)])[0]
    arms = np.array([m["contact"][1] - axle.centreline_y for m in design.sides])
    base = equilibrium(AxleStatics(axle, rack=s), what="roll test at phi = 0 (design ground)")
    total = float(sum(base.tyre_forces))
    phis = np.radians(np.linspace(lo, hi, steps))
    order = np.argsort(np.abs(phis), kind="stable")
    points: list = [None] * len(phis)
    x0 = np.concatenate([base.state.q, [0.0]])
    start = {1: (x0, None), -1: (x0, None)}
    for k in sorted(order, key=lambda j: abs(phis[j])):
        sign = 1 if phis[k] >= 0 else -1
        try:
            p = roll_point(axle, data, s, arms, total, float(phis[k]), *start[sign],
                           split=split, lateral_force=lateral_force)  # fmt: skip
        except FoldError as exc:
            done = sum(x is not None for x in points)
            raise SimulationError(
                f"roll test failed after {done} of {len(phis)} roll angles: {exc}"
            ) from None
        points[k] = p
        start[sign] = (p.state.state.q, p.state.state.mu)
        if phis[k] == 0.0:
            start[-sign] = start[sign]
    return RollRun(axle, float(s), points, arms, total, split, float(lateral_force))
