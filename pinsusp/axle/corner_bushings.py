"""The corners' bushings in an axle (docs/axle.md, "Bushed corners").

Each side's bushed mounts are the corner's chains (:mod:`pinsusp.model.urdf`: three
translations, then rotations, before the mount's own joint), built by the corner's builder
from the axle geometry's prefixed bushings (``left_lower_arm_bush_x``, ...:
:func:`pinsusp.axle.compose.combine_geometry`); the force element is the corner's
(:func:`pinsusp.model.bushings.bushing_forces`: per mount a
:class:`~pinsusp.model.bushings.MountElement`, deflection delta = T q_m), its joint indices
moved to the axle's. The right side is the mirror image: its chain axes are mirrored, a
left-handed basis, so a mirrored rotation coordinate turns the other way and the body point's
translation from a rotation, t + theta x r in a right-handed basis, is t - theta x r in the
mirrored one: T's translation-from-rotation block changes sign (T_R = D T_L S with D, S
flipping the rotations), and V_R(q) = V_L(S q), the left's energy of the mirror pose.

A rack mounting (a slider's axial bushing) is not carried: the axle's one rack is held at s
by its row in every test (the corner's ``hold_rack``), so it would carry no force.  A bushed
inner tie-rod joint (on a rack with mass) is a chain like any other: both sides' hang from the
shared rack, which carries both corners' mass shares (:func:`pinsusp.axle.compose.combine_bodies`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinsusp.model.bushings import BushingForces, MountElement, bushing_forces
from pinsusp.model.urdf import BUSHING_JOINTS

__all__ = ["CornerBushingElement", "corner_bushings"]


def corner_bushings(sides, joint_q: dict[str, int], nv: int):
    """(BushingForces of both sides on the axle's q, the bushing chains' q indices), or (None, ()).

    Args:
        sides: (name, corner) per side.
        joint_q: the axle's joint name -> q index.
        nv: the axle's nv.
    """
    mounts, chains = [], []
    for name, corner in sides:
        forces = bushing_forces(corner)
        if forces is None:
            continue
        names = {i: n for n, i in corner.joint_q.items()}
        for m in forces.mounts:
            index = np.array([joint_q[f"{name}_{names[int(i)]}"] for i in m.index])
            chains += [
                int(j) for i, j in zip(m.index, index, strict=True)
                if names[int(i)].removeprefix(f"{m.mount}_") in BUSHING_JOINTS
            ]  # fmt: skip
            mounts.append(_mirrored(m, index) if name == "right" else _moved(m, index))
    if not mounts:
        return None, ()
    return BushingForces(mounts, None, nv), tuple(chains)


def _moved(m: MountElement, index: np.ndarray, side: str = "left") -> MountElement:
    return MountElement(f"{side}_{m.mount}", index, list(m.maps), list(m.k), list(m.c),
                        list(m.tables), m.stiffness.copy(), m.damping.copy())  # fmt: skip


def _mirrored(m: MountElement, index: np.ndarray) -> MountElement:
    """The right side's mount: T with its rotation columns and rows flipped (T_R = D T_L S)."""
    n = len(index)
    s = np.ones(n)
    s[3:] = -1.0
    d = np.ones(6)
    d[3:] = -1.0
    maps = [d[:, None] * t * s[None, :] for t in m.maps]
    flip = np.outer(s, s)
    return MountElement(f"right_{m.mount}", index, maps, list(m.k), list(m.c), list(m.tables),
                        m.stiffness * flip, m.damping * flip)  # fmt: skip


@dataclass(frozen=True, eq=False)
class CornerBushingElement:
    """The corners' bushings as a statics element (group ``bushings``).

    Attributes:
        forces: the :class:`~pinsusp.model.bushings.BushingForces` of both sides.
        name: what it is in a message.
        group: its roll-stiffness column.
    """

    forces: BushingForces
    name: str = "corner_bushings"
    group: str = "bushings"

    def terms(self, problem, q, hessian):
        """(dV/dq, d2V/dq2) of the bushings (``None`` unless ``hessian``)."""
        g, h = self.forces.gradient_hessian(q)
        return g, (h if hessian else None)

    def potential(self, problem, q) -> float:
        """The bushings' potential (J)."""
        return self.forces.potential(q)
