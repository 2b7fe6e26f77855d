"""The axle's Pitman-arm-and-idler steering linkage (docs/axle.md, "Pitman arm and idler").

The classic parallelogram steering of a beam-less front axle, composed into the axle's
description and geometry (:func:`add_pitman_idler`) in place of each corner's own steering
part (the shared rack, or each Pitman corner's arm):

- the Pitman arm: a ``driven_hinge`` on the chassis about ``pitman`` through
  ``pitman_pivot`` (the steering box's output shaft, left side); its angle ``pitman_theta``
  (rad, 0 at the design pose) is the axle's steering coordinate;
- the idler arm: a free hinge on the chassis about ``idler`` through ``idler_pivot``
  (the right side; by default the Pitman arm's mirror image);
- the centre link: a universal joint at the Pitman arm's end (first axis the Pitman
  shaft's, the second normal to it and to the link) and a ball joint at the idler arm's
  end, hinted cut.  A link with two balls would spin freely about the line through them,
  and the tie rods' points on it lie off that line: the spin would steer.  The universal
  takes that spin away (the centre link turns with the Pitman arm about the link's own
  line), so the linkage keeps one degree of freedom: 1 + 2 + 1 coordinates, 3 cut rows;
- each corner's tie rod keeps its universal joint at its ``tie_rod_inner`` point, now on
  the centre link (so the tie rods keep the corner's lengths); the frames the corners'
  steering parts carried (the tie-rod inner points) move onto the centre link.

Nothing here branches on a corner's kind: the steering part is the child of the corner
description's driven steering joint (a ``slider`` or ``driven_hinge``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pinsusp.axle.compose import SIDES, mirror_vector
from pinsusp.corner.geometry import Body, SuspensionGeometry
from pinsusp.corner.hardpoint_reader import COINCIDENT, to0
from pinsusp.corner.topologies.blocks import ball_frame, hinge_frame
from pinsusp.corner.topologies.description import Axis, Hardpoint, Joint, Part, Topology, Visual
from pinsusp.errors import ModelFileError

__all__ = ["PITMAN_RANGE", "REACH_SAMPLES", "add_pitman_idler", "circle_reach"]

#: The steering test's default Pitman arm range (rad), as the Pitman corner's.
PITMAN_RANGE = (-0.35, 0.35)

#: Pitman arm angles over :data:`PITMAN_RANGE` at which the idler arm's reach is checked.
REACH_SAMPLES = 141

_NAMES = {
    "pitman": "pitman", "idler": "idler", "theta": "pitman_theta", "idler_theta": "idler_theta",
    "pitman_arm": "pitman_arm", "idler_arm": "idler_arm", "link": "centre_link",
    "link_pitman": "centre_link_pitman", "link_idler": "centre_link_idler",
}  # fmt: skip


#: The linkage's geometry points (m, the left {0}).
_POINTS = ("pitman_pivot", "pitman_arm_end", "idler_pivot", "idler_arm_end")


def _fail(path: str, key: str, problem: str) -> ModelFileError:
    return ModelFileError(f"{path}: steering.{key}: {problem}")


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``v`` turned by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle), np.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * (axis @ v) * (1.0 - c)


def circle_reach(centre, axis, end, target, length: float) -> float:
    """How far a link of ``length`` from ``target`` misses the circle ``end`` sweeps (m).

    The circle is ``end`` turned about the unit ``axis`` through ``centre``; the distance
    from ``target`` to its points ranges over [d_min, d_max]; returns
    max(d_min - length, length - d_max, 0): 0 when the link reaches.
    """
    n = np.asarray(axis, dtype=float)
    r_vec = np.asarray(end, dtype=float) - centre
    r_vec = r_vec - (r_vec @ n) * n
    r = float(np.linalg.norm(r_vec))
    c = np.asarray(centre, dtype=float) + (np.asarray(end, dtype=float) - centre) @ n * n
    w = c - np.asarray(target, dtype=float)
    w_in = w - (w @ n) * n
    base = float(w @ w) + r * r
    d_min = np.sqrt(max(base - 2.0 * r * float(np.linalg.norm(w_in)), 0.0))
    d_max = np.sqrt(base + 2.0 * r * float(np.linalg.norm(w_in)))
    return float(max(d_min - length, length - d_max, 0.0))


def _steering_part(corner: Topology) -> tuple[Joint, str]:
    j = corner.steering_joint
    return j, j.parts[1]


def _defaults(corner: Topology, g: SuspensionGeometry) -> dict:
    """The corner's Pitman shaft, axis and arm end ({0}) when it is steered by a hinge."""
    j, part = _steering_part(corner)
    if j.type != "driven_hinge":
        return {}
    keys = corner.hardpoint_keys()
    ends = [jj.point for jj in corner.joints if jj.parts[0] == part and jj is not j]
    out = {"pitman_pivot": g.point(keys[j.point]), "pitman_axis": np.array(g.axes[j.axes[0]])}
    if ends:
        out["pitman_arm_end"] = g.point(keys[ends[0]])
    return out


def _points(link, corner, g, origin_iso, centre, path) -> dict[str, np.ndarray]:
    """The linkage's points and axes in the left {0} (m; the idler's mirrored)."""
    dflt = _defaults(corner, g)
    out = {}
    for key in ("pivot", "axis", "arm_end"):
        given = link.pitman(key)
        if given is None and f"pitman_{key}" not in dflt:
            raise _fail(path, f"pitman_{key}", "missing (the corner has no Pitman arm to "
                                                "take it from)")  # fmt: skip
        if given is None:
            left = dflt[f"pitman_{key}"]
        else:
            left = to0(np.array(given)) if key == "axis" else to0(np.array(given) - origin_iso)
        ig = link.idler(key)
        if ig is None:
            right = left.copy()
        else:
            right = to0(np.array(ig)) if key == "axis" else to0(np.array(ig) - origin_iso)
        if key == "axis":
            left, right = left / np.linalg.norm(left), right / np.linalg.norm(right)
            right = mirror_vector(right)
        else:
            right = right.copy()
            right[0] = 2.0 * centre - right[0]
        out[f"pitman_{key}"], out[f"idler_{key}"] = left, right
    for side in ("pitman", "idler"):
        arm = out[f"{side}_arm_end"] - out[f"{side}_pivot"]
        n = out[f"{side}_axis"]
        radius = float(np.linalg.norm(arm - (arm @ n) * n))
        if not radius >= COINCIDENT:
            raise _fail(
                path,
                f"{side}_arm_end",
                f"lies on the {side} hinge axis: no arm (radius {radius:.3g} m)",
            )
    span = float(np.linalg.norm(out["idler_arm_end"] - out["pitman_arm_end"]))
    if not span >= COINCIDENT:
        raise _fail(path, "idler_arm_end", f"coincides with pitman_arm_end (a centre link of "
                                           f"length {span:.3g} m)")  # fmt: skip
    return out


def _check_reach(pts: dict, path: str) -> None:
    """The idler arm must reach the centre link at every Pitman angle of :data:`PITMAN_RANGE`."""
    length = float(np.linalg.norm(pts["idler_arm_end"] - pts["pitman_arm_end"]))
    for theta in np.linspace(*PITMAN_RANGE, REACH_SAMPLES):
        end = pts["pitman_pivot"] + _rotate(
            pts["pitman_arm_end"] - pts["pitman_pivot"], pts["pitman_axis"], float(theta)
        )
        gap = circle_reach(pts["idler_pivot"], pts["idler_axis"], pts["idler_arm_end"], end,
                           length)  # fmt: skip
        if gap > 1e-9:
            raise _fail(
                path, "idler_arm_end",
                f"the idler arm cannot reach the centre link at Pitman angle {theta:+.4g} rad "
                f"(misses by {gap:.3g} m; the linkage must close over {PITMAN_RANGE[0]:g} to "
                f"{PITMAN_RANGE[1]:g} rad)",
            )  # fmt: skip


def _rod(mass: float, a: np.ndarray, b: np.ndarray) -> Body:
    """A slender rod from ``a`` to ``b`` ({0}): m L^2/12 about every axis normal to it."""
    d = b - a
    u = d / np.linalg.norm(d)
    inertia = mass * float(d @ d) / 12.0 * (np.eye(3) - np.outer(u, u))
    return Body(
        float(mass), tuple(0.5 * (a + b)), tuple(tuple(float(x) for x in r) for r in inertia)
    )


def _linkage_parts() -> tuple[list[Part], list[Joint], list[Hardpoint]]:
    n = _NAMES
    parts = [
        Part(n["pitman_arm"], (), "the steering box's Pitman arm (massless, as the rack)",
             frames=(ball_frame("pitman_arm_end", "pitman_arm_end", 0.022),),
             visuals=(Visual("pitman_arm", "segment", ("pitman_pivot", "pitman_arm_end"),
                             "steering_arm", 0.016),)),
        Part(n["idler_arm"], (), "the idler arm (massless)",
             frames=(ball_frame("idler_arm_end", "idler_arm_end", 0.022),),
             visuals=(Visual("idler_arm", "segment", ("idler_pivot", "idler_arm_end"),
                             "steering_arm", 0.016),)),
        Part(n["link"], (n["link"],), "the centre link: Pitman arm end to idler arm end, "
             "carrying both tie rods' inner joints",
             visuals=(Visual("centre_link", "segment", ("pitman_arm_end", "idler_arm_end"),
                             "rack", 0.016),)),
    ]  # fmt: skip
    joints = [
        Joint(n["pitman"], "driven_hinge", ("chassis", n["pitman_arm"]), "pitman_pivot",
              Axis(key="pitman"), coordinates=(n["theta"],), axes=("pitman",)),
        Joint(n["link_pitman"], "universal", (n["pitman_arm"], n["link"]), "pitman_arm_end",
              Axis(key="pitman"), toward="idler_arm_end",
              coordinates=("centre_link_a", "centre_link_b"),
              axes=("centre_link_1", "centre_link_2")),
        Joint(n["idler"], "hinge", ("chassis", n["idler_arm"]), "idler_pivot",
              Axis(key="idler"), coordinates=(n["idler_theta"],), axes=("idler",)),
        Joint(n["link_idler"], "ball", (n["idler_arm"], n["link"]), "idler_arm_end", cut=True),
    ]  # fmt: skip
    hardpoints = [
        Hardpoint("pitman_pivot", "chassis", "a point on the steering box's output shaft",
                  "pitman_pivot"),
        Hardpoint("pitman_arm_end", n["pitman_arm"], "the Pitman arm's end (centre link)",
                  "pitman_arm_end"),
        Hardpoint("idler_pivot", "chassis", "a point on the idler arm's hinge axis",
                  "idler_pivot"),
        Hardpoint("idler_arm_end", n["idler_arm"], "the idler arm's end (centre link ball)",
                  "idler_arm_end"),
    ]  # fmt: skip
    return parts, joints, hardpoints


def add_pitman_idler(
    topo: Topology,
    geom: SuspensionGeometry,
    link,
    corners: tuple[Topology, Topology],
    left: SuspensionGeometry,
    *,
    origin_iso: np.ndarray,
    centre: float,
    path: str,
) -> tuple[Topology, SuspensionGeometry]:
    """The axle's description and geometry with the corners' steering replaced by the linkage.

    Args:
        topo: the composed axle description (:func:`pinsusp.axle.compose.compose`).
        geom: its geometry (:func:`pinsusp.axle.compose.combine_geometry`).
        link: the file's :class:`~pinsusp.axle.file.PitmanIdlerFile`.
        corners: the (left, right) corners' descriptions.
        left: the left corner's own geometry (its Pitman arm gives the defaults).
        origin_iso: the left corner file's origin (its ``o1``) in the file's ISO frame (m).
        centre: the centreline plane's X0 in the left {0} (m).
        path: the axle file (for messages).

    Raises:
        ModelFileError: a corner without steering, a missing point the corner cannot give,
            an arm end on its hinge axis, a centre link of no length, or an idler arm that
            cannot reach the centre link over :data:`PITMAN_RANGE` (one line naming the key).
    """
    for c in corners:
        if c.steering_joint is None:
            raise _fail(path, "linkage", f"the {c.name} corner has no steering (no tie rod to "
                                         "hang on the centre link)")  # fmt: skip
    pts = _points(link, corners[0], left, origin_iso, centre, path)
    _check_reach(pts, path)
    gone_parts, gone_joints = set(), set()
    for side, c in zip(SIDES, corners, strict=True):
        j, part = _steering_part(c)
        gone_parts.add(part if j.type == "slider" else f"{side}_{part}")
        gone_joints.add(j.name if j.type == "slider" else f"{side}_{j.name}")
    new_parts, new_joints, new_hps = _linkage_parts()
    link_name = _NAMES["link"]

    def onto_link(name: str) -> str:
        return link_name if name in gone_parts else name

    joints = [
        replace(j, parts=(onto_link(j.parts[0]), onto_link(j.parts[1])))
        for j in topo.joints
        if j.name not in gone_joints
    ]
    hardpoints = [replace(h, owner=onto_link(h.owner)) for h in topo.hardpoints]
    parts = [p for p in topo.parts if p.name not in gone_parts]
    carried = tuple(f for p in topo.parts if p.name in gone_parts for f in p.frames)
    new_parts[-1] = replace(new_parts[-1], frames=(*new_parts[-1].frames, *carried))
    chassis = parts[0]
    hinges = (
        hinge_frame("pitman_pivot", "pitman", 0.03, 0.08),
        hinge_frame("idler_pivot", "idler", 0.03, 0.08),
    )
    chassis = replace(chassis, frames=(*chassis.frames, *hinges))
    order = topo.tree_order
    if order:
        tree = tuple(j.name for j in new_joints if not j.cut)
        at = min(i for i, n in enumerate(order) if n in gone_joints)
        rest = [n for n in order if n not in gone_joints]
        order = (*rest[:at], *tree, *rest[at:])
    new_topo = replace(
        topo,
        parts=(chassis, *parts[1:], *new_parts),
        hardpoints=(*hardpoints, *new_hps),
        joints=(*joints, *new_joints),
        geometry_points=(*topo.geometry_points, *_POINTS),
        body_names=(*topo.body_names, link_name),
        tree_order=order,
        steering_input="Pitman arm angle",
        steering_range=PITMAN_RANGE,
    )
    return new_topo, _geometry(geom, pts, link.centre_link_mass)


def _geometry(geom: SuspensionGeometry, pts: dict, mass: float) -> SuspensionGeometry:
    hp = dict(geom.hardpoints)
    for k in _POINTS:
        hp[k] = tuple(float(x) for x in pts[k])
    u = pts["pitman_axis"]
    d = pts["idler_arm_end"] - pts["pitman_arm_end"]
    second = np.cross(d / np.linalg.norm(d), u)
    if not np.linalg.norm(second) > 1e-6:
        raise ModelFileError(f"{geom.kind}: the centre link runs along the Pitman shaft")
    axes = dict(geom.axes)
    axes["pitman"] = tuple(float(x) for x in u)
    axes["idler"] = tuple(float(x) for x in pts["idler_axis"])
    axes["centre_link_1"] = tuple(float(x) for x in u)
    axes["centre_link_2"] = tuple(float(x) for x in second / np.linalg.norm(second))
    bodies = dict(geom.bodies)
    bodies[_NAMES["link"]] = _rod(mass, pts["pitman_arm_end"], pts["idler_arm_end"])
    return replace(geom, hardpoints=hp, axes=axes, bodies=bodies)
