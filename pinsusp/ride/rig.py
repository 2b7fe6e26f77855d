"""The quarter-car post rig: the corner's chassis on a vertical slide, a road under the tyre.

The rig model is the suspension's URDF parsed with a vertical prismatic root
joint (``pin.JointModelPZ``, ISO z = Y0) that carries the chassis link, to
which the sprung mass ``m_s`` is added (a point mass at o1: on a pure
translation its position and rotational inertia do not enter the dynamics).
With the rack held (default) the rack joint is removed with
``pin.buildReducedModel`` (locked at ``rack_position``); ``--rack free`` keeps
the report's free massless rack.  ``fixed_body`` keeps the fixed chassis (no
root joint).  The loop closures are rebuilt on the new model from the same
named frames (:data:`pinsusp.model.suspension.CUTS`), so the rig is a
:class:`~pinsusp.model.suspension.Suspension` and every model-level function
(forces, projection, closure Jacobians) works on it.

Independent coordinates u (the rig's chart; ``Rig.coordinate_names``):

- ``body_z``: the chassis height z_b (m) (absent with a fixed body);
- ``travel``: wheel travel relative to the chassis, y = z_p8 - z_b - p8_ref (m),
  bump positive (the report's y);
- ``rack``: rack travel s (m) (only with a free rack);
- on a bushed corner, its bushing coordinates (joints ``*_bush_*``,
  :func:`pinsusp.model.held.bushing_coordinates`; m and rad).

A configuration for u comes from the fixed-chassis closed-loop kinematics
(:func:`pinsusp.model.kinematics.solve`) at (s, y), with z_b prepended: the
chassis translates rigidly, so the linkage's shape only depends on (s, y)
(bushed: on (s, y, bushing coordinates), :func:`pinsusp.model.held.chart_solve`).
The bushings act on the rig as on the fixed corner (a held rack is locked
away with its mounting; a free one's mounting is commanded to ``rack_position``).

Default sprung mass: m_s g = F_tyre - m_moving g at the fixed-chassis static
equilibrium with the rack at ``rack_position``
(:func:`pinsusp.analysis.equilibrium.static_equilibrium`),
which makes that equilibrium the rig's with z_b = 0.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.corner.topologies import topology
from pinsusp.errors import InputError
from pinsusp.limits import (
    MAX_PLAUSIBLE_TYRE_DAMPING,
    MAX_TYRE_DAMPING,
    RIDE_TYRE_DAMPING,
    SPRUNG_MASS_MIN,
)
from pinsusp.model import held, massless
from pinsusp.model import kinematics as kin
from pinsusp.model.bushings import bushing_forces
from pinsusp.model.closed_loop import loop_fields
from pinsusp.model.forces import ForceModel, force_model
from pinsusp.model.suspension import Suspension, create_data

__all__ = [
    "MAX_PLAUSIBLE_TYRE_DAMPING",
    "RACK_MODES",
    "RIDE_TYRE_DAMPING",
    "Rig",
    "RigParameters",
    "build_rig",
    "new_data",
    "rig_configuration",
    "rig_coordinates",
    "rig_jacobian",
    "rig_tyre_damping",
    "tyre_damping_text",
    "tyre_damping_warning",
]

RACK_MODES = ("held", "free")

# RIDE_TYRE_DAMPING (the rig's ct when the model's is not a tyre's) and
# MAX_PLAUSIBLE_TYRE_DAMPING (the warning's bound) are pinsusp.limits' (with their reasons;
# one definition, which the command line's help reads too).


@dataclass(frozen=True)
class RigParameters:
    """Choices of the rig (SI units).

    Attributes:
        sprung_mass: m_s (kg), or None for the default (module docstring).
        fixed_body: keep the chassis fixed (no body coordinate).
        rack: ``"held"`` (locked at ``rack_position``) or ``"free"``.
        rack_position: s at which the rack is held (m).
        tyre_damping: tyre damper ct (N s/m), or None for the default
            (:func:`rig_tyre_damping`).
    """

    sprung_mass: float | None = None
    fixed_body: bool = False
    rack: str = "held"
    rack_position: float = 0.0
    tyre_damping: float | None = None


@dataclass(frozen=True)
class Rig:
    """A corner on the post rig.

    Attributes:
        base: the fixed-chassis suspension it was built from.
        susp: the rig's suspension (model, closures, frames, joint indices).
        params: the rig choices.
        sprung_mass: m_s (kg), 0 with a fixed body.
        moving_mass: total mass of the suspension's moving bodies (kg).
        fm: the force model of ``susp`` (ct: :attr:`tyre_damping_source`).
        body_index: index of z_b in q and v, or None.
        rack_index: index of s in q and v (free rack), or None.
        coordinate_names: names of u.
        base_to_rig: index map: rig q[k] = base q[base_to_rig[k]] for k not the body.
        rig_joints: the rig indices that ``base_to_rig`` fills.
        default_equilibrium: the fixed-chassis equilibrium used for the default m_s.
        bushing_index: the bushing coordinates' indices in the rig's q (empty: ideal joints).
        base_bushing_index: the same coordinates' indices in the base's q.
        tyre_damping_source: where ``fm.ct`` comes from: ``"given"``
            (``params.tyre_damping``), ``"model"`` (the model's, plausible) or
            ``"default"`` (:data:`RIDE_TYRE_DAMPING`: the model's is above
            :data:`MAX_PLAUSIBLE_TYRE_DAMPING`).
        model_tyre_damping: the model's own ct (N s/m; the free fall's).
    """

    base: Suspension
    susp: Suspension
    params: RigParameters
    sprung_mass: float
    moving_mass: float
    fm: ForceModel
    body_index: int | None
    rack_index: int | None
    coordinate_names: tuple[str, ...]
    base_to_rig: np.ndarray
    rig_joints: np.ndarray
    default_equilibrium: object
    bushing_index: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, int))
    base_bushing_index: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, int))
    tyre_damping_source: str = "given"
    model_tyre_damping: float | None = None

    @property
    def bushed(self) -> bool:
        """True when the corner has bushing coordinates."""
        return len(self.bushing_index) > 0

    @property
    def nu(self) -> int:
        """Number of independent coordinates (the rig's mobility)."""
        return len(self.coordinate_names)

    @property
    def g(self) -> float:
        """Gravity (m/s^2)."""
        return self.base.geometry.forces.g


def rig_tyre_damping(model_ct: float, given: float | None = None) -> tuple[float, str]:
    """The rig's tyre damping (N s/m) and its source (:attr:`Rig.tyre_damping_source`).

    Args:
        model_ct: the model's tyre damping (``tyre.damping``; the free fall's).
        given: an explicit value (``--tyre-damping`` or the file's ``[rig]`` table), or None.
    """
    if given is not None:
        return float(given), "given"
    if model_ct <= MAX_PLAUSIBLE_TYRE_DAMPING:
        return float(model_ct), "model"
    return RIDE_TYRE_DAMPING, "default"


def tyre_damping_warning(rig: Rig) -> str | None:
    """One line when the rig's tyre damping is above :data:`MAX_PLAUSIBLE_TYRE_DAMPING`."""
    ct = rig.fm.ct
    if not ct > MAX_PLAUSIBLE_TYRE_DAMPING:
        return None
    return (
        f"tyre damping {ct:g} N s/m is above the {MAX_PLAUSIBLE_TYRE_DAMPING:g} N s/m a tyre "
        f"has (real tyres: a few hundred to a few thousand N s/m); --tyre-damping "
        f"{RIDE_TYRE_DAMPING:g} is a physical value"
    )


def tyre_damping_text(rig: Rig) -> str:
    """The tyre damping and where it comes from, for the outputs (e.g. ``ct 500 N s/m ...``)."""
    ct = rig.fm.ct
    if rig.tyre_damping_source == "given":
        return f"ct {ct:g} N s/m (given)"
    if rig.tyre_damping_source == "model":
        return f"ct {ct:g} N s/m (default: the model's)"
    return (
        f"ct {ct:g} N s/m (default; the model's {rig.model_tyre_damping:g} N s/m, the free "
        f"fall's, is above {MAX_PLAUSIBLE_TYRE_DAMPING:g}: --tyre-damping "
        f"{rig.model_tyre_damping:g} for it)"
    )


def _positive_or_none(name: str, val) -> None:
    if val is not None and not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
        raise InputError(f"{name} must be a positive finite number, got {val!r}")


def build_rig(base: Suspension, params: RigParameters | None = None) -> Rig:
    """Build the post-rig model of a corner.

    Args:
        base: the fixed-chassis suspension (:func:`pinsusp.load`).
        params: the rig choices (default :class:`RigParameters`).

    Raises:
        InputError: an unknown rack mode, a non-positive mass or damping, a
            non-finite rack position.
        UnreachableError: the fixed-chassis equilibrium does not exist.
    """
    p = params or RigParameters()
    if p.rack not in RACK_MODES:
        raise InputError(f"unknown rack mode {p.rack!r}; valid: {', '.join(RACK_MODES)}")
    _positive_or_none("sprung mass", p.sprung_mass)
    if p.sprung_mass is not None and p.sprung_mass < SPRUNG_MASS_MIN:
        raise InputError(
            f"sprung mass (--sprung-mass) must be at least {SPRUNG_MASS_MIN:g} kg (a quarter "
            f"car's is 60-500 kg; --fixed-body for none), got {p.sprung_mass!r}"
        )
    if p.tyre_damping is not None and not (math.isfinite(p.tyre_damping) and p.tyre_damping >= 0):
        raise InputError(
            f"tyre damping must be a non-negative finite number, got {p.tyre_damping!r}"
        )
    if p.tyre_damping is not None and p.tyre_damping > MAX_TYRE_DAMPING:
        raise InputError(
            f"tyre damping {p.tyre_damping:g} N s/m is above the limit of {MAX_TYRE_DAMPING:g} "
            f"N s/m ({MAX_TYRE_DAMPING / MAX_PLAUSIBLE_TYRE_DAMPING:g} x the "
            f"{MAX_PLAUSIBLE_TYRE_DAMPING:g} N s/m a tyre plausibly has)"
        )
    if not math.isfinite(p.rack_position):
        raise InputError(f"rack position must be finite, got {p.rack_position!r}")
    if base.rack_index is None and p.rack == "free":
        raise InputError(f"{base.name} has no steering (no rack): --rack free needs a rack")
    xml = base.urdf
    if p.fixed_body:
        model = pin.buildModelFromXML(xml)
    else:
        model = pin.buildModelFromXML(xml, pin.JointModelPZ())
    model.gravity = pin.Motion(np.array([0.0, 0.0, -base.geometry.forces.g]), np.zeros(3))
    visual = pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.VISUAL)
    moving = float(sum(model.inertias[j].mass for j in range(1, model.njoints)))
    eq = static_equilibrium(base, rack=p.rack_position, tol=1e-9)
    if p.fixed_body:
        m_s = 0.0
    elif p.sprung_mass is None:
        m_s = (eq.tyre_force - moving * base.geometry.forces.g) / base.geometry.forces.g
        if not m_s > 0:
            raise InputError(
                f"{base.name}: the default sprung mass is not positive ({m_s:.4g} kg: tyre force "
                f"{eq.tyre_force:.4g} N at the fixed-chassis equilibrium); give --sprung-mass, or "
                "--corner-load N (ride) to solve the spring free length from the tyre force"
            )
    else:
        m_s = float(p.sprung_mass)
    if not p.fixed_body:
        model.inertias[1] = model.inertias[1] + pin.Inertia(m_s, np.zeros(3), np.zeros((3, 3)))
    if p.rack == "held" and base.rack_index is not None:  # no rack: nothing to lock
        q_ref = pin.neutral(model)
        rack_name = next(n for n, i in base.joint_q.items() if i == base.rack_index)
        rack_jid = model.getJointId(rack_name)
        q_ref[model.joints[rack_jid].idx_q] = p.rack_position
        model, visual = pin.buildReducedModel(model, visual, [rack_jid], q_ref)
        model.gravity = pin.Motion(np.array([0.0, 0.0, -base.geometry.forces.g]), np.zeros(3))
    susp = _rebuild(base, model, visual)
    fm = force_model(susp)
    model_ct = fm.ct
    ct, ct_source = rig_tyre_damping(model_ct, p.tyre_damping)
    if ct != fm.ct:
        fm = dataclasses.replace(fm, ct=ct)
    body_index = None if p.fixed_body else 0
    rack_index = susp.rack_index if p.rack == "free" else None
    bnames, base_bi = held.bushing_coordinates(base)
    names = (
        (() if p.fixed_body else ("body_z",))
        + ("travel",)
        + (("rack",) if p.rack == "free" else ())
        + bnames
    )
    bush = bushing_forces(susp)
    if bush is not None:  # the rig's own force element (a fresh suspension object)
        bush.rack_command = p.rack_position
    rig_idx = [susp.joint_q[n] for n in susp.joint_q if n in base.joint_q]
    base_idx = [base.joint_q[n] for n in susp.joint_q if n in base.joint_q]
    return Rig(
        base=base,
        susp=susp,
        params=p,
        sprung_mass=float(m_s),
        moving_mass=moving,
        fm=fm,
        body_index=body_index,
        rack_index=rack_index,
        coordinate_names=names,
        base_to_rig=np.array(base_idx, dtype=int),
        rig_joints=np.array(rig_idx, dtype=int),
        default_equilibrium=eq,
        bushing_index=np.array([susp.joint_q[n] for n in bnames], dtype=int),
        base_bushing_index=base_bi,
        tyre_damping_source=ct_source,
        model_tyre_damping=float(model_ct),
    )


def _rebuild(base: Suspension, model: pin.Model, visual) -> Suspension:
    """The base suspension's closures, frames and indices on a new model."""
    loops = loop_fields(model, topology(base.kind))
    massless.regularise(model, loops["constraint_models"], base.geometry.bodies)  # as build()
    return dataclasses.replace(base, model=model, visual_model=visual, **loops)


def _split_u(rig: Rig, u) -> tuple[float, float, float, np.ndarray]:
    """(z_b, y, s, bushing coordinates) of independent coordinates u."""
    u = np.asarray(u, dtype=float)
    k = 0
    zb = 0.0
    if rig.body_index is not None:
        zb = float(u[0])
        k = 1
    y = float(u[k])
    s = float(u[k + 1]) if rig.rack_index is not None else rig.params.rack_position
    nb = len(rig.bushing_index)
    return zb, y, s, u[len(u) - nb :]


def rig_configuration(rig: Rig, base_data, u, q0_base: np.ndarray | None = None):
    """Rig configuration q at independent coordinates u.

    Args:
        rig: the rig.
        base_data: a workspace of ``rig.base`` (``create_data(rig.base)``).
        u: independent coordinates (``rig.coordinate_names``; m).
        q0_base: a fixed-chassis configuration to warm-start from.

    Returns:
        (q, q_base): the rig's q and the fixed-chassis q at (s, y).

    Raises:
        UnreachableError: (s, y) is not reachable on the assembly branch.
    """
    zb, y, s, b = _split_u(rig, u)
    if rig.bushed:
        qb = held.chart_solve(rig.base, base_data, s, y, b, q0_base)
    else:
        qb = kin.solve(rig.base, base_data, s, y, q0_base)
    return _to_rig(rig, qb, zb), qb


def _to_rig(rig: Rig, q_base: np.ndarray, zb: float) -> np.ndarray:
    q = np.zeros(rig.susp.model.nq)
    q[rig.rig_joints] = q_base[rig.base_to_rig]
    if rig.body_index is not None:
        q[rig.body_index] = zb
    return q


def rig_jacobian(rig: Rig, base_data, q_base: np.ndarray) -> np.ndarray:
    """X = dq/du of the rig (nv x nu): joint velocities per unit rate of each coordinate."""
    if rig.bushed:  # columns d q_base / d(s, y, bushing coordinates)
        jb = held.chart_jacobian(rig.base, base_data, q_base)
    else:  # columns d q_base/ds, d q_base/dy
        jb = kin.actuator_jacobian(rig.base, base_data, q_base)
    nv = rig.susp.model.nv
    cols = []
    if rig.body_index is not None:
        e = np.zeros(nv)
        e[rig.body_index] = 1.0
        cols.append(e)
    bush_cols = tuple(range(2, 2 + len(rig.bushing_index)))
    for k in (1,) + ((0,) if rig.rack_index is not None else ()) + bush_cols:
        c = np.zeros(nv)
        c[rig.rig_joints] = jb[rig.base_to_rig, k]
        cols.append(c)
    return np.column_stack(cols)


def rig_coordinates(rig: Rig, data, q: np.ndarray) -> np.ndarray:
    """Independent coordinates u of a rig configuration (m).

    Args:
        rig: the rig.
        data: a workspace of ``rig.susp``.
        q: rig configuration.
    """
    pin.forwardKinematics(rig.susp.model, data.pin, q)
    z8 = pin.updateFramePlacement(rig.susp.model, data.pin, rig.fm.p8_frame).translation[2]
    out = []
    zb = 0.0
    if rig.body_index is not None:
        zb = float(q[rig.body_index])
        out.append(zb)
    out.append(float(z8 - zb - rig.fm.p8y_reference))
    if rig.rack_index is not None:
        out.append(float(q[rig.rack_index]))
    out.extend(float(x) for x in q[rig.bushing_index])
    return np.array(out)


def new_data(rig: Rig):
    """(rig workspace, base workspace)."""
    return create_data(rig.susp), create_data(rig.base)
