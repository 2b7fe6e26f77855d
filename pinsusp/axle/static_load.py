"""The axle's static-load test and its compliance matrix (docs/axle.md).

The chassis is fixed, the rack held, each tyre the corner's vertical tyre spring on a
ground at the corner's road (:class:`~pinsusp.axle.statics.AxleStatics`, ground 0).  Dead
loads (world axes: Fx forward, Fy left, N) act per side at the wheel carrier's material
point at the contact point C (``contact``) or at the wheel centre (``wheel_centre``), as
placed at the unloaded equilibrium.  Outputs per side: the displacement of the wheel
centre and of the load point, the camber and toe change (as the other tests: camber +
top outboard, toe + toe-in, chassis frame), the wheel travel and tyre force changes,
and the change of the corner's K&C columns :data:`KC_CHANGES` (caster, KPI, scrub
radius, trail, kingpin offset, half-track, spring length: :mod:`pinsusp.axle.side_kc`,
mirrored convention) between the two equilibria.

The compliance matrix C (m/N) maps the four loads (Fx_L, Fy_L, Fx_R, Fy_R) to the
displacements of their points along their directions, at the unloaded equilibrium:
C = B^T X with X the top rows of K^-1 [B; 0] (K the KKT matrix, B the loads' generalised
forces): the tangent of the constrained equilibrium, symmetric (Maxwell-Betti) as the
loads derive from a potential.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle import kinematics as ak
from pinsusp.axle import side_kc
from pinsusp.axle.compose import SIDES
from pinsusp.axle.model import Axle
from pinsusp.axle.statics import AxleStatics, equilibrium
from pinsusp.errors import InputError, SimulationError
from pinsusp.model.kc_columns import METRIC_BY_NAME
from pinsusp.model.statics import DeadLoad, FoldError

__all__ = ["KC_CHANGES", "LOAD_POINTS", "StaticRun", "compliance", "load_points", "payload",
           "run_static", "summary_text", "write_csv"]  # fmt: skip

#: Where the loads act.
LOAD_POINTS = ("contact", "wheel_centre")

_DIRS = ((0, 0), (0, 1), (1, 0), (1, 1))  # (side, axis: 0 = x, 1 = y) of the four loads

#: The corner's K&C columns (pinsusp.axle.side_kc) whose change under the loads is reported.
KC_CHANGES = ("caster", "kingpin_inclination", "scrub_radius", "trail", "kingpin_offset",
              "half_track_change", "spring_length")  # fmt: skip


@dataclass
class StaticRun:
    """A static-load test: the unloaded and loaded states and their per-side changes."""

    axle: Axle
    s: float
    at: str
    fx: tuple[float, float]
    fy: tuple[float, float]
    unloaded: object
    loaded: object
    changes: list
    compliance: np.ndarray


def load_points(axle: Axle, data, q: np.ndarray, at: str) -> list[tuple[int, np.ndarray]]:
    """Per side (joint, point in its frame) of the carrier's material point where loads act."""
    if at not in LOAD_POINTS:
        raise InputError(f"load point must be one of {', '.join(LOAD_POINTS)}, got {at!r}")
    pin.framesForwardKinematics(axle.model, data.pin, q)
    out = []
    for side in axle.sides:
        joint = int(axle.model.frames[side.wheel_centre].parentJoint)
        if at == "wheel_centre":
            p = data.pin.oMf[side.wheel_centre].translation
        else:
            r = data.pin.oMf[side.wheel_centre].rotation
            a = r @ side.spin_axis
            up = np.array([0.0, 0.0, 1.0]) - a[2] * a
            p = data.pin.oMf[side.wheel_centre].translation - side.radius * up / np.linalg.norm(up)
        oj = data.pin.oMi[joint]
        out.append((joint, oj.rotation.T @ (p - oj.translation)))
    return out


def _dead(points, fx, fy) -> tuple[DeadLoad, ...]:
    return tuple(DeadLoad(j, p, np.array([fx[i], fy[i], 0.0])) for i, (j, p) in enumerate(points))


def compliance(prob: AxleStatics, state, points) -> np.ndarray:
    """The 4 x 4 compliance matrix (m/N) at a solved state (see the module)."""
    nq = prob.nq
    pin.computeJointJacobians(prob.model, prob.pd, state.q[:nq])
    b = np.zeros((prob.nv, 4))
    for k, (i, ax) in enumerate(_DIRS):
        _, jp = prob.point(*points[i])
        b[:nq, k] = jp[ax]
    x = prob.sensitivity(state.kkt, b)
    return b.T @ x


def _side_state(axle, data, q, i, point):
    pin.framesForwardKinematics(axle.model, data.pin, q)
    side = axle.sides[i]
    m = data.pin.oMf[side.wheel_centre]
    a = m.rotation @ side.spin_axis
    oj = data.pin.oMi[point[0]]
    return {
        "wheel_centre": m.translation.copy(),
        "load_point": oj.rotation @ point[1] + oj.translation,
        "camber": math.asin(max(-1.0, min(1.0, -a[2]))),
        "toe": math.atan2(a[0], side.outboard * a[1]),
        "travel": float(data.pin.oMf[side.p8].translation[2] - side.p8_height),
    }


def run_static(axle: Axle, fx=(0.0, 0.0), fy=(0.0, 0.0), at: str = "contact",
               s: float = 0.0) -> StaticRun:  # fmt: skip
    """Solve the unloaded and the loaded equilibrium and the compliance matrix.

    Raises:
        InputError: a bad load point or a load that is not finite.
        SimulationError: no stable loaded equilibrium (the load folds the linkage).
    """
    for name, v in (("--fx", fx), ("--fy", fy)):
        if len(v) != 2 or not all(math.isfinite(float(x)) for x in v):
            raise InputError(f"{name}: two finite forces (left, right) in N, got {tuple(v)!r}")
    data = ak.create_data(axle)
    base = AxleStatics(axle, rack=s)
    st0 = equilibrium(base, what="static-load test: the unloaded equilibrium")
    points = load_points(axle, data, st0.q, at)
    prob = AxleStatics(axle, rack=s, loads=_dead(points, fx, fy))
    c = compliance(prob, st0.state, points)
    try:
        st1 = equilibrium(prob, st0.state.q, st0.state.mu, factor=1.0,
                          what="static-load test: the loaded equilibrium")  # fmt: skip
    except FoldError as exc:
        raise SimulationError(f"{exc} (loads fx {tuple(fx)}, fy {tuple(fy)} N)") from None
    changes = []
    poses = [ak.pose_at(axle, data, st.q) for st in (st0, st1)]
    for i in range(2):
        a0 = _side_state(axle, data, st0.q, i, points[i])
        a1 = _side_state(axle, data, st1.q, i, points[i])
        changes.append({
            "wheel_centre_displacement": a1["wheel_centre"] - a0["wheel_centre"],
            "load_point_displacement": a1["load_point"] - a0["load_point"],
            "camber_change": a1["camber"] - a0["camber"],
            "toe_change": a1["toe"] - a0["toe"],
            "travel_change": a1["travel"] - a0["travel"],
            "tyre_force_change": st1.tyre_forces[i] - st0.tyre_forces[i],
        })  # fmt: skip
        m0, m1 = poses[0].sides[i], poses[1].sides[i]
        changes[-1].update({_KC_NAMES[k]: m1[k] - m0[k] for k in KC_CHANGES if k in m0})
    return StaticRun(axle, float(s), at, tuple(map(float, fx)), tuple(map(float, fy)), st0, st1,
                     changes, c)  # fmt: skip


_NAMES = ("fx_left", "fy_left", "fx_right", "fy_right")
_KC_NAMES = {k: k if k.endswith("_change") else f"{k}_change" for k in KC_CHANGES}
_KC_KEYS = {v: k for k, v in _KC_NAMES.items()}


def columns(run: StaticRun) -> dict:
    """Per side the changes (SI, units in the names), one value each."""
    out = {}
    for side, ch in zip(SIDES, run.changes, strict=True):
        for k, v in ch.items():
            unit = {"camber_change": "rad", "toe_change": "rad", "tyre_force_change": "N"}.get(
                k, METRIC_BY_NAME[_KC_KEYS[k]].unit if k in _KC_KEYS else "m"
            )
            if np.ndim(v):
                for a, x in zip("xyz", v, strict=True):
                    out[f"{side}_{k}_{a}_{unit}"] = float(x)
            else:
                out[f"{side}_{k}_{unit}"] = float(v)
    return out


def payload(run: StaticRun) -> dict:
    """The JSON object of a static-load test."""
    c = run.compliance
    asym = float(np.max(np.abs(c - c.T)) / np.max(np.abs(c)))
    return {
        "axle": run.axle.name,
        "source": run.axle.file.path,
        "test": "static",
        **{("pitman_arm_angle_rad" if run.axle.steering_unit == "rad" else "rack_travel_m"): run.s},
        "load_point": run.at,
        "fx_N": list(run.fx),
        "fy_N": list(run.fy),
        "conventions": {
            "frame": "ISO 8855 chassis frame (x forward, y left, z up), origin at the left "
            "corner's o1; the chassis fixed, the rack held",
            "tyre_model": "the corners' vertical tyre springs at p8 on a flat ground at the "
            "corner's road; no lateral or longitudinal tyre stiffness (the loads are applied "
            "to the wheel carrier)",
            "loads": "dead forces in chassis axes at the carrier's material point at the "
            "contact point (load_point contact) or the wheel centre, placed at the unloaded "
            "equilibrium",
            "angles": "camber + top outboard, toe + toe-in, per side (changes from unloaded)",
            "corner_columns": "<side>_caster_change_rad ... <side>_spring_length_change_m: "
            "the change of the corner's K&C columns (as pinsusp kc) in the mirrored convention "
            "(KPI + top inboard, scrub radius + kingpin inboard of C, half-track + outboard, on "
            "both sides); absent without a kingpin (the test's 'absent')",
            "compliance": "C[i][j] = displacement of load i's point along its direction per "
            "N of load j, loads (fx_left, fy_left, fx_right, fy_right), at the unloaded "
            "equilibrium (the constrained tangent)",
        },
        "kingpin": side_kc.side_constants(run.axle)[0].kingpin_source.label,
        "absent": {
            _KC_NAMES[k]: why for k, why in side_kc.absent(run.axle).items() if k in KC_CHANGES
        },
        "unloaded_tyre_forces_N": list(run.unloaded.tyre_forces),
        "loaded_tyre_forces_N": list(run.loaded.tyre_forces),
        "changes": columns(run),
        "compliance_loads": list(_NAMES),
        "compliance_m_per_N": c.tolist(),
        "compliance_asymmetry": asym,
    }


def write_csv(run: StaticRun, path) -> object:
    """Write the per-side changes as CSV: one row, SI units in the names."""
    import csv

    from pinsusp.io import atomic_write

    cols = columns(run)

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["test", *cols])
        w.writerow(["static", *(repr(v) for v in cols.values())])

    return atomic_write(path, write)


def summary_text(run: StaticRun) -> str:
    """The changes per side (mm, deg, N) and the compliance matrix (mm/kN)."""
    lines = [
        f"{run.axle.name}: static loads at the {run.at.replace('_', ' ')} (chassis fixed, rack "
        f"at {1e3 * run.s:g} mm): fx L/R {run.fx[0]:g}/{run.fx[1]:g} N, fy L/R "
        f"{run.fy[0]:g}/{run.fy[1]:g} N",
        f"  {'':6} {'dWC x mm':>9} {'dWC y mm':>9} {'dWC z mm':>9} {'dcamb deg':>10} "
        f"{'dtoe deg':>9} {'dy mm':>8} {'dFz N':>9}",
    ]
    for side, ch in zip(SIDES, run.changes, strict=True):
        w = ch["wheel_centre_displacement"]
        lines.append(
            f"  {side:6} {1e3 * w[0]:9.4f} {1e3 * w[1]:9.4f} {1e3 * w[2]:9.4f} "
            f"{math.degrees(ch['camber_change']):10.5f} {math.degrees(ch['toe_change']):9.5f} "
            f"{1e3 * ch['travel_change']:8.4f} {ch['tyre_force_change']:9.2f}"
        )
    lines.append("  compliance (mm/kN), loads " + ", ".join(_NAMES) + ":")
    for name, row in zip(_NAMES, run.compliance, strict=True):
        lines.append(f"    {name:9} " + " ".join(f"{1e6 * v:10.5f}" for v in row))
    lines.append(
        "  ISO chassis frame; camber + top outboard, toe + toe-in; tyres: vertical springs only"
    )
    return "\n".join(lines)
