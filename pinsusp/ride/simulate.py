"""Time simulation of the rig over a road: the run, its step, its metrics.

:func:`ride` integrates :class:`~pinsusp.ride.formulation.RideFormulation` (RK4 with
projection; the C++ loop where the formulation has one) and measures the run.  Its
default step (:func:`default_step`) is chosen from the linearised rig's fastest pole,
so that RK4 resolves it (|lambda| h <= :data:`STEP_POLE_PRODUCT`, or
:data:`UNILATERAL_STEP_POLE_PRODUCT` with the unilateral tyre), and capped at
:data:`MAX_DEFAULT_DT`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy import signal

from pinsusp.dynamics.integrators import run, validate_default_duration, validate_times
from pinsusp.dynamics.interruption import kept_interruption
from pinsusp.errors import InputError, InterruptedRunError
from pinsusp.limits import RIDE_DEFAULT_TYRE as DEFAULT_TYRE
from pinsusp.limits import RIDE_KEEP_ROWS as KEEP_ROWS
from pinsusp.limits import RIDE_MAX_DEFAULT_DT as MAX_DEFAULT_DT
from pinsusp.limits import RIDE_MAX_ROWS as MAX_ROWS
from pinsusp.limits import STEP_POLE_PRODUCT, UNILATERAL_STEP_POLE_PRODUCT, step_for_pole
from pinsusp.model.held import commanded, held_equilibrium
from pinsusp.ride.comfort import weighted_rms
from pinsusp.ride.formulation import NATIVE_ROAD_SAMPLES, ROAD_BLOCK, RideFormulation
from pinsusp.ride.linear import LinearModel, linearise
from pinsusp.ride.rig import Rig, new_data, rig_configuration, rig_jacobian, tyre_damping_warning
from pinsusp.ride.road import Road, check_road_resolved, iso8608_psd

__all__ = [
    "DEFAULT_TYRE",
    "KEEP_ROWS",
    "MAX_DEFAULT_DT",
    "MAX_ROWS",
    "NATIVE_ROAD_SAMPLES",
    "ROAD_BLOCK",
    "RUN_ENDED",
    "STEP_POLE_PRODUCT",
    "UNILATERAL_STEP_POLE_PRODUCT",
    "RideFormulation",
    "RideResult",
    "check_default_duration",
    "check_ride_times",
    "ctrl_c_in_ride",
    "default_step",
    "fastest_pole",
    "keeping",
    "kept_rows_label",
    "ride",
    "ride_notes",
    "ride_series",
    "ride_step",
    "road_psd",
]

# MAX_ROWS (the most rows a ride may record), KEEP_ROWS (rows of the driver's trajectory
# kept in memory), MAX_DEFAULT_DT, STEP_POLE_PRODUCT and UNILATERAL_STEP_POLE_PRODUCT (the
# default step's) are pinsusp.limits' (one definition, which the command line reads too).

#: How an interruption after a ride's run had ended begins what it kept ("...; nothing
#: written", or the outputs written: :func:`ctrl_c_in_ride`, ``pinsusp ride``).
RUN_ENDED = "the run had ended; "


def check_ride_times(duration: float, dt: float, every: int = 1) -> int:
    """Validate a ride's duration, step and recording stride; return the steps.

    Raises:
        InputError: as :func:`pinsusp.dynamics.integrators.validate_times`, or more
            than :data:`MAX_ROWS` recorded rows (refused before any work).
    """
    n = validate_times(duration, dt)
    rows = n // max(int(every), 1)  # after the initial row
    if rows > MAX_ROWS:
        raise InputError(
            f"duration={duration!r} s at dt={dt:.6g} s records {rows:.3g} rows, more than the "
            f"limit of {MAX_ROWS:.0e} (the time histories are kept): raise --every or --dt"
        )
    return n


def check_default_duration(duration: float, every: int = 1) -> None:
    """Refuse, before any work, a duration that no default ride step can run.

    The default step is :data:`MAX_DEFAULT_DT` or shorter (:func:`default_step`), so a
    duration of more than MAX_STEPS of it is refused whatever the rig.

    Raises:
        InputError: ``duration`` not positive, more than MAX_STEPS steps or MAX_ROWS
            recorded rows at the longest default step (one line naming it as the bound).
    """
    validate_default_duration(duration, MAX_DEFAULT_DT, "a stiff rig")
    rows = int(duration / MAX_DEFAULT_DT) // max(int(every), 1)
    if rows > MAX_ROWS:
        raise InputError(
            f"duration={duration!r} s records {rows:.3g} rows or more at the default step "
            f"({MAX_DEFAULT_DT:g} s or shorter), more than the limit of {MAX_ROWS:.0e} (the "
            "time histories are kept): raise --every or --dt"
        )


@dataclass
class RideResult:
    """A ride run: time histories (SI units), metrics, the trajectory.

    Attributes:
        t: times (s).
        series: name -> array per time: road z_r (m), road_rate (m/s), body_z (m),
            body_acceleration (m/s^2), travel (m, wheel relative to body, bump
            positive), rack (m), tyre_force (N, up on the wheel), dynamic_tyre_load
            (N, minus the static load), stop_force (N, the travel stops' force along
            their line, + compression, - rebound; 0 without stops), energy H (J),
            dissipated W_damp (J), road_work W_road (J).
        metrics: the run's metrics (see :func:`ride`).
        trajectory: the :class:`~pinsusp.dynamics.integrators.Trajectory`.
        linear: the linear model about the equilibrium the run started from.
        settings: the run's settings.
    """

    t: np.ndarray
    series: dict
    metrics: dict
    trajectory: object
    linear: LinearModel
    settings: dict
    road: Road | None = None


def road_psd(road: Road, t: np.ndarray, z: np.ndarray) -> dict | None:
    """The road's single-sided displacement PSD along the road (scipy.signal.welch).

    Returns:
        None without a speed; else n (cycles/m), G_d measured (m^3), the ISO 8608
        target (None unless iso8608) and the mean of log10(measured / target) over
        the band 0.05-2 cycles/m.
    """
    if road.speed is None or len(t) < 64:
        return None
    dx = road.speed * (t[1] - t[0])
    nper = min(len(z), max(256, len(z) // 8))
    n, g = signal.welch(z, fs=1.0 / dx, nperseg=nper)
    out = {"n": n[1:], "measured": g[1:], "target": None, "log10_ratio_mean": None}
    if road.kind == "iso8608":
        tgt = iso8608_psd(road.params["road_class"], n[1:])
        band = (n[1:] >= 0.05) & (n[1:] <= 2.0)
        out["target"] = tgt
        if np.any(band):
            out["log10_ratio_mean"] = float(np.mean(np.log10(g[1:][band] / tgt[band])))
    return out


#: |lambda| h below which RK4 is stable for the rig's poles (imaginary axis: 2 sqrt 2 = 2.83).
RK4_STABLE = 2.78


def fastest_pole(lin: LinearModel) -> float:
    """|lambda| of the fastest pole of the linearised rig (1/s)."""
    return float(np.max(np.abs(np.linalg.eigvals(lin.state_matrix))))


def default_step(lin: LinearModel, tyre: str = "bilateral") -> float:
    """The default RK4 step (s): the longest :data:`MAX_DEFAULT_DT` / n resolving the poles.

    n is the least integer with |lambda_max| h <= :data:`STEP_POLE_PRODUCT` (with the
    unilateral tyre :data:`UNILATERAL_STEP_POLE_PRODUCT`).  RK4's error on a mode of rate
    |lambda| grows as (|lambda| h)^5 per step: the report's MPS tyre damper (8e4 N s/m)
    makes a real pole at about -2049 1/s, which h = 1e-3 s integrates stably but
    inaccurately.  The unilateral tyre's landing is a jump of the force (ct |d'|); the
    ride splits the step there (fourth order again, docs/ride.md), and what is left is
    the ordinary RK4 error on the tyre mode's transient after each landing, hence the
    smaller product.  A divisor of 1e-3 s keeps the time grid on whole milliseconds.
    """
    product = UNILATERAL_STEP_POLE_PRODUCT if tyre == "unilateral" else STEP_POLE_PRODUCT
    return step_for_pole(fastest_pole(lin), product, MAX_DEFAULT_DT)


def initial_state(rig: Rig, lin: LinearModel, road: Road, *, initial: str = "equilibrium"):
    """(q0, v0): the static equilibrium raised by z_r(0), or the report's free-fall state.

    ``equilibrium``: with a body the whole rig is raised by z_r(0) (gravity is
    uniform: the same equilibrium on a raised road); ``free-fall``: s = y = 0.05 m
    (fixed-chassis kinematics), body at 0, all velocities zero.
    """
    _, bdata = new_data(rig)
    if initial == "free-fall":
        u = []
        if rig.body_index is not None:
            u.append(0.0)
        u.append(0.05)
        if rig.rack_index is not None:
            u.append(0.05)
        if rig.bushed:  # the bushings at their held static deflection there (fixed chassis)
            s = 0.05 if rig.rack_index is not None else rig.params.rack_position
            qh = held_equilibrium(commanded(rig.base, s), s, 0.05).q
            u.extend(qh[rig.base_bushing_index])
        q, _ = rig_configuration(rig, bdata, u)
        return q, np.zeros(rig.susp.model.nv)
    u = lin.equilibrium.u.copy()
    z0 = float(road(0.0)[0])
    if rig.body_index is not None:
        u[0] += z0
    q, _ = rig_configuration(rig, bdata, u, lin.equilibrium.q_base)
    return q, np.zeros(rig.susp.model.nv)


def ride(
    rig: Rig,
    road: Road,
    *,
    duration: float,
    dt: float | None = None,
    damper: bool = True,
    tyre: str | None = None,
    stops=None,
    initial: str = "equilibrium",
    every: int = 1,
    q0=None,
    v0=None,
    lin: LinearModel | None = None,
    progress: bool = False,
    energy_bound: float = math.inf,
) -> RideResult:
    """Simulate the rig over a road (RK4 with projection) and measure it.

    The RK4 loop runs in C++ where :class:`RideFormulation` has ``native_rk4``
    (``settings["loop"]`` says which).

    Metrics: ``rms_body_acceleration`` and ``rms_body_acceleration_wk`` (ISO
    2631-1 Wk, m/s^2), ``rms_dynamic_tyre_load_over_static``,
    ``suspension_travel_peak_to_peak`` (m), ``peak_stop_force`` (N: the largest bump-stop
    force, >= 0, and the largest rebound-stop force, <= 0), ``lift_off`` (first time, total
    duration and count of tyre force <= 0; bilateral: the time it pulls),
    ``energy_balance`` (max |H - H0 - W_road + W_damp| over the scale
    int |F_tyre z_r'| dt + W_damp), ``speed`` (the stepping's wall time ``wall_s``
    over rhs evaluations x one bare ``pin.constraintDynamics`` call; beside it the
    road table's ``road_table_s`` and the record pass's ``records_s``), the road
    PSD, and notes (:func:`ride_notes`: ``tyre_damping_warning`` above
    :data:`~pinsusp.ride.rig.MAX_PLAUSIBLE_TYRE_DAMPING`).

    Args:
        rig: the rig.
        road: the road profile.
        duration: simulated time (s); at most :data:`MAX_ROWS` recorded rows.
        dt: RK4 step (s); None: :func:`default_step` of the linearised rig
            (``settings["dt_source"]`` says which).
        damper: include the strut/leg and tyre dampers.
        tyre: ``"unilateral"`` (no pull, lift-off) or ``"bilateral"`` (the report's);
            None: :data:`DEFAULT_TYRE` (``settings["tyre_source"]`` says which).  The
            tyre damping is the rig's (:func:`pinsusp.ride.rig.rig_tyre_damping`).
        stops: travel stops or None.
        initial: ``"equilibrium"`` or ``"free-fall"`` (see :func:`initial_state`).
        every: record every N-th step.
        q0: an explicit initial configuration instead of ``initial``.
        v0: its velocity (default zero).
        lin: a precomputed linear model about the equilibrium.
        progress: show a tqdm bar on stderr when the run lasts more than ~2 s.
        energy_bound: the driver's energy-balance divergence bound (percent of |H(0)|,
            :func:`pinsusp.dynamics.integrators.run`); none by default: H(0) is
            measured from the gravity reference, not a scale of the ride's energy, and
            the road feeds energy in.  The ride's own ``energy_balance`` metric
            (relative to the road's work and the dampers') is in the metrics.

    Raises:
        InputError: bad duration or dt, or more than :data:`MAX_ROWS` recorded rows.
        SimulationError: the run diverged, or was interrupted (Ctrl-C, SIGTERM:
            :class:`~pinsusp.errors.InterruptedRunError`, naming the time; interrupted in
            its stepping loop, its ``partial`` is the :class:`RideResult` of the rows
            recorded up to ``t``, their metrics over them, ``metrics["over"]`` saying so).
    """
    tyre_source = "given" if tyre is not None else "default"
    tyre = DEFAULT_TYRE if tyre is None else tyre
    if dt is None:  # before any work: the default step is MAX_DEFAULT_DT or shorter
        check_default_duration(duration, every)
    else:
        check_ride_times(duration, dt, every)
    # overflow ends as a DivergenceError, not as warnings.  Ctrl-C while the rig and the road
    # table are prepared is an interruption at t = 0, the stepping loop has its own, and one
    # after the run (the driver delivers it again once its own handler is gone) is at the
    # run's end: the time is the formulation's last recorded row, set by the run itself
    form = stopped = None
    try:
        with np.errstate(all="ignore"):
            lin = lin or linearise(rig, damper=damper, stops=stops)
            dt, dt_source = ride_step(rig, lin, duration, dt, every, tyre)
            check_road_resolved(road, dt)
            if q0 is None:
                q0, v0 = initial_state(rig, lin, road, initial=initial)
            form = RideFormulation(
                rig, road, damper=damper, tyre=tyre, stops=stops, q0=q0, v0=v0, dt=dt,
                duration=duration,
            )  # fmt: skip
            # The trajectory keeps a thinned subset of rows; the series come from every row
            # (batch_records), so that memory is about 100 bytes per recorded row.
            tr = run(form, duration=duration, dt=dt, every=every, energy_bound=energy_bound,
                     keep_rows=KEEP_ROWS, progress=progress)  # fmt: skip
        stopped = kept_interruption(tr)  # other errors raised; an interruption keeps its rows
        # the record pass ran per chunk on the recorded rows only: the first rows_total
        t, series = ride_series(rig, lin, form.records, tr.rows_total)
        with np.errstate(all="ignore"):
            metrics = _metrics(tr, t, series, lin, road, dt * every, tyre, form)
        metrics.update(ride_notes(rig, lin, series, dt))
        if stopped is not None:
            metrics["over"] = kept_rows_label(len(t), float(t[-1]), duration)
        settings = {
            "duration": duration,
            "dt": dt,
            "dt_source": dt_source,
            "every": every,
            "damper": damper,
            "tyre": tyre,
            "tyre_source": tyre_source,
            "tyre_damping": rig.fm.ct,
            "tyre_damping_source": rig.tyre_damping_source,
            "model_tyre_damping": rig.model_tyre_damping,
            "initial": initial,
            "road": road.describe(),
            "loop": tr.meta.get("loop"),
            "stops": None if stops is None else vars(stops),
        }
        res = RideResult(t, series, metrics, tr, lin, settings, road)
    except KeyboardInterrupt:
        raise ctrl_c_in_ride(form, stopped) from None
    if stopped is not None:
        raise keeping(stopped, res)
    return res


def kept_rows_label(rows: int, t_reached: float, duration: float) -> str:
    """What an interrupted ride's metrics are over (``metrics["over"]``)."""
    return (
        f"the {rows} rows kept, t = 0 to {t_reached:.6g} s of the {duration:g} s asked for "
        "(the run was interrupted)"
    )


def keeping(stopped: InterruptedRunError, partial) -> InterruptedRunError:
    """The interruption ``stopped`` again, carrying a ride's result of its kept rows."""
    return InterruptedRunError.at(stopped.t, rows=stopped.rows, partial=partial)


def ctrl_c_in_ride(
    form: RideFormulation | None, stopped: InterruptedRunError | None = None
) -> InterruptedRunError:
    """The interruption of a Ctrl-C outside the stepping loop of a ride (``form``: its run's).

    Before the run's first recorded row it is at t = 0; once the run has recorded rows
    (the stepping loop takes a Ctrl-C as its own interruption, so one that reaches here
    came after the run had ended, or, ``stopped``, while its kept rows were measured)
    it is at the run's last recorded row.  Nothing is written either way.
    """
    records = {} if form is None else form.records
    if not records:
        return InterruptedRunError.at(0.0, kept="nothing written")
    t = float(records["t"][-1])
    if stopped is not None:
        kept = "a second Ctrl-C while its kept rows were measured: nothing written"
        return InterruptedRunError.at(stopped.t, kept=kept)
    return InterruptedRunError.at(t, kept=RUN_ENDED + "nothing written")


def ride_step(rig: Rig, lin: LinearModel, duration: float, dt: float | None, every: int,
              tyre: str) -> tuple[float, str]:  # fmt: skip
    """(dt, "given" or "default"): the step of a ride, checked (:func:`default_step`).

    Raises:
        InputError: the default step records too many rows, or a bushed corner's step is
            above RK4's stability limit for its fastest pole.
    """
    dt_source = "given"
    if dt is None:
        dt, dt_source = default_step(lin, tyre), "default"
        try:
            check_ride_times(duration, dt, every)
        except InputError as exc:  # name the step as the default it is
            raise InputError(
                f"{exc} (dt={dt:.3g} s: the default step of {rig.base.name} on the rig, "
                f"{MAX_DEFAULT_DT:g} / n s; give --dt or another --duration)"
            ) from None
    if rig.bushed:  # stiff bushing modes: explicit RK4 beyond its stability limit diverges
        w_max = fastest_pole(lin)
        if w_max * dt > RK4_STABLE:
            raise InputError(
                f"dt={dt:g} s is above the largest stable RK4 step {RK4_STABLE / w_max:.3g} "
                f"s of {rig.base.name} on the rig (fastest pole {w_max:.4g} 1/s, |lambda| h "
                f"<= {RK4_STABLE}); use a smaller --dt"
            )
    return dt, dt_source


def ride_series(rig: Rig, lin: LinearModel, rec: dict, m: int) -> tuple[np.ndarray, dict]:
    """(t, series) of a ride's first m recorded rows (:class:`RideResult`'s ``series``)."""
    names = rig.coordinate_names
    zr = rec["road"][:m]
    u = rec["u"][:m]
    f = rec["tyre_force"][:m]
    series = {
        "road": zr,
        "road_rate": rec["road_rate"][:m],
        "body_z": u[:, 0] if "body_z" in names else np.zeros(len(zr)),
        "body_acceleration": rec["body_acceleration"][:m],
        "travel": u[:, names.index("travel")],
        "rack": u[:, names.index("rack")]
        if "rack" in names
        else np.full(len(zr), rig.params.rack_position),
        "tyre_force": f,
        "dynamic_tyre_load": f - lin.tyre_load,
        "stop_force": rec["stop_force"][:m],
        "energy": rec["energy"][:m],
        "dissipated": rec["dissipated"][:m],
        "road_work": rec["road_work"][:m],
    }
    return rec["t"][:m], series


def ride_notes(rig: Rig, lin: LinearModel, series: dict, dt: float) -> dict:
    """The ride's notes and warnings (metrics keys): free rack range, unstable start, step."""
    out: dict = {}
    if rig.rack_index is not None:
        out["rack_range"] = [float(np.min(series["rack"])), float(np.max(series["rack"]))]
    if not lin.equilibrium.stable:
        w2 = np.linalg.eigvals(np.linalg.solve(lin.M, lin.K)).real
        out["unstable_equilibrium"] = (
            f"the static equilibrium the run starts from is unstable (a stiffness eigenvalue "
            f"{np.min(w2):.4g} 1/s^2: divergence rate {np.sqrt(-np.min(w2)):.3g} 1/s"
            + (", the free rack's steer mode" if rig.rack_index is not None else "")
            + "): the run drifts away from it"
        )
    fastest = fastest_pole(lin)
    out["fastest_pole"] = fastest
    if fastest * dt > 1.0:
        out["stiffness_warning"] = (
            f"the fastest pole, {fastest:.4g} 1/s, has a time constant below the step "
            f"(|lambda| h = {fastest * dt:.3g}): "
            + (
                f"beyond RK4's stability limit {RK4_STABLE} (that mode grows once excited)"
                if fastest * dt > RK4_STABLE
                else f"RK4 is stable up to {RK4_STABLE} but inaccurate for that mode"
            )
            + "; the default step (no --dt), a smaller --dt or a realistic --tyre-damping "
            "tightens the energy balance"
        )
    warn = tyre_damping_warning(rig)
    if warn is not None:
        out["tyre_damping_warning"] = warn
    return out


def _bare_dynamics_time(form: RideFormulation, x: np.ndarray, n: int = 400) -> float:
    """Seconds per bare ``pin.constraintDynamics`` call at state x (median of 5 batches of n)."""
    nq, nv = form.nq, form.nv
    q, v = x[:nq].copy(), x[nq : nq + nv].copy()
    tau = np.zeros(nv)
    m, pd, cms, cds = (
        form.model,
        form.data.pin,
        form.susp.constraint_models,
        form.data.constraint_datas,
    )
    f = pin.constraintDynamics
    batches = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            f(m, pd, q, v, tau, cms, cds)
        batches.append((time.perf_counter() - t0) / n)
    return float(np.median(batches))


def _metrics(tr, t, s, lin, road, h, tyre, form) -> dict:
    fs = 1.0 / h
    acc = s["body_acceleration"]
    wk, _ = weighted_rms(acc, fs)
    f = s["tyre_force"]
    static = lin.tyre_load
    off = f <= 0.0 if tyre == "unilateral" else f < 0.0
    n_off = int(np.count_nonzero(np.diff(off.astype(int)) == 1) + (1 if off[0] else 0))
    h_err = s["energy"] - s["energy"][0] - s["road_work"] + s["dissipated"]
    scale = float(np.sum(np.abs(f[:-1] * s["road_rate"][:-1]) * np.diff(t))) + float(
        s["dissipated"][-1]
    )
    bare = _bare_dynamics_time(form, tr.states[-1])
    psd = road_psd(road, t, s["road"])
    return {
        "rms_body_acceleration": float(np.sqrt(np.mean(acc**2))),
        "rms_body_acceleration_wk": wk,
        "static_tyre_load": static,
        "rms_dynamic_tyre_load_over_static": float(np.sqrt(np.mean((f - static) ** 2)) / static),
        "suspension_travel_peak_to_peak": float(np.ptp(s["travel"])),
        "body_z_peak_to_peak": float(np.ptp(s["body_z"])),
        "min_tyre_force": float(np.min(f)),
        "peak_stop_force": {
            "bump": float(max(np.max(s["stop_force"]), 0.0)),
            "rebound": float(min(np.min(s["stop_force"]), 0.0)),
        },
        "lift_off": {
            "first_time": float(t[np.argmax(off)]) if np.any(off) else None,
            "duration": float(np.count_nonzero(off) * h),
            "events": n_off,
            "meaning": "tyre force zero (unilateral)"
            if tyre == "unilateral"
            else "tyre force negative: the bilateral tyre pulls",
        },
        "energy_balance": {
            "max_abs_error": float(np.max(np.abs(h_err))),
            "scale": scale,
            "relative": float(np.max(np.abs(h_err)) / scale) if scale > 1e-9 else None,
            "road_work": float(s["road_work"][-1]),
            "dissipated": float(s["dissipated"][-1]),
        },
        "max_constraint_residual": float(
            tr.extrema[0] if tr.extrema is not None else np.max(tr.checks[:, 0])
        ),
        "speed": {
            "wall_s": tr.wall_time_s,
            "rhs_evaluations": tr.rhs_evaluations,
            "bare_constraint_dynamics_s": bare,
            "ratio": tr.wall_time_s / (tr.rhs_evaluations * bare) if tr.rhs_evaluations else None,
            "loop": tr.meta.get("loop"),
            "road_table_s": form.road_table_s,
            "records_s": tr.checks_time_s,
        },
        "road_psd_log10_ratio_mean": None if psd is None else psd["log10_ratio_mean"],
    }


__all__ += ["initial_state", "rig_jacobian"]
