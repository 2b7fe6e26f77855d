"""The axle's wheel-travel rig sweeps: parallel, opposite and single (docs/axle.md).

``parallel``: y_left = y_right = y; ``opposite``: y_left = y, y_right = -y (left up,
right down); ``single``: one side's y swept, the other held at its design height
(y = 0); all at a fixed rack travel s, from the design pose.  Every point
gives per side camber, toe, wheel centre and front-view instant centre, every
column ``pinsusp kc`` gives (:mod:`pinsusp.axle.side_kc`, the wheel rate
:mod:`pinsusp.axle.wheel_rate`), and the kinematic roll centre
(:mod:`pinsusp.axle.kinematics`); units SI in the arrays,
the JSON and the CSV, mm and degrees in the text.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from pinsusp.axle import bar_motion, side_kc, wheel_rate
from pinsusp.axle import kinematics as ak
from pinsusp.axle.compose import SIDES
from pinsusp.axle.force_rc import sweep_columns
from pinsusp.axle.model import Axle
from pinsusp.errors import InputError
from pinsusp.io import atomic_write
from pinsusp.limits import KC_MAX_POINTS

__all__ = [
    "TESTS",
    "AxleRun",
    "columns",
    "payload",
    "pose_columns",
    "run_test",
    "summary_text",
    "targets",
    "write_csv",
]

#: The wheel-travel tests: per test, (y_left, y_right) per unit of the swept travel y
#: (``single``: of the moving side; the other is held at y = 0).
TESTS = {"parallel": (1.0, 1.0), "opposite": (1.0, -1.0), "single": (1.0, 0.0)}


@dataclass(frozen=True)
class AxleRun:
    """One rig test.

    Attributes:
        axle: the axle.
        test: a key of :data:`TESTS`.
        s: the rack travel (m).
        poses: one :class:`~pinsusp.axle.kinematics.Pose` per point.
        side: the swept side (``left``; ``single`` may sweep the ``right``).
    """

    axle: Axle
    test: str
    s: float
    poses: list
    side: str = "left"


def targets(test: str, ys, s: float = 0.0, side: str = "left") -> list[tuple[float, float, float]]:
    """The (s, y_left, y_right) targets of a wheel-travel test over the swept travels ``ys``.

    Raises:
        InputError: an unknown test or side, or a ``right`` side for a test but ``single``.
    """
    if test not in TESTS:
        raise InputError(f"unknown axle test {test!r}; valid: {', '.join(TESTS)}, steer")
    if side not in SIDES or (side == "right" and test != "single"):
        raise InputError(f"side {side!r}: the swept side is 'left', or 'right' for --test single")
    kl, kr = TESTS[test]
    if side == "right":
        kl, kr = kr, kl
    return [(float(s), kl * float(y) + 0.0, kr * float(y) + 0.0) for y in ys]


def run_test(
    axle: Axle,
    test: str,
    travel=(-0.05, 0.05),
    steps: int = 21,
    s: float = 0.0,
    side: str = "left",
):
    """Sweep a wheel's travel (the left's, or ``side``'s for ``single``) over ``travel`` (m).

    Raises:
        InputError: an unknown test or side, a bad range or point count, s != 0
            without a rack.
        UnreachableError: a point cannot be reached on the assembly branch.
    """
    targets(test, (), s, side)  # checks the test and the side first
    lo, hi = (float(x) for x in travel)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"travel range must be MIN < MAX (m), got {lo!r} {hi!r}")
    if not 2 <= steps <= KC_MAX_POINTS:
        raise InputError(f"steps must be 2 to {KC_MAX_POINTS}, got {steps!r}")
    data = ak.create_data(axle)
    poses = ak.sweep(axle, data, targets(test, np.linspace(lo, hi, steps), s, side))
    return AxleRun(axle, test, float(s), poses, side)


def _val(x) -> float | None:
    return None if x is None else float(x)


def columns(run: AxleRun) -> dict[str, list[float | None]]:
    """Column name (SI units in the name) -> values per point; ``None``: at infinity.

    Also each side's wheel rate (:func:`pinsusp.axle.wheel_rate.wheel_rates`), the
    force-based roll centre and the jacking forces of 1000 N of lateral force
    split equally (:func:`pinsusp.axle.force_rc.sweep_columns`).  With an anti-roll bar
    also its twist, torque, motion ratio and drop-link ratios (:func:`pinsusp.axle.bar.columns`).
    """
    out = pose_columns(run.poses, run.axle.steering_unit)
    rates = wheel_rate.wheel_rates(run.axle, run.poses, run.s)
    for side, r in zip(SIDES, rates, strict=True):  # the rig's wheel rate (pinsusp kc's)
        out[side_kc.column_name(side, "wheel_rate")] = r
    out.update(sweep_columns(run.axle, ak.create_data(run.axle), run.poses, run.s))
    if run.axle.bar is not None:
        out.update(bar_motion.columns(run.axle, ak.create_data(run.axle), run.poses))
    return out


def pose_columns(poses, s_unit: str = "m") -> dict[str, list[float | None]]:
    """The per-side and roll-centre columns of solved poses (SI; ``None``: at infinity).

    ``s_unit``: the steering coordinate's unit in its column's name (``s_m``; ``s_rad``:
    the Pitman arm angle).
    """
    key = f"s_{s_unit or 'm'}"
    out: dict[str, list] = {key: [], "y_left_m": [], "y_right_m": []}
    for p in poses:
        out[key].append(p.target[0])
        out["y_left_m"].append(p.target[1])
        out["y_right_m"].append(p.target[2])
        for side, m in zip(SIDES, p.sides, strict=True):
            ic = (None, None) if m["instant_centre"] is None else m["instant_centre"]
            vals = {
                "camber_rad": m["camber"],
                "toe_rad": m["toe"],
                **{f"wheel_centre_{a}_m": m["wheel_centre"][i] for i, a in enumerate("xyz")},
                **{f"contact_{a}_m": m["contact"][i] for i, a in enumerate("xyz")},
                "instant_centre_y_m": ic[0],
                "instant_centre_z_m": ic[1],
            }
            for k, v in vals.items():
                out.setdefault(f"{side}_{k}", []).append(_val(v))
            for k, v in side_kc.columns_of(side, m, s_unit).items():  # the corner's K&C
                out.setdefault(k, []).append(v)
        rc = p.roll_centre
        for k, v in (("y", rc.y), ("z", rc.z), ("height", rc.height), ("lateral", rc.lateral)):
            out.setdefault(f"roll_centre_{k}_m", []).append(_val(v))
        out.setdefault("closure_residual_m", []).append(p.closure_residual)
    return out


def payload(run: AxleRun) -> dict:
    """The JSON object of a run."""
    a = run.axle
    return {
        "axle": a.name,
        "source": a.file.path,
        "test": run.test,
        "swept_side": run.side,
        "held_side": (
            {"left": "right", "right": "left"}[run.side] if run.test == "single" else None
        ),
        "rack_travel_m": run.s if a.steering_unit != "rad" else None,
        **({"pitman_arm_angle_rad": run.s} if a.steering_unit == "rad" else {}),
        "centreline_y_m": a.centreline_y,
        "wheelbase_m": a.file.wheelbase,
        "rack_ratio_m_per_rev": a.file.rack_ratio,
        "steering": "no rack"
        if a.rack_index is None
        else "Pitman arm + idler arm + centre link"
        if a.file.linkage is not None
        else f"rack line: {a.file.rack_line}",
        "frame": "ISO 8855 chassis frame, origin at the left corner's o1 (as pinsusp kc)",
        "conventions": (
            "camber + top outboard, toe + toe-in, on each side; roll_centre_height above the "
            "line through the two contact points; roll_centre_lateral from the centreline, + left; "
            "force_roll_centre: the point on the centreline about which 1000 N of lateral ground "
            "force (+y on the tyres, split equally, at the contact points) and the jacking forces "
            "it causes with the contact points held have no moment; <side>_jacking_force_N up on "
            "the wheel (docs/axle.md); the corner's K&C columns per side (<side>_caster_rad, "
            "..., as pinsusp kc) in the mirrored convention: the right side's are its mirror "
            "image's, a left-hand corner's (KPI + top inboard, scrub radius + kingpin inboard "
            "of C, half-track change + outboard, on both sides) but <side>_steer_rad and "
            "<side>_steering_ratio_rad_per_m (_rad_per_rad with a Pitman arm), ISO (+ left) on "
            "both; changes from the design pose"
        ),
        "kingpin": side_kc.side_constants(a)[0].kingpin_source.label,
        "absent": side_kc.absent(a),
        "columns": columns(run),
        "anti_roll_bar": _bar_payload(a),
        "roll_centre_notes": [
            f"y_left = {p.target[1]!r} m: {p.roll_centre.reason}"
            for p in run.poses
            if p.roll_centre.reason
        ],
    }


def _bar_payload(a: Axle) -> dict | None:
    """The bar's rate and the conventions of its columns, or ``None``: no bar."""
    if a.bar is None:
        return None
    return {
        "rate_nm_per_rad": a.bar.rate,
        "attach": a.bar.attach,
        "drop_link_mass_kg": a.bar.drop_link_mass,
        "conventions": (
            "bar_twist_rad = theta_L - theta_R about the bar axis (right mount to left), "
            "bar_torque_nm = rate x twist; bar_motion_ratio_rad_per_m = d twist / "
            "d (y_left - y_right) at the mean height held; <side>_drop_link_ratio = d "
            "(link end along the drop link) / d y of that side"
        ),
    }


def write_csv(run: AxleRun, path) -> object:
    """Write the run's columns as CSV (SI units; an empty field: at infinity)."""
    cols = columns(run)

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["test", *cols])
        for k in range(len(run.poses)):
            w.writerow([run.test, *("" if c[k] is None else repr(c[k]) for c in cols.values())])

    return atomic_write(path, write)


def _mm(x) -> str:
    return "   at inf" if x is None else f"{1e3 * x:9.2f}"


def summary_text(run: AxleRun, rows: int = 11) -> str:
    """A table of the run (mm and degrees), at most ``rows`` rows."""
    a = run.axle
    what = run.test
    if run.test == "single":
        held = {"left": "right", "right": "left"}[run.side]
        what = f"single ({run.side} moving, {held} held at y = 0)"
    head = (
        f"{a.name}: {what} wheel travel at "
        + (
            f"Pitman arm angle s = {run.s:g} rad "
            if a.steering_unit == "rad"
            else f"s = {1e3 * run.s:g} mm "
        )
        + f"(centreline y = {1e3 * a.centreline_y:.1f} mm from the left o1)"
    )
    cols = ("y_L mm", "y_R mm", "camb_L deg", "camb_R deg", "toe_L deg", "toe_R deg",
            "wc_y_L mm", "wc_y_R mm", "RC h mm", "RC lat mm")  # fmt: skip
    if a.bar is not None:
        bar = bar_motion.columns(a, ak.create_data(a), run.poses)
        cols += ("twist deg", "T_bar N m")
    lines = [head, "  ".join(f"{c:>10}" for c in cols)]
    idx = np.unique(np.linspace(0, len(run.poses) - 1, min(rows, len(run.poses))).round())
    for i in idx.astype(int):
        p = run.poses[i]
        left, right = p.sides
        rc = p.roll_centre
        vals = [
            f"{1e3 * p.target[1]:10.2f}", f"{1e3 * p.target[2]:10.2f}",
            f"{math.degrees(left['camber']):10.4f}", f"{math.degrees(right['camber']):10.4f}",
            f"{math.degrees(left['toe']):10.4f}", f"{math.degrees(right['toe']):10.4f}",
            f"{1e3 * left['wheel_centre'][1]:10.2f}", f"{1e3 * right['wheel_centre'][1]:10.2f}",
            f" {_mm(rc.height)}", f" {_mm(rc.lateral)}",
        ]  # fmt: skip
        if a.bar is not None:
            vals += [f"{math.degrees(bar['bar_twist_rad'][i]):10.4f}",
                     f"{bar['bar_torque_nm'][i]:10.2f}"]  # fmt: skip
        lines.append("  ".join(vals))
    lines.append(
        "  camber + top outboard, toe + toe-in (each side); RC: kinematic roll centre, height "
        "above the line through the contact points, lateral from the centreline (+ left)"
    )
    return "\n".join(lines)
