"""The actuator space's driven coordinates as rows of its closure matrix A (any mobility).

A driven coordinate is a joint coordinate q[i] (a unit row of A, no drift) or the world
height of a point fixed on a joint less an offset (the z row of the point's Jacobian; its
drift the point's classical vertical acceleration).  :func:`driven_rows` derives a corner's
from its description and file: the rack travel s, the bushing chains' coordinates, the
wheel travel y; :func:`driven_system` is the closure system [eta; rows - theta].  Used by
:class:`pinsusp.dynamics.actuator.DrivenCoordinates` and, in C++, ``Solver::driven_system``
(docs/model.md, "The actuator space for m > 2").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pinsusp.model.held import bushing_coordinates
from pinsusp.model.kinematics import closure_error
from pinsusp.model.suspension import Suspension

__all__ = ["DrivenRow", "coordinate_unit", "driven_rows", "driven_system", "joint_row"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class DrivenRow:
    """One driven coordinate of the actuator space: a joint coordinate or a point's height.

    theta_k = q[index] (m or rad) when ``index >= 0``; else the world z of ``point`` (m,
    in the frame of joint ``joint``) less ``offset`` (a corner's wheel travel y: p8's
    height above its reference).

    Attributes:
        name: for messages and outputs (``s``, ``y``, ``lower_arm_bush_x``, ...).
        index: the q (and v) index, or -1 for a point's height.
        joint: the point's joint.
        point: the point in that joint's frame (m).
        offset: subtracted from the point's world z (m).
        unit: ``m`` or ``rad`` (a revolute joint's coordinate), for messages.
    """

    name: str
    index: int = -1
    joint: int = 0
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    offset: float = 0.0
    unit: str = "m"

    def placement(self) -> pin.SE3:
        """The point's frame on its joint (the joint's axes)."""
        return pin.SE3(np.eye(3), np.array(self.point, dtype=float))

    def classical_z(self, model, pd) -> float:
        """The point's classical vertical acceleration after ``forwardKinematics(q, v, a)``."""
        place = self.placement()
        vel, acc = place.actInv(pd.v[self.joint]), place.actInv(pd.a[self.joint])
        local = acc.linear + np.cross(vel.angular, vel.linear)
        return float((pd.oMi[self.joint].rotation @ local)[2])

    def native(self) -> tuple:
        """(index, joint, point, offset): the kernel's ``DrivenRow``."""
        return (int(self.index), int(self.joint), np.array(self.point, dtype=float),
                float(self.offset))  # fmt: skip


def coordinate_unit(model: pin.Model, index: int) -> str:
    """``m`` for a prismatic joint's coordinate ``q[index]``, else ``rad``."""
    for joint in model.joints[1:]:
        if joint.idx_q <= index < joint.idx_q + joint.nq:
            name = joint.shortname()
            return "m" if "Prismatic" in name or name[-2:-1] == "P" else "rad"
    raise IndexError(f"q[{index}] is no joint's coordinate")


def joint_row(model: pin.Model, name: str, index: int) -> DrivenRow:
    """The driven row of the joint coordinate ``q[index]`` (its unit from the joint)."""
    return DrivenRow(name, index=int(index), unit=coordinate_unit(model, int(index)))


def driven_rows(susp: Suspension) -> tuple[DrivenRow, ...]:
    """A corner's driven coordinates and the coordinates its mobility adds, as rows.

    From the description: the rack travel s (its steering joint's coordinate, if the model
    has it), then every bushing chain's coordinates (the compliant joints a bushed mount
    adds, :func:`pinsusp.model.held.bushing_coordinates`, in q order), then the wheel
    travel y (p8's height above its reference).  For an ideal corner these are (s, y) or
    y, the rows of :func:`pinsusp.model.kinematics.closure_system`.
    """
    rows = []
    if susp.rack_index is not None:
        rows.append(joint_row(susp.model, "s", susp.rack_index))
    names, index = bushing_coordinates(susp)
    rows += [joint_row(susp.model, n, i) for n, i in zip(names, index, strict=True)]
    frame = susp.model.frames[susp.frames["p8"]]
    rows.append(DrivenRow("y", joint=int(frame.parentJoint),
                          point=tuple(float(c) for c in frame.placement.translation),
                          offset=float(susp.chart.p8_reference[1])))  # fmt: skip
    return tuple(rows)


def driven_system(susp, data, q: np.ndarray, rows, theta: np.ndarray):
    """Residual and matrix A of [eta; row_1(q) - theta_1; ...] for driven rows (nv x nv).

    The eta rows are :func:`pinsusp.model.kinematics.closure_error`'s (sign flipped, A =
    d r / dv); a joint coordinate's row is a unit row, a point height's the z row of the
    point's Jacobian (LOCAL_WORLD_ALIGNED).
    """
    e, jac = closure_error(susp, data, q)  # also the joint Jacobians and placements at q
    model, pd = susp.model, data.pin
    nv, nc = model.nv, susp.n_constraints
    a = np.zeros((nv, nv))
    a[:nc] = jac
    r = np.empty(nv)
    r[:nc] = -e
    for k, (row, target) in enumerate(zip(rows, theta, strict=True)):
        i = nc + k
        if row.index >= 0:
            a[i, row.index] = 1.0
            r[i] = q[row.index] - target
        else:
            a[i] = pin.getFrameJacobian(model, pd, row.joint, row.placement(), _LWA)[2]
            r[i] = pd.oMi[row.joint].act(np.array(row.point))[2] - row.offset - target
    return r, a
