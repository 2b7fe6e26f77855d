"""Massless links: which coordinates carry no inertia, whether the cuts fix them, the armature.

A body of mass 0 (Project Chrono's tie rods and spring-leg parts, ``--link-mass 0``) at the
end of a branch of the tree leaves the coordinates of the joints above it with no inertia at
all: a joint whose whole subtree has zero spatial inertia has an identically zero row and
column in M(q).  Pinocchio's ``constraintDynamics`` factors M first and fails (NaN) there,
although the KKT system [M J^T; J 0] stays nonsingular when the cuts fix those coordinates:
when J restricted to their columns has full column rank (M is then positive definite on the
null space of J).

:func:`regularise` checks that rank per massless body (a body with free motion is refused
in one line naming it) and gives those coordinates ``model.armature`` =
:data:`pinsusp.limits.MASSLESS_ARMATURE` (Pinocchio 4.1's ``crba``, hence
``constraintDynamics`` and ``computeKineticEnergy``, add it to M's diagonal; the C++
kernel carries it per joint: :mod:`pinsusp.native`).  docs/model.md states the effect.
Last, every motion the cuts leave free must move some inertia (M positive definite on
their null space): a massless part between two compliant joints (a massless rack between
a bushed inner tie-rod joint and its slider) has none although nothing above it is
inertialess; it is refused in one line naming its coordinates.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinsusp.errors import InputError
from pinsusp.limits import MASSLESS_ARMATURE
from pinsusp.model.urdf import BUSHING_JOINTS

__all__ = [
    "INERTIA_TOLERANCE",
    "RANK_TOLERANCE",
    "free_motion_message",
    "inertialess_joints",
    "regularise",
]

#: A singular value of the cut Jacobian's massless columns below this fraction of the
#: largest is a free motion (the columns are m/rad and 1: lever arms of 0.1-1 m).
RANK_TOLERANCE = 1e-9
#: A free motion whose mass (the smallest eigenvalue of M on the cuts' null space) is below
#: this fraction of the largest moves no inertia (shipped corners: 5e-4 and above).
INERTIA_TOLERANCE = 1e-12


def inertialess_joints(model: pin.Model) -> list[int]:
    """The joints (ids, model order) whose whole subtree has zero mass and rotational inertia."""
    empty = {j: model.inertias[j].mass == 0.0 and not np.any(model.inertias[j].inertia)
             for j in range(1, model.njoints)}  # fmt: skip
    for j in range(model.njoints - 1, 0, -1):  # children after parents: leaves first
        p = model.parents[j]
        if p > 0 and not empty[j]:
            empty[p] = False
    return [j for j in range(1, model.njoints) if empty[j]]


def _columns(model: pin.Model, joints) -> list[int]:
    return [model.joints[j].idx_v + k for j in joints for k in range(model.joints[j].nv)]


def _free_directions(jac: np.ndarray, cols: list[int]) -> np.ndarray:
    """An orthonormal basis (len(cols) x k) of the directions of ``cols`` the cuts leave free."""
    if not cols:
        return np.zeros((0, 0))
    _, sv, vt = np.linalg.svd(jac[:, cols])
    big = float(sv[0]) if sv.size else 0.0
    rank = int(np.sum(sv > RANK_TOLERANCE * big)) if big > 0.0 else 0
    return vt[rank:].T


def free_motion_message(bodies: list[str], free: int) -> str:
    """Why massless bodies with a free motion are refused (one line naming them)."""
    names = ", ".join(repr(b) for b in bodies)
    which = f"body {names} has" if len(bodies) == 1 else f"bodies {names} have"
    return (
        f"{which} mass 0 kg and {free} motion(s) the loop closures leave free (no inertia "
        "to move it: a singular mass matrix); give "
        + ("it" if len(bodies) == 1 else "one of them")
        + " a mass"
    )


def _body_chain(model: pin.Model, body: str, inertialess: set[int]) -> list[int]:
    """The inertialess joints from ``body``'s joint up to the first joint with inertia."""
    fid = model.getFrameId(body)
    if fid >= model.nframes:
        return []
    chain, j = [], model.frames[fid].parentJoint
    while j in inertialess:
        chain.append(j)
        j = model.parents[j]
    return chain[::-1]


def regularise(model: pin.Model, cmodels, bodies) -> list[int]:
    """Check the massless links are fixed by the cuts and give their coordinates the armature.

    Args:
        model: the corner's model at its design pose (q = 0); its armature is set in place.
        cmodels: the loop closures (``RigidConstraintModel``).
        bodies: {name: body with ``.mass``} of the geometry (names the refused body).

    Returns:
        The velocity indices given :data:`~pinsusp.limits.MASSLESS_ARMATURE` (empty for a
        model whose every branch carries inertia: the model is unchanged).

    Raises:
        InputError: a massless body (or, failing a name, the massless coordinates together)
            has a direction the cuts leave free; or, armature given, some free motion of
            the cuts still moves no inertia (named by its coordinates).
    """
    joints = inertialess_joints(model)
    hanging = _chain_on_massless_joint(model)
    if not joints and not hanging:
        return []  # every branch carries inertia, no compliant chain on a massless part
    jac = _cut_jacobian(model, cmodels)
    cols = _give_armature(model, jac, joints, bodies) if joints else []
    if hanging:
        _check_free_motions_have_inertia(model, jac)
    return cols


def _chain_on_massless_joint(model: pin.Model) -> bool:
    """Whether a bushing chain hangs from a moving joint whose own body has no inertia.

    E.g. a bushed inner tie-rod joint on a massless rack: the one case where a motion
    without inertia can hide behind a branch that carries some (the rack's slide against
    the bushing's translation).  Chains on the chassis or on a body with mass cannot.
    """
    for j in range(1, model.njoints):
        p = model.parents[j]
        if p == 0 or not model.names[j].endswith(BUSHING_JOINTS):
            continue
        own = model.inertias[p]
        if (
            own.mass == 0.0
            and not np.any(own.inertia)
            and not model.names[p].endswith(BUSHING_JOINTS)
        ):
            return True
    return False


def _cut_jacobian(model: pin.Model, cmodels) -> np.ndarray:
    """The loop closures' Jacobian at the design pose (q = 0), rows x nv (0 rows: no cut)."""
    if not len(cmodels):
        return np.zeros((0, model.nv))
    data = model.createData()
    cdatas = pin.StdVec_RigidConstraintData()
    for cm in cmodels:
        cdatas.append(cm.createData())
    pin.computeJointJacobians(model, data, np.zeros(model.nq))
    for cm, cd in zip(cmodels, cdatas, strict=True):
        cm.calc(model, data, cd)
    return np.array(pin.getConstraintsJacobian(model, data, cmodels, cdatas))


def _check_free_motions_have_inertia(model: pin.Model, jac: np.ndarray) -> None:
    """Refuse a motion the cuts leave free that moves no inertia (a singular mass matrix).

    M (armature included) restricted to the null space N of the cut Jacobian: N^T M N must be
    positive definite, its smallest eigenvalue above :data:`INERTIA_TOLERANCE` of its largest
    (the shipped corners: 5e-4 or more; a massless link's armature 1e-7).  Such a motion that
    no massless body explains alone: e.g. a massless rack between two bushings, or between a
    bushed inner tie-rod joint and its slider (the file refuses both first, naming the keys).
    """
    nullspace = _free_directions(jac, list(range(model.nv))) if jac.shape[0] else np.eye(model.nv)
    if not nullspace.shape[1]:
        return
    m = pin.crba(model, model.createData(), np.zeros(model.nq))
    m = 0.5 * (m + m.T)
    ev, vec = np.linalg.eigh(nullspace.T @ m @ nullspace)
    if ev[0] > INERTIA_TOLERANCE * max(ev[-1], 0.0):
        return
    motion = nullspace @ vec[:, 0]
    names = [model.names[j] for j in range(1, model.njoints)
             for k in range(model.joints[j].nv)
             if abs(motion[model.joints[j].idx_v + k]) > 0.1 * np.max(np.abs(motion))]  # fmt: skip
    raise InputError(
        f"a motion the loop closures leave free moves no inertia (coordinates "
        f"{', '.join(dict.fromkeys(names))}: a singular mass matrix); give the parts it "
        "moves a mass"
    )


def _give_armature(model: pin.Model, jac: np.ndarray, joints: list[int], bodies) -> list[int]:
    """The massless bodies' checks and their coordinates' armature (:func:`regularise`)."""
    inertialess = set(joints)
    chains = {name: _body_chain(model, name, inertialess)
              for name, body in bodies.items() if body.mass == 0.0}  # fmt: skip
    for name, chain in chains.items():  # a body alone (the others held)
        free = _free_directions(jac, _columns(model, chain)).shape[1]
        if free:
            raise InputError(free_motion_message([name], free))
    cols = _columns(model, joints)
    basis = _free_directions(jac, cols)
    if basis.shape[1]:  # together: name the massless bodies the free motions move
        moving = {c for c, row in zip(cols, basis, strict=True) if np.abs(row).max() > 1e-6}
        names = [n for n, ch in chains.items() if moving & set(_columns(model, ch))]
        raise InputError(free_motion_message(names or sorted(chains), basis.shape[1]))
    armature = np.array(model.armature, dtype=float)
    armature[cols] = np.maximum(armature[cols], MASSLESS_ARMATURE)
    model.armature = armature
    return cols
