"""Text and JSON views of the ride analyses (what the command line prints)."""

from __future__ import annotations

import numpy as np

__all__ = [
    "LINEAR_TYRE",
    "frf_payload",
    "linear_tyre_text",
    "modes_payload",
    "modes_text",
    "ride_text",
    "rig_payload",
]

#: The tyre of the linear analyses (``modes``, ``frf``): the linear model has no one-sided
#: tyre, so it is the two-way spring-damper about the static equilibrium (where the tyre
#: is in contact, a one-sided tyre's linearisation is the same).
LINEAR_TYRE = "bilateral"


def linear_tyre_text(rig) -> str:
    """The tyre line of ``modes`` and ``frf``: which tyre, which damping, which default."""
    from pinsusp.ride.rig import tyre_damping_text

    return (
        f"tyre: kt {rig.fm.kt:g} N/m, {tyre_damping_text(rig)}; two-way (a linear model has "
        "no one-sided tyre)"
    )


def rig_payload(rig, lin) -> dict:
    """The rig's settings and equilibrium (JSON-ready)."""
    eq = lin.equilibrium
    return {
        "model": rig.base.name,
        "kind": rig.base.kind,
        "sprung_mass": rig.sprung_mass,
        "moving_mass": rig.moving_mass,
        "fixed_body": rig.params.fixed_body,
        "rack": "none" if rig.base.rack_index is None else rig.params.rack,  # none: no steering
        "rack_position": rig.params.rack_position,
        "tyre_rate": rig.fm.kt,
        "tyre_damping": rig.fm.ct,
        "tyre_damping_source": rig.tyre_damping_source,
        "model_tyre_damping": rig.model_tyre_damping,
        "coordinates": list(rig.coordinate_names),
        "equilibrium": {
            "u": eq.u.tolist(),
            "residual_force": eq.residual,
            "iterations": eq.iterations,
            "stable": eq.stable,
        },
        "static_tyre_load": lin.tyre_load,
        "fixed_chassis_tyre_force": rig.default_equilibrium.tyre_force,
        "moving_weight": rig.moving_mass * rig.g,
    }


def modes_payload(lin, md: dict, qc: dict) -> dict:
    """The ``pinsusp modes`` JSON object."""
    return {
        **rig_payload(lin.rig, lin),
        "mass_matrix": lin.M.tolist(),
        "stiffness_matrix": lin.K.tolist(),
        "damping_matrix": lin.C.tolist(),
        "road_input": lin.b.tolist(),
        "undamped": md["undamped"],
        "poles": md["poles"],
        "quarter_car": qc,
        "units": "SI: kg, N/m, N s/m, Hz, 1/s; coordinates m (body_z, travel, rack)",
        "tyre": LINEAR_TYRE,
    }


def _f(v, fmt="{:9.3f}") -> str:
    return "      -  " if v is None else fmt.format(v)


def modes_text(lin, md: dict, qc: dict) -> str:
    """The modes table (and the classic quarter car beside it)."""
    rig = lin.rig
    eq = lin.equilibrium
    body = "fixed body" if rig.params.fixed_body else f"sprung mass {rig.sprung_mass:.1f} kg"
    rack = f"rack {rig.params.rack}"
    if rig.base.rack_index is None:
        rack = "no steering (no rack)"
    elif rig.params.rack == "held":
        rack += f" at {1e3 * rig.params.rack_position:g} mm"
    where = ", ".join(
        f"{n} = {1e3 * v:.3f} {'mrad' if n.endswith(('_rx', '_ry')) else 'mm'}"
        for n, v in zip(lin.names, eq.u, strict=True)
    )
    lines = [
        f"{rig.base.name}: ride modes about the static equilibrium ({body}, {rack})",
        f"  equilibrium: {where} (|g| = {eq.residual:.2g} N"
        + (", UNSTABLE" if not eq.stable else "")
        + f"); static tyre load {lin.tyre_load:.1f} N",
        f"  {linear_tyre_text(rig)}",
        "  undamped modes (M, K incl. the geometric stiffness of spring preload and gravity):",
        "    mode          f (Hz)   shape (" + ", ".join(lin.names) + ")",
    ]
    for m in md["undamped"]:
        shape = ", ".join(f"{v:+.3f}" for v in m["shape"].values())
        if m["stable"]:
            f = f"{m['frequency_hz']:9.3f}"
        else:
            f = f"unstable (divergence rate {m['divergence_rate']:.3g} 1/s)"
        lines.append(f"    {m['name']:12s} {f}   ({shape})")
    lines.append("  poles " + ("with dampers" if np.any(lin.C) else "without dampers") + " (1/s):")
    lines.append("    mode             Re         Im     f (Hz)    zeta  kind")
    for p in md["poles"]:
        z = "     -" if p["damping_ratio"] is None else f"{p['damping_ratio']:6.3f}"
        lines.append(
            f"    {p['name']:12s} {p['real']:9.3f}  {p['imag']:9.3f}  "
            f"{p['frequency_hz']:9.3f}  {z}  "
            f"{p['kind']}"
        )
    lines += [
        "  classic 2-DOF quarter car from the corner's own rates:",
        f"    k_w {qc['wheel_rate']:.1f} N/m, m_u {qc['unsprung_mass']:.3f} kg (moving bodies "
        f"{qc['moving_mass']:.1f} kg), c_w {qc['wheel_damping']:.1f} N s/m,",
        f"    m_s {qc['sprung_mass']:.1f} kg, kt {qc['tyre_rate']:.0f} N/m, "
        f"ct {qc['tyre_damping']:.0f} N s/m",
        "    undamped: "
        + ", ".join(f"{m['name']} {m['frequency_hz']:.3f} Hz" for m in qc["undamped"]),
    ]
    for p in qc.get("poles", []):
        z = "     -" if p["damping_ratio"] is None else f"{p['damping_ratio']:6.3f}"
        lines.append(
            f"    pole         {p['real']:9.3f}  {p['imag']:9.3f}  {p['frequency_hz']:9.3f}  {z}"
        )
    return "\n".join(lines)


def frf_payload(lin, resp: dict, md: dict) -> dict:
    """The ``pinsusp frf`` JSON object (magnitude and phase in degrees)."""
    out = {**rig_payload(lin.rig, lin), "tyre": LINEAR_TYRE,
           "frequency_hz": resp["frequency_hz"].tolist()}  # fmt: skip
    for key, unit in (
        ("body_displacement", "m/m"),
        ("body_acceleration", "m/s^2 per m"),
        ("suspension_travel", "m/m"),
        ("tyre_load", "N/m"),
    ):
        h = resp[key]
        out[key] = {
            "magnitude": np.abs(h).tolist(),
            "phase_deg": np.degrees(np.angle(h)).tolist(),
            "unit": unit,
        }
    out["modes_hz"] = [m["frequency_hz"] for m in md["undamped"] if m["stable"]]
    return out


def ride_text(res) -> str:
    """The ride run's summary."""
    from pinsusp.ride.rig import tyre_damping_text

    m = res.metrics
    rig = res.linear.rig
    lo = m["lift_off"]
    eb = m["energy_balance"]
    sp = m["speed"]
    road = res.settings["road"]
    lines = [
        f"{rig.base.name}: ride over {road['kind']} road "
        + ", ".join(f"{k}={v}" for k, v in road.items() if k not in ("kind", "band", "path"))
        + f"; {res.settings['duration']:g} s, RK4 h = {res.settings['dt']:g} s"
        + (
            f" (default: |lambda| h = {res.settings['dt'] * m['fastest_pole']:.3g} for the "
            f"fastest pole {m['fastest_pole']:.4g} 1/s), "
            if res.settings.get("dt_source") == "default"
            else ", "
        )
        + f"tyre {res.settings['tyre']}"
        + (" (default)" if res.settings.get("tyre_source") == "default" else "")
        + ", "
        + ("dampers on" if res.settings["damper"] else "no dampers"),
        f"  sprung mass {rig.sprung_mass:.1f} kg, "
        + ("no rack" if rig.base.rack_index is None else f"rack {rig.params.rack}")
        + ", static tyre load "
        f"{m['static_tyre_load']:.1f} N; tyre kt {rig.fm.kt:g} N/m, {tyre_damping_text(rig)}",
        f"  RMS body acceleration      {m['rms_body_acceleration']:.4f} m/s^2 (ISO 2631-1 Wk: "
        f"{m['rms_body_acceleration_wk']:.4f} m/s^2)",
        f"  RMS dynamic tyre load      {m['rms_dynamic_tyre_load_over_static']:.4f} x static",
        f"  suspension travel p-p      {1e3 * m['suspension_travel_peak_to_peak']:.2f} mm; "
        f"body p-p {1e3 * m['body_z_peak_to_peak']:.2f} mm",
        f"  min tyre force             {m['min_tyre_force']:.1f} N; lift-off: "
        + (
            "none"
            if lo["first_time"] is None
            else f"first at {lo['first_time']:.4f} s, {lo['duration']:.4f} s in "
            f"{lo['events']} event(s) ({lo['meaning']})"
        ),
        f"  energy balance             max |H - H0 - W_road + W_damp| = {eb['max_abs_error']:.3g} "
        + (
            "J (no work in or out)"
            if eb["relative"] is None
            else f"J = {eb['relative']:.3g} x (int |F z_r'| dt + W_damp)"
        ),
        f"                             (W_road {eb['road_work']:.3f} J, "
        f"W_damp {eb['dissipated']:.3f} J)",
        f"  speed                      {sp['wall_s']:.3f} s wall, {sp['rhs_evaluations']} rhs, "
        f"{_ratio_text(sp['ratio'])} ({sp['loop']} loop); road table "
        f"{sp['road_table_s']:.3f} s, records {sp['records_s']:.3f} s",
    ]
    if m.get("road_psd_log10_ratio_mean") is not None:
        lines.append(
            f"  road PSD / ISO 8608 target: mean log10 ratio {m['road_psd_log10_ratio_mean']:+.3f} "
            "over 0.05-2 cycles/m"
        )
    stops = res.settings.get("stops")
    if stops:
        ps = m["peak_stop_force"]
        lines.append(
            f"  peak stop force            bump {ps['bump']:.1f} N, rebound {ps['rebound']:.1f} N "
            f"(on the {stops.get('line', 'spring')}'s length)"
        )
    if m.get("rack_range"):
        lo_s, hi_s = m["rack_range"]
        lines.append(
            f"  rack travel                {1e3 * lo_s:.2f} .. {1e3 * hi_s:.2f} mm (free rack)"
        )
    if m.get("unstable_equilibrium"):
        lines.append(f"  warning: {m['unstable_equilibrium']}")
    if m.get("stiffness_warning"):
        lines.append(f"  note: {m['stiffness_warning']}")
    return "\n".join(lines)


def _ratio_text(ratio: float | None) -> str:
    """The cost per right-hand side against a bare constraintDynamics call, or why none.

    None when no right-hand side was counted (a run interrupted before its first one).
    """
    if ratio is None:
        return "no right-hand side counted"
    return f"{ratio:.2f} x bare constraintDynamics"
