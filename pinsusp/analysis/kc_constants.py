"""The knuckle-fixed constants of a corner that every K&C metric reads.

Frames and conventions: :mod:`pinsusp.analysis.kc_metrics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinsusp.analysis.kingpin import KingpinSource, kingpin_source
from pinsusp.errors import InputError
from pinsusp.limits import MAX_HALF_TRACK
from pinsusp.model.forces import force_model
from pinsusp.model.wheel_metrics import contact_point

__all__ = ["KCConstants", "contact_point", "kc_constants"]


@dataclass(frozen=True)
class KCConstants:
    """Knuckle-fixed data of a corner, in its knuckle joint frame (m).

    Attributes:
        p1: the physical kingpin axis's lower point (lower ball joint); ``None``
            for a virtual kingpin or none.
        kingpin: unit physical kingpin direction (upward at the design pose), or ``None``.
        wheel_centre: the wheel centre.
        p8: the model's contact point p8 (its vertical travel is the report's y).
        spin_axis: unit wheel spin axis (outboard).
        radius: wheel radius (m).
        centreline_y: chassis y of the vehicle centreline (m, from o1).
        half_track: the half-track used for it (m).
        ks: spring stiffness (N/m).
        spring_offset: L = spring_offset + q[slide] (m).
        slide_index, rack_index: indices in q and v (``rack_index`` ``None``: no rack,
            no steering).
        joint_id: the knuckle's Pinocchio joint.
        kingpin_source: which kingpin axis the metrics use (physical, virtual, none).
    """

    p1: np.ndarray | None
    kingpin: np.ndarray | None
    wheel_centre: np.ndarray
    p8: np.ndarray
    spin_axis: np.ndarray
    radius: float
    centreline_y: float
    half_track: float
    ks: float
    spring_offset: float
    slide_index: int
    rack_index: int | None
    joint_id: int
    kingpin_source: KingpinSource


def kc_constants(susp, *, half_track: float | None = None) -> KCConstants:
    """The knuckle-fixed constants of ``susp``.

    Args:
        susp: the suspension.
        half_track: lateral distance from the vehicle centreline to the design
            contact point (m); default the hardpoint file's
            ``vehicle.half_track``, else the contact point's lateral distance
            from o1.

    Raises:
        InputError: ``half_track`` is not a positive finite number of at most
            :data:`pinsusp.limits.MAX_HALF_TRACK` m.
    """
    import pinocchio as pin

    g = susp.geometry
    model = susp.model
    jid = model.getJointId(susp.chart.knuckle_joint)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    m0 = data.oMi[jid]
    hp = {k: susp.to_world(np.asarray(v, dtype=float)) for k, v in g.hardpoints.items()}
    source = kingpin_source(susp)
    rot_t = m0.rotation.T
    p1 = k_local = None
    if source.kind == "physical":
        top = hp[source.top]
        k_local = rot_t @ ((top - hp["p1"]) / np.linalg.norm(top - hp["p1"]))
        p1 = rot_t @ (hp["p1"] - m0.translation)
    a_world = susp.to_world(np.asarray(g.wheel_axis, dtype=float))
    a_world /= np.linalg.norm(a_world)
    fm = force_model(susp)
    contact = contact_point(hp["wheel_centre"][None], a_world[None], g.wheel_radius)[0]
    if half_track is None:
        half_track = g.extras.get("half_track") if isinstance(g.extras, dict) else None
    if half_track is None:
        half_track = float(contact[1] - hp["o1"][1])
    if not (math.isfinite(half_track) and 0.0 < half_track <= MAX_HALF_TRACK):
        raise InputError(
            f"half-track must be a positive number of metres, at most {MAX_HALF_TRACK:g} m (a "
            f"car's is under 1 m), got {half_track!r}"
        )
    return KCConstants(
        p1=p1,
        kingpin=k_local,
        wheel_centre=rot_t @ (hp["wheel_centre"] - m0.translation),
        p8=rot_t @ (hp["p8"] - m0.translation),
        spin_axis=rot_t @ a_world,
        radius=float(g.wheel_radius),
        centreline_y=float(contact[1] - half_track),
        half_track=float(half_track),
        ks=float(fm.ks),
        spring_offset=float(fm.spring_offset),
        slide_index=int(fm.slide_index),
        rack_index=susp.rack_index,
        joint_id=int(jid),
        kingpin_source=source,
    )
