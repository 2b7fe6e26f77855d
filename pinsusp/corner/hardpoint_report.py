"""Hardpoint files that claim to be a report model (``report_model = ...``).

:func:`report_params` checks that a file's geometry, bodies and force elements
equal the report's model (:func:`pinsusp.corner.geometry.from_report`; hardpoints to
1e-12 m) and returns the report's parameters, which the builder attaches
(``Suspension.params``) so the Lagrangian formulation also runs on the file.
"""

from __future__ import annotations

import math

import numpy as np

from pinsusp.corner import geometry as geo
from pinsusp.corner.hardpoint_reader import HARDPOINT_KEYS, FileInfo
from pinsusp.corner.params import DoubleWishboneParams, MacPhersonParams
from pinsusp.errors import ModelFileError

__all__ = ["report_params"]


def _file_key(kind: str, hardpoint: str) -> str:
    for k, v in HARDPOINT_KEYS[kind].items():
        if v == hardpoint:
            return f"hardpoints.{k}"
    return {
        "p8": "wheel.contact_point",
        "wheel_centre": "wheel.centre",
        "knuckle_top": "spring.dead_length",
    }.get(hardpoint, "hardpoints")


def report_params(geom: geo.SuspensionGeometry, info: FileInfo):
    """The report's parameters if the file's geometry is the report's (else a one-line error)."""
    params = MacPhersonParams() if info.report_model == "macpherson" else DoubleWishboneParams()
    ref = geo.from_report(params)
    where = f"{info.path}: report_model"

    def close(a, b, tol=1e-12) -> bool:
        return bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0.0, atol=tol))

    for n, p in ref.hardpoints.items():
        if not close(geom.hardpoints[n], p):
            dev = float(np.max(np.abs(np.subtract(geom.hardpoints[n], p))))
            raise ModelFileError(
                f"{where}: {_file_key(geom.kind, n)} differs from the report's "
                f"{info.report_model} by {dev:.3g} m; remove report_model or "
                "restore the value"
            )
    for n, b in ref.bodies.items():
        mine = geom.bodies[n]
        for attr in ("mass", "com", "inertia"):
            if not close(getattr(mine, attr), getattr(b, attr)):
                raise ModelFileError(
                    f"{where}: bodies.{n} differs from the report's "
                    f"{info.report_model} ({attr}); remove report_model or "
                    "restore the value"
                )
    fe, rf = geom.forces, ref.forces
    for attr, key in (
        ("ks", "spring.stiffness"),
        ("cs", "spring.damping"),
        ("l0", "spring.free_length"),
        ("l7", "spring.dead_length"),
        ("kt", "tyre.stiffness"),
        ("ct", "tyre.damping"),
        ("tyre_preload_mass", "tyre.preload_mass"),
        ("g", "vehicle.gravity"),
    ):
        if not math.isclose(getattr(fe, attr), getattr(rf, attr), rel_tol=1e-12, abs_tol=0.0):
            raise ModelFileError(
                f"{where}: {key} differs from the report's {info.report_model}; "
                "remove report_model or restore the value"
            )
    others = [
        ("wheel.travel_reference", geom.p8_reference, ref.p8_reference),
        ("axes.rack", geom.rack_axis, ref.rack_axis),
        ("axes.lower_arm_hinge", geom.axes["lower_arm"], ref.axes["lower_arm"]),
        ("wheel.radius", geom.wheel_radius, ref.wheel_radius),
        ("wheel.static_camber_deg / static_toe_deg", geom.wheel_axis, ref.wheel_axis),
    ]
    if geom.kind == "double_wishbone":
        others.append(
            (
                "axes.upper_arm_hinge / upper_arm_reference",
                geom.upper_arm_frame,
                ref.upper_arm_frame,
            )
        )
    for key, a, b in others:
        if not close(a, b):
            raise ModelFileError(
                f"{where}: {key} differs from the report's {info.report_model}; "
                "remove report_model or restore the value"
            )
    return params
