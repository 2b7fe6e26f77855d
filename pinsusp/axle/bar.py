"""The anti-roll bar of an axle: twist, torque, generalised force, motion ratios (docs/axle.md).

The bar is a linkage in the axle model (:func:`pinsusp.axle.compose.add_anti_roll_bar`):
per side a bar half turning about the bar's axis u on the chassis (coordinate
θ_L, θ_R; both revolutes about the same u, from the right mount to the left),
a drop link with a universal joint at the arm's end and a ball joint (a loop
cut) on a corner part.  Its loops add three coordinates and three equations per
side: the mobility is the axle's without it, and the bar's angles follow from
the corners' pose.

- **Twist** φ = θ_L - θ_R (rad): zero at the design pose, and zero in parallel
  travel of a symmetric axle (a rotation about u commutes with the mirror in the
  plane normal to u, so mirrored arm poses have equal θ).
- **Torque** T = k φ (N m; k the file's rate in N m/rad), the torque the bar
  exerts on the right half about +u (and -T on the left half).
- **Potential** V = k φ² / 2; **generalised force** Q = -dV/dq: -T on θ_L's
  velocity index, +T on θ_R's, zero elsewhere (an nv vector, added to the axle's
  force sum by its statics).
- **Motion ratio** dφ/dΔ (rad/m) with Δ = y_L - y_R, the mean height held:
  (dφ/dy_L - dφ/dy_R) / 2, each dφ/dy from the closure system's tangent
  A⁻¹ e_y (that side's travel row; s and the other side held); in
  :mod:`pinsusp.axle.bar_motion` with the drop-link ratios and the rig columns
  (it needs the kinematics, which need the model, which needs this module).
- **Statics**: :class:`BarElement` is V as a force element of the axle statics
  (:mod:`pinsusp.axle.statics`: dV/dq = -Q, d²V/dq² = k e eᵀ with e = e_L - e_R on the
  two velocity indices, exact: the bar's revolutes are additive coordinates), group
  ``bar``; :func:`bar_elements` lists it (none without a bar).
- **Drop-link ratio** of a side: d ℓ / d y of that side (m/m), ℓ the link end's
  (on the corner part) displacement along the drop link, from the arm end to the
  link end: how fast the wheel pushes the drop link.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle.compose import SIDES, bar_names
from pinsusp.errors import ModelFileError

__all__ = [
    "DEAD_CENTRE",
    "AntiRollBar",
    "BarElement",
    "bar_elements",
    "generalised_force",
    "locate",
    "potential",
    "torque",
    "twist",
]

#: The smallest singular value of a side's bar loop (its 3 rows on the bar half's and
#: drop link's 3 coordinates), relative to the largest, below which the bar cannot carry
#: its torque (the drop link at a dead centre of the arm): the columns are lever arms in
#: m/rad of 0.05-0.5 m, so 1e-6 is a lever of well under a micrometre.
DEAD_CENTRE = 1e-6


@dataclass(frozen=True, eq=False)
class AntiRollBar:
    """Where the bar lives in an axle model.

    Attributes:
        rate: torsional rate k, arm to arm (N m/rad).
        attach: the corner part the drop links are on (its description name).
        drop_link_mass: kg.
        theta_q: the (left, right) bar halves' q indices.
        theta_v: their velocity indices.
        arm_end: the (left, right) arm-end frame ids (on the bar halves).
        link_end: the (left, right) drop-link-end frame ids (on the drop links).
        cut: the (left, right) indices of the drop links' cuts in the constraint list.
        axis: the bar's unit axis u in the world (from the right mount to the left).
        mounts: the mount bushings' chains (:class:`pinsusp.axle.bar_mounts.MountBushings`),
            or ``None``: rigid mounts.
    """

    rate: float
    attach: str
    drop_link_mass: float
    theta_q: tuple[int, int]
    theta_v: tuple[int, int]
    arm_end: tuple[int, int]
    link_end: tuple[int, int]
    cut: tuple[int, int]
    axis: np.ndarray
    mounts: object = None


def locate(model: pin.Model, cmodels, constraint_names, spec, axis_world, path: str):
    """The :class:`AntiRollBar` of a built axle model; refuses a bar that cannot work.

    Args:
        model: the axle's Pinocchio model (design pose at q = neutral).
        cmodels: its loop closures.
        constraint_names: their names, in order.
        spec: the file's :class:`~pinsusp.axle.file.AntiRollBarFile`.
        axis_world: the bar's unit axis u (world).
        path: the axle file (messages).

    Raises:
        ModelFileError: a side's drop link is at a dead centre of its arm at the design
            pose (the loop cannot fix the bar's angle: :data:`DEAD_CENTRE`); one line.
    """
    names = [bar_names(s) for s in SIDES]
    jid = [model.getJointId(n["theta"]) for n in names]
    bar = AntiRollBar(
        rate=float(spec.rate),
        attach=spec.attach,
        drop_link_mass=float(spec.drop_link_mass),
        theta_q=tuple(model.joints[j].idx_q for j in jid),
        theta_v=tuple(model.joints[j].idx_v for j in jid),
        arm_end=tuple(model.getFrameId(n["arm_end"]) for n in names),
        link_end=tuple(model.getFrameId(n["link_end"]) for n in names),
        cut=tuple(list(constraint_names).index(n["link_end"]) for n in names),
        axis=np.array(axis_world, dtype=float),
    )
    _check_assembles(model, cmodels, bar, names, path)
    return bar


def _check_assembles(model, cmodels, bar: AntiRollBar, names, path: str) -> None:
    data = model.createData()
    cdatas = pin.StdVec_RigidConstraintData()
    for cm in cmodels:
        cdatas.append(cm.createData())
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    for cm, cd in zip(cmodels, cdatas, strict=True):
        cm.calc(model, data, cd)
    jac = pin.getConstraintsJacobian(model, data, cmodels, cdatas)
    for side, n, cut in zip(SIDES, names, bar.cut, strict=True):
        cols = [model.joints[model.getJointId(c)].idx_v
                for c in (n["theta"], f"{n['link']}_a", f"{n['link']}_b")]  # fmt: skip
        sv = np.linalg.svd(jac[3 * cut : 3 * cut + 3][:, cols], compute_uv=False)
        if not sv[-1] > DEAD_CENTRE * sv[0]:
            raise ModelFileError(
                f"{path}: anti_roll_bar.link_end: the bar cannot assemble: the {side} drop "
                "link is at a dead centre of its arm (the arm's end moves normal to the link), "
                "so the loop does not fix the bar's angle"
            )


def twist(axle, q: np.ndarray) -> float:
    """φ = θ_L - θ_R (rad), the bar's twist (see the module docstring)."""
    b = axle.bar
    return float(q[b.theta_q[0]] - q[b.theta_q[1]])


def torque(axle, q: np.ndarray) -> float:
    """T = k φ (N m): the bar's torque (on the right half about +u; -T on the left)."""
    return axle.bar.rate * twist(axle, q)


def potential(axle, q: np.ndarray) -> float:
    """V = k φ² / 2 (J)."""
    return 0.5 * axle.bar.rate * twist(axle, q) ** 2


def generalised_force(axle, q: np.ndarray) -> np.ndarray:
    """Q = -dV/dq (nv): -T on the left half's velocity index, +T on the right's."""
    out = np.zeros(axle.model.nv)
    t = torque(axle, q)
    out[axle.bar.theta_v[0]] -= t
    out[axle.bar.theta_v[1]] += t
    return out


@dataclass(frozen=True, eq=False)
class BarElement:
    """The bar's torsion V = k φ² / 2 as a force element of the axle statics.

    Attributes:
        axle: the axle (with a bar).
        name: what it is in a message.
        group: its roll-stiffness column (``roll_stiffness_bar``).
    """

    axle: object
    name: str = "anti_roll_bar"
    group: str = "bar"

    def terms(self, problem, q, hessian):
        """(dV/dq, d²V/dq²): -Q and k e eᵀ (``None`` unless ``hessian``)."""
        grad = -generalised_force(self.axle, q)
        if not hessian:
            return grad, None
        e = np.zeros(self.axle.model.nv)
        e[self.axle.bar.theta_v[0]], e[self.axle.bar.theta_v[1]] = 1.0, -1.0
        return grad, self.axle.bar.rate * np.outer(e, e)

    def potential(self, problem, q) -> float:
        """V = k φ² / 2 (J)."""
        return potential(self.axle, q)


def bar_elements(axle) -> list:
    """The bar's statics elements: ``[BarElement(axle)]``, or ``[]`` without a bar."""
    return [] if axle.bar is None else [BarElement(axle)]
