"""Static compliance tests and the wheel-centre compliance matrix (the "C" of K&C).

As on a K&C rig with the chassis fixed and the rack held at s: the tyre is
removed and its static force (the corner load at the ride height) is held as a
dead vertical pad force at the contact point p8; then one load is applied and
the loaded static equilibrium solved (:class:`pinsusp.model.statics.StaticProblem`,
Newton on the KKT system with analytic Jacobians, warm-started along the sweep).

Loads (dead forces at material points of the knuckle, world = chassis ISO axes):

- ``fy``: lateral force F_y (N, +y = outboard for this left-hand corner) at the
  contact patch (the knuckle point at the geometric contact point C of the
  unloaded equilibrium);
- ``fx_brake``: longitudinal force F_x (N, +x forward; braking is F_x < 0) at the
  contact patch;
- ``fx_drive``: longitudinal force F_x at the wheel centre (traction, inboard drive);
- ``mz``: aligning torque M_z (N m, about +z) as a couple of two dead forces
  +-M_z/(2a) y at C +- a x (a = 0.1 m), not a follower load.

Outputs per load value: toe, camber, steer (:mod:`pinsusp.analysis.kc`
conventions), wheel-centre and contact-point displacement (m), and at zero load
the analytic gradients (d/d load from the KKT sensitivity): compliance steer
d steer / d F (deg/kN), camber compliance (deg/kN), the stiffness of the loaded
point along the load (N/mm), aligning-torque compliance d steer / d M_z
(deg/(kN m)).

The compliance matrix at the unloaded equilibrium is C = J K^-1 J^T (6 x 6):
J the knuckle's wheel-centre Jacobian (translation of the wheel centre, world
rotation vector) on the manifold and K the Hessian of the total potential on it
(gravity, spring preload and pad-force geometric terms included), computed as
J X with [[L, A^T], [A, 0]] [X; Y] = [J^T; 0]; rows (dx, dy, dz, rx, ry, rz) per
columns (F_x, F_y, F_z, M_x, M_y, M_z) at the wheel centre (m/N, rad/N, m/(N m),
rad/(N m)).  It is not symmetrised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pinsusp.analysis.kc_metrics import corner_metrics, kc_constants
from pinsusp.errors import InputError
from pinsusp.limits import COMPLIANCE_FRICTION, COMPLIANCE_TRAIL

__all__ = [
    "LOADS",
    "ComplianceResult",
    "LoadSweep",
    "compliance_matrix",
    "compliance_text",
    "default_ranges",
    "rig",
    "run_compliance",
]

_DEG = 180.0 / math.pi
#: Load name -> (description, unit).
LOADS = {
    "fy": ("lateral force at the contact patch", "N"),
    "fx_brake": ("longitudinal force at the contact patch (braking < 0)", "N"),
    "fx_drive": ("longitudinal force at the wheel centre (traction > 0)", "N"),
    "mz": ("aligning torque about z (a couple of dead forces)", "N m"),
}
_COUPLE_ARM = 0.1  # m


@dataclass
class Rig:
    """The compliance rig of one corner: the unloaded state and the load points.

    Attributes:
        problem: the :class:`~pinsusp.model.statics.StaticProblem` (tyre removed,
            pad force held, rack held).
        state: the unloaded equilibrium.
        knuckle: the knuckle's joint id.
        contact_local, centre_local: contact point C and wheel centre in the
            knuckle joint frame (m).
        pad_force: the held vertical force (N).
        constants: :func:`pinsusp.analysis.kc_metrics.kc_constants`.
    """

    problem: object
    state: object
    knuckle: int
    contact_local: np.ndarray
    centre_local: np.ndarray
    pad_force: float
    constants: object

    def load(self, name: str) -> tuple:
        """The dead loads of a unit load ``name`` (tuple of DeadLoad)."""
        from pinsusp.model.statics import DeadLoad

        if name not in LOADS:
            raise InputError(f"unknown load {name!r}; valid: {', '.join(LOADS)}")
        ex, ey = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
        k, c, w = self.knuckle, self.contact_local, self.centre_local
        if name == "fy":
            return (DeadLoad(k, c, ey),)
        if name == "fx_brake":
            return (DeadLoad(k, c, ex),)
        if name == "fx_drive":
            return (DeadLoad(k, w, ex),)
        rot = self.problem.pd.oMi[k].rotation  # after the unloaded solve
        u = rot.T @ ex * _COUPLE_ARM
        f = ey / (2.0 * _COUPLE_ARM)
        return (DeadLoad(k, c + u, f), DeadLoad(k, c - u, -f))

    def wrench_loads(self, wrench: np.ndarray) -> tuple:
        """Dead loads of a wrench (F, M) at the wheel centre (M as couples, world axes)."""
        from pinsusp.model.statics import DeadLoad

        k, w = self.knuckle, self.centre_local
        pin_rot = self.problem.pd.oMi[k].rotation
        out = [DeadLoad(k, w, np.asarray(wrench[:3], dtype=float))]
        for i in range(3):
            m = float(wrench[3 + i])
            if m == 0.0:
                continue
            e = np.zeros(3)
            e[i] = 1.0
            u = np.zeros(3)
            u[(i + 1) % 3] = 1.0
            f = m * np.cross(e, u) / (2.0 * _COUPLE_ARM)
            d = pin_rot.T @ u * _COUPLE_ARM
            out += [DeadLoad(k, w + d, f), DeadLoad(k, w - d, -f)]
        return tuple(out)


def rig(susp, *, rack: float = 0.0) -> Rig:
    """Set up the compliance rig: ride-height equilibrium, then tyre -> pad force.

    Args:
        susp: the suspension (ideal or bushed).
        rack: commanded rack travel s (m).

    Raises:
        InputError: ``rack`` is not finite.
        UnreachableError: no ride-height equilibrium.
    """
    import pinocchio as pin

    from pinsusp.model.statics import StaticProblem

    if not math.isfinite(rack):
        raise InputError(f"rack must be a finite number of metres, got {rack!r}")
    ride = StaticProblem(susp, tyre="spring", rack=rack)
    q = pin.neutral(susp.model)
    if susp.rack_index is not None:  # no rack: no steering, nothing to set
        q[susp.rack_index] = rack
    st = ride.solve(q, what=f"ride-height equilibrium at s = {rack:g} m")
    pin.forwardKinematics(susp.model, ride.pd, st.q)
    m8 = ride.pd.oMi[ride.p8[0]]
    z8 = (m8.rotation @ ride.p8[1] + m8.translation)[2]
    pad = float(ride.tyre_element.force(z8, 0.0, 0.0, 0.0, damper=False)[0])
    prob = StaticProblem(susp, tyre="pad", pad_force=pad, rack=rack)
    st = prob.solve(st.q, st.mu, what="unloaded equilibrium")
    c = kc_constants(susp)
    knuckle = c.joint_id
    pin.forwardKinematics(susp.model, prob.pd, st.q)
    mk = prob.pd.oMi[knuckle]
    cols = _angles(c, st.q, prob)
    contact = np.array([cols["contact_x"], cols["contact_y"], cols["contact_z"]])
    return Rig(
        problem=prob,
        state=st,
        knuckle=knuckle,
        contact_local=mk.rotation.T @ (contact - mk.translation),
        centre_local=np.array(c.wheel_centre),
        pad_force=pad,
        constants=c,
    )


def _angles(c, q: np.ndarray, prob) -> dict:
    """Toe, camber, steer and positions at q (kc conventions), scalars."""
    import pinocchio as pin

    pin.forwardKinematics(prob.model, prob.pd, q)
    m = prob.pd.oMi[c.joint_id]
    cols = corner_metrics(
        c, m.rotation[None], m.translation[None], np.zeros((1, 6, 2)),
        np.array([q[c.slide_index]]), np.zeros((1, 2)),
    )  # fmt: skip
    return {k: float(v[0]) for k, v in cols.items()}


def compliance_matrix(r: Rig, state=None) -> np.ndarray:
    """C = J K^-1 J^T (6 x 6) at ``state`` (default the unloaded equilibrium); see the module."""
    prob = r.problem
    st = r.state if state is None else state
    _, kkt = prob.evaluate(st.q, st.mu, 0.0)
    _, jw = prob.point(r.knuckle, r.centre_local)
    x = prob.sensitivity(kkt, jw.T)
    return jw @ x


@dataclass(frozen=True)
class LoadSweep:
    """One load's compliance test.

    Attributes:
        load: the load name (:data:`LOADS`).
        unit: ``"N"`` or ``"N m"``.
        values: the applied load values.
        columns: name -> array per value (SI): toe, camber, steer (rad),
            wheel_centre_dx/dy/dz and contact_dx/dy/dz (m, from the unloaded state).
        gradients: at zero load (SI per N or per N m): steer, toe, camber,
            wheel_centre_dx/dy/dz, contact_dx/dy/dz, and ``stiffness`` (N/m,
            forces only: load over the loaded point's displacement along it).
        iterations: Newton iterations per point.
    """

    load: str
    unit: str
    values: np.ndarray
    columns: dict
    gradients: dict
    iterations: np.ndarray

    def display_gradients(self) -> dict:
        """The gradients in a rig report's units (deg/kN, mm/kN, N/mm, deg/(kN m))."""
        out = {}
        k = 1e3  # per kN or per kN m
        for n in ("steer", "toe", "camber"):
            out[f"{n}_deg_per_k{self.unit.replace(' ', '')}"] = self.gradients[n] * _DEG * k
        for n in ("wheel_centre_dx", "wheel_centre_dy", "wheel_centre_dz",
                  "contact_dx", "contact_dy", "contact_dz"):  # fmt: skip
            out[f"{n}_mm_per_k{self.unit.replace(' ', '')}"] = self.gradients[n] * 1e3 * k
        if "stiffness" in self.gradients:
            out["stiffness_N_per_mm"] = self.gradients["stiffness"] * 1e-3
        return out


@dataclass(frozen=True)
class ComplianceResult:
    """The result of :func:`run_compliance`.

    Attributes:
        model, kind, source: what was analysed.
        rack: commanded rack travel (m).
        pad_force: the held vertical force (N).
        matrix: the 6 x 6 compliance matrix at the unloaded equilibrium.
        sweeps: load name -> :class:`LoadSweep`.
        bushed: whether the model has bushings.
        timings: wall times (s).
    """

    model: str
    kind: str
    source: str
    rack: float
    pad_force: float
    matrix: np.ndarray
    sweeps: dict
    bushed: bool
    timings: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """JSON-ready dict (SI units, plus display-unit gradients)."""
        return {
            "model": self.model,
            "kind": self.kind,
            "source": self.source,
            "bushed": self.bushed,
            "rack": self.rack,
            "pad_force": self.pad_force,
            "compliance_matrix": {
                "rows": ["dx", "dy", "dz", "rx", "ry", "rz"],
                "columns": ["Fx", "Fy", "Fz", "Mx", "My", "Mz"],
                "units": "m/N (translation per force), rad/N, m/(N m), rad/(N m); "
                "world (ISO) axes at the wheel centre",
                "values": self.matrix.tolist(),
            },
            "loads": {
                k: {
                    "unit": sw.unit,
                    "description": LOADS[k][0],
                    "values": sw.values.tolist(),
                    "columns": {n: v.tolist() for n, v in sw.columns.items()},
                    "gradients": sw.gradients,
                    "gradients_display": sw.display_gradients(),
                }
                for k, sw in self.sweeps.items()
            },
            "conventions": "ISO 8855 chassis axes (x forward, y left = outboard, z up); toe + "
            "toe-in, steer = -toe (+ left), camber + top outboard; dead loads at knuckle points; "
            "tyre removed, its static force held as a dead pad force; rack held; default "
            f"load ranges +-mu F_z (mu = {COMPLIANCE_FRICTION:g}) and mz +-mu F_z "
            f"{COMPLIANCE_TRAIL * 1e3:g} mm with F_z the pad force",
            "timings": self.timings,
        }


def default_ranges(tyre_force: float) -> dict:
    """The default load ranges: what a tyre under ``tyre_force`` (N) can pass.

    Forces -mu F_z .. mu F_z (:data:`pinsusp.limits.COMPLIANCE_FRICTION`), the
    aligning torque -mu F_z t .. mu F_z t (:data:`pinsusp.limits.COMPLIANCE_TRAIL`),
    so that a Formula Student corner is not loaded as a saloon's.
    """
    f = COMPLIANCE_FRICTION * abs(float(tyre_force))
    m = f * COMPLIANCE_TRAIL
    return {"fy": (-f, f), "fx_brake": (-f, f), "fx_drive": (-f, f), "mz": (-m, m)}


def _check_range(load: str, rng) -> tuple[float, float]:
    lo, hi = (float(v) for v in rng)
    if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
        raise InputError(
            f"--range for load {load} must be finite with MIN < MAX, got {lo!r} {hi!r}"
        )
    return lo, hi


def run_load(r: Rig, load: str, values) -> LoadSweep:
    """Solve the loaded equilibrium at every value of ``load``.

    From the unloaded state outwards in both directions, each point warm-started
    by the load path's tangent (one KKT solve), then Newton.

    Raises:
        UnreachableError: a load that folds the linkage (the message names the load).
    """
    from pinsusp.model.statics import StaticProblem

    values = np.asarray(values, dtype=float)
    base = r.problem
    prob = StaticProblem(
        base.susp, tyre="pad", pad_force=base.pad_force, rack=base.rack, loads=r.load(load)
    )
    unit = LOADS[load][1]
    nv = prob.nv
    st0 = prob.solve(r.state.q, r.state.mu, what="unloaded equilibrium")
    n = len(values)
    qs = np.empty((n, prob.model.nq))
    iters = np.zeros(n, dtype=int)
    idx = np.argsort(values)
    for order in ([i for i in idx if values[i] >= 0.0], [i for i in idx[::-1] if values[i] < 0.0]):
        cur, lam = st0, 0.0
        for i in order:
            step = float(values[i]) - lam
            t = cur.tangent()
            cur = prob.solve(
                cur.q + step * t[:nv], cur.mu + step * t[nv:], factor=float(values[i]),
                what=f"load {load} = {values[i]:g} {unit}", det_sign=st0.det_sign,
            )  # fmt: skip
            lam = float(values[i])
            qs[i] = cur.q
            iters[i] = cur.iterations
    cols = _columns(r, prob, qs, st0.q)
    grads = _gradients(r, prob, load, st0)
    return LoadSweep(load, unit, values, cols, grads, iters)


def _columns(r: Rig, prob, qs: np.ndarray, q0: np.ndarray) -> dict:
    """Toe, camber, steer and displacements of many states (one vectorised metrics call)."""
    import pinocchio as pin

    c = r.constants
    allq = np.vstack([q0[None], qs])
    n = len(allq)
    rot = np.empty((n, 3, 3))
    tr = np.empty((n, 3))
    for k, q in enumerate(allq):
        pin.forwardKinematics(prob.model, prob.pd, q)
        m = prob.pd.oMi[c.joint_id]
        rot[k], tr[k] = m.rotation, m.translation
    cols = corner_metrics(c, rot, tr, np.zeros((n, 6, 2)), allq[:, c.slide_index], np.zeros((n, 2)))
    pc = np.einsum("nij,j->ni", rot, r.contact_local) + tr
    out = {k: cols[k][1:] for k in ("toe", "camber", "steer")}
    for j, ax in enumerate("xyz"):
        w = cols[f"wheel_centre_{ax}"]
        out[f"wheel_centre_d{ax}"] = w[1:] - w[0]
        out[f"contact_d{ax}"] = pc[1:, j] - pc[0, j]
    return out


def _gradients(r: Rig, prob, load: str, st) -> dict:
    """d(outputs)/d(load) at zero load, from the KKT sensitivity (analytic)."""
    import pinocchio as pin

    prob.evaluate(st.q, st.mu, 0.0)
    dq = st.tangent()[: prob.nv]
    c = r.constants
    jk = pin.getJointJacobian(
        prob.model, prob.pd, c.joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )
    tw = jk @ dq
    m = prob.pd.oMi[c.joint_id]
    cols = corner_metrics(
        c, m.rotation[None], m.translation[None], np.stack([tw, tw], axis=1)[None],
        np.array([st.q[c.slide_index]]), np.zeros((1, 2)),
    )  # fmt: skip
    _, jw = prob.point(r.knuckle, r.centre_local)
    _, jc = prob.point(r.knuckle, r.contact_local)
    vw, vc = jw[:3] @ dq, jc[:3] @ dq
    toe = float(cols["bump_steer"][0])  # column 1 of the twist: d/d load
    out = {"steer": -toe, "toe": toe, "camber": float(cols["camber_gain"][0])}
    for j, ax in enumerate("xyz"):
        out[f"wheel_centre_d{ax}"] = float(vw[j])
        out[f"contact_d{ax}"] = float(vc[j])
    if load != "mz":
        f = prob.loads[0].force
        point_rate = vw if load == "fx_drive" else vc
        along = float(point_rate @ f)
        out["stiffness"] = 1.0 / along if along != 0.0 else math.inf
    return out


def run_compliance(
    susp,
    *,
    loads=("fy", "fx_brake", "fx_drive", "mz"),
    ranges: dict | None = None,
    points: int = 41,
    rack: float = 0.0,
) -> ComplianceResult:
    """Compliance tests (each load swept over its range) and the compliance matrix.

    Args:
        susp: the suspension (bushed for a non-trivial result; ideal joints give
            compliance from the spring only).
        loads: load names (:data:`LOADS`).
        ranges: load name -> (min, max) (N or N m); default :func:`default_ranges` of
            the corner's static tyre force (what its tyre can pass).
        points: values per sweep (at least 2).
        rack: commanded rack travel s (m).

    Raises:
        InputError: unknown load, bad range or points.
        UnreachableError: a load folds the linkage (named in the message).
    """
    import time

    for ld in loads:
        if ld not in LOADS:
            raise InputError(f"unknown load {ld!r}; valid: {', '.join(LOADS)}")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise InputError(f"points must be an integer of at least 2, got {points!r}")
    t0 = time.perf_counter()
    r = rig(susp, rack=rack)
    rngs = default_ranges(r.pad_force)
    rngs.update(ranges or {})
    timings = {"rig_s": time.perf_counter() - t0}
    cm = compliance_matrix(r)
    sweeps = {}
    for ld in loads:
        lo, hi = _check_range(ld, rngs[ld])
        t1 = time.perf_counter()
        sweeps[ld] = run_load(r, ld, np.linspace(lo, hi, points))
        timings[f"{ld}_sweep_s"] = time.perf_counter() - t1
    return ComplianceResult(
        model=susp.name,
        kind=susp.kind,
        source=susp.source,
        rack=float(rack),
        pad_force=r.pad_force,
        matrix=cm,
        sweeps=sweeps,
        bushed=bool(susp.geometry.bushings),
        timings=timings,
    )


def compliance_text(res: ComplianceResult) -> str:
    """The gradients and the compliance matrix as the command line prints them."""
    lines = [
        f"{res.model} ({res.kind}) compliance, chassis fixed, rack held at s = "
        f"{res.rack * 1e3:g} mm, tyre removed (pad force {res.pad_force:.1f} N held); "
        f"{'bushed' if res.bushed else 'ideal joints'}; ISO 8855 (y outboard)",
        "",
        "gradients at zero load:",
    ]
    for k, sw in res.sweeps.items():
        g = sw.gradients
        per = "kN" if sw.unit == "N" else "kN m"
        lines.append(
            f"  {k:9s} steer {g['steer'] * _DEG * 1e3:+9.4f} deg/{per}   toe "
            f"{g['toe'] * _DEG * 1e3:+9.4f} deg/{per}   camber {g['camber'] * _DEG * 1e3:+9.4f} "
            f"deg/{per}"
        )
        lines.append(
            f"  {'':9s} wheel centre d(x,y,z) ({g['wheel_centre_dx'] * 1e6:+.4f}, "
            f"{g['wheel_centre_dy'] * 1e6:+.4f}, {g['wheel_centre_dz'] * 1e6:+.4f}) mm/{per}; "
            f"contact ({g['contact_dx'] * 1e6:+.4f}, {g['contact_dy'] * 1e6:+.4f}, "
            f"{g['contact_dz'] * 1e6:+.4f}) mm/{per}"
            + (f"; stiffness {g['stiffness'] * 1e-3:.1f} N/mm" if "stiffness" in g else "")
        )
    lines += [
        "",
        "compliance matrix C = J K^-1 J^T at the wheel centre (world axes; columns Fx Fy Fz "
        "[m/N, rad/N], Mx My Mz [m/(N m), rad/(N m)]):",
    ]
    for name, row in zip(("dx", "dy", "dz", "rx", "ry", "rz"), res.matrix, strict=True):
        lines.append(f"  {name}  " + " ".join(f"{v:+.4e}" for v in row))
    return "\n".join(lines)


def write_csv(res: ComplianceResult, path) -> object:
    """Every load sweep as one CSV (SI units): columns ``load``, ``value``, then the outputs."""
    import csv

    from pinsusp.errors import ModelFileError
    from pinsusp.io import atomic_write

    names = ["toe", "camber", "steer", "wheel_centre_dx", "wheel_centre_dy", "wheel_centre_dz",
             "contact_dx", "contact_dy", "contact_dz"]  # fmt: skip

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["load", "value", *names])
        for k, sw in res.sweeps.items():
            for i, v in enumerate(sw.values):
                w.writerow([k, repr(float(v)), *(repr(float(sw.columns[n][i])) for n in names)])

    try:
        return atomic_write(path, write)
    except OSError as exc:
        raise ModelFileError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
