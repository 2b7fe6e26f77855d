"""The C++ step loops of the Pinocchio formulations (``pinsusp.native._native``).

The fixed-step RK4 runs of :class:`~pinsusp.dynamics.configuration.PinocchioConfiguration`
and :class:`~pinsusp.dynamics.actuator.PinocchioActuator` spend most of their time in
Python between Pinocchio calls (docs/validation.md, "Coordinate partitioning", times a
Python right-hand side against a bare ``constraintDynamics``).  ``pinsusp.native._native``
runs the same loops in C++: the same right-hand sides, the same projection, the same actuator-space
kinematics and reduction, and the same state layout, so the Python checks and
outputs read its states unchanged.  It is compiled once at install time (``setup.py``,
``docs/benchmark-install.md``) and linked by soname to ``libpinocchio_default.so``, the
library that ``import pinocchio`` loads, so it is imported after pinocchio and only when
it was built against the running Pinocchio version (else the Python loops run, with a
one-line warning).  The model is rebuilt inside it joint by joint from the Python
``pin.Model`` (:func:`kernel`), and tests compare both sides at random states.  The C++
side (``kernel.hpp``) also takes force elements described by data, runs in chunks
(``first_step``) and exports its state layouts (``Kernel.layout``), status codes and the
reason codes of a stop with its numbers (:func:`message` words them).

Set ``PINSUSP_NATIVE=0`` to run the pure-Python loops instead (the reference
the native loops are tested against).
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

from pinsusp.errors import DivergenceError, SimulationError, SingularityError
from pinsusp.model.elements import frame_spec
from pinsusp.model.forces import extra_force_elements, force_model

__all__ = [
    "NativeLoop",
    "available",
    "built_against",
    "chart_kernel",
    "chart_sweep",
    "driven_text",
    "element_kernel",
    "enabled",
    "joint_text",
    "kernel",
    "message",
    "no_partition_message",
    "records",
    "ride_kernel",
    "singular_message",
    "smallest_singular_value",
    "status_error",
    "sweep",
    "sweep_kernel",
    "unavailable_reason",
]


def _load():
    """The compiled extension and why it is missing ("" when it loads)."""
    # The extension links libpinocchio_default.so by soname, without a path: loading
    # pinocchio first puts that library in the process, so the name resolves to it.
    import pinocchio

    try:  # compiled at install time; absent if the build was skipped
        from pinsusp.native import _native as ext
    except ImportError as exc:  # pragma: no cover - exercised only without a compiler
        return None, f"not built or not loadable: {exc}"
    built = getattr(ext, "PINOCCHIO_VERSION", pinocchio.__version__)
    if built != pinocchio.__version__:  # the soname carries no version: check it here
        return None, (f"built against Pinocchio {built} but {pinocchio.__version__} is "
                      "installed; reinstall pinsusp")  # fmt: skip
    return ext, ""


_native, _IMPORT_ERROR = _load()
if _native is None and os.environ.get("PINSUSP_NATIVE", "1") != "0":
    print(f"pinsusp: warning: C++ step loops unavailable ({_IMPORT_ERROR}); "
          "the Python loops run instead", file=sys.stderr)  # fmt: skip

_SUPPORTED = frozenset({
    "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelPX", "JointModelPY",
    "JointModelPZ", "JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned",
})  # fmt: skip


def available() -> bool:
    """True when the compiled extension imports."""
    return _native is not None


def built_against() -> str | None:
    """The Pinocchio version the loaded extension was compiled against (None if not loaded)."""
    return None if _native is None else getattr(_native, "PINOCCHIO_VERSION", "unknown")


def unavailable_reason() -> str:
    """Why the extension is not available ("" when it is)."""
    return _IMPORT_ERROR


def enabled() -> bool:
    """True when the native loops are used (available and not disabled by PINSUSP_NATIVE=0)."""
    return available() and os.environ.get("PINSUSP_NATIVE", "1") != "0"


def _se3_parts(m) -> tuple[np.ndarray, np.ndarray]:
    return np.array(m.rotation), np.array(m.translation)


def _linkage(susp):
    """(joints, cuts) of the kernel's constructor, or None for an unsupported model."""
    model = susp.model
    armature = np.asarray(model.armature, dtype=float)  # a massless link's (model.massless)
    joints = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        kind = jm.shortname()
        if kind not in _SUPPORTED:
            return None
        ext = jm.extract()
        axis = np.array(ext.axis) if hasattr(ext, "axis") else np.zeros(3)
        inertia = model.inertias[j]
        joints.append((
            int(model.parents[j]), kind, axis, *_se3_parts(model.jointPlacements[j]),
            float(inertia.mass), np.array(inertia.lever), np.array(inertia.inertia),
            model.names[j], float(armature[model.joints[j].idx_v]),
        ))  # fmt: skip
    cuts = []
    for cm in susp.constraint_list:
        cuts.append((
            int(cm.joint1_id), *_se3_parts(cm.joint1_placement),
            int(cm.joint2_id), *_se3_parts(cm.joint2_placement),
        ))  # fmt: skip
    return joints, cuts


def _force_spec(spring, tyre, *, rack_index: int = 0, p8_reference_z: float = 0.0) -> dict:
    """The kernel's ForceSpec, made from the spring and tyre elements.

    Its first seven fields are the legacy force description: a kernel built without an
    ``elements`` list makes its spring and tyre elements from them (``default_elements`` in
    ``model.cpp``), and the K&C sweep's wheel rate reads the slide spring (``sweep.cpp``).
    ``rack_index`` and ``p8_reference_z`` are the actuator-space chart (s = q[rack_index],
    y = z(p8) - p8_reference_z; ``rack_index = -1``: no rack, y alone); a kernel without
    actuator spaces (the ride's) leaves them 0.
    """
    return {
        "slide_index": int(spring.index), "spring_rest_q": spring.rest, "ks": spring.rate,
        "cs": spring.damping, "kt": tyre.rate, "ct": tyre.damping,
        "y_free": tyre.free_height, "rack_index": int(rack_index),
        "p8_reference_z": float(p8_reference_z),
    }  # fmt: skip


def sweep_kernel(susp):
    """The C++ kernel of a suspension's K&C sweeps, or None (native loops off or unsupported).

    The sweep reads the linkage, the chart (rack index, p8 reference), gravity and the slide
    spring (rate and rest length) only, so bushings in the file do not matter here.
    Built from the arrays of the Python ``pin.Model`` (its cost: docs/development.md), so it
    matches a variant updated in place (:mod:`pinsusp.model.variant`) when built after it.
    """
    if not enabled():
        return None
    kern = _linkage_kernel(susp, damper=False, baumgarte=(0.0, 0.0))
    ok = kern is not None and hasattr(kern, "sweep") and getattr(kern, "square", kern.two_dof)
    return kern if ok else None


def _extra_elements(susp) -> list[dict] | None:
    """The kernel's descriptions of the force elements beyond spring, damper and tyre.

    The bushings, each describing itself (:meth:`pinsusp.model.bushings.BushingForces.native`;
    empty for ideal joints), or None when the loaded extension lacks one of their kinds.
    """
    out = [d for element in extra_force_elements(susp) for d in element.native()]
    if {d["kind"] for d in out} - set(getattr(_native, "ELEMENT_KINDS", ())):
        return None
    return out


def _linkage_kernel(susp, *, damper: bool, baumgarte: tuple[float, float], extras=()):
    """The kernel of the linkage with the legacy force description, or None if unsupported.

    ``extras`` (:func:`_extra_elements`) follow the spring and the tyre, before the lines,
    as in :func:`pinsusp.model.forces.force_function`.
    """
    parts = _linkage(susp)
    if parts is None:
        return None
    joints, cuts = parts
    model, fm = susp.model, force_model(susp)
    spring, tyre = fm.spring, fm.tyre()
    rack = -1 if susp.rack_index is None else susp.rack_index  # -1: no rack (no steering)
    spec = _force_spec(spring, tyre, rack_index=rack,
                       p8_reference_z=float(susp.chart.p8_reference[1]))  # fmt: skip
    kw = {}  # no ``elements``: the kernel makes the spring and tyre from the spec
    if fm.lines or extras:  # the same two, the bushings, then the lines (as in Python)
        kw["elements"] = [spring.native(), tyre.native(model), *extras,
                          *(ln.native() for ln in fm.lines)]  # fmt: skip
    try:
        return _native.Kernel(
            joints, cuts, frame_spec(model, fm.p8_frame), np.array(model.gravity.linear),
            spec, bool(damper), float(baumgarte[0]), float(baumgarte[1]), **kw,
        )  # fmt: skip
    except ValueError:  # not a 2-DOF linkage of 1-DOF joints: the Python loops serve it
        return None


_SWEEP_STATUS = {0: "done", 1: "robust", 2: "singular"}
_CHART_STATUS = {0: "done", 1: "start_failed", 2: "unreachable"}


def chart_kernel(system):
    """The C++ kernel of a linkage's closure system alone (no force elements), or None.

    For :func:`chart_sweep`: ``system`` has a ``model`` (a ``pin.Model`` of 1-DOF joints)
    and a ``constraint_list`` (its ``CONTACT_3D`` cuts), as an axle or a corner has.  None
    when the native loops are off, a joint is unsupported or the extension predates the
    chart sweep.
    """
    if not enabled() or not hasattr(_native.Kernel, "chart_sweep"):
        return None
    parts = _linkage(system)
    if parts is None:
        return None
    joints, cuts = parts
    model = system.model
    unused = (0, np.eye(3), np.zeros(3))  # the kernel's p8 frame: no force element reads it
    spec = {"slide_index": 0, "spring_rest_q": 0.0, "ks": 0.0, "cs": 0.0, "kt": 0.0,
            "ct": 0.0, "y_free": 0.0, "rack_index": -1, "p8_reference_z": 0.0}  # fmt: skip
    try:
        return _native.Kernel(
            joints, cuts, unused, np.array(model.gravity.linear), spec, False, 0.0, 0.0,
            elements=[],
        )  # fmt: skip
    except ValueError:  # a joint with nq != nv: the Python loop serves it
        return None


def chart_sweep(kern, drivers, frames, targets, q0, *, from_q0: bool, tol: float,
                max_step: float, max_iter: int, rows) -> tuple[str, int, np.ndarray]:  # fmt: skip
    """Continue through driven-coordinate targets in the kernel (``native/axle_sweep.cpp``).

    The continuation of :func:`pinsusp.axle.kinematics.follow` (its steps, Newton and fold
    check) on the closure system [cuts; drivers].

    Args:
        kern: :func:`chart_kernel`.
        drivers: per driven row ``(0, q index)`` (a joint coordinate) or
            ``(1, (joint, R, p), reference)`` (the world height of a point above
            ``reference``, m).
        frames: ``(joint, R, p)`` per frame recorded at every target.
        targets: N x len(drivers) (m or rad).
        q0: the start configuration.
        from_q0: start closed at q0's own driven values (else at zero, from q0).
        tol: residual tolerance (m).
        max_step: largest step in the targets' norm (m).
        max_iter: Newton steps per solve (3 x for the start).
        rows: C-contiguous float64 arrays written in place: q (N x nq), tangents
            (N x nv d), |e| (N), frame placements (N x 16 F), Jacobians (N x 6 nv F).

    Returns:
        (status, next, here): ``"done"``, ``"start_failed"`` (the start does not close)
        or ``"unreachable"`` (target ``next`` folds the linkage); ``here`` the driven
        values last reached.
    """
    q, x, residual, pose, jac = rows
    status, nxt, here, _ = kern.chart_sweep(
        list(drivers), list(frames), np.ascontiguousarray(targets, dtype=float),
        np.asarray(q0, dtype=float), bool(from_q0), float(tol), float(max_step),
        int(max_iter), q, x, residual, pose, jac,
    )  # fmt: skip
    return _CHART_STATUS[status], int(nxt), np.asarray(here)


def sweep(kern, targets, k0: int, q_start, sign0: int, *, joint_id: int, mass_g: float,
          tol: float, max_step: float, rows) -> tuple[str, int, int]:  # fmt: skip
    """Continue a K&C sweep in the kernel (``Kernel.sweep``, ``native/sweep.cpp``).

    Records target ``k0`` at ``q_start`` (on the manifold there) and continues along
    ``targets`` as :meth:`pinsusp.analysis.sweeper.Sweeper.run` does, writing into ``rows``.

    Args:
        kern: :func:`sweep_kernel` of the suspension.
        targets: N x 2 (s, y) (m).
        k0: the first target to record.
        q_start: the configuration at target ``k0``.
        sign0: sign of det A at the sweep's first point (0: take it at ``k0``).
        joint_id: the knuckle joint.
        mass_g: the rig's M g (N).
        tol: residual tolerance (m).
        max_step: largest target step of the fast path (m).
        rows: C-contiguous float64 arrays written in place: q (N x nq), knuckle pose
            (N x 16), joint Jacobian (N x 6 nv), J_q_theta (N x 2 nv), wheel rate (N).

    Returns:
        (status, next, sign0): ``"done"``; ``"robust"`` (target ``next`` needs the
        robust solve, rows before it are written); ``"singular"`` (A is singular at
        ``q_start``).
    """
    status, nxt, sign = kern.sweep(
        np.ascontiguousarray(targets, dtype=float), int(k0), np.asarray(q_start, dtype=float),
        int(sign0), int(joint_id), float(mass_g), float(tol), float(max_step), *rows,
    )  # fmt: skip
    return _SWEEP_STATUS[status], int(nxt), int(sign)


def kernel(susp, *, damper: bool, baumgarte: tuple[float, float] = (0.0, 0.0)):
    """The C++ kernel of a suspension, or None if the native loops are off or unsupported.

    Args:
        susp: the suspension (a linkage of 1-DOF joints; a bushed corner's bushings are
            ``joint_mount`` elements and its rack mounting a spring at its command).
        damper: include the strut/leg and tyre dampers (and the bushings' damping).
        baumgarte: (Kp, Kd) Baumgarte gains on every cut (1/s^2, 1/s); (0, 0) for none.
    """
    if not enabled():
        return None
    extras = _extra_elements(susp)
    if extras is None:  # an extension without the bushings' element kind
        return None
    return _linkage_kernel(susp, damper=damper, baumgarte=baumgarte, extras=extras)


def ride_kernel(
    rig, *, damper: bool, road_dt: float, road_z, road_zdot, tyre: str = "bilateral", stops=None
):
    """The C++ kernel of the post rig over a tabulated road, or None where it does not apply.

    Its configuration states are the ride's, x = [q, v, W_damp, W_road, t]
    (:class:`pinsusp.ride.formulation.RideFormulation`). The elements are those of
    :func:`pinsusp.ride.forces.ride_force_function`, with the same arithmetic: the coil
    spring and strut damper on the slide joint, the travel stops on the spring length
    L = spring_offset + q_slide (the strut's or the leg's slide; a spring on its own
    line: the line's length less l7, a ``frame_stop``), and the bilateral or
    unilateral vertical tyre at p8 against the road r(t) tabulated every ``road_dt``
    (h/2 for an RK4 step h, so every stage time is a sample; cubic
    Hermite between samples), its run splitting a step at the unilateral tyre's landing
    or lift-off as :meth:`~pinsusp.ride.formulation.RideFormulation.road_at` and
    ``_landing_step`` do; a bushed corner's bushings follow the tyre (``joint_mount``
    elements and the rack mounting, :meth:`pinsusp.model.bushings.BushingForces.native`).
    None (the Python loop runs) when the native loops are off, the extension lacks an
    element kind, or for an unsupported model.

    Args:
        rig: the :class:`~pinsusp.ride.rig.Rig`.
        damper: include the strut and tyre dampers.
        road_dt: the table's sample interval (s).
        road_z: road height z_r per sample from t = 0 (m).
        road_zdot: its rate z_r' per sample (m/s).
        tyre: ``"bilateral"`` or ``"unilateral"``.
        stops: travel stops (:class:`pinsusp.ride.forces.Stops`) or None.
    """
    if not enabled() or tyre not in ("bilateral", "unilateral"):
        return None
    extras = _extra_elements(rig.susp)  # the rig's bushings (at the rig's rack command)
    if extras is None:
        return None
    one_sided = tyre == "unilateral" or (stops is not None and stops.active)
    stop = stops.on(rig.fm) if stops is not None and stops.active else None
    needed = {"joint_stop", "unilateral_tyre"} | ({stop.kind} if stop is not None else set())
    if one_sided and not needed <= set(getattr(_native, "ELEMENT_KINDS", ())):
        # an extension built before these elements would ignore them
        return None
    parts = _linkage(rig.susp)
    if parts is None:
        return None
    joints, cuts = parts
    model, fm = rig.susp.model, rig.fm
    spring, tyre_el = fm.spring, fm.tyre(unilateral=tyre == "unilateral")
    elements = [spring.native()]
    if stop is not None:  # after the spring: tau[slide] (or the line's) sums as in Python
        elements.append(stop.native())
    elements.append(tyre_el.native(model, road_dt=road_dt, road_z=road_z, road_zdot=road_zdot))
    elements.extend(extras)  # bushings after the tyre, as ride_force_function sums them
    elements.extend(line.native() for line in fm.lines)  # dampers on their own lines, last
    try:
        return _native.Kernel(
            joints, cuts, frame_spec(model, fm.p8_frame), np.array(model.gravity.linear),
            _force_spec(spring, tyre_el), bool(damper), 0.0, 0.0, elements=elements,
            road_state=True,
        )  # fmt: skip
    except (ValueError, TypeError):  # an extension without road_state, or an odd model
        return None


def element_kernel(susp, elements: list, *, p8: tuple, damper: bool, kinds=()):
    """The C++ kernel of a closed-loop model with the given force elements, or None.

    Its configuration states are the ride's, x = [q, v, W_damp, W_road, t]; every force
    comes from ``elements`` (the kernel's dicts, ``bindings.cpp``); gravity is the model's.
    None (the Python loop runs) when the native loops are off, the extension lacks one of
    ``kinds`` (``ELEMENT_KINDS`` names), or the model is not supported.

    Args:
        susp: anything with ``model`` (a ``pin.Model`` of 1-DOF joints) and
            ``constraint_list`` (its loop cuts, CONTACT_3D).
        elements: the force elements, in summation order.
        p8: a frame (joint, R, p) (the kernel's p8; unused by a configuration run).
        damper: include every damping term.
        kinds: the element kinds the model needs.
    """
    if not enabled() or not set(getattr(_native, "ELEMENT_KINDS", ())) >= set(kinds):
        return None
    parts = _linkage(susp)
    if parts is None:
        return None
    joints, cuts = parts
    forces = {"slide_index": 0, "spring_rest_q": 0.0, "ks": 0.0, "cs": 0.0, "kt": 0.0,
              "ct": 0.0, "y_free": 0.0, "rack_index": 0, "p8_reference_z": 0.0}  # fmt: skip
    try:
        return _native.Kernel(
            joints, cuts, p8, np.array(susp.model.gravity.linear), forces, bool(damper), 0.0,
            0.0, elements=elements, road_state=True,
        )  # fmt: skip
    except (ValueError, TypeError):
        return None


def records(kern, susp, qs: np.ndarray, vs: np.ndarray, work: np.ndarray):
    """Checks and report coordinates of many states through the kernel.

    Args:
        kern: the suspension's kernel (:func:`kernel`).
        susp: the suspension.
        qs: configurations, one row per state.
        vs: joint velocities (m/s, rad/s), one row per state.
        work: the work dissipated by the dampers per state (J).

    Returns:
        (checks, rows): ``checks`` has the columns of
        :data:`pinsusp.dynamics.integrators.CHECK_NAMES` per state; ``rows(n)`` gives the
        report coordinates of the first n states (n x len(report names)).
    """
    from pinsusp.model.coordinates import report_q_from_placements

    jid = susp.model.getJointId(susp.chart.knuckle_joint)
    rec = kern.records(np.ascontiguousarray(qs), np.ascontiguousarray(vs), jid)
    checks = np.column_stack((rec[:, 0], rec[:, 1], rec[:, 2], work, rec[:, 3]))

    def rows(n: int) -> np.ndarray:
        return report_q_from_placements(susp, qs[:n], rec[:n, 4:7], rec[:n, 7:16])

    return checks, rows


def driven_text(names, theta, units=None) -> str:
    """The driven coordinates for messages: "(s, y) = (a, b) m" or "y = a m".

    With a rotation among them (``units``: each coordinate's ``m`` or ``rad``) each value
    carries its own unit: "(s = a m, phi = b rad)".
    """
    if units is not None and any(u != "m" for u in units):
        return "(" + ", ".join(f"{n} = {v:.6g} {u}" for n, v, u in
                               zip(names, theta, units, strict=True)) + ")"  # fmt: skip
    vals = ", ".join(f"{v:.6g}" for v in theta)
    if len(names) == 1:
        return f"{names[0]} = {vals} m"
    return f"({', '.join(names)}) = ({vals}) m"


def smallest_singular_value(a: np.ndarray) -> float:
    """sigma_min of the square matrix A (the actuator spaces' singularity check).

    As the kernel: sqrt of the least eigenvalue of A^T A (its absolute error is about
    eps sigma_max^2 / sigma_min, far below the 5e-3 stop threshold on these matrices).
    """
    return math.sqrt(max(float(np.linalg.eigvalsh(a.T @ a)[0]), 0.0))


def singular_message(at: str, names, theta, sigma: float, bound: float, units=None) -> str:
    """The stop of the actuator space at a singularity of its driven coordinates.

    Args:
        at: "t = ... s".
        names: the driven coordinates' names (("s", "y") or ("y",)).
        theta: their values (m).
        sigma: the smallest singular value of A.
        bound: the stop threshold.
        units: the coordinates' units (None: all m).
    """
    rows = "; ".join(["J_eta", *(f"d{n}/dq" for n in names)])
    why = "dead centre of the linkage"
    if "s" in names:  # the rack is a free body in a free fall
        why += "; in a free fall nothing holds the rack, which drifts under the tie-rod load"
    return (f"actuator coordinates become singular at {at}, {driven_text(names, theta, units)}: "
            f"smallest singular value of [{rows}] {sigma:.3g} < {bound:g} ({why})")  # fmt: skip


def no_partition_message(at: str, sigma: float, bound: float, m: int) -> str:
    """The partitioned space's stop: even the best m joint coordinates are not independent."""
    what = {1: "joint coordinate", 2: "pair of joint coordinates"}.get(m, f"set of {m} joints")
    return (f"no {what} is independent at {at}: best smallest singular value "
            f"{sigma:.3g} < {bound:g}")  # fmt: skip


def message(t: float, reason: int, values, names=(), driven=("s", "y"), units=None) -> str:
    """The message of a native run's stop, formatted from its reason and details.

    The C++ kernel returns a reason code (``_native.REASON``) and its numbers;
    the wording is the Python loops' (the same text for the same stop).

    Args:
        t: time of the stop (s).
        reason: the kernel's reason code.
        values: its details (see ``Reason`` in ``kernel.hpp``).
        names: the joint names of the model (``pin.Model.names``), for the
            partitioned reduction's coordinates.
        driven: the actuator space's driven coordinates (("s", "y") or ("y",)).
        units: their units (None: all m).
    """
    r, at = _native.REASON, f"t = {t:.6g} s"
    if reason == r["NOT_FINITE"]:
        return f"run diverged at {at}: the state is not finite"
    if reason == r["PROJECTION_FAILED"]:
        return (f"run diverged at {at}: projection onto the loop closures failed "
                f"(|eta| = {values[0]:.3g} m)")  # fmt: skip
    if reason == r["JACOBIAN_RANK"]:
        return f"run diverged at {at}: the loop-closure Jacobian lost rank"
    if reason == r["KINEMATICS"]:  # theta (m values), then their joints (-1: driven)
        m = len(values) // 2
        theta, index = values[:m], [int(k) for k in values[m:]]
        if index[0] < 0:
            return (f"actuator-space kinematics failed at {at}, "
                    f"{driven_text(driven, theta, units)}")  # fmt: skip
        return (f"partitioned-space kinematics failed at {at}, "
                f"{joint_text([names[k + 1] for k in index], theta)}")  # fmt: skip
    if reason == r["ACTUATOR_SINGULAR"]:  # theta (m values), sigma, bound
        return singular_message(at, driven, values[:-2], values[-2], values[-1], units)
    if reason == r["NO_INDEPENDENT_PAIR"]:
        sigma, bound, m = values
        return no_partition_message(at, sigma, bound, int(m))
    return f"native run stopped at {at} (reason {reason})"


def joint_text(joints, theta) -> str:
    """Joint coordinates for messages: "(q[a], q[b]) = (1, 2)" or "q[a] = 1"."""
    qs = [f"q[{j}]" for j in joints]
    vals = ", ".join(f"{v:.6g}" for v in theta)
    return f"{qs[0]} = {vals}" if len(qs) == 1 else f"({', '.join(qs)}) = ({vals})"


def status_error(
    code: int, t: float, details, names=(), driven=("s", "y"), units=None
) -> SimulationError | None:
    """The exception a native run's status stands for (None for OK).

    The classes and messages are those the Python loops raise.

    Args:
        code: the kernel's status.
        t: time of the stop (s).
        details: the kernel's (reason, values) (:func:`message`).
        names: the model's joint names (:func:`message`).
        driven: the actuator space's driven coordinates (:func:`message`).
        units: their units (:func:`message`).
    """
    if code == _native.OK:
        return None
    message_ = message(t, *details, names, driven, units)
    if code == _native.DIVERGED:
        return DivergenceError(message_, t=t)
    if code == _native.SINGULAR:
        return SingularityError(message_, t=t)
    return SimulationError(message_, t=t)


class NativeLoop:
    """Mixin of the Pinocchio formulations: ``native_rk4`` through their kernel.

    A class sets ``self._kernel`` (:func:`kernel`, or None) and implements
    ``_native_call(x0, n_steps, dt, every, first_step)`` returning the kernel's tuple
    (states, step numbers, steps done, status, t, (reason, values)); ``self.susp``
    names the joints in messages.
    """

    _kernel = None

    @property
    def native_rk4(self):
        """The C++ RK4 loop, or None for the Python loop (:mod:`pinsusp.dynamics.integrators`)."""
        return None if self._kernel is None else self._native_loop

    def _native_loop(self, x0: np.ndarray, n_steps: int, dt: float, every: int,
                     first_step: int = 0):  # fmt: skip
        states, ks, done, code, t, details = self._native_call(x0, n_steps, dt, every,
                                                               first_step)  # fmt: skip
        driven = getattr(self, "driven_names", ("s", "y"))
        units = getattr(self, "driven_units", None)
        err = status_error(code, t, details, self.susp.model.names, driven, units)
        return list(states), ks, done, err
