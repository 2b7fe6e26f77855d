"""The car on its four posts over a road: the ride in time (docs/vehicle.md, "Four-post ride").

:class:`FourPostFormulation` is a Formulation of the integrator driver
(:func:`pinsusp.dynamics.integrators.run`, the corner ride's driver: RK4, projection after
each step, chunks, Ctrl-C) on the four-post model (:mod:`pinsusp.vehicle.multibody`):
state x = [q, v, W_damp, W_road, t]; accelerations from ``pin.constraintDynamics`` with
the axles' loop cuts (``CONTACT_3D``, LOCAL, as a corner's) and the generalised forces

- the axles' elements but gravity (springs, bars; each on its axle's slice of q, as the
  statics), gravity through Pinocchio's dynamics;
- each corner's damper, -cs L' dL/dq;
- four one-sided vertical tyres (:class:`~pinsusp.model.elements.VerticalTyre`, the
  corner's: F = max(0, kt d + ct d') in contact, 0 off the post) on posts at the road
  heights r_w(t), r_w'(t) of :data:`~pinsusp.vehicle.multibody.WHEELS` from ``road(t)``
  (any callable t -> (z (4,), z' (4,)): the car's road, :mod:`pinsusp.ride.road_tracks`).

The energy balance is the corner rig's: H = T + V (gravity, elements, tyres' 1/2 kt
min(d, 0)^2 over the post) changes by the road's work W_road = ∫ Σ F_w r_w' dt less the
dampers' W_damp = ∫ (Σ cs L'^2 + Σ (F_spring - F) d') dt, so H(t) + W_damp - W_road =
H(0).  A step across a tyre's landing or lift-off is split there, any number of events
per step (:mod:`pinsusp.vehicle.landing`), so RK4 keeps its order; every other step is
the plain RK4 step.  The loop and the record pass run in C++ when the native loops are on
(:mod:`pinsusp.vehicle.native_ride`; this Python loop is the fallback and the reference,
``PINSUSP_NATIVE=0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from pinsusp.dynamics.configuration import project
from pinsusp.dynamics.integrators import run
from pinsusp.dynamics.interruption import kept_interruption
from pinsusp.errors import DivergenceError, InputError, InterruptedRunError
from pinsusp.formulation import FormulationBase
from pinsusp.limits import RIDE_MAX_DEFAULT_DT, UNILATERAL_STEP_POLE_PRODUCT, step_for_pole
from pinsusp.model.elements import VerticalTyre
from pinsusp.model.kinematics import closure_error
from pinsusp.native import NativeLoop
from pinsusp.vehicle import native_ride
from pinsusp.vehicle.landing import split_step
from pinsusp.vehicle.modes import LinearVehicle, rig_modes
from pinsusp.vehicle.multibody import BODY_JOINTS, WHEELS, VehicleModel
from pinsusp.vehicle.rig_statics import VehicleStatics

__all__ = [
    "RECORD_NAMES",
    "FourPostFormulation",
    "FourPostRide",
    "RoadTable",
    "default_step",
    "finish_ride",
    "four_post_ride",
    "records",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

#: Per recorded state, beside ``t``: per wheel (prefix ``<wheel>_``) these columns.
RECORD_NAMES = ("road_m", "tyre_force_n", "travel_m")


class RoadTable:
    """The four posts' road tabulated at h/2, as the corner ride's (``RideFormulation.road_at``).

    Every RK4 stage time of a fixed-step run is a sample (read by index); between samples
    (the landing split's stage times) the cubic Hermite interpolant of the (z, z')
    samples either side and its derivative, so that W_road = ∫ F r' dt is the work of the
    interpolated road whose height the energy reads; the first sample before t = 0, the
    last after the end.

    Args:
        road: t -> (z (4, ...), z' (4, ...)).
        dt: the run's step (s).
        duration: the run's end (s).
    """

    def __init__(self, road, dt: float, duration: float) -> None:
        self.step = 0.5 * float(dt)
        n = round(duration / self.step) + 1
        z, zd = road(np.arange(n) * self.step)
        self.z, self.zd = np.asarray(z, dtype=float), np.asarray(zd, dtype=float)
        if self.z.shape != (4, n) or self.zd.shape != (4, n):
            raise InputError(f"a four-post road gives (4, n) heights and rates, got {self.z.shape}")
        self.last = n - 1

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(z (4,), z' (4,)) at time t (s)."""
        x = float(t) / self.step
        if not x > 0.0:
            return self.z[:, 0], self.zd[:, 0]
        if x >= self.last:
            return self.z[:, -1], self.zd[:, -1]
        i = math.floor(x + 1e-6)
        w = x - i
        if abs(w) <= 1e-6:
            return self.z[:, i], self.zd[:, i]
        z0, d0, z1, d1 = self.z[:, i], self.zd[:, i], self.z[:, i + 1], self.zd[:, i + 1]
        u, h = 1.0 - w, self.step
        r = ((1.0 + 2.0 * w) * u * u * z0 + w * u * u * h * d0 + w * w * (3.0 - 2.0 * w) * z1
             + w * w * (w - 1.0) * h * d1)  # fmt: skip
        rdot = (6.0 * w * (w - 1.0) * (z0 - z1) / h + (3.0 * w * w - 4.0 * w + 1.0) * d0
                + (3.0 * w * w - 2.0 * w) * d1)  # fmt: skip
        return r, rdot


def _closed_loop(vm: VehicleModel):
    """(the 'susp' and 'data' :func:`pinsusp.dynamics.configuration.project` reads)."""
    cms = pin.StdVec_RigidConstraintModel()
    for ja, pa, jb, pb in vm.cuts:
        cms.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, vm.model, ja, pa, jb,
                                            pb, pin.ReferenceFrame.LOCAL))  # fmt: skip
    cds = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    susp = SimpleNamespace(model=vm.model, constraint_models=cms, constraint_list=list(cms))
    data = SimpleNamespace(pin=vm.model.createData(), constraint_datas=cds,
                           constraint_data_list=list(cds))  # fmt: skip
    return susp, data


class FourPostFormulation(NativeLoop, FormulationBase):
    """The car on its four posts over a road (configuration space; RK4 in C++ or Python).

    Args:
        vm: the four-post model.
        road: t -> (z (4,), z' (4,)) of the posts (m, m/s), :data:`WHEELS` order.
        q0: the start (the static equilibrium on flat posts, normally).
        damper: the corners' dampers and the tyres' damping.
        dt, duration: tabulate the road at dt/2 over [0, duration] (:class:`RoadTable`).
    """

    kind = "vehicle"
    space = "configuration"
    formulation = "pinocchio-four-post"
    load_names: tuple[str, ...] = ()

    def __init__(self, vm: VehicleModel, road, *, q0: np.ndarray, damper: bool = True,
                 dt: float | None = None, duration: float | None = None) -> None:  # fmt: skip
        self.vm, self.damper = vm, damper
        self.road = road if dt is None or duration is None else RoadTable(road, dt, duration)
        self.model = vm.model
        self.nq = self.nv = vm.model.nv
        self.mass_matrix_dim = self.nv
        self.report_names = tuple(vm.model.names[1:])
        self.susp, self.data = _closed_loop(vm)
        pin.initConstraintDynamics(self.model, self.data.pin, self.susp.constraint_models,
                                   self.data.constraint_datas)  # fmt: skip
        self.statics = VehicleStatics(vm)
        self.tyres = [VerticalTyre(t.frame, t.rate, t.damping, t.free_height, unilateral=True)
                      for t in vm.tyres]  # fmt: skip
        self.q0 = np.array(q0, dtype=float)
        self._contact: list = [None] * 4  # per tyre: held in contact / airborne, or None
        self.fixed_step = self._split_step
        self._dt = dt
        self._kernel = native_ride.kernel(self)

    def _native_call(self, x0: np.ndarray, n_steps: int, dt: float, every: int,
                     first_step: int = 0):  # fmt: skip
        """The C++ RK4 loop's raw result (:class:`pinsusp.native.NativeLoop`)."""
        if dt != self._dt:
            raise InputError(f"the ride's road is tabulated for dt={self._dt!r} s, not {dt!r} s")
        return self._kernel.run_configuration(x0, n_steps, dt, every, "projection", 1e-12,
                                              1e-12, first_step=first_step)  # fmt: skip

    def batch_records(self, states, times=None):
        """The checks of recorded states in one C++ pass (None: per state, in Python)."""
        if self._kernel is None:
            return None
        states = np.asarray(states, dtype=float)
        times = states[:, -1] if times is None else np.asarray(times, dtype=float)
        n = self.nv
        rec = self._kernel.records(np.ascontiguousarray(states[:, :n]),
                                   np.ascontiguousarray(states[:, n : 2 * n]), 1,
                                   [float(t) for t in times])  # fmt: skip
        checks = np.column_stack((rec[:, 0], rec[:, 1], rec[:, 2],
                                  states[:, 2 * n] - states[:, 2 * n + 1], rec[:, 3]))  # fmt: skip

        def outputs(m: int):
            return np.zeros(m), np.zeros(m), states[:m, :n].copy()

        return checks, outputs

    def _split_step(self, f, t0: float, x: np.ndarray, h: float) -> np.ndarray:
        """The RK4 step split at every tyre landing or lift-off in it (:mod:`landing`)."""
        return split_step(f, t0, x, h, self.deflections, self._contact)

    def deflections(self, x: np.ndarray, t: float) -> np.ndarray:
        """Each tyre's deflection d = z_p8 - r(t) - free height (m, negative: on its post)."""
        pd = self.data.pin
        pin.forwardKinematics(self.model, pd, x[: self.nq])
        zr, _ = self.road(t)
        out = np.empty(4)
        for k, wt in enumerate(self.vm.tyres):
            m = pd.oMi[wt.joint]
            out[k] = (m.rotation @ wt.point + m.translation)[2] - zr[k] - wt.free_height
        return out

    # -- forces ---------------------------------------------------------------------
    def forces(self, t: float, q: np.ndarray, v: np.ndarray):
        """(tau, dissipated power P, tyre forces (4,), road rates (4,)) at (t, q, v)."""
        model = self.model
        zr, zrd = self.road(t)
        tau = np.zeros(self.nv)
        power = 0.0
        for slot, elements in self.statics.slots:
            ctx, sl, kept = slot.context, slice(slot.start, slot.stop), slot.kept
            qa = slot.axle_q(q)
            pin.computeJointJacobians(ctx.model, ctx.pd, qa)
            for e in elements:
                tau[sl] -= e.terms(ctx, qa, False)[0][kept]
            if not self.damper:
                continue
            va = np.zeros(ctx.model.nv)
            va[kept] = v[sl]
            for _, index, line, cs in slot.damping_lines:
                g = _length_gradient(ctx, index, line)
                rate = float(g @ va)
                tau[sl] -= cs * rate * g[kept]
                power += cs * rate * rate
        st = self.statics
        pin.computeJointJacobians(model, st.pd, q)
        f = np.empty(4)
        for k, (tyre, wt) in enumerate(zip(self.tyres, self.vm.tyres, strict=True)):
            p, jp = st.point(wt.joint, wt.point)
            z_rate = float(jp[2] @ v)
            f[k], pk = tyre.force(float(p[2]), z_rate, float(zr[k]), float(zrd[k]), self.damper,
                                  self._contact[k])  # fmt: skip
            tau += f[k] * jp[2]
            power += pk
        return tau, power, f, np.asarray(zrd, dtype=float)

    # -- Formulation protocol ---------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """x(0) = [q0, 0, 0, 0, 0]."""
        return np.concatenate((self.q0, np.zeros(self.nv), (0.0, 0.0, 0.0)))

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt: [q', v', P, Σ F r', 1]."""
        n = self.nv
        q, v = x[:n], x[n : 2 * n]
        tau, power, f, zrd = self.forces(t, q, v)
        susp, data = self.susp, self.data
        out = np.empty(2 * n + 3)
        out[:n] = v
        cms, cds = susp.constraint_models, data.constraint_datas
        out[n : 2 * n] = pin.constraintDynamics(self.model, data.pin, q, v, tau, cms, cds)
        out[2 * n] = power
        out[2 * n + 1] = float(f @ zrd)
        out[2 * n + 2] = 1.0
        return out

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Project (q, v) onto the loop closures and their tangent space; set the clock."""
        n = self.nv
        if not math.isfinite(x.sum()):
            raise DivergenceError(f"run diverged at t = {t:.6g} s: the state is not finite", t=t)
        q, v, _ = project(self.susp, self.data, x[:n], x[n : 2 * n])
        x = x.copy()
        x[:n], x[n : 2 * n], x[-1] = q, v, t
        return x

    def energy(self, t: float, x: np.ndarray) -> float:
        """H = T + V (J) at state x over the posts at time t."""
        n = self.nv
        q, v = x[:n], x[n : 2 * n]
        zr, _ = self.road(t)
        st = self.statics
        v_pot = st.gravity.potential(st, q)
        for slot, elements in st.slots:
            qa = slot.axle_q(q)
            pin.forwardKinematics(slot.context.model, slot.context.pd, qa)
            v_pot += sum(e.potential(slot.context, qa) for e in elements)
        pin.forwardKinematics(self.model, self.data.pin, q)
        for tyre, wt, r in zip(self.tyres, self.vm.tyres, zr, strict=True):
            m = self.data.pin.oMi[wt.joint]
            v_pot += tyre.potential(float((m.rotation @ wt.point + m.translation)[2]), float(r))
        return float(pin.computeKineticEnergy(self.model, self.data.pin, q, v) + v_pot)

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """(|eta|, |J v|, H, W_damp - W_road, T)."""
        n = self.nv
        q, v = x[:n], x[n : 2 * n]
        e, jac = closure_error(self.susp, self.data, q)
        kinetic = pin.computeKineticEnergy(self.model, self.data.pin, q, v)
        return np.array([math.sqrt(e @ e), np.linalg.norm(jac @ v), self.energy(t, x),
                         x[2 * n] - x[2 * n + 1], kinetic])  # fmt: skip

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(0, 0, q): no actuator coordinates on the four-post rig."""
        return 0.0, 0.0, x[: self.nq].copy()

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """No cut loads are recorded."""
        return np.zeros((0, 3))


def _length_gradient(ctx, index, line) -> np.ndarray:
    """dL/dq of a damper in its axle's coordinates (after the axle's joint Jacobians)."""
    g = np.zeros(ctx.model.nv)
    if line is None:
        g[index] = 1.0
        return g
    (pa, ja), (pb, jb) = (ctx.point(j, p) for j, p in ((line.joint_a, line.point_a),
                                                        (line.joint_b, line.point_b)))  # fmt: skip
    u = (pb - pa) / np.linalg.norm(pb - pa)
    return (jb[:3] - ja[:3]).T @ u


def records(form: FourPostFormulation, times: np.ndarray, states: np.ndarray) -> dict:
    """Per recorded state: the body's and each wheel's columns, the energy balance.

    Columns: ``t``; ``body_z_m``, ``body_roll_rad``, ``body_pitch_rad`` and their
    accelerations ``..._acceleration`` (m/s², rad/s²); per wheel ``<wheel>_road_m``,
    ``<wheel>_tyre_force_n`` (up on the wheel, 0 off the post) and ``<wheel>_travel_m``
    (the contact point's height in the body above its design); ``energy_j`` (H),
    ``dissipated_j``, ``road_work_j`` and ``energy_balance_j`` = H + W_damp - W_road - H(0).
    """
    if form._kernel is not None:
        return native_ride.records(form, times, states)
    n = form.nv
    cols: dict[str, list] = {"t": [float(t) for t in times]}
    names = [f"{j}_{u}" for j, u in zip(BODY_JOINTS, ("m", "rad", "rad"), strict=True)]
    for c in names:
        cols[c], cols[c.rsplit("_", 1)[0] + "_acceleration"] = [], []
    for w in WHEELS:
        for c in RECORD_NAMES:
            cols[f"{w}_{c}"] = []
    cols.update(energy_j=[], dissipated_j=[], road_work_j=[], energy_balance_j=[])
    h0 = None
    for t, x in zip(times, states, strict=True):
        t = float(t)
        q, v = x[:n], x[n : 2 * n]
        tau, _, f, _ = form.forces(t, q, v)
        cms, cds = form.susp.constraint_models, form.data.constraint_datas
        acc = pin.constraintDynamics(form.model, form.data.pin, q, v, tau, cms, cds)
        zr, _ = form.road(t)
        for i, c in enumerate(names):
            cols[c].append(float(x[i]))
            cols[c.rsplit("_", 1)[0] + "_acceleration"].append(float(acc[i]))
        travel = _travels(form.vm, x[:n])
        for k, w in enumerate(WHEELS):
            cols[f"{w}_road_m"].append(float(zr[k]))
            cols[f"{w}_tyre_force_n"].append(float(f[k]))
            cols[f"{w}_travel_m"].append(travel[k])
        h = form.energy(t, x)
        h0 = h if h0 is None else h0
        cols["energy_j"].append(h)
        cols["dissipated_j"].append(float(x[2 * n]))
        cols["road_work_j"].append(float(x[2 * n + 1]))
        cols["energy_balance_j"].append(h + float(x[2 * n] - x[2 * n + 1]) - h0)
    return cols


def _travels(vm: VehicleModel, q: np.ndarray) -> list[float]:
    out = []
    for slot in vm.slots:
        model, data = slot.axle.model, slot.context.pd
        pin.framesForwardKinematics(model, data, slot.axle_q(q))
        out += [float(data.oMf[s.p8].translation[2] - s.p8_height) for s in slot.axle.sides]
    return out


def default_step(lin: LinearVehicle) -> float:
    """The longest step RIDE_MAX_DEFAULT_DT / n with |lambda| h <= 0.25 (the one-sided tyre's).

    lambda: the linearised car's fastest pole (:func:`pinsusp.vehicle.modes.rig_modes`),
    the corner ride's rule (:func:`pinsusp.ride.simulate.default_step`).
    """
    fastest = float(np.max(np.abs(rig_modes(lin).poles)))
    return step_for_pole(fastest, UNILATERAL_STEP_POLE_PRODUCT, RIDE_MAX_DEFAULT_DT)


@dataclass(frozen=True)
class FourPostRide:
    """A four-post run.

    Attributes:
        columns: :func:`records` of the recorded states.
        dt: the RK4 step (s).
        duration: the time reached (s).
        cpu_s: the CPU time of the run and of its record pass (s).
        steps: RK4 steps taken.
        loop: ``native`` (the C++ loop and record pass) or ``python``.
        q: the recorded configurations, one row per ``columns["t"]`` (the vehicle
            model's q), or ``None``.
    """

    columns: dict
    dt: float
    duration: float
    cpu_s: tuple[float, float]
    steps: int
    loop: str = "python"
    q: np.ndarray | None = field(default=None, repr=False, compare=False)

    def metrics(self) -> dict:
        """Per wheel tyre-force range, lift-off share, travel range; body RMS; energy."""
        c = {k: np.asarray(v) for k, v in self.columns.items()}
        out: dict = {"wheels": {}}
        for w in WHEELS:
            f, y = c[f"{w}_tyre_force_n"], c[f"{w}_travel_m"]
            out["wheels"][w] = {
                "tyre_force_min_n": float(f.min()), "tyre_force_max_n": float(f.max()),
                "airborne_fraction": float(np.mean(f <= 0.0)),
                "travel_min_m": float(y.min()), "travel_max_m": float(y.max()),
            }  # fmt: skip
        for j in BODY_JOINTS:
            a = c[f"{j}_acceleration"]
            out[f"{j}_acceleration_rms"] = float(np.sqrt(np.mean(a * a)))
        h0 = abs(float(c["energy_j"][0])) or 1.0
        out["energy_balance_max_j"] = float(np.max(np.abs(c["energy_balance_j"])))
        out["energy_balance_max_percent"] = 100.0 * out["energy_balance_max_j"] / h0
        return out


def four_post_ride(vm: VehicleModel, lin: LinearVehicle, road, *, duration: float,
                   dt: float | None = None, damper: bool = True, every: int = 1,
                   chunk_steps: int | None = None) -> FourPostRide:  # fmt: skip
    """Run the car from its static equilibrium ``lin.q`` over ``road`` (RK4: C++, else Python).

    Raises:
        InterruptedRunError: Ctrl-C or SIGTERM; in the stepping loop its ``partial`` is the
            FourPostRide of the rows recorded up to ``t`` (the record pass run on them only,
            ``duration`` the time reached); DivergenceError: the run diverged.
    """
    import time

    h = default_step(lin) if dt is None else float(dt)
    form = FourPostFormulation(vm, road, q0=lin.q, damper=damper, dt=h, duration=duration)
    t0 = time.process_time()
    tr = run(form, duration=duration, dt=h, every=every, chunk_steps=chunk_steps)
    loop = "python" if form._kernel is None else "native"
    return finish_ride(form, tr, h, time.process_time() - t0, loop)


def finish_ride(form: FourPostFormulation, tr, h: float, run_cpu_s: float, loop: str,
                to_states=None) -> FourPostRide:  # fmt: skip
    """The record pass and result of a four-post run; an interruption keeps its rows.

    Args:
        form: the ride's (configuration-space) formulation, whose records are computed.
        tr: the run's trajectory.
        h: its step (s).
        run_cpu_s: the CPU time of the stepping (s).
        loop: ``native`` or ``python``.
        to_states: maps ``tr``'s states to the configuration states (a reduced space's
            run), or None (they are).

    Raises:
        InterruptedRunError: Ctrl-C or SIGTERM in the stepping loop, its ``partial`` the
            FourPostRide of the rows up to ``t``; in the record pass, nothing kept.
    """
    import time

    stopped = kept_interruption(tr)  # other errors raised; an interruption keeps its rows
    t1 = time.process_time()
    try:
        states = tr.states if to_states is None else to_states(tr.t, tr.states)
        cols = records(form, tr.t, states)
    except KeyboardInterrupt:
        done = "the run had ended" if stopped is None else "the run was interrupted"
        raise InterruptedRunError.at(
            float(tr.t[-1]), kept=f"{done}, its record pass had not: nothing written"
        ) from None
    t2 = time.process_time()
    steps = round(float(tr.t[-1]) / h)
    q = np.array(states[:, : form.nq], dtype=float)
    res = FourPostRide(cols, h, float(tr.t[-1]), (run_cpu_s, t2 - t1), steps, loop, q)
    if stopped is not None:
        raise InterruptedRunError.at(stopped.t, rows=len(tr.t), partial=res)
    return res
