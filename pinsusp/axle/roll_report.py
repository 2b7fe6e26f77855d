"""Outputs of the axle's roll test: columns, JSON object, CSV and text (docs/axle.md)."""

from __future__ import annotations

import csv
import math

from pinsusp.axle import bar_motion, side_kc
from pinsusp.axle import kinematics as ak
from pinsusp.axle.compose import SIDES
from pinsusp.axle.roll import RollRun
from pinsusp.io import atomic_write

__all__ = ["columns", "payload", "summary_text", "write_csv"]

_PER_DEG = math.pi / 180.0

CONVENTIONS = {
    "frame": "ISO 8855 chassis frame, origin at the left corner's o1 (as pinsusp kc); the "
    "chassis is fixed and the ground rolls under it",
    "roll_angle": "body roll phi about +x (ISO), positive with the left side up; the ground "
    "under each tyre at g = h - a tan(phi), a its design contact point's lateral offset from "
    "the centreline (+ left), h the heave solved so that the vertical tyre forces sum to "
    "their total at phi = 0",
    "tyre_model": "the corners' vertical tyre springs (chassis z) at the contact point p8 "
    "against the ground height under it; bilateral",
    "angles": "camber (+ top outboard) and toe (+ toe-in) of each wheel relative to the "
    "ground (the spin axis in the ground's axes); roll camber and roll steer: their rates per "
    "unit body roll (deg/deg), steer + to the left",
    "travel": "y: the contact point's height above its travel reference, relative to the body",
    "track": "the contact points' distance along the ground; change from the design track",
    "corner_columns": "<side>_caster_rad ... <side>_steering_ratio_rad_per_m (_rad_per_rad with "
    "a Pitman arm): the corner's "
    "K&C columns (as pinsusp kc) relative to the body, in the mirrored convention (the right "
    "side's are its mirror image's), <side>_steer_rad ISO (+ left) on both sides; changes "
    "from the design pose (docs/axle.md)",
    "roll_centre": "kinematic: front-view lines from each contact point through its instant "
    "centre; force-based: the point on the centreline about which the ground's lateral forces "
    "(split as lateral_split) and the jacking forces they cause with the contact points held "
    "(no suspension roll) have no moment; heights above the line through the contact points",
    "jacking_force": "the vertical force change on each wheel (up +) from the lateral force "
    "lateral_force_N (+y on the tyres) with no suspension roll",
    "roll_stiffness": "N m/deg: total = dM/dphi of the solved roll (tyres in series, heave "
    "solved); each element group with rigid tyres = d2V/dphi2 along the kinematic roll path; "
    "suspension = their sum; tyres = d2V_tyres/dphi2 with the axle held; series = "
    "1/(1/suspension + 1/tyres)",
}


def columns(run: RollRun) -> dict[str, list[float | None]]:
    """Column name (units in the name) -> values per roll angle."""
    out: dict[str, list] = {}

    def put(name, v):
        out.setdefault(name, []).append(None if v is None else float(v))

    for p in run.points:
        put("roll_angle_rad", p.phi)
        put("heave_m", p.state.heave)
        rc, fr = p.pose.roll_centre, p.force_rc
        for i, side in enumerate(SIDES):
            m = p.pose.sides[i]
            put(f"{side}_tyre_force_N", p.state.tyre_forces[i])
            put(f"{side}_spring_force_N", p.state.spring_forces[i])
            put(f"{side}_spring_length_m", p.state.spring_lengths[i])
            put(f"{side}_travel_m", p.pose.target[1 + i])
            put(f"{side}_camber_ground_rad", p.camber_ground[i])
            put(f"{side}_toe_ground_rad", p.toe_ground[i])
            put(f"{side}_roll_camber_deg_per_deg", p.roll_camber[i])
            put(f"{side}_roll_steer_deg_per_deg", p.roll_steer[i])
            put(f"{side}_contact_y_m", m["contact"][1])
            put(f"{side}_contact_z_m", m["contact"][2])
            put(f"{side}_lateral_force_N", fr.lateral_forces[i])
            put(f"{side}_jacking_force_N", fr.jacking[i])
            for k, v in side_kc.columns_of(side, m, run.axle.steering_unit).items():
                if len(out.get(k, ())) < len(out["roll_angle_rad"]):  # not one of the above
                    put(k, v)
        put("net_jacking_force_N", fr.net_jacking)
        put("track_m", p.track)
        put("track_change_m", p.track - _design_track(run))
        for k, v in (("y", rc.y), ("z", rc.z), ("height", rc.height), ("lateral", rc.lateral)):
            put(f"roll_centre_{k}_m", v)
        for k, v in (("y", fr.y), ("z", fr.z), ("height", fr.height), ("lateral", fr.lateral)):
            put(f"force_roll_centre_{k}_m", v)
        for name, k in p.stiffness.items():
            put(f"roll_stiffness_{name}_Nm_per_deg", k * _PER_DEG)
    if run.axle.bar is not None:  # its twist, torque and motion ratios at each solved pose
        out.update(_bar_columns(run))
    return out


def _bar_columns(run: RollRun) -> dict[str, list[float]]:
    """The bar's rig columns at each roll angle and its share of the suspension's stiffness."""
    poses = [p.pose for p in run.points]
    out = bar_motion.columns(run.axle, ak.create_data(run.axle), poses)
    out["bar_roll_stiffness_share_percent"] = [
        100.0 * p.stiffness["bar"] / p.stiffness["suspension"] for p in run.points
    ]
    return out


def _design_track(run: RollRun) -> float:
    return float(run.arms[0] - run.arms[1])


def payload(run: RollRun) -> dict:
    """The JSON object of a roll test."""
    a = run.axle
    return {
        "axle": a.name,
        "source": a.file.path,
        "test": "roll",
        **{("pitman_arm_angle_rad" if a.steering_unit == "rad" else "rack_travel_m"): run.s},
        "centreline_y_m": a.centreline_y,
        "design_track_m": _design_track(run),
        "total_vertical_force_N": run.total_force,
        "lateral_force_N": run.lateral_force,
        "lateral_split": run.points[0].force_rc.split,
        "conventions": CONVENTIONS,
        "kingpin": side_kc.side_constants(a)[0].kingpin_source.label,
        "absent": side_kc.absent(a),
        "columns": columns(run),
        "roll_centre_notes": [
            f"phi = {math.degrees(p.phi):.6g} deg: {p.pose.roll_centre.reason}"
            for p in run.points
            if p.pose.roll_centre.reason
        ],
    }


def write_csv(run: RollRun, path) -> object:
    """Write the roll test's columns as CSV (units in the names; an empty field: at infinity)."""
    cols = columns(run)

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["test", *cols])
        for k in range(len(run.points)):
            w.writerow(["roll", *("" if c[k] is None else repr(c[k]) for c in cols.values())])

    return atomic_write(path, write)


def _mm(x) -> str:
    return "   at inf" if x is None else f"{1e3 * x:9.2f}"


def summary_text(run: RollRun) -> str:
    """A table of the roll test (deg, N, mm, N m/deg)."""
    a = run.axle
    lines = [
        f"{a.name}: roll test at s = {1e3 * run.s:g} mm, total vertical tyre force held at "
        f"{run.total_force:.1f} N (design track {1e3 * _design_track(run):.1f} mm); lateral "
        f"force {run.lateral_force:g} N split by {run.points[0].force_rc.split}",
    ]
    cols = ("phi deg", "Fz_L N", "Fz_R N", "y_L mm", "y_R mm", "camb_L", "camb_R",
            "RCk h mm", "RCf h mm", "jack N", "K_spr", "K_tyre", "K_tot")  # fmt: skip
    bar = _bar_columns(run) if a.bar is not None else None
    if bar is not None:
        cols += ("T_bar N m", "MR rad/m", "K_bar", "bar %")
    lines.append("  ".join(f"{c:>9}" for c in cols))
    for i, p in enumerate(run.points):
        k = {n: v * _PER_DEG for n, v in p.stiffness.items()}
        vals = [
            f"{math.degrees(p.phi):9.3f}", f"{p.state.tyre_forces[0]:9.1f}",
            f"{p.state.tyre_forces[1]:9.1f}", f"{1e3 * p.pose.target[1]:9.2f}",
            f"{1e3 * p.pose.target[2]:9.2f}", f"{math.degrees(p.camber_ground[0]):9.4f}",
            f"{math.degrees(p.camber_ground[1]):9.4f}", _mm(p.pose.roll_centre.height),
            _mm(p.force_rc.height), f"{p.force_rc.net_jacking:9.2f}",
            f"{k.get('springs', 0.0):9.1f}", f"{k['tyres']:9.1f}", f"{k['total']:9.1f}",
        ]  # fmt: skip
        if bar is not None:
            vals += [
                f"{bar['bar_torque_nm'][i]:9.2f}",
                f"{bar['bar_motion_ratio_rad_per_m'][i]:9.4f}",
                f"{k['bar']:9.1f}",
                f"{bar['bar_roll_stiffness_share_percent'][i]:9.2f}",
            ]
        lines.append("  ".join(vals))
    p0 = min(run.points, key=lambda p: abs(p.phi))
    k0 = {n: v * _PER_DEG for n, v in p0.stiffness.items()}
    lines.append(
        f"  at phi = {math.degrees(p0.phi):g} deg: roll stiffness (N m/deg) "
        + ", ".join(f"{n} {v:.1f}" for n, v in k0.items())
        + f"; roll camber L/R {p0.roll_camber[0]:.4f}/{p0.roll_camber[1]:.4f} deg/deg, "
        f"roll steer L/R {p0.roll_steer[0]:.4f}/{p0.roll_steer[1]:.4f} deg/deg"
    )
    lines.append(
        "  camber (+ top outboard) relative to the ground; y: contact point travel relative to "
        "the body; RCk/RCf: kinematic / force-based roll centre height above the contact-point "
        "line; jack: net jacking force; K: roll stiffness N m/deg (springs with rigid tyres, "
        "tyres, total with tyres in series)"
        + (
            "; T_bar: the bar's torque (on the right half about +u), MR: its motion ratio "
            "d twist / d (y_L - y_R), K_bar: the bar's roll stiffness (with its mounts), bar %: "
            "its share of the suspension's"
            if bar is not None
            else ""
        )
    )
    return "\n".join(lines)
