"""The ride's record pass: checks and time histories of the recorded states.

:func:`ride_records` is :meth:`~pinsusp.ride.formulation.RideFormulation.batch_records`'
work.  Per recorded state it gives the driver's checks
(:data:`pinsusp.dynamics.integrators.CHECK_NAMES`: |eta|, |J v|, H, W_damp - W_road, T)
and the ride's histories: road height and rate, body acceleration, independent
coordinates u, tyre force, energy.

Where the formulation has a C++ kernel (ideal or bushed), the pass is array-wise: the
road comes from the run's road table by index, |eta|, |J v|, H and T and the contact
point's height from one ``Kernel.records`` call for the whole block, and per state only
the kernel's state rate (the body acceleration) and the contact point's vertical
velocity (for the tyre force, :meth:`pinsusp.model.elements.VerticalTyre.force`) are
evaluated.  Without a kernel (``PINSUSP_NATIVE=0``) the Python pass: the rig's forces,
``pin.constraintDynamics`` and the potential of every state.

Either pass gives the travel stops' force ``stop_force`` (N, + in compression, - in
rebound, along the line the stops are on: :meth:`pinsusp.ride.forces.Stops.on`) from the
recorded configurations by the stop element's own law on its length: array-wise for a
stop on the slide (L = offset + q_slide), a forward pass per state for a stop on a line
(:class:`~pinsusp.model.elements.FrameStop`: its two points' distance plus its offset);
zeros without stops.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from pinsusp.model import kinematics as kin
from pinsusp.model.elements import JointStop
from pinsusp.ride.forces import ride_potential

__all__ = ["HISTORY_NAMES", "ride_records", "stop_forces"]

#: The scalar histories of a ride's record pass (``u`` is n x nu beside them).
HISTORY_NAMES = (
    "t", "road", "road_rate", "body_acceleration", "tyre_force", "stop_force", "energy",
)  # fmt: skip

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def ride_records(form, states: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, dict]:
    """(checks, histories) of recorded ride states.

    Args:
        form: the :class:`~pinsusp.ride.formulation.RideFormulation`.
        states: the recorded states, one per row ([q, v, W_damp, W_road, t]).
        times: their times (s; the driver's, from the step numbers).

    Returns:
        checks (n x 5) and the histories (:data:`HISTORY_NAMES`, ``u``, ``dissipated``,
        ``road_work``), one entry per state.
    """
    states = np.asarray(states, dtype=float)
    times = np.asarray(times, dtype=float)
    zr, zrd = form.road_rows(times)
    if form.record_kernel is not None:
        checks, rec = _kernel_pass(form, states, times, zr, zrd)
    else:
        checks, rec = _python_pass(form, states, times, zr, zrd)
    rec["t"], rec["road"], rec["road_rate"] = times.copy(), zr, zrd
    rec["stop_force"] = stop_forces(form, states[:, : form.nq])
    rec["energy"] = checks[:, 2].copy()
    rec["dissipated"] = states[:, -3].copy()
    rec["road_work"] = states[:, -2].copy()
    checks[:, 3] = states[:, -3] - states[:, -2]
    return checks, rec


def stop_forces(form, qs: np.ndarray) -> np.ndarray:
    """The travel stops' force (N, + compression) at each configuration row of ``qs``.

    The element is ``form.stops.on(form.rig.fm)`` (the one the run steps), its length
    the slide's offset + q_slide (:class:`~pinsusp.model.elements.JointStop`) or the
    line's (:meth:`~pinsusp.model.elements.FrameStop.length`'s: the two points' distance
    plus the offset, a forward pass per row on a workspace of its own), its law
    ``force_at_length``.  Zeros without stops.
    """
    n = len(qs)
    stops = form.stops
    if stops is None or not stops.active:
        return np.zeros(n)
    stop = stops.on(form.rig.fm)
    if isinstance(stop, JointStop):
        lengths = qs[:, stop.index] + stop.length_offset
    else:  # FrameStop.length: a forward pass per row on a workspace of its own
        data = form.model.createData()
        lengths = [stop.length(form.model, data, q) for q in qs]
    law = stop.force_at_length
    return np.fromiter((law(float(x)) for x in lengths), dtype=float, count=n)


def _coordinates(rig, qs: np.ndarray, z8: np.ndarray) -> np.ndarray:
    """The independent coordinates of many states (:func:`~pinsusp.ride.rig.rig_coordinates`)."""
    u = np.empty((len(qs), rig.nu))
    k = 0
    zb = 0.0
    if rig.body_index is not None:
        zb = qs[:, rig.body_index]
        u[:, 0] = zb
        k = 1
    u[:, k] = z8 - zb - rig.fm.p8y_reference
    k += 1
    if rig.rack_index is not None:
        u[:, k] = qs[:, rig.rack_index]
        k += 1
    u[:, k:] = qs[:, rig.bushing_index]
    return u


def _kernel_pass(form, states, times, zr, zrd):
    nq, nv = form.nq, form.nv
    rig, kern = form.rig, form.record_kernel
    qs = np.ascontiguousarray(states[:, :nq])
    vs = np.ascontiguousarray(states[:, nq : nq + nv])
    out = kern.records(qs, vs, form.knuckle_joint, times.tolist())
    n = len(states)
    checks = np.empty((n, 5))
    checks[:, :3] = out[:, :3]  # |eta|, |J v|, H
    checks[:, 4] = out[:, 3]  # T
    z8 = out[:, 6].copy()
    if hasattr(kern, "dynamics_records"):  # one call: tyre force and accelerations per row
        dyn = kern.dynamics_records(qs, vs, times.tolist())
        f = dyn[:, 0].copy()
        acc = dyn[:, 1 + rig.body_index] if rig.body_index is not None else np.zeros(n)
    else:  # an extension built before dynamics_records: the kernel's rate per row
        f, acc = _rows_one_by_one(form, states, times, z8, zr, zrd)
    rec = {"u": _coordinates(rig, qs, z8), "body_acceleration": acc, "tyre_force": f}
    return checks, rec


def _rows_one_by_one(form, states, times, z8, zr, zrd):
    """(tyre force, body acceleration) per row through the kernel's state rate."""
    nq, nv, rig = form.nq, form.nv, form.rig
    model, pd, fid = form.model, form.data.pin, rig.fm.p8_frame
    fk, velocity, rate = pin.forwardKinematics, pin.getFrameVelocity, form.record_kernel.rhs
    force, damper = form.tyre_element.force, form.damper
    n = len(states)
    acc, f = np.zeros(n), np.empty(n)
    body = None if rig.body_index is None else nq + rig.body_index
    for k in range(n):
        x = states[k]
        if body is not None:
            acc[k] = rate(float(times[k]), x)[body]
        fk(model, pd, x[:nq], x[nq : nq + nv])
        z_rate = velocity(model, pd, fid, _LWA).linear[2]
        f[k] = force(float(z8[k]), float(z_rate), float(zr[k]), float(zrd[k]), damper)[0]
    return f, acc


def _python_pass(form, states, times, zr, zrd):
    nq, nv = form.nq, form.nv
    n2 = nq + nv
    rig = form.rig
    model, pd, fid = form.model, form.data.pin, rig.fm.p8_frame
    cms, cds = form.susp.constraint_models, form.data.constraint_datas
    n = len(states)
    checks = np.empty((n, 5))
    acc = np.zeros(n)
    f = np.empty(n)
    z8 = np.empty(n)
    for k, x in enumerate(states):
        q, v = x[:nq], x[nq:n2]
        tau, _, f[k] = form.forces(q, v, float(zr[k]), float(zrd[k]))
        z8[k] = pd.oMf[fid].translation[2]
        a = pin.constraintDynamics(model, pd, q, v, tau, cms, cds)
        e, jac = kin.closure_error(form.susp, form.data, q)
        kinetic = pin.computeKineticEnergy(model, pd, q, v)
        pot = ride_potential(rig, form.data, q, float(zr[k]), tyre=form.tyre, stops=form.stops)
        checks[k] = (math.sqrt(e @ e), np.linalg.norm(jac @ v), kinetic + pot, 0.0, kinetic)
        if rig.body_index is not None:
            acc[k] = a[rig.body_index]
    rec = {"u": _coordinates(rig, states[:, :nq], z8), "body_acceleration": acc, "tyre_force": f}
    return checks, rec
