"""The anti-roll bar's optional mount bushings: compliant chains and their force element.

An ``[anti_roll_bar]`` with ``mount_radial_n_per_m`` and/or ``mount_axial_n_per_m``
(docs/axle.md, "Bar mount bushings") frees each bar half to translate at its mount:
the half's hinge about the bar's axis u sits on a chain of prismatic joints from the
chassis at the mount point, as a corner's bushed mount (:mod:`pinsusp.model.urdf`,
``<mount>_bush_x``, ``_bush_y``, ``_bush_z``: radial 1, radial 2, axial), with only the
directions that have a rate (a missing rate is rigid: no joint).  The halves keep their
axes parallel to u (the bar's bending and the bushings' conical rates are not
modelled: the bar is rigid in bending between its mounts).

The bushings' potential is the corner's bushing element
(:class:`pinsusp.model.bushings.BushingForces` of one linear
:class:`~pinsusp.model.bushings.MountElement` per side, T = I on the chain's
translations): V = sum 1/2 k t^2, exact and constant in its Hessian.  It is a statics
element of group ``bar`` (:func:`mount_elements`), so the bar's roll stiffness is that
of the bar and its mounts in series.  The kinematics hold the chains at t = 0
(:attr:`pinsusp.axle.model.Axle.held`: the corners' kinematics do not depend on them);
the statics free them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.axle.compose import BAR_AXIS, SIDES, bar_names
from pinsusp.model.bushings import BushingForces, MountElement
from pinsusp.model.urdf import BUSHING_JOINTS

__all__ = [
    "MountBushingElement",
    "MountBushings",
    "add_mount_chains",
    "armature_cuts",
    "chain_names",
    "locate_mounts",
    "mount_elements",
]

_SLIDE = (-0.3, 0.3)


def chain_names(spec) -> list[tuple[str, int]]:
    """(joint suffix, direction index 0/1/2) of the compliant directions the file gives."""
    out = []
    if spec.mount_radial is not None:
        out += [(BUSHING_JOINTS[0], 0), (BUSHING_JOINTS[1], 1)]
    if spec.mount_axial is not None:
        out.append((BUSHING_JOINTS[2], 2))
    return out


def _directions(u: np.ndarray) -> np.ndarray:
    """Rows: radial 1 (the ISO vertical normal to u), radial 2, axial u ({0} axes)."""
    up = np.array([0.0, 1.0, 0.0])  # ISO z is Y0
    r1 = up - (up @ u) * u
    if not np.linalg.norm(r1) > 1e-6:  # a vertical bar: any normal
        r1 = np.array([1.0, 0.0, 0.0]) - u[0] * u
    r1 /= np.linalg.norm(r1)
    return np.array([r1, np.cross(u, r1), u])


def add_mount_chains(tree, geom, spec) -> None:
    """Put each bar half's hinge on its compliant chain at the mount (edits ``tree``).

    Args:
        tree: the axle's open tree (:func:`pinsusp.model.urdf.urdf_tree`).
        geom: the axle's geometry (the bar's points and axis, {0}).
        spec: the file's :class:`~pinsusp.axle.file.AntiRollBarFile` (with a rate).
    """
    dirs = _directions(np.array(geom.axes[BAR_AXIS], dtype=float))
    for side in SIDES:
        n = bar_names(side)
        at = next(i for i, j in enumerate(tree.joints) if j.name == n["theta"])
        origin = np.array(geom.hardpoints[n["mount"]], dtype=float)
        prev = tree.joints[at].parent
        for suffix, k in chain_names(spec):
            name = f"{n['mount']}_{suffix}"
            tree.link(f"{name}_link", origin)
            tree.joint(name, "prismatic", prev, f"{name}_link", tuple(dirs[k]), _SLIDE)
            tree.joints.insert(at, tree.joints.pop())
            at += 1
            prev = f"{name}_link"
        tree.joints[at].parent = prev


def armature_cuts(model, cmodels, spec) -> list:
    """The loop closures plus, with bushed mounts, one cut holding each chain's end.

    For the massless-link check and armature (:func:`pinsusp.model.massless.regularise`):
    a massless bar half and drop link on a compliant mount have no inertia along the
    chain, which the loops leave free (the bushing holds it, a stiffness, not an
    inertia); with the chain's end held to the chassis (a ``CONTACT_3D`` at its origin)
    the check sees the bar as with rigid mounts, and every inertialess coordinate, the
    chain's included, gets the armature.  Only for that call: the model's loops are
    ``cmodels``.
    """
    out = list(cmodels)
    if spec is None or not spec.bushed:
        return out
    pd = model.createData()
    pin.forwardKinematics(model, pd, pin.neutral(model))
    for side in SIDES:
        last = f"{bar_names(side)['mount']}_{chain_names(spec)[-1][0]}"
        j = model.getJointId(last)
        out.append(pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, j, pin.SE3.Identity(), 0, pd.oMi[j],
            pin.ReferenceFrame.LOCAL,
        ))  # fmt: skip
    return out


@dataclass(frozen=True, eq=False)
class MountBushings:
    """Where the mount chains live in the axle model.

    Attributes:
        index: per side, the chain's q (= v) indices (radial 1, radial 2, axial as given).
        rates: per side, their rates (N/m).
    """

    index: tuple[tuple[int, ...], tuple[int, ...]]
    rates: tuple[tuple[float, ...], tuple[float, ...]]

    @property
    def held(self) -> tuple[int, ...]:
        """Every chain coordinate (both sides): the rows the kinematics hold at 0."""
        return self.index[0] + self.index[1]


def locate_mounts(model, spec) -> MountBushings | None:
    """The :class:`MountBushings` of a built model, or ``None``: rigid mounts."""
    if spec is None or not spec.bushed:
        return None
    rate = {0: spec.mount_radial, 1: spec.mount_radial, 2: spec.mount_axial}
    index, rates = [], []
    for side in SIDES:
        n = bar_names(side)
        names = chain_names(spec)
        index.append(tuple(model.joints[model.getJointId(f"{n['mount']}_{s}")].idx_q
                           for s, _ in names))  # fmt: skip
        rates.append(tuple(float(rate[k]) for _, k in names))
    return MountBushings(tuple(index), tuple(rates))


@dataclass(frozen=True, eq=False)
class MountBushingElement:
    """The mount bushings as a statics element (the corner's bushing force, group ``bar``).

    Attributes:
        forces: the :class:`~pinsusp.model.bushings.BushingForces` of both mounts.
        name: what it is in a message.
        group: its roll-stiffness column: the bar's (bar and mounts in series).
    """

    forces: BushingForces
    name: str = "anti_roll_bar_mounts"
    group: str = "bar"

    def terms(self, problem, q, hessian):
        """(dV/dq, d2V/dq2): K t and K (``None`` unless ``hessian``)."""
        g, h = self.forces.gradient_hessian(q)
        return g, (h if hessian else None)

    def potential(self, problem, q) -> float:
        """V = sum 1/2 k t^2 (J)."""
        return self.forces.potential(q)


def mount_elements(axle) -> list:
    """The mount bushings' statics element, or ``[]`` (no bar, or rigid mounts)."""
    mounts = None if axle.bar is None else axle.bar.mounts
    if mounts is None:
        return []
    elements = []
    for side, idx, k in zip(SIDES, mounts.index, mounts.rates, strict=True):
        n = len(idx)
        kk = np.diag(k)
        elements.append(MountElement(
            f"{side}_arb_mount", np.array(idx), [np.eye(n)], [np.array(k)], [np.zeros(n)],
            [None], kk, np.zeros((n, n)),
        ))  # fmt: skip
    return [MountBushingElement(BushingForces(elements, None, axle.model.nv))]
