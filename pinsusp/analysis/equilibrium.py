"""Static equilibrium of a corner with the chassis fixed (ride height).

The corner rests under gravity, the suspension spring and the tyre (docs/model.md,
"Force elements") with the chassis fixed and the rack held at a given travel s.
With the rack held, the mechanism has one degree of freedom, the wheel travel y
(the report's: vertical displacement of the contact point p8 from its
reference).  The equilibrium is the stationary point of the potential energy

    V(q) = sum(m g z_COM) + 1/2 ks (L - l0)^2 + 1/2 kt (y - m5 g / kt)^2

along the closed-loop manifold at fixed s, i.e. the root of the reduced force

    f(y) = (dq/dy)^T dV/dq   (N),

where dq/dy is the second column of the actuator Jacobian J_q_theta
(:func:`pinsusp.model.kinematics.actuator_jacobian`) and dV/dq is Pinocchio's
generalised gravity plus the spring and tyre terms.  f is found by a secant
iteration on y (closed-loop kinematics warm-started at each iterate), started
with the slope kt + ks (dL/dy)^2.  The rack holding force is (dq/ds)^T dV/dq.

The loads follow from Pinocchio's constrained dynamics at v = 0 with the rack
holding force applied: the accelerations vanish (checked) and the constraint
forces are the static cut-joint loads (:func:`pinsusp.dynamics.configuration.constraint_loads`).

Sign conventions: spring force positive in compression (the spring pushes the
knuckle away from the top mount), tyre force positive upwards on the wheel, tyre
deflection positive in compression, rack force along the rack axis (+s) applied
to the rack by whatever holds it.  Cut-joint loads are the forces on the
knuckle (MPS p1, p4; DWB p2, p4) or spring leg (DWB p7) from the body on the
other side of the cut, in N, given in {0} axes and in ISO 8855 (chassis) axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.dynamics.configuration import constraint_loads
from pinsusp.errors import InputError, SimulationError, UnreachableError
from pinsusp.model import coordinates
from pinsusp.model import kinematics as kin
from pinsusp.model.forces import force_function, force_model
from pinsusp.model.statics import StaticProblem
from pinsusp.model.steering_columns import steering_held
from pinsusp.model.suspension import create_data

__all__ = [
    "Equilibrium",
    "equilibrium_text",
    "reduced_forces",
    "static_equilibrium",
]


@dataclass(frozen=True)
class Equilibrium:
    """A static equilibrium of a corner (chassis fixed, rack held).

    Attributes:
        model: the suspension's name.
        q: Pinocchio configuration.
        rack: rack travel s (m).
        travel: wheel travel y of the contact point from its reference (m).
        spring_length: L = slide length - l7 (m).
        spring_force: ks (l0 - L), positive in compression (N).
        tyre_deflection: m5 g / kt - y, positive in compression (m).
        tyre_force: kt times the deflection, positive upwards on the wheel (N).
        rack_force: force along +s that holds the rack (N).
        cut_loads_frame0: cut name -> force on the side-1 body, {0} axes (N).
        cut_loads_iso: the same forces in ISO 8855 chassis axes (N).
        wheel_centre: wheel centre in the chassis ISO frame, origin o1 (m).
        contact_point: the model's contact point p8 (the knuckle point where the tyre
            force acts) in the chassis ISO frame (m).
        residual_force: |f(y)| at the solution (N).
        max_acceleration: largest |joint acceleration| of the constrained
            dynamics at v = 0 with the rack force applied (rad/s^2 or m/s^2).
        iterations: secant iterations used.
        report_q: the report's coordinates of q.
    """

    model: str
    q: np.ndarray
    rack: float
    travel: float
    spring_length: float
    spring_force: float
    tyre_deflection: float
    tyre_force: float
    rack_force: float
    cut_loads_frame0: dict
    cut_loads_iso: dict
    wheel_centre: np.ndarray
    contact_point: np.ndarray
    residual_force: float
    max_acceleration: float
    iterations: int
    report_q: np.ndarray

    def as_dict(self) -> dict:
        """JSON-ready dict (SI units)."""
        return {
            "model": self.model,
            "rack": self.rack,
            "travel": self.travel,
            "spring_length": self.spring_length,
            "spring_force": self.spring_force,
            "tyre_deflection": self.tyre_deflection,
            "tyre_force": self.tyre_force,
            "rack_force": self.rack_force,
            "cut_loads_frame0": {k: v.tolist() for k, v in self.cut_loads_frame0.items()},
            "cut_loads_iso": {k: v.tolist() for k, v in self.cut_loads_iso.items()},
            "wheel_centre": self.wheel_centre.tolist(),
            "contact_point_p8": self.contact_point.tolist(),
            "residual_force": self.residual_force,
            "max_acceleration": self.max_acceleration,
            "iterations": self.iterations,
            "pinocchio_q": self.q.tolist(),
            "report_q": self.report_q.tolist(),
        }


def _gradient(susp, data, fm, q: np.ndarray) -> np.ndarray:
    """dV/dq: gravity (Pinocchio), spring and tyre terms (N or N m per joint)."""
    grad = pin.computeGeneralizedGravity(susp.model, data.pin, q).copy()
    tau, _ = force_function(susp, data, damper=False)(q, np.zeros(susp.model.nv))
    return grad - tau  # force_function gives the applied forces -dV/dq of spring and tyre


def reduced_forces(susp, data, q: np.ndarray) -> tuple[float, float]:
    """Generalised forces dV/ds and dV/dy along the closed-loop manifold (N).

    Args:
        susp: the suspension.
        data: its workspace.
        q: a configuration on the constraint manifold.

    Returns:
        (f_s, f_y): the rack holding force and the reduced force of wheel
        travel; f_y = 0 at a static equilibrium.
    """
    fm = force_model(susp)
    x = kin.actuator_jacobian(susp, data, q)
    grad = _gradient(susp, data, fm, q)
    return float(x[:, 0] @ grad), float(x[:, 1] @ grad)


def static_equilibrium(
    susp, data=None, *, rack: float = 0.0, tol: float = 1e-6, max_iter: int = 40
) -> Equilibrium:
    """The static equilibrium with the chassis fixed and the rack held at ``rack``.

    Args:
        susp: the suspension.
        data: its workspace (created if ``None``).
        rack: rack travel s (m).
        tol: tolerance on the reduced force |f(y)| (N).
        max_iter: secant iterations allowed.

    Returns:
        The :class:`Equilibrium`.

    Raises:
        InputError: ``rack`` is not finite.
        UnreachableError: the rack travel is unreachable, or the iteration
            leaves the reachable wheel travel or does not converge.
    """
    if not math.isfinite(rack):
        raise InputError(f"rack must be a finite number of metres, got {rack!r}")
    data = create_data(susp) if data is None else data
    if susp.geometry.bushings:  # more than (s, y): the KKT statics settle the bushings
        return _bushed_equilibrium(susp, data, rack)
    fm = force_model(susp)
    q = kin.solve(susp, data, rack, 0.0)

    def force(q) -> tuple[float, float, np.ndarray]:
        x = kin.actuator_jacobian(susp, data, q)
        grad = _gradient(susp, data, fm, q)
        return float(x[:, 1] @ grad), float(x[:, 0] @ grad), x

    y = 0.0
    f, _, x = force(q)
    # the first secant slope: tyre rate + spring rate at the wheel (slide or own line)
    spring = fm.spring if fm.spring_line is None else fm.spring_line
    grad_l = fm.spring_length_gradient(susp.model, data.pin, q)[1]
    slope = fm.tyre().rate + spring.rate * float(grad_l @ x[:, 1]) ** 2
    it = 0
    while True:
        if abs(f) <= tol:
            break
        if it == max_iter:
            raise UnreachableError(
                f"static equilibrium did not converge in {max_iter} iterations at rack "
                f"s = {rack:g} m (last y = {y:.6g} m, |f| = {abs(f):.3g} N)",
                s=rack,
                y=y,
            )
        step = -f / slope
        step = max(-0.05, min(0.05, step))  # stay within continuation reach per iterate
        y_new = y + step
        q = kin.solve(susp, data, rack, y_new, q)
        f_new, _, x = force(q)
        if f_new != f and y_new != y:
            secant = (f_new - f) / (y_new - y)
            if secant > 0.0:
                slope = secant
        y, f = y_new, f_new
        it += 1
        if abs(step) < 1e-15:
            break
    f_y, f_s, x = force(q)

    # Loads: constrained dynamics at v = 0 with the rack held.
    tau, _ = force_function(susp, data, damper=False)(q, np.zeros(susp.model.nv))
    if susp.rack_index is not None:  # no rack: f_s = 0 (no d/ds direction)
        tau[susp.rack_index] += f_s
    return _equilibrium(susp, data, q, rack=rack, rack_force=f_s, tau=tau,
                        residual=abs(float(f_y)), iterations=it)  # fmt: skip


def _bushed_equilibrium(susp, data, rack: float) -> Equilibrium:
    """The ride height of a bushed corner (:class:`pinsusp.model.statics.StaticProblem`).

    Newton on the KKT system from the design pose, tyre spring on, rack held (or, with a
    rack-mounting bushing, pulled towards ``rack`` by it).  The multipliers are the cut-joint
    forces (the force on side 1 is -mu, world axes) and the rack holding force.
    """
    prob = StaticProblem(susp, tyre="spring", rack=rack)
    q0 = pin.neutral(susp.model)
    if susp.rack_index is not None:  # the steering coordinate (a rack's s, a Pitman angle)
        q0[susp.rack_index] = rack
    st = prob.solve(q0, what=f"static equilibrium at rack s = {rack:g} m")
    q, mu = st.q, st.mu
    nc = prob.nc
    cut_iso = {n: -mu[3 * k : 3 * k + 3].copy() for k, n in enumerate(susp.constraint_names)}
    if prob.rack_spring:
        k_rack = prob.bush.rack[1]
        f_s = -k_rack * (q[prob.rack_index] - rack)
        extra = 0.0
    elif not prob.rack_row:  # no steering coordinate (the STA, the multi-link): no holding force
        f_s = extra = 0.0
    else:
        f_s = -float(mu[nc])
        extra = f_s
    model = susp.model
    saved = prob.bush.rack_command
    prob.bush.rack_command = rack  # the rack mounting's command for this check (restored)
    try:
        tau, _ = force_function(susp, data, damper=False)(q, np.zeros(model.nv))
    finally:
        prob.bush.rack_command = saved
    if susp.rack_index is not None:
        tau[susp.rack_index] += extra
    return _equilibrium(susp, data, q, rack=rack, rack_force=f_s, tau=tau,
                        residual=float(st.residual), iterations=st.iterations,
                        cut_loads_iso=cut_iso)  # fmt: skip


def _equilibrium(
    susp, data, q: np.ndarray, *, rack: float, rack_force: float, tau: np.ndarray,
    residual: float, iterations: int, cut_loads_iso: dict | None = None,
) -> Equilibrium:  # fmt: skip
    """The :class:`Equilibrium` at a solved pose q (both solvers).

    The accelerations at v = 0 under ``tau`` (spring, tyre and the rack holding
    force) check the balance; the cut-joint loads are the constraint forces of that
    call unless given (the bushed solver's multipliers, world axes).
    """
    model = susp.model
    fm = force_model(susp)
    pin.initConstraintDynamics(model, data.pin, susp.constraint_models, data.constraint_datas)
    acc = pin.constraintDynamics(
        model, data.pin, q, np.zeros(model.nv), tau, susp.constraint_models, data.constraint_datas
    )
    if cut_loads_iso is None:
        loads0 = constraint_loads(susp, data)
        cut0 = {n: loads0[k].copy() for k, n in enumerate(susp.constraint_names)}
        cut_loads_iso = {n: susp.to_world(v) for n, v in cut0.items()}
    else:
        cut0 = {n: susp.to_frame0(v) for n, v in cut_loads_iso.items()}
    hps = kin.hardpoints(susp, data, q)
    _, y = kin.actuators(susp, data, q)
    tyre = fm.tyre()
    length = fm.spring_length_gradient(model, data.pin, q)[0]  # the coil spring, wherever
    pin.forwardKinematics(model, data.pin, q)
    z8 = pin.updateFramePlacement(model, data.pin, tyre.frame).translation[2]
    deflection = tyre.free_height - z8  # compression positive
    _check_finite(rack, acc, cut_loads_iso)
    return Equilibrium(
        model=susp.name,
        q=q.copy(),
        rack=float(rack),
        travel=float(y),
        spring_length=float(length),
        spring_force=float(fm.spring_force(length)),
        tyre_deflection=float(deflection),
        tyre_force=float(tyre.force(z8, 0.0, 0.0, 0.0, False)[0]),
        rack_force=float(rack_force),
        cut_loads_frame0=cut0,
        cut_loads_iso=cut_loads_iso,
        wheel_centre=susp.to_world(hps["wheel_centre"]),
        contact_point=susp.to_world(hps["p8"]),
        residual_force=residual,
        max_acceleration=float(np.max(np.abs(acc))),
        iterations=iterations,
        report_q=coordinates.report_q(susp, data, q),
    )


def _check_finite(rack: float, acc: np.ndarray, cut_loads: dict) -> None:
    """Refuse to report an equilibrium whose check or cut loads are not finite.

    Raises:
        SimulationError: the constrained dynamics at the solved pose gave a non-finite
            acceleration or cut load (a singular mass matrix or constraint system).
    """
    bad = [n for n, v in cut_loads.items() if not np.all(np.isfinite(v))]
    if np.all(np.isfinite(acc)) and not bad:
        return
    what = f"cut loads at {', '.join(bad)}" if bad else "joint accelerations"
    raise SimulationError(
        f"static equilibrium at rack s = {rack:g} m failed: the constrained dynamics at the "
        f"solved pose give non-finite {what} (singular mass matrix or constraints: check the "
        "bodies' masses and inertias)"
    )


# ------------------------------------------------------------------- CLI
def _mm(v) -> str:
    return "(" + ", ".join(f"{1e3 * c:.2f}" for c in v) + ")"


def equilibrium_text(eq: Equilibrium, susp) -> str:
    """The equilibrium as the text the command line prints (mm, N)."""
    steering = susp.rack_index is not None
    held = steering_held(susp.steering_unit if steering else "", susp.steering_input, eq.rack)
    held = f"held at {held}" if steering else held
    angle = susp.steering_unit == "rad"  # a driven hinge (a Pitman arm): a torque holds it
    hold = (
        f"  holding torque        {eq.rack_force:10.2f} N m (about +s, on the Pitman arm)"
        if angle
        else f"  rack holding force    {eq.rack_force:10.2f} N   (along +s, on the rack)"
    )
    lines = [
        f"{eq.model}: static equilibrium, chassis fixed, {held}",
        f"  wheel travel y        {eq.travel * 1e3:10.3f} mm  (contact point from its reference, "
        "bump positive)",
        f"  wheel centre (ISO)    {_mm(eq.wheel_centre)} mm from o1 (ride height)",
        f"  tyre point p8 (ISO)   {_mm(eq.contact_point)} mm from o1",
        f"  spring length         {eq.spring_length * 1e3:10.3f} mm",
        f"  spring force          {eq.spring_force:10.2f} N   (compression positive)",
        f"  tyre deflection       {eq.tyre_deflection * 1e3:10.3f} mm  (compression positive)",
        f"  tyre force            {eq.tyre_force:10.2f} N   (upwards on the wheel)",
        *([hold] if steering else []),
        "  cut-joint loads on the knuckle/leg (N, ISO: x forward, y left, z up):",
    ]
    for n, v in eq.cut_loads_iso.items():
        lines.append(
            f"    {n:3s} ({v[0]:10.2f}, {v[1]:10.2f}, {v[2]:10.2f})  |F| = {np.linalg.norm(v):.2f}"
        )
    lines.append(
        f"  check: |f(y)| = {eq.residual_force:.3g} N, max |a| = "
        f"{eq.max_acceleration:.3g} at v = 0 ({eq.iterations} iterations)"
    )
    return "\n".join(lines)
