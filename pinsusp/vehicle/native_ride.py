"""The four-post ride's C++ loop and record pass (docs/vehicle.md, "Four-post ride").

:func:`kernel` hands the car of :mod:`pinsusp.vehicle.multibody` to the C++ kernel
(:mod:`pinsusp.native`, ``vehicle.cpp``): the same joints and loop cuts, and the force
elements of :class:`pinsusp.vehicle.ride.FourPostFormulation` translated element by element
into the vehicle model's joints:

- an axle's coil spring (:class:`~pinsusp.axle.statics.LineSpring`) as a
  ``frame_spring_damper`` between the same two points, now on the vehicle's joints;
- the anti-roll bar (:class:`~pinsusp.axle.bar.BarElement`) as a ``joint_torsion`` on the
  difference of its halves' coordinates (its C++ twin, tested equal on force and energy);
- each corner's damper on the spring's line as that spring element's c (one element, one
  pair of frame Jacobians per right-hand side), on another line as a ``frame_spring_damper``
  of rate 0, or on its slide as a ``joint_spring_damper`` of rate 0;
- the anti-roll bar's mount bushings (:class:`~pinsusp.axle.bar_mounts.MountBushingElement`)
  as one ``joint_mount`` per side (:meth:`pinsusp.model.bushings.MountElement.native`, its
  indices moved to the vehicle's chain coordinates);
- the four one-sided tyres as ``vertical_tyre`` elements, each with its own road table
  (:class:`~pinsusp.vehicle.ride.RoadTable`'s samples, h/2 apart).

The run splits a step at every tyre landing or lift-off as :mod:`pinsusp.vehicle.landing`
does; :func:`records` is :func:`pinsusp.vehicle.ride.records` from the kernel's
``vehicle_records``.  Any element the table does not know, an unsupported joint or a build
without these element kinds: None, and the Python loop runs (also the reference:
``PINSUSP_NATIVE=0``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinsusp import native
from pinsusp.axle.bar import BarElement
from pinsusp.axle.bar_mounts import MountBushingElement
from pinsusp.axle.statics import LineSpring
from pinsusp.vehicle.multibody import BODY_JOINTS, WHEELS

__all__ = ["kernel", "records"]

_KINDS = {"joint_mount", "joint_torsion", "several_unilateral_tyres", "unilateral_tyre"}


def _vehicle_place(vm, slot, offset, joint: int):
    """(vehicle joint, SE3 of the axle joint's frame in it) of axle joint ``joint``."""
    src = slot.axle.model
    if joint == 0:
        body = vm.model.getJointId(BODY_JOINTS[-1])
        return body, pin.SE3(np.eye(3), np.asarray(offset, dtype=float) - vm.sprung_cg)
    name = f"{slot.position}_{src.names[joint]}"
    if vm.model.existJointName(name):
        return vm.model.getJointId(name), pin.SE3.Identity()
    vj, pre = _vehicle_place(vm, slot, offset, int(src.parents[joint]))  # the welded rack
    return vj, pre * src.jointPlacements[joint]


def _frame(vm, slot, offset, joint: int, point) -> tuple:
    vj, pre = _vehicle_place(vm, slot, offset, int(joint))
    return int(vj), np.array(pre.rotation), np.array(pre.act(np.asarray(point, dtype=float)))


def _line(vm, slot, offset, line, k: float, c: float) -> dict:
    return {"kind": "frame_spring_damper", "k": float(k), "c": float(c),
            "rest": float(line.rest), "preload": float(line.preload) if k else 0.0,
            "frame_a": _frame(vm, slot, offset, line.joint_a, line.point_a),
            "frame_b": _frame(vm, slot, offset, line.joint_b, line.point_b)}  # fmt: skip


def _mount(mount, index) -> dict:
    """A bar mount's ``joint_mount``: on the vehicle's q, each bushing's map padded to 6 rows.

    The mount's n <= 3 chain translations have n x n maps (T = I) and n rates; the kernel
    takes 6 x n and 6 (the rows past n zero: no deflection, no rate).
    """
    spec = mount.native()
    spec["index"] = [index(i) for i in spec["index"]]
    for b in spec["bushings"]:
        n = b["map"].shape[0]
        b["map"] = np.vstack([b["map"], np.zeros((6 - n, b["map"].shape[1]))])
        b["k"] = np.concatenate([b["k"], np.zeros(6 - n)])
    return spec


def _axle_elements(vm, form) -> list | None:
    """The axles' elements and dampers as kernel dicts, or None for an unknown element."""
    out = []
    for (slot, elements), offset in zip(form.statics.slots, vm.vehicle.offsets, strict=True):
        kept = [int(i) for i in slot.kept]

        def index(iq: int, slot=slot, kept=kept) -> int:
            return slot.start + kept.index(int(iq))

        on_line = {}  # id of a spring's line -> its element in out
        for e in elements:
            if isinstance(e, LineSpring):
                on_line[id(e.line)] = len(out)
                out.append(_line(vm, slot, offset, e.line, e.line.rate, 0.0))
            elif isinstance(e, BarElement):
                b = e.axle.bar
                out.append({"kind": "joint_torsion", "index": index(b.theta_v[0]),
                            "index_b": index(b.theta_v[1]), "k": float(b.rate)})  # fmt: skip
            elif isinstance(e, MountBushingElement):
                out += [_mount(m, index) for m in e.forces.mounts]
            else:
                return None
        for _, iq, line, cs in slot.damping_lines:
            if line is None:
                if int(iq) not in kept:
                    return None
                out.append({"kind": "joint_spring_damper", "index": index(iq), "c": float(cs)})
            elif id(line) in on_line:  # the spring's own line: one element, k and c
                out[on_line[id(line)]]["c"] = float(cs)
            else:
                out.append(_line(vm, slot, offset, line, 0.0, cs))
    return out


def kernel(form):
    """The C++ kernel of a :class:`~pinsusp.vehicle.ride.FourPostFormulation`, or None.

    None (the Python loop runs) when the native loops are off, the extension lacks the
    four-post element kinds, an element or joint is not supported, or the road is not
    tabulated (``form.road`` not a :class:`~pinsusp.vehicle.ride.RoadTable`).
    """
    if not native.enabled() or not hasattr(form.road, "z"):
        return None
    vm = form.vm
    elements = _axle_elements(vm, form)
    if elements is None:
        return None
    table = form.road
    for k, wt in enumerate(vm.tyres):
        elements.append({"kind": "vertical_tyre", "frame": _tyre_frame(wt), "k": float(wt.rate),
                         "c": float(wt.damping), "free_height": float(wt.free_height),
                         "road_dt": float(table.step), "road_z": table.z[k].tolist(),
                         "road_zdot": table.zd[k].tolist(), "unilateral": True})  # fmt: skip
    return native.element_kernel(form.susp, elements, p8=_tyre_frame(vm.tyres[0]),
                                 damper=form.damper, kinds=_KINDS)  # fmt: skip


def _tyre_frame(wt) -> tuple:
    return int(wt.joint), np.eye(3), np.array(wt.point, dtype=float)


def records(form, times: np.ndarray, states: np.ndarray) -> dict:
    """:func:`pinsusp.vehicle.ride.records`' columns from the kernel (same names, order)."""
    n = form.nv
    states = np.ascontiguousarray(states, dtype=float).reshape(len(times), -1)
    ts = [float(t) for t in times]
    body = form.model.getJointId(BODY_JOINTS[-1])
    rec = form._kernel.vehicle_records(
        np.ascontiguousarray(states[:, :n]), np.ascontiguousarray(states[:, n : 2 * n]), ts, body
    )
    nt = len(WHEELS)
    cols: dict = {"t": ts}
    for i, (j, u) in enumerate(zip(BODY_JOINTS, ("m", "rad", "rad"), strict=True)):
        cols[f"{j}_{u}"] = states[:, i].tolist()
        cols[f"{j}_acceleration"] = rec[:, i].tolist()
    heights = _design_heights(form)
    for k, w in enumerate(WHEELS):
        cols[f"{w}_road_m"] = rec[:, n + nt + k].tolist()
        cols[f"{w}_tyre_force_n"] = rec[:, n + k].tolist()
        cols[f"{w}_travel_m"] = (rec[:, n + 2 * nt + k] - heights[k]).tolist()
    h = rec[:, n + 3 * nt]
    w_damp, w_road = states[:, 2 * n], states[:, 2 * n + 1]
    cols["energy_j"] = h.tolist()
    cols["dissipated_j"] = w_damp.tolist()
    cols["road_work_j"] = w_road.tolist()
    cols["energy_balance_j"] = (h + (w_damp - w_road) - h[0]).tolist()
    return cols


def _design_heights(form) -> list[float]:
    """Per wheel the body-frame z of its contact point at its design travel (m)."""
    vm = form.vm
    out = []
    for slot, offset in zip(vm.slots, vm.vehicle.offsets, strict=True):
        dz = float(np.asarray(offset, dtype=float)[2] - vm.sprung_cg[2])
        out += [dz + s.p8_height for s in slot.axle.sides]
    return out
