"""The four-post rig in the reduced spaces (partitioned, actuator), split at tyre landings.

The configuration-space ride (:class:`pinsusp.vehicle.ride.FourPostFormulation`) integrates
q, v of the whole car; here the same car, forces and road are integrated in m = 7
independent coordinates (:mod:`pinsusp.dynamics.partition`): ``partitioned`` (seven joint
coordinates, the best conditioned) or ``actuator`` (the driven coordinates: the body's
joints, those outside every axle, and each wheel's contact-point height,
:func:`rig_rows`).  A step across a tyre's landing or lift-off is split there as the
configuration space's (:func:`pinsusp.vehicle.landing.split_step`: the deflections read
at the state's configuration), so RK4 keeps its order.  The run is the Python loop (the
C++ reduced loop has no landing split).

The reduced state [theta, theta', W | anchor | tail] is followed by two entries: the road's
work W_road (J, W_road' = sum of the tyres' F r'(t)) and the road power at the anchor
(reused by a step's first stage, whose forces the reduction does not evaluate again).
The records are the ride's (:func:`pinsusp.vehicle.ride.records`) of the states mapped to
the configuration space's [q, v, W_damp, W_road, t].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinsusp.dynamics.driven import DrivenRow, joint_row
from pinsusp.dynamics.partition import ActuatedSystem, PartitionedSystem, closed_loop_system
from pinsusp.errors import InputError
from pinsusp.formulation import FormulationBase
from pinsusp.model.kinematics import closure_error
from pinsusp.vehicle.landing import split_step

__all__ = ["SPACES", "ReducedFourPost", "reduced_four_post_ride", "rig_rows", "to_configuration"]

#: The reduced spaces of the rig.
SPACES = ("partitioned", "actuator")


def rig_rows(vm) -> tuple[DrivenRow, ...]:
    """The rig's driven coordinates: the body's joints, then each wheel's contact height.

    From the model's data: the joints outside every axle slot (the body's heave, roll and
    pitch) and the four tyres' contact points (world z, m).
    """
    axle = set()
    for slot in vm.slots:
        axle.update(range(slot.start, slot.stop))
    names = vm.model.names
    rows = [joint_row(vm.model, names[i + 1], i) for i in range(vm.nv) if i not in axle]
    rows += [DrivenRow(f"{t.name}_z", joint=int(t.joint),
                       point=tuple(float(c) for c in t.point)) for t in vm.tyres]  # fmt: skip
    return tuple(rows)


class ReducedFourPost(FormulationBase):
    """The ride (a :class:`~pinsusp.vehicle.ride.FourPostFormulation`) in a reduced space.

    Args:
        ride: the configuration-space ride (its model, forces, road, tyres, contact list).
        space: ``partitioned`` or ``actuator``.
        switch_ratio: the partitioned space's (:class:`PartitionedSystem`).

    Raises:
        InputError: an unknown space; the actuator space's rows not fixing the car.
    """

    kind = "vehicle"
    formulation = "pinocchio-four-post"
    load_names: tuple[str, ...] = ()

    def __init__(self, ride, space: str, *, switch_ratio: float = 0.5) -> None:
        if space not in SPACES:
            raise InputError(f"unknown reduced space {space!r}; valid: {', '.join(SPACES)}")
        self.ride, self.space = ride, space
        self._calls = 0
        self._road_power = 0.0
        system = closed_loop_system(
            ride.vm.model, ride.vm.cuts, self._forces, self._potential,
            name=ride.vm.vehicle.name, driven=rig_rows(ride.vm),
        )  # fmt: skip
        if space == "partitioned":
            self.inner = PartitionedSystem(system, ride.q0, damper=ride.damper,
                                           switch_ratio=switch_ratio)  # fmt: skip
            self.coordinate_history = self.inner.coordinate_history
        else:
            self.inner = ActuatedSystem(system, ride.q0, damper=ride.damper)
        inner = self.inner
        self.nq, self.nv, self.m = inner.nq, inner.nv, inner.m
        self.mass_matrix_dim = inner.m
        self.report_names = inner.report_names
        self.susp = inner.susp
        self.fixed_step = self._split_step

    # -- the ride's forces at time t ----------------------------------------------------
    def _forces(self, q, v, damper: bool, t: float):
        ride = self.ride
        keep, ride.damper = ride.damper, damper
        try:
            tau, power, f, zrd = ride.forces(t, q, v)
        finally:
            ride.damper = keep
        self._calls += 1
        self._road_power = float(np.dot(f, zrd))
        return tau, power

    def _potential(self, q):
        raise InputError("the reduced ride's energy is read by its checks at a time")

    # -- Formulation protocol -----------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """[the reduced state at t = 0 | W_road = 0 | the anchor's road power]."""
        x = self.inner.initial_state()
        return np.concatenate((x, (0.0, self._road_power)))

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """The reduced rhs with W_road' (the anchor's road power at a step's first stage)."""
        calls = self._calls
        out = np.zeros_like(x)
        out[:-2] = self.inner.rhs(t, x[:-2])
        out[-2] = self._road_power if self._calls != calls else x[-1]
        return out

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """The reduced anchor refreshed (new coordinates, or a stop) and its road power."""
        xi = self.inner.end_step(t, x[:-2])
        return np.concatenate((xi, (x[-2], self._road_power)))

    def _split_step(self, f, t0: float, x: np.ndarray, h: float) -> np.ndarray:
        """The RK4 step split at every tyre landing or lift-off (the ride's rule)."""
        return split_step(f, t0, x, h, self.deflections, self.ride._contact)

    def deflections(self, x: np.ndarray, t: float) -> np.ndarray:
        """The tyres' deflections (m) at the state's configuration."""
        q, _ = self.inner.configuration(t, x[:-2])
        return self.ride.deflections(q, t)

    def configuration_state(self, t: float, x: np.ndarray) -> np.ndarray:
        """The ride's configuration-space state [q, v, W_damp, W_road, t] of a reduced state."""
        q, v = self.inner._configuration_velocity(t, x[:-2])
        return np.concatenate((q, v, (x[2 * self.m], x[-2], t)))

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta| (m), |J v| (m/s), H (J, the ride's at t), W_damp - W_road (J), T (J)]."""
        q, v = self.inner._configuration_velocity(t, x[:-2])
        e, jac = closure_error(self.susp, self.inner.data, q)
        h = float(self.ride.energy(t, np.concatenate((q, v))))
        kin = float(pin.computeKineticEnergy(self.susp.model, self.inner.data.pin, q, v))
        w = float(x[2 * self.m] - x[-2])
        return np.array([float(np.sqrt(e @ e)), float(np.linalg.norm(jac @ v)), h, w, kin])

    def outputs(self, t: float, x: np.ndarray):
        """(0, 0, q): no (s, y) on the car."""
        q, _ = self.inner.configuration(t, x[:-2])
        return 0.0, 0.0, q


def to_configuration(form: ReducedFourPost, times, states) -> np.ndarray:
    """The recorded reduced states as the ride's configuration states (one row each)."""
    return np.array(
        [form.configuration_state(float(t), x) for t, x in zip(times, states, strict=True)]
    )


def reduced_four_post_ride(vm, lin, road, *, space: str, duration: float,
                           dt: float | None = None, damper: bool = True,
                           every: int = 1):  # fmt: skip
    """:func:`pinsusp.vehicle.ride.four_post_ride` in a reduced space (the Python loop).

    Returns:
        The :class:`~pinsusp.vehicle.ride.FourPostRide` of the run (loop ``python``), its
        records the ride's of the configuration states the reduced states stand for.

    Raises:
        InputError: an unknown space; InterruptedRunError: Ctrl-C or SIGTERM (the rows up
            to it kept, as :func:`~pinsusp.vehicle.ride.finish_ride`); DivergenceError: the
            run diverged; SingularityError: the actuator space's rows became singular.
    """
    import time

    from pinsusp.dynamics.integrators import run
    from pinsusp.vehicle.ride import FourPostFormulation, default_step, finish_ride

    h = default_step(lin) if dt is None else float(dt)
    ride = FourPostFormulation(vm, road, q0=lin.q, damper=damper, dt=h, duration=duration)
    form = ReducedFourPost(ride, space)
    t0 = time.process_time()
    tr = run(form, duration=duration, dt=h, every=every)
    run_cpu = time.process_time() - t0
    return finish_ride(ride, tr, h, run_cpu, "python",
                       to_states=lambda t, x: to_configuration(form, t, x))  # fmt: skip
