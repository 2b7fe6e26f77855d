"""The steering test's outputs: columns, JSON object, CSV and text (docs/axle.md).

SI units in the columns, the JSON and the CSV (names carry the unit); mm and
degrees in the text.  An item the axle file cannot give (no wheelbase, no rack
ratio) is absent from the columns and listed under ``absent`` with the reason; a
point without a turn (straight ahead) has ``null`` (JSON) or an empty field (CSV)
in the turn columns and a note.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from pinsusp.axle.rig import pose_columns
from pinsusp.axle.steer import STRAIGHT, TRACKS, SteerRun
from pinsusp.io import atomic_write

__all__ = ["FORMULAS", "columns", "payload", "summary_text", "write_csv"]

#: The definitions every steering output states.
FORMULAS = {
    "steer_angle": (
        "road-wheel steer angle delta: the wheel heading's angle about +z from its heading "
        "at s = 0 (ISO 8855: positive to the left), wheels at their design heights"
    ),
    "turn": (
        "left turn when (delta_L + delta_R) / 2 > 0 (inner wheel: left), right turn when < 0; "
        f"|mean| < {STRAIGHT:g} rad: straight ahead; delta_i, delta_o: inner and outer angles "
        "into the turn (positive)"
    ),
    "toe_out_on_turns": "delta_i - delta_o",
    "ackermann_ideal": "cot(delta_o) - cot(delta_i,ideal) = T / L (T: ackermann_track)",
    "ackermann_percent": (
        "100 (delta_i - delta_o) / (delta_i,ideal - delta_o): 100 % ideal Ackermann, "
        "0 % parallel steer, negative anti-Ackermann"
    ),
    "turning_circle": (
        "kerb-to-kerb diameter D = 2 (L + dx_o) / sin(delta_o): the outer front wheel's "
        "contact point about the turning centre on the rear axle line, L behind the design "
        "contact points; dx_o the outer contact point's forward displacement from design; "
        "wall-to-wall (body overhang) not computed"
    ),
    "hand_wheel_angle": (
        "theta = sigma 360 deg s / rack_ratio, sigma = +-1 so that theta > 0 steers left"
    ),
    "steering_ratio": (
        "theta / delta_mean per point; at the centre the slope "
        "(360 deg / rack_ratio) / |d delta_mean / ds| (analytic rack tangent)"
    ),
}


def columns(run: SteerRun) -> dict[str, list]:
    """Column name (SI units in the name) -> values per point; absent items left out."""
    out = pose_columns(run.poses, run.axle.steering_unit)
    out["left_steer_rad"] = [float(d) for d in run.delta[:, 0]]
    out["right_steer_rad"] = [float(d) for d in run.delta[:, 1]]
    out["mean_steer_rad"] = [float(d) for d in run.delta.mean(axis=1)]
    per = _per(run)
    for side in ("left", "right"):
        out[f"{side}_steer_rate_rad_per_{per}"] = [
            p.sides[0 if side == "left" else 1]["steer_rate"] for p in run.poses
        ]
    if run.hand_wheel is not None:
        out["hand_wheel_angle_rad"] = [float(t) for t in run.hand_wheel]
        out["steering_ratio"] = [
            None if t.inner_side is None else float(th / m)
            for t, th, m in zip(run.turns, run.hand_wheel, run.delta.mean(axis=1), strict=True)
        ]
    turns = run.turns
    out["inner_side"] = [t.inner_side for t in turns]
    out["inner_steer_rad"] = [t.inner for t in turns]
    out["outer_steer_rad"] = [t.outer for t in turns]
    out["toe_out_on_turns_rad"] = [t.toe_out for t in turns]
    if "ackermann" not in run.absent:
        out["ackermann_inner_ideal_rad"] = [t.inner_ideal for t in turns]
        out["ackermann_percent"] = [t.ackermann for t in turns]
        out["turning_circle_kerb_to_kerb_m"] = [t.turning_circle for t in turns]
    return out


def payload(run: SteerRun) -> dict:
    """The JSON object of a steering test."""
    a = run.axle
    return {
        "axle": a.name,
        "source": a.file.path,
        "test": "steer",
        "centreline_y_m": a.centreline_y,
        "wheelbase_m": a.file.wheelbase,
        "rack_ratio_m_per_rev": a.file.rack_ratio,
        **_steering(a),
        "frame": "ISO 8855 chassis frame, origin at the left corner's o1 (as pinsusp kc)",
        "wheel_travel": "both wheels at their design heights (y_left = y_right = 0)",
        "kingpin": run.kingpin,
        "ackermann_track": {
            "definition": run.track_choice,
            "meaning": TRACKS[run.track_choice],
            "track_m": run.track,
            "kingpin_ground_track_m": run.tracks["kingpin"],
            "contact_track_m": run.tracks["contact"],
        },
        "hand_wheel_sign": run.hand_wheel_sign,
        f"mean_steer_rate_at_centre_rad_per_{_per(run)}": run.centre_rate[0],
        f"left_steer_rate_at_centre_rad_per_{_per(run)}": run.centre_rate[1],
        f"right_steer_rate_at_centre_rad_per_{_per(run)}": run.centre_rate[2],
        "steering_ratio_at_centre": run.steering_ratio_at_centre,
        "formulas": FORMULAS,
        "absent": run.absent,
        "columns": columns(run),
        "turn_notes": sorted({t.note for t in run.turns if t.note}),
    }


def _per(run: SteerRun) -> str:
    """The steering coordinate's unit in column names: ``m`` (rack) or ``rad`` (Pitman arm)."""
    return run.axle.steering_unit


def _steering(a) -> dict:
    """The payload's steering items: the rack line, or the Pitman linkage and its box ratio."""
    if a.file.linkage is None:
        return {"steering": f"rack line: {a.file.rack_line}"}
    return {
        "steering": "Pitman arm (driven, left) + idler arm (right) + centre link; s is the "
        "Pitman arm angle (rad)",
        "steering_input": a.steering_input,
        "steering_unit": a.steering_unit,
        "box_ratio": a.file.linkage.box_ratio,
    }


def write_csv(run: SteerRun, path) -> object:
    """Write the test's columns as CSV (SI units; an empty field: absent at that point)."""
    cols = columns(run)

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["test", *cols])
        for k in range(len(run.poses)):
            w.writerow(["steer", *("" if c[k] is None else _csv(c[k]) for c in cols.values())])

    return atomic_write(path, write)


def _csv(v) -> str:
    return v if isinstance(v, str) else repr(float(v))


def _rate_text(run: SteerRun, rate: float) -> str:
    """A steer rate in display units: deg/mm (rack), deg/deg (Pitman arm: rad/rad)."""
    if run.axle.steering_unit == "rad":
        return f"{rate:.4f} deg/deg"
    return f"{math.degrees(rate) / 1e3:.4f} deg/mm"


def _deg(x, width: int = 9) -> str:
    return f"{'-':>{width}}" if x is None else f"{math.degrees(x):{width}.3f}"


def summary_text(run: SteerRun, rows: int = 11) -> str:
    """A table of the steering test (mm and degrees), at most ``rows`` rows."""
    a = run.axle
    ratio = run.steering_ratio_at_centre
    head = [
        f"{a.name}: steering test at the design heights ({len(run.poses)} points), "
        f"kingpin: {run.kingpin}",
        f"  Ackermann track T = {1e3 * run.track:.1f} mm ({run.track_choice}: "
        f"{TRACKS[run.track_choice]}); wheelbase L = "
        + ("absent" if a.file.wheelbase is None else f"{1e3 * a.file.wheelbase:.0f} mm"),
        "  steering ratio at centre: "
        + (f"{ratio:.3f}" if ratio is not None else f"absent ({run.absent['steering_ratio']})")
        + f"; d delta_mean/ds = {_rate_text(run, run.centre_rate[0])}",
        "  per side d delta/ds: left "
        + f"{_rate_text(run, run.centre_rate[1])}, right {_rate_text(run, run.centre_rate[2])}",
    ]
    angle = run.axle.steering_unit == "rad"
    cols = [
        "s deg" if angle else "s mm",
        "hw deg",
        "dL deg",
        "dR deg",
        "inner",
        "TOOT deg",
        "Ack %",
        "D m",
    ]
    lines = [*head, "  ".join(f"{c:>9}" for c in cols)]
    idx = np.unique(np.linspace(0, len(run.poses) - 1, min(rows, len(run.poses))).round())
    for i in idx.astype(int):
        t = run.turns[i]
        hw = None if run.hand_wheel is None else run.hand_wheel[i]
        vals = [
            f"{(math.degrees(1.0) if angle else 1e3) * run.poses[i].target[0]:9.2f}",
            _deg(hw, 9),
            _deg(run.delta[i, 0]), _deg(run.delta[i, 1]), f"{t.inner_side or '-':>9}",
            _deg(t.toe_out),
            f"{'-':>9}" if t.ackermann is None else f"{t.ackermann:9.2f}",
            f"{'-':>9}" if t.turning_circle is None else f"{t.turning_circle:9.3f}",
        ]  # fmt: skip
        lines.append("  ".join(vals))
    lines.append(
        "  d: steer angle (+ left) from s = 0; TOOT: toe-out on turns delta_i - delta_o; "
        "Ack % = 100 (delta_i - delta_o)/(delta_i,ideal - delta_o); D: kerb-to-kerb diameter"
    )
    lines += [f"  absent: {k}: {v}" for k, v in run.absent.items()]
    return "\n".join(lines)
