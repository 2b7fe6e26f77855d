"""The rig over a road as a Formulation of the integrator driver.

:class:`RideFormulation` implements the Formulation protocol of
:func:`pinsusp.dynamics.integrators.run` on the rig model: state
x = [q, v, W_damp, W_road, t] (the dampers' dissipated work and the road's work
int F_tyre z_r' dt, J, and the clock, set to the step's time k dt after each step:
row and road times come from the step number, never from an integrated clock),
accelerations from ``pin.constraintDynamics`` with the rig's forces at
the road height of each Runge-Kutta stage, projection onto the loop closures
after each step (:func:`pinsusp.dynamics.configuration.project`).
For a fixed-step run the road is tabulated at h/2, so that every RK4 stage time
is a sample; between samples it is the cubic Hermite interpolant of the (z_r, z_r')
samples (:meth:`RideFormulation.road_at`).  With the unilateral tyre a step across
which the tyre deflection changes sign (a landing, where the force jumps, or a
lift-off) is split at the sign change (:meth:`RideFormulation._landing_step`), so
that RK4 keeps its order; every other step is the plain RK4 step.  The RK4 loop
runs in C++ (``native_rk4``, :func:`pinsusp.native.ride_kernel`: the same state,
forces, road table and projection) for the bilateral and the unilateral tyre, with
or without travel stops, ideal or bushed (the rig's bushings as the kernel's
``joint_mount`` elements).  The run's ``loop`` says which.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

from pinsusp import native
from pinsusp.dynamics import events
from pinsusp.dynamics.configuration import constraint_loads, project
from pinsusp.dynamics.events import crossing
from pinsusp.dynamics.integrators import rk4_step
from pinsusp.errors import DivergenceError, InputError
from pinsusp.formulation import FormulationBase
from pinsusp.model import kinematics as kin
from pinsusp.ride.forces import ride_force_function, ride_potential
from pinsusp.ride.records import ride_records
from pinsusp.ride.rig import Rig, new_data, rig_coordinates
from pinsusp.ride.road import Road

__all__ = [
    "LANDING_DEFLECTION_TOL",
    "LANDING_MAX_ITER",
    "LANDING_TIME_TOL",
    "NATIVE_ROAD_SAMPLES",
    "ROAD_BLOCK",
    "RideFormulation",
]

#: Road samples (on the h/2 grid) tabulated at a time.
ROAD_BLOCK = 1024
#: The longest road table (samples on the h/2 grid) handed to the C++ loop whole: 4e6
#: samples (2000 s at h = 1e-3 s) are 64 MB; longer rides run in the Python loop.
NATIVE_ROAD_SAMPLES = 4_000_001
#: The landing split's root finder (pinsusp.dynamics.events; the C++ loop's LANDING_*): it
#: stops when the trial step's tyre deflection |d| is below LANDING_DEFLECTION_TOL (m), when
#: the landing time's bracket is shorter than LANDING_TIME_TOL (s), or after
#: LANDING_MAX_ITER trial steps.
LANDING_DEFLECTION_TOL = events.DEFLECTION_TOL
LANDING_TIME_TOL = events.TIME_TOL
LANDING_MAX_ITER = events.MAX_ITER


class RideFormulation(native.NativeLoop, FormulationBase):
    """The rig over a road, configuration space (``pin.constraintDynamics``).

    ``native_rk4`` is the C++ loop (:func:`pinsusp.native.ride_kernel`) for either tyre,
    with or without stops, ideal or bushed, when the road is tabulated (dt and duration
    given, at most :data:`NATIVE_ROAD_SAMPLES` samples).

    Args:
        rig: the rig.
        road: the road profile.
        damper: include the strut/leg and tyre dampers.
        tyre: ``"bilateral"`` or ``"unilateral"``.
        stops: travel stops or None.
        q0, v0: initial rig state (default: the caller's).
        dt, duration: tabulate the road at dt/2 over [0, duration].
        position_tol, velocity_tol: projection thresholds (m, m/s).
    """

    space = "configuration"
    formulation = "pinocchio-rig"
    load_names: tuple[str, ...] = ()

    def __init__(
        self,
        rig: Rig,
        road: Road,
        *,
        damper: bool = True,
        tyre: str = "bilateral",
        stops=None,
        q0: np.ndarray,
        v0: np.ndarray | None = None,
        dt: float | None = None,
        duration: float | None = None,
        position_tol: float = 1e-12,
        velocity_tol: float = 1e-12,
    ) -> None:
        self.rig, self.road, self.tyre, self.stops = rig, road, tyre, stops
        self.kind = rig.base.kind
        susp = rig.susp
        self.susp = susp
        self.model = susp.model
        self.nq, self.nv = self.model.nq, self.model.nv
        self.report_names = tuple(susp.joint_q)
        self.mass_matrix_dim = self.nv
        self.load_names = susp.constraint_names
        self.position_tol, self.velocity_tol = position_tol, velocity_tol
        self.data, self.base_data = new_data(rig)
        self.forces = ride_force_function(rig, self.data, damper=damper, tyre=tyre, stops=stops)
        pin.initConstraintDynamics(
            self.model, self.data.pin, susp.constraint_models, self.data.constraint_datas
        )
        self.q0 = np.array(q0, dtype=float)
        self.v0 = np.zeros(self.nv) if v0 is None else np.array(v0, dtype=float)
        self._table = None
        self._record_parts: list[dict] = []
        self._dt = dt
        self._road_dt = None if dt is None else 0.5 * dt
        self._z_free = rig.fm.p8_free_height
        self._contact: list[bool | None] = [None]  # the tyre's contact override
        if tyre == "unilateral":
            self.fixed_step = self._landing_step
        self.damper = damper
        self.tyre_element = rig.fm.tyre(unilateral=tyre == "unilateral")
        self.knuckle_joint = self.model.getJointId(susp.chart.knuckle_joint)
        #: Seconds spent tabulating the road (the whole table, or the lazy blocks so far).
        self.road_table_s = 0.0
        if dt is not None and duration is not None:
            # (samples per second, samples in the run, block start, z block, z' block)
            n = round(2 * duration / dt) + 1
            self._table = [2.0 / dt, n, -1, None, None]
            if n <= NATIVE_ROAD_SAMPLES and native.enabled():
                # the C++ loop takes the whole road table; the record pass reads it too
                t0 = time.perf_counter()
                z, zd = road(np.arange(n) * (0.5 * dt))
                self.road_table_s += time.perf_counter() - t0
                self._kernel = native.ride_kernel(
                    rig, damper=damper, road_dt=0.5 * dt, road_z=z, road_zdot=zd, tyre=tyre,
                    stops=stops,
                )  # fmt: skip
                if self._kernel is not None:
                    self._table[2:] = [0, z, zd]
        #: The C++ kernel of the array-wise record pass (:mod:`pinsusp.ride.records`), or None.
        self.record_kernel = self._kernel
        self._rhs = self._make_rhs()

    def _block(self, kr: int) -> None:
        """Tabulate the road on the h/2 grid for the block of samples holding sample kr.

        The table is built lazily, :data:`ROAD_BLOCK` samples at a time, so that a
        long run needs neither the memory nor the time of a whole-run table upfront
        (Ctrl-C and the progress bar act from the first step).
        """
        tab = self._table
        start = kr - kr % ROAD_BLOCK
        k = np.arange(start, min(start + ROAD_BLOCK, tab[1]))
        t0 = time.perf_counter()
        z, zd = self.road(k / tab[0])
        self.road_table_s += time.perf_counter() - t0
        tab[2], tab[3], tab[4] = start, z, zd

    def road_rows(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(z_r, z_r') at many times (s) as :meth:`road_at` gives them, array-wise.

        Times on the table's grid (all the recorded rows) read the table by index;
        any other time goes through :meth:`road_at`.
        """
        times = np.asarray(times, dtype=float)
        tab = self._table
        if tab is None:
            z, zd = self.road(times)
            return np.asarray(z, dtype=float), np.asarray(zd, dtype=float)
        k = times * tab[0]
        kr = np.rint(k)
        on = (np.abs(k - kr) < 1e-6) & (kr >= 0) & (kr < tab[1])
        whole = tab[2] == 0 and tab[3] is not None and tab[3].size == tab[1]
        if whole and np.all(on):
            kr = kr.astype(np.int64)
            return tab[3][kr], tab[4][kr]
        rows = [self.road_at(float(t)) for t in times]
        return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])

    def _native_call(self, x0: np.ndarray, n_steps: int, dt: float, every: int,
                     first_step: int = 0):  # fmt: skip
        """The C++ RK4 loop's raw result (:class:`pinsusp.native.NativeLoop`).

        The chunk starts at step ``first_step`` (the driver's step count, never the
        state's clock): the road is read at the run's stage times (first_step + k) dt;
        dt must be the step the road was tabulated for.
        """
        if dt != self._dt:
            raise InputError(f"the ride's road is tabulated for dt={self._dt!r} s, not {dt!r} s")
        return self._kernel.run_configuration(
            x0, n_steps, dt, every, "projection", self.position_tol, self.velocity_tol,
            first_step=first_step,
        )  # fmt: skip

    def _sample(self, kr: int) -> tuple[float, float]:
        """(z_r, z_r') of table sample kr."""
        tab = self._table
        j = kr - tab[2]
        if tab[2] < 0 or not 0 <= j < tab[3].size:
            self._block(kr)
            j = kr - tab[2]
        return float(tab[3][j]), float(tab[4][j])

    def road_at(self, t: float) -> tuple[float, float]:
        """(z_r, z_r') at time t (s) of the tabulated road (the C++ loop's ``road``).

        The table sample when t is on the h/2 grid (to 1e-6 of a sample interval);
        between samples (only the landing split's stage times) the cubic Hermite
        interpolant of the (z_r, z_r') samples either side and its derivative, so that
        W_road = int F z_r' dt is the work of the interpolated road whose height the
        energy reads; the first sample before t = 0, the last after the end.  Without
        a table (no dt or duration given) the road itself.
        """
        tab = self._table
        if tab is None:
            z, zd = self.road(t)
            return float(z), float(zd)
        k = t * tab[0]
        kr = round(k)
        if abs(k - kr) < 1e-6 and 0 <= kr < tab[1]:
            return self._sample(kr)
        return self._hermite(t)

    def _hermite(self, t: float) -> tuple[float, float]:
        """The road between table samples (:meth:`road_at`), the C++ arithmetic."""
        step = self._road_dt
        x = t / step
        last = self._table[1] - 1
        if not x > 0.0:
            return self._sample(0)
        if x >= last:
            return self._sample(last)
        i = math.floor(x + 1e-6)
        w = x - i
        if abs(w) <= 1e-6:
            return self._sample(i)
        z0, d0 = self._sample(i)
        z1, d1 = self._sample(i + 1)
        u = 1.0 - w
        r = ((1.0 + 2.0 * w) * u * u * z0 + w * u * u * step * d0 + w * w * (3.0 - 2.0 * w) * z1
             + w * w * (w - 1.0) * step * d1)  # fmt: skip
        rdot = (6.0 * w * (w - 1.0) * (z0 - z1) / step + (3.0 * w * w - 4.0 * w + 1.0) * d0
                + (3.0 * w * w - 2.0 * w) * d1)  # fmt: skip
        return r, rdot

    def _deflection(self, q: np.ndarray, t: float) -> float:
        """The tyre deflection d = z_p8 - z_r(t) - z_free (m) at q and time t."""
        pin.forwardKinematics(self.model, self.data.pin, q)
        z = pin.updateFramePlacement(self.model, self.data.pin, self.rig.fm.p8_frame)
        zr, _ = self.road_at(t)
        return z.translation[2] - zr - self._z_free

    def _landing_step(self, f, t0: float, x: np.ndarray, h: float) -> np.ndarray:
        """One RK4 step of the unilateral tyre, split at a landing (``fixed_step``).

        The tyre force jumps at a landing (from 0 to -ct d' > 0, d' < 0), so that a
        plain RK4 step across it is first order; at a lift-off the force is already
        clipped to 0, but the dissipation -kt d d' of the clipped tyre has a kink.  A
        step whose deflection d changes sign (d at t0 and at the plain step's end of
        opposite signs) is taken again as two RK4 steps, t0 -> t0 + tau* with the tyre
        held on the start's side (airborne for a landing) and t0 + tau* -> t0 + h held
        on the end's side, where d(t0 + tau*) = 0: the Illinois method (regula falsi
        that halves the kept end's value when one end is kept twice) on trial RK4
        steps of size tau from x (held as the first part), to |d| <
        LANDING_DEFLECTION_TOL, a bracket below LANDING_TIME_TOL or LANDING_MAX_ITER
        trials.  Each part sees smooth forces (the clip F = max(0, ...) in contact is
        only a kink), so the step keeps RK4's order.  Every other step is the plain
        RK4 step, bit for bit.  A landing and a lift-off within one step are not seen.
        The C++ loop (``Solver::landing_step``) does the same arithmetic.

        Args:
            f: the rhs (t, x) -> dx/dt.
            t0: the step's start (s).
            x: the state at t0.
            h: the step (s).

        Returns:
            The state at t0 + h (before ``end_step``).
        """
        x1 = rk4_step(f, t0, x, h)
        nq = self.nq
        d0 = self._deflection(x[:nq], t0)
        if d0 == 0.0:
            return x1
        d1 = self._deflection(x1[:nq], t0 + h)
        if not ((d0 > 0.0 and d1 < 0.0) or (d0 < 0.0 and d1 > 0.0)):
            return x1
        contact = self._contact
        before = not d0 > 0.0  # held airborne (landing) / in contact (lift-off)
        contact[0] = before
        try:
            xa = rk4_step(f, t0, x, h)
            fa, fb = d0, self._deflection(xa[:nq], t0 + h)
            if not ((fa > 0.0 and fb < 0.0) or (fa < 0.0 and fb > 0.0)):
                return x1
            tau, xc = crossing(
                lambda tau: rk4_step(f, t0, x, tau),
                lambda xc, tau: self._deflection(xc[:nq], t0 + tau),
                h, fa, fb,
            )  # fmt: skip
            contact[0] = not before
            return rk4_step(f, t0 + tau, xc, h - tau)
        finally:
            contact[0] = None

    def _make_rhs(self):
        n, nq = self.nv, self.nq
        n2 = nq + n
        model, pd = self.model, self.data.pin
        cms, cds = self.susp.constraint_models, self.data.constraint_datas
        forces, road_at, dynamics, empty = (
            self.forces,
            self.road_at,
            pin.constraintDynamics,
            np.empty,
        )
        contact = self._contact

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            q, v = x[:nq], x[nq:n2]
            zr, zrd = road_at(t)
            tau, power, f = forces(q, v, zr, zrd, contact[0])
            out = empty(n2 + 3)
            out[:nq] = v
            out[nq:n2] = dynamics(model, pd, q, v, tau, cms, cds)
            out[n2] = power
            out[n2 + 1] = f * zrd
            out[n2 + 2] = 1.0
            return out

        return rhs

    # -- Formulation protocol -------------------------------------------------------
    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt: [q', v', P, tyre road work rate, 1]."""
        return self._rhs(t, x)

    def initial_state(self) -> np.ndarray:
        """x(0) = [q0, v0, 0, 0, 0]."""
        return np.concatenate((self.q0, self.v0, (0.0, 0.0, 0.0)))

    def end_step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Project (q, v) onto the loop closures and their tangent space; set the clock to t.

        The clock x[-1] is set to the step's time t = k dt (the driver's, from the step
        number; the C++ loop does the same), not left as the RK4 sum of dt/6-weighted
        stages, whose last bit depends on where a landing split the step.
        """
        nq, nv = self.nq, self.nv
        if not math.isfinite(x.sum()):
            raise DivergenceError(f"run diverged at t = {t:.6g} s: the state is not finite", t=t)
        q, v, _ = project(
            self.susp,
            self.data,
            x[:nq],
            x[nq : nq + nv],
            position_tol=self.position_tol,
            velocity_tol=self.velocity_tol,
        )
        out = x.copy()
        out[:nq], out[nq : nq + nv], out[-1] = q, v, t
        return out

    def energy(self, t: float, x: np.ndarray) -> tuple[float, float]:
        """(H, T) at state x and time t (J): H = T + V with the road height z_r(t)."""
        nq, nv = self.nq, self.nv
        q, v = x[:nq], x[nq : nq + nv]
        zr, _ = self.road_at(t)
        kinetic = pin.computeKineticEnergy(self.model, self.data.pin, q, v)
        return kinetic + ride_potential(
            self.rig, self.data, q, zr, tyre=self.tyre, stops=self.stops
        ), kinetic

    def checks(self, t: float, x: np.ndarray) -> np.ndarray:
        """[|eta|, |J v|, H, W_damp - W_road, T] (CHECK_NAMES).

        The fourth check is the net work that left the system (dampers minus road),
        so that the driver's energy balance |H + W - H(0) - W(0)| is the ride's
        |H - H0 - W_road + W_damp|.
        """
        nq, nv = self.nq, self.nv
        q, v = x[:nq], x[nq : nq + nv]
        e = kin.constraint_residual(self.susp, self.data, q)
        jv = kin.velocity_residual(self.susp, self.data, q, v)
        h, kinetic = self.energy(t, x)
        return np.array([np.linalg.norm(e), np.linalg.norm(jv), h, x[-3] - x[-2], kinetic])

    def outputs(self, t: float, x: np.ndarray) -> tuple[float, float, np.ndarray]:
        """(s, travel, rig q): s is the rack travel (held: its position)."""
        q = x[: self.nq]
        u = rig_coordinates(self.rig, self.data, q)
        names = self.rig.coordinate_names
        s = u[names.index("rack")] if "rack" in names else self.rig.params.rack_position
        return float(s), float(u[names.index("travel")]), q.copy()

    def batch_records(self, states: np.ndarray, times: np.ndarray | None = None):
        """Checks, outputs and the ride's time histories of recorded states in one pass.

        The histories are appended to :attr:`records` (arrays per state: t, road,
        road_rate, body_acceleration, u, tyre_force): the driver calls this once per
        chunk of recorded states, in order.  The rows' times (and the road's) are the
        driver's ``times`` (from the step numbers), not the states' clock (None: the
        clock).  The pass: :func:`pinsusp.ride.records.ride_records`.

        Returns:
            (checks, outputs) as :func:`pinsusp.dynamics.integrators.run` expects.
        """
        states = np.asarray(states, dtype=float)
        times = states[:, -1] if times is None else np.asarray(times, dtype=float)
        checks, rec = ride_records(self, states, times)
        self._record_parts.append(rec)
        rig = self.rig
        names = rig.coordinate_names
        nq = self.nq

        def outputs(m: int):
            u = rec["u"][:m]
            s = (
                u[:, names.index("rack")]
                if "rack" in names
                else np.full(m, rig.params.rack_position)
            )
            return s, u[:, names.index("travel")], np.asarray(states[:m, :nq])

        return checks, outputs

    @property
    def records(self) -> dict:
        """The ride's time histories of every state recorded so far (see batch_records)."""
        parts = self._record_parts
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]} if parts else {}

    def loads(self, t: float, x: np.ndarray) -> np.ndarray:
        """Cut-joint loads (N, {0} axes) at state x."""
        self.rhs(t, x)
        return constraint_loads(self.susp, self.data)
