"""One description and one geometry for an axle: two corners and one rack (docs/axle.md).

:func:`compose` joins the left corner's topology description and the right's
(the left's, mirrored) into one :class:`~pinsusp.corner.topologies.description.Topology`
that the corner's own builder (:func:`pinsusp.model.urdf.urdf_tree`) turns into
one open tree: every part, hardpoint, joint, coordinate, frame and visual of a
side gets the prefix ``left_`` or ``right_``; the chassis is shared; with a rack,
the rack part (the child of the corner's ``slider`` joint) is shared: one slider
joint (the left's, keeping its names: joint ``rack``, coordinate ``rack_s``) and
both tie rods' inner joints on that one body.  :func:`combine_geometry` makes the
matching :class:`~pinsusp.corner.geometry.SuspensionGeometry`: the right corner's
points, axes and bodies mirrored in the centreline plane X0 = c (ISO y = c), the
rack's sliding direction the axle's rack line.

A mirror is improper: a mirrored revolute axis turns the other way for the same
coordinate, so the right side's joint coordinates are not the left's, but every
position (and so every loop equation and every metric) is the mirror image.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pinsusp.corner.geometry import Body, Bushing, SuspensionGeometry
from pinsusp.corner.topologies import topology
from pinsusp.corner.topologies.description import (
    Axis,
    Frame,
    Hardpoint,
    Joint,
    Part,
    Topology,
    Visual,
)
from pinsusp.errors import InputError, ModelFileError
from pinsusp.model.tree import spanning_tree

__all__ = [
    "BAR_AXIS",
    "SIDES",
    "add_anti_roll_bar",
    "bar_names",
    "combine_bodies",
    "combine_geometry",
    "compose",
    "mirror_vector",
    "rack_part",
    "slider_joint",
]

#: The two sides, in the order every per-side tuple uses.
SIDES = ("left", "right")

#: The shared part names (never prefixed).
_CHASSIS = "chassis"


def slider_joint(topo: Topology) -> Joint | None:
    """The corner's rack joint (its ``slider``), or ``None``: no rack."""
    return next((j for j in topo.joints if j.type == "slider"), None)


def rack_part(topo: Topology) -> str | None:
    """The part the rack joint moves (the rack), or ``None``."""
    j = slider_joint(topo)
    return None if j is None else j.parts[1]


def mirror_vector(v) -> np.ndarray:
    """A {0} direction mirrored in an x-z plane of ISO (X0 = ISO y negated)."""
    out = np.array(v, dtype=float)
    out[0] = -out[0]
    return out


class _Prefix:
    """Renames one side's names: ``left_`` / ``right_`` before everything not shared."""

    def __init__(self, side: str, topo: Topology, spring: dict[str, tuple[float, float]]):
        self.side, self.topo = side, topo
        self.shared = {_CHASSIS, rack_part(topo)} - {None}
        self.spring = spring  # line visual "spring" -> (l7, spring length) of this side

    def n(self, name: str | None) -> str | None:
        return None if name is None else f"{self.side}_{name}"

    def part_name(self, name: str) -> str:
        return name if name in self.shared else f"{self.side}_{name}"

    def axis(self, a: Axis | None) -> Axis | None:
        if a is None:
            return None
        return Axis(
            vector=a.vector,
            key=self.n(a.key),
            through=None if a.through is None else (self.n(a.through[0]), self.n(a.through[1])),
        )

    def visual(self, v: Visual) -> Visual:
        if v.shape == "line" and v.axis == "spring":
            l7, length = self.spring["spring"]

            def metres(c):
                return (c[0] + c[1] * l7 + c[2] * length, 0.0, 0.0)

            return replace(
                v, name=self.n(v.name), points=tuple(self.n(p) for p in v.points),
                axis=self.n("spring"), start=metres(v.start), end=metres(v.end),
            )  # fmt: skip
        return replace(
            v,
            name=self.n(v.name),
            points=tuple(self.n(p) for p in v.points),
            axis=self.n(v.axis) if v.axis else "",
        )

    def frame(self, f: Frame) -> Frame:
        return Frame(self.n(f.name), self.n(f.point), tuple(self.visual(v) for v in f.visuals))

    def joint(self, j: Joint) -> Joint:
        changes = dict(
            name=self.n(j.name),
            parts=(self.part_name(j.parts[0]), self.part_name(j.parts[1])),
            point=self.n(j.point),
            axis=self.axis(j.axis),
            toward=self.n(j.toward),
            coordinates=tuple(self.n(c) for c in j.coordinates),
            axes=tuple(self.n(a) for a in j.axes),
            mount=self.n(j.mount) if j.mount else "",  # a bushed corner's chains, per side
        )
        if getattr(j, "second", None) is not None:
            changes["second"] = self.axis(j.second)
        return replace(j, **changes)


def _shared_rack(joints: dict[str, Joint]) -> Joint:
    """The left corner's slider joint under its own names, on the left's point."""
    j = joints["left"]
    return replace(j, point=f"left_{j.point}", mount="")


def compose(
    topos: tuple[Topology, Topology],
    springs: tuple[dict, dict],
    name: str,
) -> Topology:
    """The axle's description: both corners' parts and joints, one chassis, one rack.

    Args:
        topos: the (left, right) corners' descriptions (the right's as a left-hand
            corner; its geometry is mirrored by :func:`combine_geometry`).
        springs: per side ``{"spring": (l7, spring length)}`` (m): the drawn spring
            visuals become lines along the axis ``<side>_spring`` in metres.
        name: the axle description's name.

    Raises:
        InputError: one corner has a rack and the other has none.
    """
    racks = [slider_joint(t) for t in topos]
    if (racks[0] is None) != (racks[1] is None):
        raise InputError(
            "axle: one corner has a rack (a slider joint) and the other has none; "
            "both steer or neither does"
        )
    px = [_Prefix(s, t, sp) for s, t, sp in zip(SIDES, topos, springs, strict=True)]
    chassis_frames: list[Frame] = []
    chassis_visuals: list[Visual] = []
    parts: list[Part] = []
    rack_frames: list[Frame] = []
    rack_at = []
    for p, topo in zip(px, topos, strict=True):
        rack = rack_part(topo)
        for part in topo.parts:
            frames = tuple(p.frame(f) for f in part.frames)
            if part.name == _CHASSIS:
                chassis_frames += frames
                chassis_visuals += [p.visual(v) for v in part.visuals]
            elif part.name == rack:
                rack_frames += frames
                rack_at.append(p.n(slider_joint(topo).point))
                if p.side == "left":
                    parts.append(part)  # replaced below, once both sides' frames are known
            else:
                parts.append(
                    replace(
                        part,
                        name=p.n(part.name),
                        bodies=tuple(p.n(b) for b in part.bodies),
                        origin=p.n(part.origin) if part.origin else "",
                        frames=frames,
                        visuals=tuple(p.visual(v) for v in part.visuals),
                    )
                )
    hardpoints = []
    joints: list[Joint] = []
    for p, topo in zip(px, topos, strict=True):
        for h in topo.hardpoints:
            hardpoints.append(
                replace(h, name=p.n(h.name), owner=p.part_name(h.owner), symbol=p.n(h.symbol))
            )
        for j in topo.joints:
            if j.type == "slider":
                if p.side == "left":
                    joints.append(_shared_rack({"left": j}))
                continue
            joints.append(p.joint(j))
    if racks[0] is not None:
        rack_name = rack_part(topos[0])
        symbols = [_symbol(topos[i], racks[i].point, SIDES[i]) for i in range(2)]
        left_rack = next(q for q in parts if q.name == rack_name)
        shared = Part(
            rack_name, (), "the steering rack: one body carrying both tie rods' inner joints",
            origin=f"left_{left_rack.origin}" if left_rack.origin else "",
            frames=tuple(rack_frames),
            visuals=(Visual("rack", "segment", tuple(symbols), "rack", 0.018),),
        )  # fmt: skip
        parts[parts.index(left_rack)] = shared
    parts.insert(0, Part(_CHASSIS, (), "the car body", frames=tuple(chassis_frames),
                         visuals=tuple(chassis_visuals)))  # fmt: skip
    order = ()
    if topos[0].tree_order or topos[1].tree_order:
        order = tuple(_tree_order(topos[0], "left", racks[0])) + tuple(
            _tree_order(topos[1], "right", racks[1], drop_rack=True)
        )
    return Topology(
        name=name,
        parts=tuple(parts),
        hardpoints=tuple(hardpoints),
        joints=tuple(joints),
        wheel_carrier=f"left_{topos[0].wheel_carrier}",
        geometry_points=tuple(
            f"{s}_{n}" for s, t in zip(SIDES, topos, strict=True) for n in t.geometry_points
        ),
        body_names=tuple(
            f"{s}_{n}" for s, t in zip(SIDES, topos, strict=True) for n in t.body_names
        ),
        tree_order=order,
    )


def _symbol(topo: Topology, hardpoint: str, side: str) -> str:
    return f"{side}_{topo.hardpoint_keys()[hardpoint]}"


def _tree_order(topo: Topology, side: str, rack: Joint | None, *, drop_rack: bool = False):
    """A side's tree-order hint under the axle's names (the shared rack once, the left's).

    A corner without the hint gets its depth-first order (:mod:`pinsusp.model.tree`).
    """
    names = topo.tree_order or tuple(j.name for j in spanning_tree(topo).joints)
    for n in names:
        if rack is not None and n == rack.name:
            if not drop_rack:
                yield n
            continue
        yield f"{side}_{n}"


def _mirror_body(b: Body, c: float) -> Body:
    m = np.diag([-1.0, 1.0, 1.0])
    com = np.array(b.com, dtype=float)
    com[0] = 2.0 * c - com[0]
    inertia = m @ np.array(b.inertia, dtype=float) @ m
    return Body(b.mass, tuple(com), tuple(tuple(r) for r in inertia))


def combine_bodies(bodies: list[Body]) -> Body:
    """One rigid body of several: masses summed, mass-weighted centre, parallel-axis inertia.

    I = sum_i [I_i + m_i (|d_i|^2 E - d_i d_i^T)], d_i = c_i - c the offset of body i's centre
    from the combined one; a total mass of 0 puts the centre at the centres' mean.

    Args:
        bodies: the bodies, in one frame ({0}).
    """
    mass = sum(float(b.mass) for b in bodies)
    coms = np.array([b.com for b in bodies], dtype=float)
    weights = np.array([b.mass for b in bodies], dtype=float)
    com = weights @ coms / mass if mass > 0.0 else coms.mean(axis=0)
    inertia = np.zeros((3, 3))
    for b, c in zip(bodies, coms, strict=True):
        d = c - com
        inertia += np.array(b.inertia, dtype=float) + b.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Body(
        mass, tuple(float(x) for x in com), tuple(tuple(float(x) for x in r) for r in inertia)
    )


def combine_geometry(
    left: SuspensionGeometry,
    right: SuspensionGeometry,
    *,
    right_offset: np.ndarray,
    centre: float,
    rack_direction: np.ndarray | None,
    rack_axis_key: str | None,
    springs: tuple[dict, dict],
    kind: str,
) -> SuspensionGeometry:
    """The axle's geometry in the left corner's {0} (origin at its o1).

    With a rack, the corners' rack bodies (each corner's share, ``[bodies.rack]``; the
    right's mirrored) are the shared rack's one body (:func:`combine_bodies`): it only
    translates along the rack line, so the mass matrix's rack entry grows by their sum.

    Args:
        left: the left corner's geometry.
        right: the right corner's geometry as a left-hand corner (the left's for a
            mirrored axle), in its own {0}.
        right_offset: the right file's {0} origin in the left's {0} (m; zero when mirrored).
        centre: the centreline plane's X0 in the left's {0} (m).
        rack_direction: the rack's unit sliding direction in {0}, or ``None``: no rack.
        rack_axis_key: the geometry axis key of the corner's rack joint (``rack``).
        springs: per side, the spring line's unit vector under key ``axis`` ({0}).
        kind: the axle description's name.
    """

    def mirror_point(p) -> tuple[float, float, float]:
        q = np.array(p, dtype=float) + right_offset
        q[0] = 2.0 * centre - q[0]
        return tuple(float(x) for x in q)

    hp = {f"left_{k}": tuple(v) for k, v in left.hardpoints.items()}
    hp.update({f"right_{k}": mirror_point(v) for k, v in right.hardpoints.items()})
    hp["wheel_centre"] = tuple(left.hardpoints["wheel_centre"])  # the builder's wheel link
    axes = {f"left_{k}": tuple(v) for k, v in left.axes.items()}
    axes.update({f"right_{k}": tuple(mirror_vector(v)) for k, v in right.axes.items()})
    for side, sp in zip(SIDES, springs, strict=True):
        if "axis" in sp:
            axes[f"{side}_spring"] = tuple(sp["axis"])
    if rack_direction is not None:
        axes[rack_axis_key] = tuple(float(x) for x in rack_direction)
    bodies = {f"left_{k}": b for k, b in left.bodies.items()}
    bodies.update(
        {f"right_{k}": _mirror_body(replace(b, com=tuple(np.array(b.com) + right_offset)), centre)
         for k, b in right.bodies.items()}
    )  # fmt: skip
    bodies["wheel"] = left.bodies["wheel"]
    rack = rack_part(topology(left.kind)) if rack_direction is not None else None
    if rack is not None:  # the corners' rack shares ([bodies.rack]) on the one shared rack
        shares = [bodies.pop(f"{s}_{rack}") for s in SIDES if f"{s}_{rack}" in bodies]
        if shares:
            bodies[rack] = combine_bodies(shares)
    return SuspensionGeometry(
        kind=kind,
        hardpoints=hp,
        axes=axes,
        bodies=bodies,
        forces=left.forces,
        p8_reference=left.p8_reference,
        rack_axis=(0.0, 0.0, 0.0) if rack_direction is None else tuple(rack_direction),
        wheel_axis=left.wheel_axis,
        wheel_width=left.wheel_width,
        wheel_radius=left.wheel_radius,
        bushings=_bushings(left, "left", lambda p: p, lambda v: v)
        + _bushings(right, "right", mirror_point, mirror_vector),
        extras={
            "centreline_x0": centre,
            # per side, each corner line element's two points in the axle's {0}, mapped as
            # the hardpoints are (the four-post's dampers on their own lines)
            "line_points": {
                "left": _line_points(left, lambda p: p),
                "right": _line_points(right, mirror_point),
            },
            # per side, the coil spring's own line ([spring] top/bottom): (parts, points)
            # mapped likewise, or None (the spring is on the strut's or leg's slide)
            "spring_line_points": {
                "left": _spring_line_points(left, lambda p: p),
                "right": _spring_line_points(right, mirror_point),
            },
        },
    )


def _line_points(g: SuspensionGeometry, to_axle) -> tuple:
    """The two points of each of ``g``'s line elements, through ``to_axle`` (axle {0}, m)."""
    lines = g.extras.get("line_elements", ())
    return tuple(tuple(np.array(to_axle(p), dtype=float) for p in ln.points) for ln in lines)


def _bushings(g: SuspensionGeometry, side: str, point, vector) -> tuple[Bushing, ...]:
    """A side's bushings under its mount names, points and axes mapped as its hardpoints.

    A rack mounting (the slider's bushing) is left out: the axle's one rack is held at s.
    """
    sliders = {j.mount for j in topology(g.kind).joints if j.type == "slider" and j.mount}
    return tuple(
        replace(
            b,
            name=f"{side}_{b.name}",
            mount=f"{side}_{b.mount}",
            point=tuple(float(x) for x in point(b.point)),
            axes=tuple(tuple(float(x) for x in vector(a)) for a in b.axes),
        )
        for b in g.bushings
        if b.mount not in sliders
    )


def _spring_line_points(g: SuspensionGeometry, to_axle) -> tuple | None:
    """(parts, (top, bottom)) of ``g``'s spring on its own line, points through ``to_axle``."""
    line = g.extras.get("spring_line")
    if line is None:
        return None
    return tuple(line.parts), tuple(np.array(to_axle(p), dtype=float) for p in line.points)


# --- the anti-roll bar (docs/axle.md, "The anti-roll bar") ---------------------------------

#: The geometry axis of both bar halves' revolutes: the bar's axis, from the right mount to the
#: left one (so one twist sign for both halves).
BAR_AXIS = "anti_roll_bar"


def bar_names(side: str) -> dict[str, str]:
    """The names of one side's bar parts, joints, coordinates and points in the axle model."""
    return {
        "half": f"{side}_anti_roll_bar",
        "link": f"{side}_drop_link",
        "pivot": f"{side}_anti_roll_bar_pivot",
        "top": f"{side}_drop_link_top",
        "lower": f"{side}_drop_link_lower",
        "theta": f"{side}_anti_roll_bar_theta",
        "mount": f"{side}_arb_mount",
        "arm_end": f"{side}_arb_arm_end",
        "link_end": f"{side}_arb_link_end",
    }


def _bar_fail(path: str, key: str, problem: str) -> ModelFileError:
    return ModelFileError(f"{path}: anti_roll_bar.{key}: {problem}")


def _bar_side(side: str, attach: str, centre_point: str) -> tuple[list, list, list, Frame]:
    """One side's bar half and drop link: parts, joints, hardpoints and the chassis mount frame."""
    n = bar_names(side)
    key = {k: f"{side}_anti_roll_bar.{k}" for k in ("mount", "arm_end", "link_end")}
    parts = [
        Part(
            n["half"], (), f"the {side} half of the anti-roll bar and its arm",
            frames=(Frame(n["arm_end"], n["arm_end"]),),
            visuals=(
                Visual(n["half"], "segment", (n["mount"], n["arm_end"]), "strut_rod", 0.011),
                Visual(f"{n['half']}_tube", "segment", (n["mount"], centre_point), "strut_rod",
                       0.011),
            ),
        ),
        Part(
            n["link"], (n["link"],), f"the {side} drop link",
            frames=(Frame(n["link_end"], n["link_end"],
                          (Visual(f"{n['link_end']}_ball", "ball", (n["link_end"],),
                                  radius=0.014),)),),
            visuals=(Visual(n["link"], "segment", (n["arm_end"], n["link_end"]), "tie_rod",
                            0.008),),
        ),
    ]  # fmt: skip
    joints = [
        Joint(
            n["pivot"], "hinge", ("chassis", n["half"]), key["mount"], Axis(key=BAR_AXIS),
            coordinates=(n["theta"],), axes=(BAR_AXIS,),
        ),
        Joint(
            n["top"], "universal", (n["half"], n["link"]), key["arm_end"], Axis(key=BAR_AXIS),
            toward=key["link_end"],
            coordinates=(f"{n['link']}_a", f"{n['link']}_b"),
            axes=(f"{n['link']}_1", f"{n['link']}_2"),
        ),
        Joint(n["lower"], "ball", (attach, n["link"]), key["link_end"], cut=True),
    ]  # fmt: skip
    hardpoints = [
        Hardpoint(key["mount"], "chassis", f"the {side} bar bushing, on the bar's axis",
                  n["mount"]),
        Hardpoint(key["arm_end"], n["half"], f"the {side} bar arm's end (drop link, universal)",
                  n["arm_end"]),
        Hardpoint(key["link_end"], attach, f"the {side} drop link's ball joint", n["link_end"]),
    ]  # fmt: skip
    mount = Frame(n["mount"], n["mount"], (Visual(f"{n['mount']}_mount", "ball", (n["mount"],),
                                                   "mount", 0.02),))  # fmt: skip
    return parts, joints, hardpoints, mount


def _bar_points(bar, origin_iso, centre: float, path: str) -> dict[str, np.ndarray]:
    """The bar's points in the left {0} (m), both sides; refuses mounts on the centreline.

    The right side's are the mirror images of its file points (``right_<point>``, else the
    left's: :meth:`~pinsusp.axle.file.AntiRollBarFile.side_point`).
    """
    from pinsusp.corner.hardpoint_reader import COINCIDENT, to0

    out = {}
    for side in SIDES:
        n = bar_names(side)
        for k in ("mount", "arm_end", "link_end"):
            q = to0(np.array(bar.side_point(side, k)) - origin_iso)
            if side == "right":
                q[0] = 2.0 * centre - q[0]
            out[n[k]] = q
    for side, key in (("left", "mount"), ("right", "right_mount" if bar.right else "mount")):
        gap = float(out[bar_names(side)["mount"]][0] - centre)
        if side == "right":
            gap = -gap
        if not gap * 2.0 >= COINCIDENT:
            what = (
                "lies on the centreline: the bar's two mounts coincide"
                if abs(2 * gap) < COINCIDENT
                else "lies right of the centreline (the left mount must be on the left)"
                if side == "left"
                else "lies right of the centreline (right_mount is written as its mirror "
                "image: on the left)"
            )
            raise _bar_fail(path, key, f"{what} (y = {gap:+.6g} m from the centreline)")
    _check_arms(out, path, bool(bar.right))
    return out


def _check_arms(pts: dict[str, np.ndarray], path: str, asymmetric: bool) -> None:
    """Each arm's end must lie off the bar's axis (the line through the two mounts)."""
    from pinsusp.corner.hardpoint_reader import COINCIDENT

    a, b = (pts[bar_names(s)["mount"]] for s in SIDES)
    u = (a - b) / np.linalg.norm(a - b)
    for side in SIDES:
        arm = pts[bar_names(side)["arm_end"]] - a
        radius = float(np.linalg.norm(arm - (arm @ u) * u))
        if not radius >= COINCIDENT:
            key = "right_arm_end" if side == "right" and asymmetric else "arm_end"
            raise _bar_fail(path, key, f"lies on the bar's axis (the line through the two "
                                       f"mounts; arm radius {radius:.3g} m)")  # fmt: skip


def _drop_link_body(mass: float, a: np.ndarray, b: np.ndarray) -> Body:
    """A slender rod from ``a`` to ``b`` ({0}): m L^2/12 about every axis normal to it."""
    d = b - a
    length = float(np.linalg.norm(d))
    u = d / length
    inertia = mass * length**2 / 12.0 * (np.eye(3) - np.outer(u, u))
    return Body(
        float(mass), tuple(0.5 * (a + b)), tuple(tuple(float(x) for x in r) for r in inertia)
    )


def add_anti_roll_bar(
    topo: Topology,
    geom: SuspensionGeometry,
    bar,
    corners: tuple[Topology, Topology],
    *,
    origin_iso: np.ndarray,
    centre: float,
    path: str,
) -> tuple[Topology, SuspensionGeometry]:
    """The axle's description and geometry with the anti-roll bar's parts, joints and points.

    Per side: the bar half (a hinge on the chassis about the bar's axis through its
    mount, carrying its arm), the drop link (a universal joint at the arm's end, first
    axis the bar's, then perpendicular to it and to the link; mass ``drop_link_mass``, a
    slender rod) and a ball joint at ``link_end`` on the corner part ``attach``, hinted
    cut (a loop closure).  Nothing here depends on the corner's kind: ``attach`` is
    looked up in the corner's description.

    Args:
        topo: the composed axle description (:func:`compose`).
        geom: its geometry (:func:`combine_geometry`).
        bar: the file's :class:`~pinsusp.axle.file.AntiRollBarFile`.
        corners: the (left, right) corners' descriptions.
        origin_iso: the left corner file's origin (its ``o1``) in the file's ISO frame (m).
        centre: the centreline plane's X0 in the left {0} (m).
        path: the axle file (for messages).

    Raises:
        ModelFileError: ``attach`` is no (unshared) part of a corner, a mount on or right
            of the centreline, a drop link along the bar's axis (one line naming the key).
    """
    for corner in corners:
        names = [p.name for p in corner.parts if p.name not in {_CHASSIS, rack_part(corner)}]
        if bar.attach not in names:
            raise _bar_fail(
                path, "attach",
                f"{bar.attach!r} is no part of the {corner.name} corner a drop link can be on "
                f"(parts: {', '.join(names)})",
            )  # fmt: skip
    pts = _bar_points(bar, origin_iso, centre, path)
    u = pts["left_arb_mount"] - pts["right_arb_mount"]
    u = u / np.linalg.norm(u)
    hp = dict(geom.hardpoints)
    hp.update({k: tuple(float(x) for x in v) for k, v in pts.items()})
    hp["arb_centre"] = tuple(0.5 * (pts["left_arb_mount"] + pts["right_arb_mount"]))
    axes = dict(geom.axes)
    axes[BAR_AXIS] = tuple(float(x) for x in u)
    bodies = dict(geom.bodies)
    parts, joints, hardpoints, frames = [], [], [], []
    for side in SIDES:
        n = bar_names(side)
        d = pts[n["link_end"]] - pts[n["arm_end"]]
        cross = np.cross(d / np.linalg.norm(d), u)
        if not np.linalg.norm(cross) > 1e-6:
            raise _bar_fail(path, "link_end", "the drop link runs along the bar's axis")
        axes[f"{n['link']}_1"] = tuple(float(x) for x in u)
        axes[f"{n['link']}_2"] = tuple(float(x) for x in cross / np.linalg.norm(cross))
        bodies[n["link"]] = _drop_link_body(bar.drop_link_mass, pts[n["arm_end"]],
                                            pts[n["link_end"]])  # fmt: skip
        p, j, h, f = _bar_side(side, f"{side}_{bar.attach}", "arb_centre")
        parts += p
        joints += j
        hardpoints += h
        frames.append(f)
    chassis = topo.parts[0]
    chassis = replace(chassis, frames=chassis.frames + tuple(frames))
    order = topo.tree_order
    if order:
        order = order + tuple(j.name for j in joints if not j.cut)
    new_topo = replace(
        topo,
        parts=(chassis, *topo.parts[1:], *parts),
        hardpoints=topo.hardpoints + tuple(hardpoints),
        joints=topo.joints + tuple(joints),
        geometry_points=topo.geometry_points
        + tuple(bar_names(s)[k] for s in SIDES for k in ("mount", "arm_end", "link_end")),
        body_names=topo.body_names + tuple(bar_names(s)["link"] for s in SIDES),
        tree_order=order,
    )
    return new_topo, replace(geom, hardpoints=hp, axes=axes, bodies=bodies)
