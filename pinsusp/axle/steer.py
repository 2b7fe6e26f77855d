"""The axle's steering test: rack (or hand-wheel) sweep at the design heights (docs/axle.md).

Both wheels are held at their design heights (y_left = y_right = 0) while the
rack travels; per point and side the road-wheel steer angle delta (the wheel
heading's angle about +z from its heading at s = 0, ISO 8855: positive to the
left), and for the axle:

- the turn: left when the mean angle (delta_L + delta_R) / 2 is positive (the
  inner wheel is then the left), right when negative; |mean| < :data:`STRAIGHT`
  is straight ahead (no turn items at that point).  Inner and outer angles
  delta_i, delta_o are magnitudes (positive into the turn);
- toe-out on turns delta_i - delta_o;
- the ideal (Ackermann) inner angle for the outer angle delta_o, wheelbase L and
  track T: cot(delta_o) - cot(delta_i,ideal) = T / L; T is the lateral distance
  between the two kingpin axes' ground points at the design pose (default,
  ``track="kingpin"``: the steering pivots) or between the design contact points
  (``track="contact"``);
- Ackermann % = 100 (delta_i - delta_o) / (delta_i,ideal - delta_o): 100 % is
  ideal Ackermann, 0 % parallel steer, negative anti-Ackermann;
- the kerb-to-kerb turning circle (diameter) D = 2 (L + dx_o) / sin(delta_o):
  the path of the outer front wheel's contact point about the turning centre on
  the rear axle line (L behind the design contact points; the outer wheel rolls
  without slip: its contact point's perpendicular to its heading meets that
  line), dx_o the outer contact point's forward displacement from its design
  position (so D = 2 L / sin(delta_o) for a contact point on a vertical kingpin);
- the hand-wheel angle theta = sigma 360 deg s / rack_ratio (sigma = +-1 so that
  a positive hand-wheel angle steers left: the sign of d delta_mean / ds at s = 0)
  and the overall steering ratio theta / delta_mean; at the centre the ratio is
  the slope (360 deg / rack_ratio) / |d delta_mean / ds| (analytic: the rack
  tangent of the closure system).

Without ``wheelbase`` the Ackermann %, ideal inner angle and turning circle are
absent with the reason; without ``rack_ratio`` the hand-wheel angle and the
steering ratios likewise; an axle without a rack has no steering test (one
:class:`~pinsusp.errors.InputError`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from pinsusp.axle import kinematics as ak
from pinsusp.axle.model import Axle
from pinsusp.corner.topologies import topology
from pinsusp.errors import InputError
from pinsusp.limits import KC_MAX_POINTS

__all__ = [
    "STRAIGHT",
    "TRACKS",
    "SteerRun",
    "TurnPoint",
    "ackermann_percent",
    "ideal_inner_angle",
    "kingpin_ground_points",
    "run_steer",
    "turn_point",
]

#: |mean road-wheel angle| below which a point is straight ahead (rad): no turn items.
STRAIGHT = 1e-4

#: The Ackermann track choices and what each means (every output names it).
TRACKS = {
    "kingpin": "between the kingpin axes' ground points at the design pose (the steering pivots)",
    "contact": "between the design contact points",
}

#: Why an item is absent (the axle file lacks what it needs).
NO_WHEELBASE = "no wheelbase in the axle file (add wheelbase = L in m)"
NO_RACK_RATIO = "no [steering] rack_ratio in the axle file (m of rack per hand-wheel revolution)"
NO_BOX_RATIO = "no [steering] box_ratio in the axle file (hand-wheel angle per Pitman arm angle)"


def no_ratio(axle: Axle) -> str:
    """Why the hand-wheel items are absent: the ratio the axle's steering lacks."""
    return NO_BOX_RATIO if axle.file.linkage is not None else NO_RACK_RATIO


def ideal_inner_angle(outer: float, track: float, wheelbase: float) -> float:
    """The Ackermann inner angle: cot(outer) - cot(inner) = track / wheelbase (rad).

    Written as atan2(tan(outer), 1 - (T / L) tan(outer)) for 0 < outer < pi / 2, so it
    passes 90 deg smoothly when the ideal inner wheel turns past the lateral.
    """
    t = math.tan(outer)
    return math.atan2(t, 1.0 - track / wheelbase * t)


def ackermann_percent(inner: float, outer: float, track: float, wheelbase: float) -> float:
    """100 (inner - outer) / (inner_ideal - outer): 100 % ideal Ackermann, 0 % parallel."""
    return 100.0 * (inner - outer) / (ideal_inner_angle(outer, track, wheelbase) - outer)


@dataclass(frozen=True)
class TurnPoint:
    """The axle's turn items at one point (angles rad, lengths m; ``None``: absent here).

    Attributes:
        inner_side: ``left`` / ``right``, or ``None``: straight ahead.
        inner: the inner wheel's angle into the turn (rad).
        outer: the outer wheel's angle into the turn (rad).
        toe_out: inner - outer (rad).
        inner_ideal: the Ackermann inner angle for ``outer`` (needs L).
        ackermann: Ackermann % (needs L).
        turning_circle: kerb-to-kerb diameter (needs L).
        note: why the items are absent at this point (``""``).
    """

    inner_side: str | None = None
    inner: float | None = None
    outer: float | None = None
    toe_out: float | None = None
    inner_ideal: float | None = None
    ackermann: float | None = None
    turning_circle: float | None = None
    note: str = ""


def turn_point(
    delta_left: float,
    delta_right: float,
    outer_dx: tuple[float, float],
    track: float,
    wheelbase: float | None,
) -> TurnPoint:
    """The turn items of one pair of road-wheel angles (module docstring).

    Args:
        delta_left: the left wheel's steer angle (rad, + left).
        delta_right: the right wheel's.
        outer_dx: (left, right) contact points' forward displacement from design (m).
        track: the Ackermann track T (m).
        wheelbase: L (m), or ``None``: no Ackermann % or turning circle.
    """
    mean = 0.5 * (delta_left + delta_right)
    if not abs(mean) >= STRAIGHT:
        return TurnPoint(note=f"straight ahead (|mean steer| < {STRAIGHT:g} rad): no turn")
    if mean > 0.0:
        side, inner, outer, dx = "left", delta_left, delta_right, outer_dx[1]
    else:
        side, inner, outer, dx = "right", -delta_right, -delta_left, outer_dx[0]
    if wheelbase is None:
        return TurnPoint(side, inner, outer, inner - outer)
    if not 0.0 < outer < 0.5 * math.pi:
        return TurnPoint(
            side, inner, outer, inner - outer,
            note=f"the outer wheel is not steered into the turn ({outer!r} rad): no Ackermann",
        )  # fmt: skip
    ideal = ideal_inner_angle(outer, track, wheelbase)
    return TurnPoint(
        side, inner, outer, inner - outer, ideal,
        100.0 * (inner - outer) / (ideal - outer),
        2.0 * (wheelbase + dx) / math.sin(outer),
    )  # fmt: skip


def kingpin_ground_points(axle: Axle, data, centre: ak.Pose) -> tuple[np.ndarray, str]:
    """Each side's kingpin axis met with the ground plane through its contact point (world, m).

    Physical kingpin (the description's ``kingpin_top``): the line p1 - top;
    virtual: the wheel carrier's screw axis under rack travel at the design
    heights (as ``pinsusp kc``).  Returns the 2 x 3 points and the kingpin's label.

    Raises:
        InputError: the axis is horizontal, or the carrier does not rotate with the rack.
    """
    model, pd = axle.model, data.pin
    pin.framesForwardKinematics(model, pd, centre.q)
    out = []
    label = ""
    for side, m in zip(axle.sides, centre.sides, strict=True):
        top = topology(side.corner.kind).kingpin_top
        if top:
            p = pd.oMf[axle.frames[f"{side.name}_p1"]].translation.copy()
            k = pd.oMf[axle.frames[f"{side.name}_{top}"]].translation - p
            label = f"physical p1–{top}"
        else:  # the screw axis of the twist (w, v at W): along w through W + w x v / |w|^2
            v, w = m["steer_twist"][:3], m["steer_twist"][3:]
            ww = float(w @ w)
            if not ww > 1e-18:  # |w| > 1e-9 rad/m, as pinsusp.analysis.kingpin.MIN_RATE
                raise InputError(f"{axle.name}: the {side.name} wheel does not steer with the rack")
            k, p = w, m["wheel_centre"] + np.cross(w, v) / ww
            label = "virtual (ISA under rack travel)"
        if not abs(k[2]) > 1e-9 * np.linalg.norm(k):
            raise InputError(f"{axle.name}: the {side.name} kingpin is horizontal: no ground point")
        out.append(p + k * ((m["contact"][2] - p[2]) / k[2]))
    return np.array(out), label


@dataclass(frozen=True)
class SteerRun:
    """One steering test.

    Attributes:
        axle: the axle.
        poses: one :class:`~pinsusp.axle.kinematics.Pose` per point (y_L = y_R = 0).
        centre: the design pose (s = 0).
        delta: N x 2 road-wheel steer angles (left, right; rad, + left, from s = 0).
        turns: one :class:`TurnPoint` per point.
        track_choice: a key of :data:`TRACKS`.
        track: the Ackermann track T (m).
        tracks: {"kingpin": m, "contact": m}.
        kingpin: the kingpin's label.
        hand_wheel_sign: sigma (module docstring).
        centre_rate: d delta_mean / ds at s = 0 (rad/m), and per side.
        hand_wheel: N hand-wheel angles (rad), or ``None``: no rack ratio.
        absent: item -> why it is absent.
    """

    axle: Axle
    poses: list
    centre: ak.Pose
    delta: np.ndarray
    turns: list
    track_choice: str
    track: float
    tracks: dict
    kingpin: str
    hand_wheel_sign: float
    centre_rate: tuple[float, float, float]
    hand_wheel: np.ndarray | None
    absent: dict = field(default_factory=dict)

    @property
    def steering_ratio_at_centre(self) -> float | None:
        """(d theta / ds) / |d delta_mean / ds| at s = 0, or ``None``: no ratio.

        d theta / ds: 360 deg / rack_ratio (a rack), box_ratio (the Pitman linkage).
        """
        r = self.axle.hand_wheel_per_unit
        return None if r is None else r / abs(self.centre_rate[0])


def _rack_points(axle, rack, hand_wheel, steps, sign) -> tuple[np.ndarray, np.ndarray | None]:
    """The rack travels (m) of the sweep and the hand-wheel angles (rad) if there is a ratio."""
    if not 2 <= steps <= KC_MAX_POINTS:
        raise InputError(f"steps must be 2 to {KC_MAX_POINTS}, got {steps!r}")
    ratio = axle.hand_wheel_per_unit  # hand-wheel rad per unit of s
    rng = hand_wheel if hand_wheel is not None else rack
    lo, hi = (float(x) for x in rng)
    unit = axle.steering_unit
    what = "hand-wheel range (deg)" if hand_wheel is not None else f"steering range ({unit})"
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{what} must be MIN < MAX, got {lo!r} {hi!r}")
    if hand_wheel is not None:
        if ratio is None:
            raise InputError(f"{axle.name}: a hand-wheel range needs {no_ratio(axle)[3:]}")
        theta = np.radians(np.linspace(lo, hi, steps))
        return sign * theta / ratio, theta
    s = np.linspace(lo, hi, steps)
    return s, None if ratio is None else sign * ratio * s + 0.0


def run_steer(
    axle: Axle,
    rack=None,
    steps: int = 21,
    *,
    hand_wheel=None,
    track: str = "kingpin",
    tol: float = 1e-12,
) -> SteerRun:
    """Sweep the rack over ``rack`` (m), or the hand wheel over ``hand_wheel`` (deg).

    With the Pitman-and-idler linkage the steering coordinate is the Pitman arm angle:
    ``rack`` is its range in rad (``None``: the linkage's default range, else +-0.05 m).

    ``tol``: Newton's residual tolerance (m) of every solve.

    Raises:
        InputError: no rack, a bad range, point count or track choice, a hand-wheel
            range without a rack ratio, a rack that does not steer at the centre.
        UnreachableError: a point cannot be reached on the assembly branch.
    """
    if axle.rack_index is None:
        raise InputError(f"{axle.name} has no steering (no rack): no steering test")
    if rack is None:
        rack = axle.topology.steering_range or (-0.05, 0.05)
    if track not in TRACKS:
        raise InputError(f"track must be one of {', '.join(TRACKS)}, got {track!r}")
    data = ak.create_data(axle)
    (centre,) = ak.sweep(axle, data, [(0.0, 0.0, 0.0)], tol=tol)
    rates = [m["steer_rate"] for m in centre.sides]
    mean_rate = 0.5 * (rates[0] + rates[1])
    if not abs(mean_rate) > 1e-6:
        raise InputError(
            f"{axle.name}: the {axle.steering_input} does not steer the wheels at the centre"
        )
    sign = 1.0 if mean_rate > 0.0 else -1.0
    s, theta = _rack_points(axle, rack, hand_wheel, steps, sign)
    poses = ak.sweep(axle, data, [(float(x), 0.0, 0.0) for x in s], centre.q, tol=tol)
    ref = np.array([m["steer"] for m in centre.sides])
    delta = np.array([[m["steer"] for m in p.sides] for p in poses]) - ref
    kp, label = kingpin_ground_points(axle, data, centre)
    c0 = np.array([m["contact"] for m in centre.sides])
    tracks = {
        "kingpin": float(abs(kp[0, 1] - kp[1, 1])),
        "contact": float(abs(c0[0, 1] - c0[1, 1])),
    }
    wb = axle.file.wheelbase
    turns = []
    for p, d in zip(poses, delta, strict=True):
        dx = tuple(float(m["contact"][0] - c[0]) for m, c in zip(p.sides, c0, strict=True))
        turns.append(turn_point(d[0], d[1], dx, tracks[track], wb))
    absent = {}
    if wb is None:
        absent.update({k: NO_WHEELBASE for k in ("ackermann", "turning_circle")})
    if axle.hand_wheel_per_unit is None:
        absent.update({k: no_ratio(axle) for k in ("hand_wheel_angle", "steering_ratio")})
    return SteerRun(
        axle, poses, centre, delta, turns, track, tracks[track], tracks, label, sign,
        (mean_rate, rates[0], rates[1]), theta, absent,
    )  # fmt: skip
