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
at contact (force and its slope vanish), potential k_stop d^3 / 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.errors import InputError
from pinsusp.model.bushings import bushing_forces

__all__ = ["TYRE_MODES", "Stops", "ride_force_function", "ride_potential"]

TYRE_MODES = ("bilateral", "unilateral")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class Stops:
    """Bump and rebound stops on the spring length (m, N/m^2).

    Attributes:
        bump_length: the spring length below which the bump stop acts, or None.
        rebound_length: the spring length above which the rebound stop acts, or None.
        rate: k_stop in F = k_stop d^2 (N/m^2).
    """

    bump_length: float | None = None
    rebound_length: float | None = None
    rate: float = 1e8

    def __post_init__(self) -> None:
        for name, v in (
            ("bump stop length", self.bump_length),
            ("rebound stop length", self.rebound_length),
        ):
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a positive finite number of metres, got {v!r}")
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

    def force(self, length: float) -> float:
        """Stop force along +L (N) at spring length L (m)."""
        f = 0.0
        if self.bump_length is not None and length < self.bump_length:
            f += self.rate * (self.bump_length - length) ** 2
        if self.rebound_length is not None and length > self.rebound_length:
            f -= self.rate * (length - self.rebound_length) ** 2
        return f

    def potential(self, length: float) -> float:
        """Stop potential (J) at spring length L (m)."""
        v = 0.0
        if self.bump_length is not None and length < self.bump_length:
            v += self.rate * (self.bump_length - length) ** 3 / 3.0
        if self.rebound_length is not None and length > self.rebound_length:
            v += self.rate * (length - self.rebound_length) ** 3 / 3.0
        return v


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
    fm = rig.fm
    model, pd, fid = rig.susp.model, data.pin, fm.p8_frame
    jacobian, placement = pin.computeFrameJacobian, pin.updateFramePlacement
    kt = fm.kt
    ct = fm.ct if damper else 0.0
    ks = fm.ks
    cs = fm.cs if damper else 0.0
    z_free = fm.p8_free_height
    rest, i = fm.spring_rest_q, fm.slide_index
    unilateral = tyre == "unilateral"
    stop = stops if stops is not None and stops.active else None
    l_offset = fm.slide_design - fm.l7  # L = l_offset + q[i]
    bush = bushing_forces(rig.susp)  # None for ideal joints

    def forces(q: np.ndarray, v: np.ndarray, zr: float, zr_dot: float, contact=None):
        tau = jacobian(model, pd, q, fid, _LWA)[2]
        d = placement(model, pd, fid).translation[2] - zr - z_free
        d_dot = tau @ v - zr_dot
        f_spring = -kt * d
        f = f_spring - ct * d_dot
        if unilateral:
            if d >= 0.0 if contact is None else not contact:
                f_spring = f = 0.0
            elif f < 0.0:
                f = 0.0
        ldot = v[i]
        tau *= f
        f_strut = ks * (rest - q[i]) - cs * ldot
        if stop is not None:
            f_strut += stop.force(l_offset + q[i])
        tau[i] += f_strut
        power = (f_spring - f) * d_dot + cs * ldot * ldot
        if bush is not None:
            tb, pb = bush(q, v, damper)
            tau += tb
            power += pb
        return tau, power, f

    return forces


def ride_potential(
    rig, data, q: np.ndarray, zr: float, *, tyre: str = "bilateral", stops: Stops | None = None
) -> float:
    """V = gravity (sprung mass included) + spring + tyre on the road + stops + bushings (J).

    Args:
        rig: the rig.
        data: a workspace of ``rig.susp``.
        q: rig configuration.
        zr: road height under the tyre (m).
        tyre: ``"bilateral"`` or ``"unilateral"``.
        stops: travel stops, or None.
    """
    fm = rig.fm
    model = rig.susp.model
    pin.forwardKinematics(model, data.pin, q)
    v_grav = pin.computePotentialEnergy(model, data.pin)
    z8 = pin.updateFramePlacement(model, data.pin, fm.p8_frame).translation[2]
    d = z8 - zr - fm.tyre_offset - fm.p8y_reference
    if tyre == "unilateral":
        d = min(d, 0.0)
    stretch = q[fm.slide_index] - fm.spring_rest_q
    v = v_grav + 0.5 * fm.ks * stretch**2 + 0.5 * fm.kt * d**2
    if stops is not None and stops.active:
        v += stops.potential(fm.slide_design - fm.l7 + q[fm.slide_index])
    bush = bushing_forces(rig.susp)
    if bush is not None:
        v += bush.potential(q)
    return float(v)
