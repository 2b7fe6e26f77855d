"""Force elements of the rig: spring, damper, travel stops, and the tyre on the road.

The tyre is the report's vertical spring-damper at the contact point p8, acting
between p8 and the road height under it, z_r(t) (a post rig): with the tyre
deflection d = z_p8 - z_r - z_free (negative in compression; z_free = p8_ref +
m5 g / kt, the report's preload offset) and its rate d' = z_p8' - z_r',

- ``bilateral`` (the report's): F = -kt d - ct d' (it pulls when d > 0);
- ``unilateral``: in contact (d < 0) F = max(0, -kt d - ct d'), else F = 0.

F acts upwards on the wheel (world z = Y0).  Its potential is 1/2 kt d^2
(unilateral: 1/2 kt min(d, 0)^2); the tyre dissipates (F_spring - F) d'
(= ct d'^2 while the force is not clipped), so that, with the strut damper
dissipating cs L'^2, the energy balance is

    H(t) - H(0) = W_road - W_damp,   W_road = int F z_r' dt.

Travel stops (optional): progressive springs on the spring length L, a force
k_stop (L_bump - L)^2 pushing L longer below the bump-stop length and
k_stop (L - L_rebound)^2 pushing it shorter above the rebound-stop length: C1
at contact (force and its slope vanish), potential k_stop d^3 / 3.  L is the coil
spring's length wherever the spring is (:meth:`Stops.on`): on the slide, a
:class:`~pinsusp.model.elements.JointStop` on the slide coordinate; on its own line
(a file's ``[spring]`` with ``top``/``bottom``), a
:class:`~pinsusp.model.elements.FrameStop` on that line's length less l7.  With
``Stops(line="damper")`` L is the length of the damper on its own line (a file's
``[damper]``, eye to eye), a ``FrameStop`` between its two points.

A damper on its own line (a file's ``[damper]``) is one of ``rig.fm.lines``
(:class:`~pinsusp.model.elements.FrameSpringDamper`, on the rig's model): -c L' along
its line, dissipating c L'^2, summed last.

Each law is its element's (:mod:`pinsusp.model.elements`): the rig's spring and tyre are
``rig.fm.spring`` and ``rig.fm.tyre(...)``, the stops :meth:`Stops.on`; the C++
kernel is handed the same elements (:func:`pinsusp.native.ride_kernel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.errors import InputError
from pinsusp.limits import STOP_LENGTH_MAX
from pinsusp.model.bushings import bushing_forces
from pinsusp.model.elements import FrameStop, JointSpringDamper, JointStop

__all__ = ["STOP_LINES", "TYRE_MODES", "Stops", "ride_force_function", "ride_potential"]

TYRE_MODES = ("bilateral", "unilateral")
#: Where the travel stops may act (:attr:`Stops.line`): the coil spring's or the damper's length.
STOP_LINES = ("spring", "damper")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Stops:
    """Bump and rebound stops on the spring's (or the damper's) length (m, N/m^2).

    Attributes:
        bump_length: the length below which the bump stop acts, or None.
        rebound_length: the length above which the rebound stop acts, or None.
        rate: k_stop in F = k_stop d^2 (N/m^2).
        line: ``"spring"`` (the coil spring's length, wherever the spring is) or
            ``"damper"`` (the length of the damper on its own line, eye to eye: a file's
            ``[damper]`` ``top`` to ``bottom``), :data:`STOP_LINES`.
    """

    bump_length: float | None = None
    rebound_length: float | None = None
    rate: float = 1e8
    line: str = "spring"

    def __post_init__(self) -> None:
        if self.line not in STOP_LINES:
            raise InputError(
                f"stops on {self.line!r}: the stops go on one of {', '.join(STOP_LINES)}"
            )
        for name, v in (
            ("bump stop length", self.bump_length),
            ("rebound stop length", self.rebound_length),
        ):
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive finite number of metres, got {v!r}")
            if v is not None and v > STOP_LENGTH_MAX:
                raise InputError(
                    f"{name} (--{name[:-7].replace(' ', '-')}) must be at most "
                    f"{STOP_LENGTH_MAX:g} m (a spring's or damper's length; "
                    f"pinsusp.limits.STOP_LENGTH_MAX), got {v!r}"
                )
        if not (math.isfinite(self.rate) and self.rate > 0):
            raise InputError(f"stop rate must be a positive finite number, got {self.rate!r}")
        if (
            self.bump_length is not None
            and self.rebound_length is not None
            and self.bump_length >= self.rebound_length
        ):
            raise InputError(
                f"bump stop length {self.bump_length!r} m must be below the rebound stop length "
                f"{self.rebound_length!r} m"
            )

    @property
    def active(self) -> bool:
        """True when a stop is set."""
        return self.bump_length is not None or self.rebound_length is not None

    def element(self, spring: JointSpringDamper) -> JointStop:
        """The stops as a force element on the spring's joint and length."""
        return JointStop(
            index=spring.index,
            length_offset=spring.length_offset,
            rate=self.rate,
            bump=self.bump_length,
            rebound=self.rebound_length,
        )

    def on(self, fm) -> JointStop | FrameStop:
        """The stops as the force element on :attr:`line` of the force model ``fm``.

        The spring's: on the slide (``fm.spring_line`` None), :meth:`element` of
        ``fm.spring``; on its own line, a :class:`~pinsusp.model.elements.FrameStop`
        between the line's two points with L = line length - l7
        (``fm.spring_length_gradient``'s length).  The damper's: a ``FrameStop`` between
        the damper line's two points with L = their distance (eye to eye).

        Raises:
            InputError: ``line`` is ``"damper"`` and ``fm`` has no damper on its own line.
        """
        if self.line == "damper":
            return self._on_damper(fm)
        line = fm.spring_line
        if line is None:
            return self.element(fm.spring)
        return self._on_line(line, fm.spring_line_offset)

    def _on_line(self, line, length_offset: float = 0.0) -> FrameStop:
        """The stops on a line element's two points, L = their distance + ``length_offset``."""
        return FrameStop(
            joint_a=line.joint_a,
            point_a=line.point_a,
            joint_b=line.joint_b,
            point_b=line.point_b,
            rate=self.rate,
            bump=self.bump_length,
            rebound=self.rebound_length,
            length_offset=length_offset,
        )

    def _on_damper(self, fm) -> FrameStop:
        """The stops on the damper's own line (L = its length, eye to eye)."""
        dampers = [line for line in fm.lines if line is not fm.spring_line]
        if not dampers:
            raise InputError(
                "stops on the damper's line (--stops-on / rig.stops_on damper): this corner "
                "has no damper on its own line (a file's [damper] with top and bottom)"
            )
        return self._on_line(dampers[0])  # a file has one [damper]

    def force(self, length: float) -> float:
        """Stop force along +L (N) at spring length L (m)."""
        return JointStop(0, 0.0, self.rate, self.bump_length, self.rebound_length).force_at_length(
            length
        )

    def potential(self, length: float) -> float:
        """Stop potential (J) at spring length L (m)."""
        return JointStop(
            0, 0.0, self.rate, self.bump_length, self.rebound_length
        ).potential_at_length(length)


def ride_force_function(
    rig, data, *, damper: bool, tyre: str = "bilateral", stops: Stops | None = None
):
    """A fast function (q, v, z_r, z_r') -> (tau, P_damp, F_tyre) for the rig's forces.

    Gravity is not included (Pinocchio's dynamics add it).

    Args:
        rig: the :class:`~pinsusp.ride.rig.Rig`.
        data: a workspace of ``rig.susp`` (``data.pin`` is overwritten).
        damper: include the strut/leg and tyre dampers.
        tyre: ``"bilateral"`` or ``"unilateral"``.
        stops: travel stops, or None.

    Returns:
        f(q, v, zr, zr_dot, contact=None) giving the joint forces tau (nv), the
        power the dampers dissipate (W) and the tyre force on the wheel (N, up).
        ``contact`` overrides the unilateral tyre's contact test (None: in contact
        when d < 0; True / False: held in contact / airborne, the sub-steps of the
        landing split of :class:`~pinsusp.ride.formulation.RideFormulation`).
    """
    if tyre not in TYRE_MODES:
        raise InputError(f"unknown tyre mode {tyre!r}; valid: {', '.join(TYRE_MODES)}")
    model, pd = rig.susp.model, data.pin
    jacobian, placement = pin.computeFrameJacobian, pin.updateFramePlacement
    spring, tyre_el = rig.fm.spring, rig.fm.tyre(unilateral=tyre == "unilateral")
    i, fid = spring.index, tyre_el.frame
    spring_force, tyre_force = spring.force, tyre_el.force
    stop = stops.on(rig.fm) if stops is not None and stops.active else None
    joint_stop = stop if isinstance(stop, JointStop) else None
    line_stop = stop if isinstance(stop, FrameStop) else None
    bush = bushing_forces(rig.susp)  # None for ideal joints
    lines = rig.fm.lines  # dampers on their own lines (none for today's files)

    def forces(q: np.ndarray, v: np.ndarray, zr: float, zr_dot: float, contact=None):
        tau = jacobian(model, pd, q, fid, _LWA)[2]
        z = placement(model, pd, fid).translation[2]
        f, power = tyre_force(z, tau @ v, zr, zr_dot, damper, contact)
        tau *= f
        f_strut, p_strut = spring_force(q[i], v[i], damper)
        if joint_stop is not None:
            f_strut += joint_stop.force(q[i])
        tau[i] += f_strut
        power += p_strut
        if line_stop is not None:  # the kernel's order: the stop right after the spring
            tau += line_stop.force(model, pd, q)
        if bush is not None:
            tb, pb = bush(q, v, damper)
            tau += tb
            power += pb
        for line in lines:
            tl, pl = line.force(model, pd, q, v, damper)
            tau += tl
            power += pl
        return tau, power, f

    return forces


def ride_potential(
    rig, data, q: np.ndarray, zr: float, *, tyre: str = "bilateral", stops: Stops | None = None
) -> float:
    """V = gravity (sprung mass included) + springs + tyre on the road + stops + bushings (J).

    Args:
        rig: the rig.
        data: a workspace of ``rig.susp``.
        q: rig configuration.
        zr: road height under the tyre (m).
        tyre: ``"bilateral"`` or ``"unilateral"``.
        stops: travel stops, or None.
    """
    model = rig.susp.model
    pin.forwardKinematics(model, data.pin, q)
    v_grav = pin.computePotentialEnergy(model, data.pin)
    spring, tyre_el = rig.fm.spring, rig.fm.tyre(unilateral=tyre == "unilateral")
    z8 = pin.updateFramePlacement(model, data.pin, tyre_el.frame).translation[2]
    qi = q[spring.index]
    v = v_grav + spring.potential(qi) + tyre_el.potential(z8, zr)
    if stops is not None and stops.active:
        stop = stops.on(rig.fm)
        v += (
            stop.potential(qi)
            if isinstance(stop, JointStop)
            else stop.potential(model, data.pin, q)
        )
    bush = bushing_forces(rig.susp)
    if bush is not None:
        v += bush.potential(q)
    for line in rig.fm.lines:  # springs on their own lines (a damper alone: 0)
        v += line.potential(model, data.pin, q)
    return float(v)
