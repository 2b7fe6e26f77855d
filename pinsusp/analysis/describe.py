"""What was built: bodies, joints, loops and mobility of a loaded suspension."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinsusp import native
from pinsusp.model.kinematics import constraint_jacobian
from pinsusp.model.suspension import create_data

__all__ = ["describe", "describe_text"]


def describe(susp) -> dict:
    """A JSON-ready description of a suspension (``pinsusp info``).

    Keys: ``model``, ``kind``, ``source``, ``nq``, ``nv``, ``bodies`` (name,
    mass in kg, COM in {0} at the design pose, joint), ``joints`` (name, type,
    parent joint, axis in {0}), ``loops`` (cut name, type, frames), ``constraint_rows``,
    ``mobility``, ``jacobian_rank`` and ``smallest_singular_value`` at the
    design pose, ``total_mass`` (kg), ``frames`` (hardpoint names).
    """
    model = susp.model
    joints = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        joints.append(
            {
                "name": model.names[j],
                "type": jm.shortname().replace("JointModel", ""),
                "parent": model.names[model.parents[j]],
                "q_index": jm.idx_q,
            }
        )
    bodies = [
        {"name": name, "mass": b.mass, "com": list(b.com)}
        for name, b in susp.geometry.bodies.items()
    ]
    loops = []
    for name, (fa, fb) in zip(susp.constraint_names, susp.cut_frames, strict=True):
        loops.append(
            {
                "name": name,
                "type": "CONTACT_3D (ball joint)",
                "frames": [model.frames[fa].name, model.frames[fb].name],
                "rows": 3,
            }
        )

    data = create_data(susp)
    jac = constraint_jacobian(susp, data, pin.neutral(model))
    sv = np.linalg.svd(jac, compute_uv=False)
    out = {
        "model": susp.name,
        "kind": susp.kind,
        "source": susp.source,
        "nq": model.nq,
        "nv": model.nv,
        "bodies": bodies,
        "total_mass": float(sum(b.mass for b in susp.geometry.bodies.values())),
        "joints": joints,
        "loops": loops,
        "constraint_rows": susp.n_constraints,
        "mobility": susp.mobility,
        "jacobian_rank": int(np.linalg.matrix_rank(jac)),
        "smallest_singular_value": float(sv[-1]),
        "frames": list(susp.frames),
        "report_q_names": list(susp.chart.names),
        "native_loops": native.enabled(),
        "native_unavailable_reason": native.unavailable_reason() or None,
        "native_built_against": native.built_against(),
    }
    if susp.geometry.bushings:  # bushed models only: the ideal models' output is unchanged
        out.update(_bushed_info(susp))
    return out


def _bushed_info(susp) -> dict:
    """Bushings, and the fastest mode with the largest stable RK4 step (bushed models)."""
    from pinsusp.analysis.modes import linear_modes

    modes = linear_modes(susp)
    loops = {}
    if native.enabled() and native.kernel(susp, damper=False) is None:
        why = "the loaded C++ extension has no joint_mount element: bushed models run in Python"
        loops = {"native_loops": False, "native_unavailable_reason": why}
    return {
        "bushings": [
            {
                "name": b.name,
                "mount": b.mount,
                "stiffness": list(b.stiffness),
                "damping": list(b.damping),
                "progressive_radial": bool(b.radial_table),
            }
            for b in susp.geometry.bushings
        ],
        "modes": {
            "frequency_hz": modes["frequency_hz"],
            "omega_max": modes["omega_max"],
            "h_max_rk4": modes["h_max_rk4"],
            "fastest_mode_joints": modes["fastest_mode"],
        },
        **loops,
    }


def describe_text(info: dict) -> str:
    """Human-readable form of :func:`describe`."""
    head = info["model"]
    if info["kind"] != info["model"]:
        head += f" ({info['kind']})"
    if info["source"] != info["model"]:
        head += f" from {info['source']}"
    lines = [
        head,
        f"nq = {info['nq']}, nv = {info['nv']}, constraint rows = {info['constraint_rows']}, "
        f"mobility = {info['mobility']} (Jacobian rank {info['jacobian_rank']} at the design pose, "
        f"smallest singular value {info['smallest_singular_value']:.3g})",
        f"bodies ({info['total_mass']:.4g} kg; COM at the design pose in the report frame {{0}}, "
        "docs/model.md#frames):",
    ]
    for b in info["bodies"]:
        c = b["com"]
        lines.append(f"  {b['name']:18s} {b['mass']:8.4f} kg  COM ({c[0]: .4f}, {c[1]: .4f}, "
                     f"{c[2]: .4f}) m")  # fmt: skip
    lines.append("joints (tree):")
    for j in info["joints"]:
        lines.append(f"  {j['name']:16s} {j['type']:22s} parent {j['parent']}")
    lines.append("loops (cut ball joints):")
    for lp in info["loops"]:
        lines.append(f"  {lp['name']:4s} {lp['type']} between {lp['frames'][0]} and "
                     f"{lp['frames'][1]}")  # fmt: skip
    lines.append("hardpoint frames: " + ", ".join(info["frames"]))
    if "bushings" in info:
        lines.append("bushings (stiffness radial 1, radial 2, axial N/m; conical 1, 2, torsional "
                     "N m/rad):")  # fmt: skip
        for b in info["bushings"]:
            k = ", ".join(f"{v:.3g}" for v in b["stiffness"])
            lines.append(f"  {b['name']:16s} {b['mount']:10s} [{k}]")
        md = info["modes"]
        lines.append(
            f"fastest mode {md['omega_max']:.1f} rad/s ({md['omega_max'] / 6.283185307:.1f} Hz; "
            f"joints {', '.join(md['fastest_mode_joints'])}): largest stable RK4 step "
            f"{md['h_max_rk4'] * 1e3:.3f} ms = 2 sqrt(2)/omega_max (accuracy needs a few times "
            "less; or --integrator adaptive)"
        )
    if info["native_loops"]:
        lines.append("RK4 loops: C++ (pinsusp.native._native, built against Pinocchio "
                     f"{info['native_built_against']})")  # fmt: skip
    else:
        reason = info["native_unavailable_reason"] or "disabled by PINSUSP_NATIVE=0"
        lines.append(f"RK4 loops: Python ({reason})")
    return "\n".join(lines)
