"""Force elements and energy on the Pinocchio model (docs/model.md#force-elements).

- Suspension spring along the strut (MPS) or spring leg (DWB): the spring length
  is L = (slide length) - l7 with the slide length |o2 - p1| (MPS) or l8 = |o3 - p7|
  (DWB), which is the design length plus the sliding joint's coordinate.
  V = 1/2 ks (L - l0)^2; damper force -cs dL/dt (damped runs).
- Tyre: a vertical (Y0) spring-damper at the contact point p8, fixed in the
  knuckle: V = 1/2 kt (y - m5 g / kt)^2 with y the Y0 travel of p8, damper
  force -ct dy/dt (damped runs); bilateral, no x or z force.
- Gravity is the model's (``model.gravity``, -g along Y0) and enters through
  Pinocchio's dynamics; its potential is sum(m g y_COM) with y_COM in {0}.

- A damper on its own line (a file's ``[damper]``, :mod:`pinsusp.corner.line_elements`):
  force -c dL/dt along the line between its two points, L their distance; each such
  element is one of :attr:`ForceModel.lines`, after the others.
- The spring on its own line (``[spring]`` with ``top``/``bottom``):
  :attr:`ForceModel.spring_line`, a :class:`FrameSpringDamper` of rate ks, damping cs
  and rest length l0 + l7, the last of :attr:`ForceModel.lines`; the slide element
  :attr:`ForceModel.spring` then has rate and damping 0.  Whatever reads "the spring"
  (its length, force, motion ratio) reads :meth:`ForceModel.spring_length_gradient`.

The spring and the tyre are the elements :attr:`ForceModel.spring` and
:meth:`ForceModel.tyre`, the lines :class:`~pinsusp.model.elements.FrameSpringDamper`
(:mod:`pinsusp.model.elements`): their laws are the ones used here, in the statics, on
the ride rig and (as data) in the C++ kernel.

Every function evaluates at the state it is given (no cached kinematics), so
the forces are exact at each Runge-Kutta stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.corner.geometry import spring_mount_length
from pinsusp.corner.topologies import topology
from pinsusp.model.elements import FrameSpringDamper, JointSpringDamper, VerticalTyre

__all__ = [
    "ForceModel",
    "energy",
    "extra_force_elements",
    "force_function",
    "force_model",
    "force_warnings",
    "generalized_forces",
    "line_elements",
    "potential_energy",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ForceModel:
    """Constants and indices of the force elements of one suspension.

    Attributes:
        slide_index: index in q and v of the sliding joint (strut_l2 / leg_l8).
        slide_design: length of the slide at the design pose (m).
        l7, l0: non-spring length of the strut/leg and unstretched spring length (m).
        ks, cs, kt, ct: spring and damper rates (N/m, N s/m).
        tyre_offset: m5 g / kt (m), the tyre's static deflection at y = 0.
        p8_frame: frame id of the contact point.
        p8y_reference: the Y0 coordinate from which y is measured (m).
        spring_rest_q: the slide coordinate at which the spring is unstretched
            (L = l0), so that L - l0 = q[slide_index] - spring_rest_q.
        lines: springs and dampers on their own lines between two bodies (a file's
            ``[damper]``, then the spring's own line), on this suspension's model; empty
            for today's corners.
        spring_line: the coil spring on its own line (also the last of ``lines``), or
            None: the spring is on the slide.
        spring_design_length: the coil spring's length at the design pose (m).

    Y0 is the world z axis (the URDF writes the rotation of {0} exactly), so
    the tyre acts along world z.
    """

    slide_index: int
    slide_design: float
    l7: float
    l0: float
    ks: float
    cs: float
    kt: float
    ct: float
    tyre_offset: float
    p8_frame: int
    p8y_reference: float
    spring_rest_q: float
    lines: tuple[FrameSpringDamper, ...] = ()
    spring_line: FrameSpringDamper | None = None
    spring_design_length: float = float("nan")

    @property
    def p8_free_height(self) -> float:
        """Height (world z = Y0, m) of the contact point p8 at zero tyre force."""
        return self.tyre_offset + self.p8y_reference

    @property
    def spring_offset(self) -> float:
        """L - q[slide_index] (m): the spring length at a zero slide coordinate."""
        return self.slide_design - self.l7

    @property
    def spring_line_offset(self) -> float:
        """L - the line's length (m) for a spring on its own line: -l7 (its stops' offset)."""
        return -self.l7

    @property
    def spring(self) -> JointSpringDamper:
        """The coil spring and damper on the slide joint (rate and damping 0 with a spring line)."""
        on_slide = self.spring_line is None
        return JointSpringDamper(
            index=self.slide_index,
            rate=self.ks if on_slide else 0.0,
            damping=self.cs if on_slide else 0.0,
            rest=self.spring_rest_q,
            length_offset=self.spring_offset,
        )

    def tyre(self, *, unilateral: bool = False) -> VerticalTyre:
        """The vertical tyre at p8 (bilateral unless ``unilateral``)."""
        return VerticalTyre(
            frame=self.p8_frame,
            rate=self.kt,
            damping=self.ct,
            free_height=self.p8_free_height,
            unilateral=unilateral,
        )

    def spring_length(self, q: np.ndarray) -> float:
        """The slide's spring length L (m) at configuration q.

        :meth:`spring_length_gradient` gives the coil spring's, wherever it is.
        """
        return self.spring.length(q[self.slide_index])

    def spring_length_gradient(self, model, data, q: np.ndarray) -> tuple[float, np.ndarray]:
        """(L, dL/dq): the coil spring's length (m) and its gradient (nv), slide or own line.

        ``data``'s joint Jacobians are recomputed for a spring line (none for the slide).
        """
        if self.spring_line is None:
            grad = np.zeros(model.nv)
            grad[self.slide_index] = 1.0
            return float(self.spring.length(q[self.slide_index])), grad
        length, grad = self.spring_line.length_gradient(model, data, q)
        return length - self.l7, grad

    def spring_force(self, length: float) -> float:
        """The coil spring's force (N, compression positive) at spring length L (m).

        The law of the element that carries it: the slide's at the slide coordinate of
        that length, or the line's at the line length L + l7.
        """
        if self.spring_line is None:
            return self.spring.force(length - self.spring_offset, 0.0, False)[0]
        return self.spring_line.force_at_length(length + self.l7)


def force_model(susp) -> ForceModel:
    """The :class:`ForceModel` of a suspension."""
    fe = susp.geometry.forces
    slide = topology(susp.kind).spring_joint
    dampers = line_elements(susp)
    spring_line = _spring_line(susp, fe)
    if spring_line is None:
        design = spring_mount_length(susp.geometry) - fe.l7
    else:
        design = _given_spring_line(susp).design_length - fe.l7
    return ForceModel(
        slide_index=susp.joint_q[slide],
        slide_design=spring_mount_length(susp.geometry),
        l7=fe.l7,
        l0=fe.l0,
        ks=fe.ks,
        cs=fe.cs,
        kt=fe.kt,
        ct=fe.ct,
        tyre_offset=fe.tyre_preload_mass * fe.g / fe.kt,
        p8_frame=susp.frames["p8"],
        p8y_reference=float(susp.chart.p8_reference[1]),
        spring_rest_q=fe.l0 + fe.l7 - spring_mount_length(susp.geometry),
        lines=dampers if spring_line is None else (*dampers, spring_line),
        spring_line=spring_line,
        spring_design_length=float(design),
    )


def _given_spring_line(susp):
    """The file's spring line (:class:`pinsusp.corner.line_elements.LineElement`) or None."""
    return susp.geometry.extras.get("spring_line")


def _spring_line(susp, fe) -> FrameSpringDamper | None:
    """The coil spring on its own line (rate ks, damping cs, rest l0 + l7), or None."""
    line = _given_spring_line(susp)
    if line is None:
        return None
    (ja, pa), (jb, pb) = _line_ends(susp, line)
    return FrameSpringDamper(name="spring", joint_a=ja, point_a=pa, joint_b=jb, point_b=pb,
                             rate=fe.ks, damping=fe.cs, rest=fe.l0 + fe.l7)  # fmt: skip


def _line_ends(susp, line) -> list[tuple[int, np.ndarray]]:
    """(joint, point in the joint's frame) of each end of a file line (design pose)."""
    model = susp.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    ends = []
    for part, p0 in zip(line.parts, line.points, strict=True):
        joint = int(model.frames[model.getFrameId(part)].parentJoint)
        m = data.oMi[joint]
        ends.append((joint, m.rotation.T @ (susp.to_world(p0) - m.translation)))
    return ends


def line_elements(susp) -> tuple[FrameSpringDamper, ...]:
    """The file's springs and dampers on their own lines, on ``susp.model`` (may be empty).

    Each end is fixed in its part's link (the Pinocchio frame named after the part):
    its point, given at the design pose, is expressed in the frame of the joint that
    carries that link, at the model's neutral configuration (the design pose).  The rest
    length is the design length.
    """
    given = susp.geometry.extras.get("line_elements", ())
    out = []
    for line in given:
        (ja, pa), (jb, pb) = _line_ends(susp, line)
        out.append(FrameSpringDamper(name=line.name, joint_a=ja, point_a=pa, joint_b=jb,
                                     point_b=pb, rate=line.rate, damping=line.damping,
                                     rest=line.design_length))  # fmt: skip
    return tuple(out)


def force_function(susp, data, *, damper: bool):
    """A fast function (q, v) -> (tau, P) for the spring, damper and tyre forces.

    The constants are bound once; a call is one frame Jacobian, one frame
    placement and a few float operations (the hot path of every right-hand
    side).  Gravity is not included: Pinocchio's dynamics add it.

    Args:
        susp: the suspension.
        data: its workspace (``data.pin`` is overwritten by each call).
        damper: include the strut/leg and tyre dampers.

    Returns:
        f(q, v) returning tau (nv, N or N m per joint) and the power P (W)
        dissipated by the dampers.
    """
    fm = force_model(susp)
    model, pd = susp.model, data.pin
    jacobian, placement = pin.computeFrameJacobian, pin.updateFramePlacement
    spring, tyre = fm.spring, fm.tyre()
    i, fid = spring.index, tyre.frame
    spring_force, tyre_force = spring.force, tyre.force

    def forces(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, float]:
        tau = jacobian(model, pd, q, fid, _LWA)[2]  # d z / dv (a fresh row)
        z_rate = tau @ v if damper else 0.0
        f_tyre, p_tyre = tyre_force(placement(model, pd, fid).translation[2], z_rate, 0.0, 0.0,
                                    damper)  # fmt: skip
        f_spring, p_spring = spring_force(q[i], v[i], damper)
        tau *= f_tyre
        tau[i] += f_spring
        return tau, p_tyre + p_spring

    base = forces
    extras = extra_force_elements(susp)
    lines = fm.lines
    if not extras and not lines:  # ideal joints, one slide: the functions above, unchanged
        return base

    def with_extras(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, float]:
        tau, power = base(q, v)
        for element in extras:  # bushings (pinsusp.model.bushings), after the others
            t_e, p_e = element(q, v, damper)
            tau += t_e
            power += p_e
        for line in lines:  # springs and dampers on their own lines, last
            t_e, p_e = line.force(model, pd, q, v, damper)
            tau += t_e
            power += p_e
        return tau, power

    return with_extras


def extra_force_elements(susp) -> list:
    """Force elements beyond spring, damper and tyre: the bushings (empty for ideal joints).

    Each is a callable (q, v, damper) -> (tau, P) with a ``potential(q)`` method.
    """
    from pinsusp.model.bushings import bushing_forces

    b = bushing_forces(susp)
    return [] if b is None else [b]


def generalized_forces(
    susp, data, q: np.ndarray, v: np.ndarray, *, damper: bool
) -> tuple[np.ndarray, float]:
    """Joint forces of the spring, damper and tyre at (q, v) (gravity excluded).

    Args:
        susp: the suspension.
        data: its workspace (``data.pin`` is overwritten).
        q: configuration.
        v: joint velocity.
        damper: include the strut and tyre dampers.

    Returns:
        (tau, P): tau (nv) and the power P (W) dissipated by the dampers.
    """
    return force_function(susp, data, damper=damper)(q, v)


def potential_energy(susp, fm: ForceModel, data, q: np.ndarray) -> float:
    """V = sum(m g y_COM) + spring + tyre potentials (J), at configuration q."""
    model = susp.model
    pin.forwardKinematics(model, data.pin, q)
    v_grav = pin.computePotentialEnergy(model, data.pin)
    spring, tyre = fm.spring, fm.tyre()
    z = pin.updateFramePlacement(model, data.pin, tyre.frame).translation[2]
    v = float(v_grav + spring.potential(q[spring.index]) + tyre.potential(z))
    for element in extra_force_elements(susp):  # bushings; none for ideal joints
        v += element.potential(q)
    for line in fm.lines:  # springs on their own lines (a damper alone: 0)
        v += line.potential(model, data.pin, q)
    return v


def energy(susp, fm: ForceModel, data, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """Total energy H = T + V and kinetic energy T (J) at state (q, v)."""
    t = pin.computeKineticEnergy(susp.model, data.pin, q, v)
    return t + potential_energy(susp, fm, data, q), t


def force_warnings(
    susp, *, static_tyre_force: float | None = None, corner_load: float | None = None
) -> list[str]:
    """One-line warnings about the force elements' static state (empty when all is well).

    - The spring in tension at the design pose (spring length above its free length: a
      coil spring then pulls the wheel up, as in a converted model whose free length
      was given for another convention).
    - A negative static tyre force (the tyre pulling the wheel down), when the caller
      gives the static tyre force of its equilibrium (N, up on the wheel).

    Each names the option that fixes it: ``--corner-load N`` (the static tyre force at
    the design ride height, from which :mod:`pinsusp.analysis.corner_load` solves the
    spring free length); with a corner load given, a spring still in tension means the
    load is below what the unsprung weight alone puts on the tyre.

    Args:
        susp: the suspension.
        static_tyre_force: the tyre force at the caller's static equilibrium, or None.
        corner_load: the corner load the spring free length was solved from (N), or None
            (the file's free length).

    Returns:
        The warnings, each naming the option or file key to change.
    """
    fm = force_model(susp)
    out = []
    length = fm.spring_design_length
    if corner_load is None:
        fix = (
            f"give --corner-load N to solve it from the static tyre force, or change "
            f"{_free_length_key(susp.source)}"
        )
    else:
        fix = (
            f"corner load {corner_load:g} N is below the unsprung weight's share at the "
            "wheel: give a larger --corner-load"
        )
    if length > fm.l0:
        out.append(
            f"spring in tension at the design pose: length {length:.4g} m is above its free "
            f"length {fm.l0:.4g} m ({fix})"
        )
    if static_tyre_force is not None and static_tyre_force < 0.0:
        out.append(
            f"static tyre force {static_tyre_force:.4g} N is negative (the tyre pulls the "
            f"wheel down): give --corner-load N, or check "
            f"{_free_length_key(susp.source, dead=True)}"
        )
    return out


def _free_length_key(source: str, *, dead: bool = False) -> str:
    """Where the spring's free length is set: a hardpoint file's key, or a Chrono file's.

    A Chrono suspension file (JSON) names it ``Spring: Free Length`` (with its
    ``Preload``); pinsusp's own keys exist only once it is converted.
    """
    if str(source).lower().endswith(".json"):
        return (
            f'the Spring\'s "Free Length" (and "Preload") in {source}, or convert it with '
            "pinsusp convert and change spring.free_length"
        )
    return f"spring.free_length{' and spring.dead_length' if dead else ''} in {source}"
