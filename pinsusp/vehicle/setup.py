"""The vehicle's spring setup: preloads that put the car at its ride height (docs/vehicle.md).

A vehicle file's ``[setup] springs`` (:data:`SPRINGS`) says where the four springs' free
lengths and the tyres' static deflections come from:

- ``"ride_height"`` (the default: what a real car's springs are set for): they are solved
  so that the four-post rig's static equilibrium on level posts
  (:mod:`pinsusp.vehicle.rig_statics`, the very model ``modes`` and ``ride`` use: the
  file's sprung mass at the sprung CG, its inertias, the corner files' link masses) is
  the **design pose**: body heave, roll and pitch 0, every wheel at travel 0 (each contact
  point at its design height in the body, the racks at 0, each anti-roll bar untwisted by
  symmetry);
- ``"as_files"``: the corner files' ``spring.free_length`` and ``tyre.preload_mass``.

The statics (all at the design pose q0, exact: nothing is iterated but a check):

1. **Corner loads** W_w.  Moving the three body joints moves the whole car rigidly (every
   axle hangs under the body), so neither a spring, a bar nor a loop closure does work on
   them: the body rows of the stationarity condition are gravity's and the tyres' alone,
   sum_w W_w dz_w/dq_b = dV_gravity/dq_b for heave, roll and pitch -- the total weight and
   its moments about the rig's axes (the model's weight, the body and every link).  A
   four-post rig is statically indeterminate once (the warp): the fourth equation is
   equal diagonal loads, W_FL + W_RR = W_FR + W_RL (a corner-weighted car; on a symmetric
   car this is left = right).
2. **Tyres**: each tyre's free height is its design contact height plus W_w / kt (the
   corner file's ``tyre.preload_mass`` replaced by the one giving that deflection, as
   :func:`pinsusp.analysis.corner_load.corner_load_suspension` does for one corner).
3. **Spring free lengths** l0_w: the wheel rows of X^T grad V(q0) (X = dq/du, u the rig's
   independent coordinates, :mod:`pinsusp.vehicle.modes`) vanish -- each wheel's virtual
   work balance of its spring, its links' weight, its bar and its tyre's W_w, the corner
   load's secant of one corner written for four.  The rows are affine in the free
   lengths: one Newton step on a finite-difference Jacobian (step 1 mm, exact up to
   rounding) and a second as a check.

With step 1 the body rows hold, with step 3 the wheel rows: X^T grad V(q0) = 0, so q0 is
stationary on the loop closures (tests/test_vehicle_setup.py: the rig's Newton from q0
stays there to 1e-9 m and 1e-9 rad).  A free length that comes out negative, or a spring
in tension at the design pose, is a warning naming the corner and the option.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from pinsusp.analysis.corner_load import with_force_elements
from pinsusp.errors import InputError
from pinsusp.vehicle.file import SPRINGS
from pinsusp.vehicle.model import Vehicle
from pinsusp.vehicle.modes import tangent
from pinsusp.vehicle.multibody import WHEELS, VehicleModel, build_rig_model
from pinsusp.vehicle.rig_statics import VehicleStatics

__all__ = [
    "SPRINGS",
    "CornerSetup",
    "VehicleSetup",
    "as_files_setup",
    "build_vehicle_model",
    "corner_loads",
    "ride_height_model",
    "vehicle_setup",
]

#: Free-length step of the finite-difference Jacobian (m): the rows are affine in it.
_STEP = 1e-3
#: The wheel rows' residual (N) accepted, relative to the car's weight.
_RTOL = 1e-11


@dataclass(frozen=True)
class CornerSetup:
    """One corner's solved spring and tyre.

    Attributes:
        wheel: ``front_left``, ... (:data:`~pinsusp.vehicle.multibody.WHEELS`).
        corner: the corner file.
        load: W, the static tyre force at the design pose (N).
        free_length: the solved spring free length (m).
        file_free_length: the corner file's (m).
        spring_force: the spring force at the design pose (N, compression positive).
        tyre_preload_mass: the tyre's preload mass giving the deflection W / kt (kg).
    """

    wheel: str
    corner: str
    load: float
    free_length: float
    file_free_length: float
    spring_force: float
    tyre_preload_mass: float


@dataclass(frozen=True)
class VehicleSetup:
    """Where the springs' preloads come from, and with ``ride_height`` what was solved.

    Attributes:
        springs: one of :data:`SPRINGS`.
        corners: the four :class:`CornerSetup` (``ride_height``), else ``()``.
        weight: the rig model's weight (N) the loads carry (``ride_height``), else 0.
        warnings: one line per corner whose spring needs a negative free length or is in
            tension at the design pose.
    """

    springs: str
    corners: tuple[CornerSetup, ...] = ()
    weight: float = 0.0
    warnings: tuple[str, ...] = ()

    @property
    def text(self) -> str:
        """One line naming the setup."""
        if self.springs == "as_files":
            return (
                'setup: springs = "as_files": the corner files\' spring free lengths and tyre '
                "preloads (the rig's equilibrium is not the design pose; [setup] springs = "
                '"ride_height" solves them for it)'
            )
        loads = ", ".join(f"{c.load:.0f}" for c in self.corners)
        l0 = ", ".join(f"{c.free_length * 1e3:.1f}" for c in self.corners)
        return (
            'setup: springs = "ride_height": preloads solved so the four-post equilibrium is '
            f"the design pose; corner loads N {loads}; free lengths mm {l0}"
        )

    def payload(self) -> dict:
        """JSON-ready, with ``text``."""
        return {
            "springs": self.springs,
            "weight_n": self.weight,
            "corners": {
                c.wheel: {
                    "corner": c.corner,
                    "load_n": c.load,
                    "free_length_m": c.free_length,
                    "file_free_length_m": c.file_free_length,
                    "spring_force_n": c.spring_force,
                    "tyre_preload_mass_kg": c.tyre_preload_mass,
                }
                for c in self.corners
            },
            "warnings": list(self.warnings),
            "text": self.text,
        }


@functools.lru_cache(maxsize=4)
def vehicle_setup(vehicle: Vehicle) -> VehicleSetup:
    """The vehicle's setup (solved on its four-post model; cached per vehicle object).

    Raises:
        InputError: as :func:`build_vehicle_model`.
    """
    return build_vehicle_model(vehicle).setup


def as_files_setup() -> VehicleSetup:
    """The ``as_files`` setup (nothing solved)."""
    return VehicleSetup("as_files")


def _body_rows(vm) -> np.ndarray:
    return np.array([vm.model.joints[vm.model.getJointId(n)].idx_v
                     for n in ("body_z", "body_roll", "body_pitch")])  # fmt: skip


def corner_loads(vm) -> np.ndarray:
    """The four static tyre forces (N) that hold the rig's model at its design pose.

    Step 1 of the module docstring: the body rows of gravity's generalised force balanced
    by the tyres, with equal diagonal loads.
    """
    problem = VehicleStatics(vm)
    q0 = pin.neutral(vm.model)
    pin.computeJointJacobians(vm.model, problem.pd, q0)
    rows = _body_rows(vm)
    grav = pin.computeGeneralizedGravity(vm.model, problem.pg, q0)[rows]
    a = np.zeros((4, 4))
    for k, t in enumerate(vm.tyres):
        a[:3, k] = problem.point(t.joint, t.point)[1][2][rows]
    a[3] = (1.0, -1.0, -1.0, 1.0)  # W_FL - W_FR - W_RL + W_RR = 0
    return np.linalg.solve(a, np.concatenate([grav, [0.0]]))


def _with_corners(vehicle: Vehicle, changes: list[dict]) -> Vehicle:
    """The vehicle with each corner's force elements changed (WHEELS order)."""
    axles, k = [], 0
    for axle in vehicle.axles:
        sides = []
        for side in axle.sides:
            sides.append(replace(side, corner=with_force_elements(side.corner, **changes[k])))
            k += 1
        axles.append(replace(axle, sides=tuple(sides)))
    return replace(vehicle, axles=tuple(axles))


def _wheel_residual(vm) -> np.ndarray:
    """The wheel rows of X^T grad V at the design pose (N)."""
    problem = VehicleStatics(vm)
    q0 = pin.neutral(vm.model)
    res, _ = problem.evaluate(q0, np.zeros(problem.m), hessian=False)
    return (tangent(problem, q0).T @ res[: problem.nv])[3:7]  # not the bar mounts' rows


def ride_height_model(vm, build: Callable[[Vehicle], object]):
    """The rig model whose static equilibrium is the design pose, and its setup.

    Args:
        vm: the rig model built from the files (a
            :class:`~pinsusp.vehicle.multibody.VehicleModel`).
        build: builds a rig model from a vehicle (the files' values taken as they are).

    Returns:
        (rig model, :class:`VehicleSetup`).

    Raises:
        InputError: a corner load not positive (the masses lift a wheel), or the wheel rows
            do not vanish after the Newton steps (one line each).
    """
    loads = corner_loads(vm)
    if not np.all(loads > 0.0):
        k = int(np.argmin(loads))
        raise InputError(
            f'{vm.vehicle.name}: [setup] springs = "ride_height": the masses put '
            f"{loads[k]:.1f} N on the {vm.tyres[k].name} tyre at the design pose (not a load: "
            'the wheel lifts off); move the CG or set [setup] springs = "as_files"'
        )
    corners = [s.corner for a in vm.vehicle.axles for s in a.sides]
    q0 = pin.neutral(vm.model)
    data = vm.model.createData()
    pin.framesForwardKinematics(vm.model, data, q0)
    changes = []
    for t, w, c in zip(vm.tyres, loads, corners, strict=True):
        fe = c.geometry.forces
        z = float(data.oMf[t.frame].translation[2])
        reference = t.free_height - fe.tyre_preload_mass * fe.g / fe.kt
        offset = z + w / t.rate - reference
        changes.append({"tyre_preload_mass": offset * fe.kt / fe.g, "l0": fe.l0})
    l0 = np.array([c["l0"] for c in changes])
    weight = float(np.sum(loads))
    for _ in range(3):
        for c, x in zip(changes, l0, strict=True):
            c["l0"] = float(x)
        out = build(_with_corners(vm.vehicle, changes))
        r = _wheel_residual(out)
        if np.max(np.abs(r)) <= _RTOL * weight:
            break
        jac = np.zeros((4, 4))
        for k in range(4):
            trial = [dict(c) for c in changes]
            trial[k]["l0"] += _STEP
            jac[:, k] = (_wheel_residual(build(_with_corners(vm.vehicle, trial))) - r) / _STEP
        l0 = l0 - np.linalg.solve(jac, r)
    else:
        raise InputError(
            f'{vm.vehicle.name}: [setup] springs = "ride_height": no spring free lengths put '
            "the four-post equilibrium at the design pose (wheel residual "
            f"{np.max(np.abs(r)):.3g} N)"
        )
    return out, _setup(out, loads, corners, weight)


def _setup(vm, loads, corners, weight: float) -> VehicleSetup:

    q0 = pin.neutral(vm.model)
    springs = []
    for slot in vm.slots:
        qa = slot.axle_q(q0)
        pin.computeJointJacobians(slot.axle.model, slot.context.pd, qa)
        springs += [e for e in slot.elements if getattr(e, "group", "") == "springs"]
    solved = [s.corner for a in vm.vehicle.axles for s in a.sides]
    out, warnings = [], []
    for k, wheel in enumerate(WHEELS):
        slot = vm.slots[k // 2]
        force = springs[k].force(slot.context, slot.axle_q(q0))
        fe = solved[k].geometry.forces
        out.append(CornerSetup(wheel, str(corners[k].source), float(loads[k]), float(fe.l0),
                               float(corners[k].geometry.forces.l0), float(force),
                               float(fe.tyre_preload_mass)))  # fmt: skip
        bad = [f"a negative free length ({fe.l0 * 1e3:.1f} mm)"] if fe.l0 < 0.0 else []
        bad += [f"a spring in tension ({force:.1f} N)"] if force < 0.0 else []
        if bad:
            warnings.append(
                f'{wheel} ({corners[k].source}): [setup] springs = "ride_height" needs '
                f'{" and ".join(bad)} to rest at the design pose; set [setup] springs = "as_files" '
                "or change the masses"
            )
    return VehicleSetup("ride_height", tuple(out), weight, tuple(warnings))


def build_vehicle_model(
    vehicle: Vehicle, *, tyre_damping_given: float | None = None
) -> VehicleModel:
    """The vehicle on a four-post rig (see the module docstring).

    With the file's ``[setup] springs = "ride_height"`` (the default) the springs' free
    lengths and the tyres' preloads are solved so that the rig's static equilibrium is
    the design pose (:func:`ride_height_model`); with
    ``"as_files"`` they are the corner files'.  :attr:`VehicleModel.setup` says which.  A
    damper (on its slide, its spring's line or its own line) has no static force: the setup
    is that of the same car without it.

    Args:
        vehicle: the vehicle.
        tyre_damping_given: ct of every tyre (N s/m) instead of
            :func:`pinsusp.vehicle.multibody.tyre_damping`'s.

    Raises:
        InputError: ``ride_height`` with masses that lift a wheel at the design pose, or
            no spring free lengths that put the car there.
    """
    vm = build_rig_model(vehicle, tyre_damping_given)
    if vehicle.file.springs == "as_files":
        return replace(vm, setup=as_files_setup())
    vm, info = ride_height_model(vm, lambda v: build_rig_model(v, tyre_damping_given))
    return replace(vm, setup=info)
