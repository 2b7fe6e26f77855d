"""The ``[bushings]`` tables of a hardpoint file (rubber bushings instead of ideal joints).

A hardpoint file (:mod:`pinsusp.corner.hardpoint_file`) may mark chassis-side
connections as bushings.  Without a ``[bushings]`` table every joint is ideal
(the report's models).  Keys (SI units, ISO 8855 like the rest of the file):

``[bushings.<name>]``: the names a kind takes are its description's
(:attr:`~pinsusp.corner.topologies.description.Topology.bushing_mounts`: bushing
name -> the mount it frees, :attr:`~pinsusp.corner.topologies.description.Joint.mount`);
the freed joint's type says what the bushing is:

- a **hinge** (an arm's, the semi-trailing arm's, a rocker's): its bushings come
  together (all the names of the mount: ``lower_arm_front`` and
  ``lower_arm_rear``; the STA's ``inner_pivot`` and ``outer_pivot``; the rocker's
  ``rocker_pivot`` and ``rocker_pivot_rear``), each at ``hardpoints.<name>`` (a
  bushing point, required with the bushing, or the joint's own pivot points), on
  the hinge axis through the joint's point to 0.1 mm and at least 1 mm apart;
  axes: axial along the hinge, radial 1 horizontal and perpendicular to it,
  radial 2 = axial x radial 1;
- a **ball** kept in the tree (the MacPherson ``strut_top``): at the joint's
  point, axes the chain's (tilt a, tilt b, spin); conical and radial rubber plus a
  spin bearing (its torsional stiffness must be 0: the spin stays ideal);
- a **universal** (a link's chassis end: the five-link's ``<link>_inner``, the
  multi-link's ``trailing_inner`` / ``lateral_inner`` and ``tie_rod_inner``, its
  tie rod's chassis end): at the joint's
  point, axes (axis 1, axis 2, axial = axis 1 x axis 2) of the universal; three
  translations and the universal's two rotations (conical 1, 2 about its axes, in
  parallel with its free rotations, may be 0); the third rotation stays locked as
  the ideal joint's (on a two-ball link nearly the link's own spin, which moves no
  mass), so its torsional entry must be 0;
- a **slider** (``rack``): the steering rack's mounting, an axial spring.

A ball joint cut from the tree (a ball at a link's or an arm's outer end, the
outer tie-rod joint) cannot take one: the chain model frees a joint towards the
chassis only, and Pinocchio 4.1 holds a cut as CONTACT_3D (rigid).  Nor can the
inner tie-rod joint where it sits on a massless rack (or Pitman arm): the rack
would keep a motion without inertia wherever it is not held (the bushed dynamics
leave it free; with ``bushings.rack`` it would be a massless node between two
springs).  A description that declares the mount there (the MacPherson strut's)
takes ``bushings.tie_rod_inner`` when the file gives the rack a mass
(``[bodies.rack]``; refused in one line otherwise, by
:mod:`pinsusp.corner.hardpoint_file`); elsewhere it is a one-line error saying so.

Each hinge, ball or universal bushing has

- ``stiffness`` = [radial_1, radial_2, axial, conical_1, conical_2, torsional]
  (N/m, N/m, N/m, N m/rad, N m/rad, N m/rad), in the bushing's own axes (above);
- ``damping`` (optional, default zeros): the same six directions (N s/m, N m s/rad);
- ``radial_table`` (optional): a progressive radial rate as
  [[deflection m, force N], ...] at increasing deflections from [0, 0]; it
  replaces the linear radial rates (both radial directions, odd in the
  deflection, linear beyond the last point with the last segment's slope).

The rack mounting has ``stiffness`` (N/m) and optional ``damping`` (N s/m),
numbers.  Stiffnesses must be positive in the directions an ideal joint
constrains (a hinge's translations and conical directions, a ball's or a
universal's translations); the rest are in parallel with a free rotation and
may be 0.  Every problem is a one-line
:class:`~pinsusp.errors.ModelFileError` naming the key.
"""

from __future__ import annotations

import numpy as np

from pinsusp.corner import geometry as geo
from pinsusp.corner.hardpoint_reader import to0
from pinsusp.corner.topologies import TOPOLOGIES, topology

__all__ = ["BUSHING_HARDPOINTS", "BUSHING_KEYS", "read_bushings"]

#: New hardpoint keys (ISO) that place arm bushings, per kind: each description's
#: ``bushing_points``.
BUSHING_HARDPOINTS = {kind: t.bushing_points for kind, t in TOPOLOGIES.items()}
#: Keys of one bushing table.
BUSHING_KEYS = ("stiffness", "damping", "radial_table")
#: Joints that cannot take a bushing, with the reason (for the error message).
_NOT_BUSHABLE = {
    "lower_ball_joint": "a ball joint stays a loop closure",
    "upper_ball_joint": "a ball joint stays a loop closure",
    "tie_rod_outer": "a ball joint stays a loop closure",
    "tie_rod_inner": (
        "the inner tie-rod joint stays ideal on a massless steering part (a rack without "
        "bodies.rack, or a Pitman arm): a bushing there would leave that part a motion "
        "without inertia wherever it is not held; bushings.rack is the rack's mounting"
    ),
    "spring_top": "the spring-leg mount stays ideal",
    "spring_lower": "the spring-leg ball joint stays a loop closure",
    "lower_arm_pivot": "give bushings.lower_arm_front and lower_arm_rear (two on the hinge axis)",
    "upper_arm_pivot": "give bushings.upper_arm_front and upper_arm_rear (two on the hinge axis)",
}


_SPIN_BEARING = (
    "the mount's spin is a bearing (an ideal rotation); a torsional rate in series with it "
    "would add a zero-inertia coordinate"
)
_LOCKED_SPIN = (
    "a universal joint's third rotation (about axial = axis 1 x axis 2) stays locked: on a "
    "two-ball link it is nearly the link's own spin, which moves no mass (docs/model.md, Bushings)"
)


def _six(rd, key: str, default_zero: bool) -> np.ndarray:
    val = rd._get(rd.doc, key)
    if val is None:
        if default_zero:
            return np.zeros(6)
        raise rd.fail(key, "missing (a list of 6 numbers: radial_1, radial_2, axial, "
                      "conical_1, conical_2, torsional)")  # fmt: skip
    if not isinstance(val, list) or len(val) != 6:
        raise rd.fail(key, f"must be a list of 6 numbers, got {val!r}")
    out = np.array([rd._float(f"{key}[{i}]", v) for i, v in enumerate(val)])
    for i, x in enumerate(out):
        if x < 0.0:
            raise rd.fail(f"{key}[{i}]", f"must be non-negative, got {float(x)!r}")
    return out


def _table(rd, key: str) -> tuple[tuple[float, float], ...]:
    val = rd._get(rd.doc, key)
    if val is None:
        return ()
    if not isinstance(val, list) or len(val) < 2:
        raise rd.fail(key, "must be a list of at least 2 [deflection, force] pairs")
    pts = []
    for i, row in enumerate(val):
        if not isinstance(row, list) or len(row) != 2:
            raise rd.fail(f"{key}[{i}]", f"must be a [deflection, force] pair, got {row!r}")
        pts.append((rd._float(f"{key}[{i}][0]", row[0]), rd._float(f"{key}[{i}][1]", row[1])))
    if pts[0] != (0.0, 0.0):
        raise rd.fail(f"{key}[0]", f"must be [0, 0], got {list(pts[0])}")
    d = np.array([p[0] for p in pts])
    f = np.array([p[1] for p in pts])
    if not np.all(np.diff(d) > 0.0):
        raise rd.fail(key, "deflections must increase")
    if not np.all(np.diff(f) > 0.0):
        raise rd.fail(key, "forces must increase with the deflection (a positive rate)")
    return tuple(pts)


def _mount_joints(topo) -> dict:
    """Mount -> the description's joint it frees (:attr:`Joint.mount`)."""
    return {j.mount: j for j in topo.joints if j.mount}


def _why_not(topo, name: str) -> str:
    """Why ``name`` cannot take a bushing (the error's reason)."""
    if name in _NOT_BUSHABLE:
        return _NOT_BUSHABLE[name]
    for j in topo.joints:
        if j.point != name and j.name != name:
            continue
        if j.type == "ball":
            return (
                "a ball joint stays a loop closure or a link's outer end (the chain model "
                "frees a joint towards the chassis only)"
            )
        if j.mount and j.type == "hinge":
            names = [b for b, m in topo.bushing_mounts if m == j.mount]
            return f"give bushings.{' and '.join(names)} (on the hinge axis)"
        return f"the {j.type} joint {j.name!r} stays ideal"
    return "no such joint"


def _hinge_axes(rd, topo, joint, name: str, iso: dict, axes0: dict):
    """(point, axes) of a hinge bushing at ``hardpoints.<name>``, on the hinge axis."""
    if name not in iso:
        raise rd.fail(f"hardpoints.{name}", f"missing (bushings.{name} needs it)")
    hinge = np.asarray(axes0[joint.axes[0]])
    rel = to0(iso[name] - iso[joint.point])
    off = float(np.linalg.norm(rel - float(rel @ hinge) * hinge))
    if off > 1e-4:
        raise rd.fail(
            f"hardpoints.{name}",
            f"is {off:.3g} m off the hinge axis through hardpoints.{joint.point} "
            "(bushings sit on the hinge axis, within 1e-4 m)",
        )
    return iso[name], geo.bushing_axes(hinge)


def _universal_axes(joint, axes0: dict):
    """A universal joint's bushing axes: its first axis, its second, their cross product."""
    u1 = geo.unit(axes0[joint.axes[0]])
    u3 = geo.unit(np.cross(u1, axes0[joint.axes[1]]))
    return (geo.vec3(u1), geo.vec3(np.cross(u3, u1)), geo.vec3(u3))


def _zero_rotation(rd, key: str, k, c, i: int, why: str) -> None:
    if k[i] != 0.0 or c[i] != 0.0:
        raise rd.fail(f"{key}.stiffness[{i}]" if k[i] != 0.0 else f"{key}.damping[{i}]",
                      f"must be 0: {why}")  # fmt: skip


def _rack(rd, key: str, name: str, mount: str):
    rd.check_keys(key, rd.table(key), ("stiffness", "damping"))
    k = rd.number(f"{key}.stiffness", positive=True)
    c = rd.number(f"{key}.damping", required=False, default=0.0, minimum=0.0)
    axes = geo.bushing_axes([1.0, 0.0, 0.0])
    return geo.Bushing(name, mount, (0.0, 0.0, 0.0), axes, (0.0, 0.0, k, 0.0, 0.0, 0.0),
                       (0.0, 0.0, c, 0.0, 0.0, 0.0))  # fmt: skip


def _one(rd, topo, joint, name: str, iso: dict, origin, axes0: dict):
    """The :class:`~pinsusp.corner.geometry.Bushing` of ``bushings.<name>`` on ``joint``."""
    key = f"bushings.{name}"
    if joint.type == "slider":
        return _rack(rd, key, name, joint.mount)
    rd.check_keys(key, rd.table(key), BUSHING_KEYS)
    k = _six(rd, f"{key}.stiffness", default_zero=False)
    c = _six(rd, f"{key}.damping", default_zero=True)
    radial = _table(rd, f"{key}.radial_table")
    if joint.type == "hinge":
        point_iso, axes = _hinge_axes(rd, topo, joint, name, iso, axes0)
        required = (0, 1, 2, 3, 4)
    elif joint.type == "ball":
        point_iso = iso[joint.point]
        axes = tuple(axes0[a] for a in joint.axes)
        _zero_rotation(rd, key, k, c, 5, _SPIN_BEARING)
        required = (0, 1, 2)
    else:  # universal: the translations, then its two revolutes; the third rotation locked
        point_iso = iso[joint.point]
        axes = _universal_axes(joint, axes0)
        _zero_rotation(rd, key, k, c, 5, _LOCKED_SPIN)
        required = (0, 1, 2)
    for i in required:
        if not k[i] > 0.0:
            raise rd.fail(
                f"{key}.stiffness[{i}]",
                f"must be positive (an ideal joint constrains this direction), got {float(k[i])!r}",
            )
    return geo.Bushing(
        name=name,
        mount=joint.mount,
        point=tuple(float(x) for x in to0(point_iso - origin)),
        axes=tuple(tuple(float(x) for x in a) for a in axes),
        stiffness=tuple(float(x) for x in k),
        damping=tuple(float(x) for x in c),
        radial_table=radial,
    )


def _no_massless_node(rd, topo, joints: dict, out: list) -> None:
    """Refuse two bushings in series around a massless part (would be a motion without inertia).

    E.g. the rack between its mounting (``bushings.rack``) and ``bushings.tie_rod_inner``,
    unless the file gives the rack a mass (``bodies.rack.mass`` > 0: an optional body,
    :func:`pinsusp.corner.hardpoint_file.optional_bodies`).
    """
    bushed = {b.mount for b in out}
    for b in out:
        parent = joints[b.mount].parts[0]
        if parent == topo.parts[0].name or topo.part(parent).bodies:
            continue
        given = rd._get(rd.doc, f"bodies.{parent}.mass")
        if isinstance(given, (int, float)) and not isinstance(given, bool) and given > 0:
            continue  # a part with a mass of its own (hardpoint_file validates it)
        into = next((j for j in topo.joints if j.parts[1] == parent), None)
        if into is not None and into.mount in bushed:
            other = next(x.name for x in out if x.mount == into.mount)
            raise rd.fail(
                f"bushings.{b.name}",
                f"cannot be given with bushings.{other}: the {parent} between them has no "
                "mass, so it would keep a motion without inertia (a singular mass matrix); "
                "give one of the two"
                + (f", or bodies.{parent}.mass > 0 kg" if any(
                    j.type == "slider" and j.parts[1] == parent for j in topo.joints) else ""),
            )  # fmt: skip


def read_bushings(rd, kind: str, iso: dict, origin: np.ndarray, axes0: dict) -> tuple:
    """The bushings of a hardpoint document (empty without a ``[bushings]`` table).

    Which names a kind takes and the joint each frees come from its description
    (:attr:`Topology.bushing_mounts`, :attr:`Joint.mount`); the joint's type says
    how the bushing is read (hinge, ball, universal, slider: the module docstring).

    Args:
        rd: the document reader (:class:`pinsusp.corner.hardpoint_reader.Reader`).
        kind: the suspension kind.
        iso: the ``[hardpoints]`` table as ISO vectors (m), including the
            bushing hardpoints the file gives.
        origin: the model origin (ISO, m).
        axes0: joint axes in {0} (``SuspensionGeometry.axes`` keys).

    Returns:
        A tuple of :class:`~pinsusp.corner.geometry.Bushing`.

    Raises:
        ModelFileError: a bushing on a joint that cannot take one, a negative,
            missing or non-finite stiffness, a missing partner or hardpoint.
    """
    table = rd.table("bushings", required=False)
    topo = topology(kind)
    allowed = dict(topo.bushing_mounts)
    joints = _mount_joints(topo)
    for name in table:
        if name not in allowed:
            where = (
                f"bushable here: {', '.join(allowed)}"
                if allowed
                else f"a {kind} has no bushable mount: its description gives no joint a mount"
            )
            raise rd.fail(f"bushings.{name}", f"cannot take a bushing: {_why_not(topo, name)} "
                          f"({where})")  # fmt: skip
    for hp_key in topo.bushing_points:
        if hp_key in iso and hp_key not in table:
            raise rd.fail(f"hardpoints.{hp_key}", f"given without bushings.{hp_key}")
    groups: dict[str, list[str]] = {}
    for name, mount in topo.bushing_mounts:
        groups.setdefault(mount, []).append(name)
    for names in groups.values():  # a hinge's bushings come together (two on its axis)
        given = [n for n in names if n in table]
        if given and len(given) < len(names):
            miss = next(n for n in names if n not in table)
            raise rd.fail(f"bushings.{miss}", f"missing: bushings.{given[0]} needs its partner")
    out = [_one(rd, topo, joints[allowed[n]], n, iso, origin, axes0) for n in table]
    _no_massless_node(rd, topo, joints, out)
    for names in groups.values():
        pts = [(b.name, np.array(b.point)) for b in out if b.name in names]
        for i in range(1, len(pts)):
            if np.linalg.norm(pts[i][1] - pts[0][1]) < 1e-3:
                raise rd.fail(f"hardpoints.{pts[i][0]}",
                              f"must be at least 1 mm from hardpoints.{pts[0][0]}")  # fmt: skip
    return tuple(out)
