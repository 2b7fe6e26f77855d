"""Load an axle: both corners and one rack in one Pinocchio model (docs/axle.md).

:func:`load_axle` reads the axle file (:mod:`pinsusp.axle.file`), loads each
corner as ``pinsusp`` loads a corner (:func:`pinsusp.model.suspension.load_hardpoint_file`:
the linkage must assemble), composes one description and one geometry
(:mod:`pinsusp.axle.compose`), builds the open tree with the corner's builder
(:func:`pinsusp.model.urdf.urdf_tree`), adds the right wheel (the builder draws
one wheel link, the wheel carrier's), parses it with Pinocchio and adds the
loop cuts of both sides (``CONTACT_3D``, as a corner's).

Frames: the world is the chassis' ISO 8855 frame with its origin at the left
corner's ``o1`` (the single corner's world), {0} its report frame; the
centreline plane is ISO y = :attr:`Axle.centreline_y`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinsusp.axle import bar as arb
from pinsusp.axle.bar_mounts import add_mount_chains, armature_cuts, locate_mounts
from pinsusp.axle.compose import (
    SIDES,
    add_anti_roll_bar,
    combine_geometry,
    compose,
    mirror_vector,
    rack_part,
    slider_joint,
)
from pinsusp.axle.corner_bushings import corner_bushings
from pinsusp.axle.file import AxleFile, read_axle_file
from pinsusp.axle.pitman_idler import add_pitman_idler
from pinsusp.corner.geometry import SuspensionGeometry, spring_mount_length
from pinsusp.corner.hardpoint_reader import to0
from pinsusp.corner.topologies import topology
from pinsusp.corner.topologies.description import Topology
from pinsusp.errors import ModelFileError
from pinsusp.model import massless
from pinsusp.model.bushings import BushingForces
from pinsusp.model.closed_loop import ClosedLoopModel, closed_loop_fields
from pinsusp.model.suspension import Suspension, load_hardpoint_file
from pinsusp.model.tree import spanning_tree
from pinsusp.model.urdf import urdf_tree
from pinsusp.model.visuals import Shape

__all__ = ["Axle", "Side", "load_axle"]


@dataclass(frozen=True, eq=False)
class Side:
    """One side of an axle.

    Attributes:
        name: ``left`` or ``right``.
        corner: the single corner as its file loads it (a left-hand corner: the
            right side is its mirror image).
        carrier: the wheel carrier's link name in the axle model.
        wheel_centre: the ``<side>_wheel_centre`` frame id (fixed in the carrier).
        p8: the ``<side>_p8`` frame id: its height above :attr:`p8_height` is the
            side's wheel travel y (as a corner's).
        p8_height: world z of the side's travel reference (m).
        spin_axis: the unit wheel spin axis (outboard) in the wheel-centre frame's axes.
        radius: wheel radius (m).
        outboard: +1 (left: +y outboard) or -1 (right).
        spring: the (top, bottom) frame ids ``<side>_spring_end_top/_bottom`` between which the
            side's coil spring acts: the description's spring points on the slide joint's
            two parts, or a spring on its own line's ends (the corner file's ``[spring]
            top/bottom`` on their parts); None: no spring points.
    """

    name: str
    corner: Suspension
    carrier: str
    wheel_centre: int
    p8: int
    p8_height: float
    spin_axis: np.ndarray
    radius: float
    outboard: float
    spring: tuple[int, int] | None = None


@dataclass(frozen=True, eq=False)
class Axle(ClosedLoopModel):
    """Both corners of an axle and its rack as one Pinocchio model.

    The Pinocchio model, the loop cuts of both sides (``left_p1``, ...), the frames
    of every geometry point (``left_p4``, ``right_wheel_centre``), the URDF and
    ``joint_q`` are :class:`~pinsusp.model.closed_loop.ClosedLoopModel`'s attributes
    (``name``: the axle's name).

    Attributes:
        file: the axle file's contents.
        topology: the composed description (:func:`pinsusp.axle.compose.compose`).
        geometry: the composed geometry (left corner's {0}).
        sides: the (left, right) :class:`Side`.
        centreline_y: world y of the centreline plane (m).
        rack_index: q index of the rack travel s, or ``None``: no rack.
        rack_direction: the rack's unit sliding direction (world), or ``None``.
        bar: the anti-roll bar (:mod:`pinsusp.axle.bar`), or ``None``: no bar.
        bushings: the corners' bushings as one force element on the axle's q
            (:mod:`pinsusp.axle.corner_bushings`), or ``None``: ideal-joint corners.
        bushed: the q indices of the corners' bushing chains (empty without bushings).
    """

    file: AxleFile
    topology: Topology
    geometry: SuspensionGeometry
    sides: tuple[Side, Side]
    centreline_y: float
    rack_index: int | None
    rack_direction: np.ndarray | None
    bar: arb.AntiRollBar | None = None
    bushings: BushingForces | None = None
    bushed: tuple[int, ...] = ()

    @property
    def held(self) -> tuple[int, ...]:
        """Velocity indices the rigid kinematics hold at 0: bar mount and bushing chains.

        The bar's mount chains, then the corners' bushing chains (:attr:`bushed`; the
        bushed sweeps then settle them at the static equilibrium).
        """
        bar = () if self.bar is None or self.bar.mounts is None else self.bar.mounts.held
        return (*bar, *self.bushed)

    @property
    def steering_unit(self) -> str:
        """The steering coordinate's unit: ``m`` (rack), ``rad`` (Pitman arm), ``""``: none."""
        return self.topology.steering_unit if self.rack_index is not None else ""

    @property
    def steering_input(self) -> str:
        """What the steering coordinate is called in outputs (``rack travel``, ...)."""
        return self.topology.steering_input

    @property
    def hand_wheel_per_unit(self) -> float | None:
        """Hand-wheel angle (rad) per unit of the steering coordinate, or ``None``: no ratio.

        A rack: 2 pi / ``rack_ratio``; the Pitman linkage: the box's ``box_ratio``.
        """
        if self.file.linkage is not None:
            return self.file.linkage.box_ratio
        r = self.file.rack_ratio
        return None if r is None else 2.0 * np.pi / r

    @property
    def driven(self) -> int:
        """Driven coordinates: (s, y_left, y_right) with a rack, (y_left, y_right) without."""
        return 2 if self.rack_index is None else 3


def _origin(g: SuspensionGeometry) -> np.ndarray:
    return np.array(g.extras.get("origin_iso", (0.0, 0.0, 0.0)), dtype=float)


def _spring(g: SuspensionGeometry, topo: Topology, mirror: bool) -> dict:
    top, bottom = topo.spring_points
    if not top:
        return {"spring": (g.forces.l7, 0.0)}
    u = g.point(top) - g.point(bottom)
    u /= np.linalg.norm(u)
    return {
        "spring": (g.forces.l7, spring_mount_length(g) - g.forces.l7),
        "axis": mirror_vector(u) if mirror else u,
    }


def _centre(spec: AxleFile, gl: SuspensionGeometry, gr: SuspensionGeometry, off) -> float:
    """The centreline's X0 in the left {0}; the wheel centres must be outboard of it."""
    if spec.centreline_y is not None:
        c = spec.centreline_y - _origin(gl)[1]
        key, given = "centreline_y", f"centreline_y = {spec.centreline_y!r} m"
    else:
        c = 0.5 * (gl.hardpoints["p8"][0] + gr.hardpoints["p8"][0] + off[0] - spec.track)
        key, given = "track", f"track = {spec.track!r} m (centreline at y = {c:.6g} m from o1)"
    for side, g, o in (("left", gl, 0.0), ("right", gr, off[0])):
        wc = g.hardpoints["wheel_centre"][0] + o
        if not wc > c:
            raise ModelFileError(
                f"{spec.path}: {key}: {given} is not inboard of the {side} wheel centre "
                f"(y = {wc:.6g} m from o1): the centreline must lie inside the axle"
            )
    return float(c)


def _rack_direction(spec, topos, gl, gr, off, c) -> np.ndarray | None:
    """The rack's sliding direction in {0}: the line through the tie-rod inner points."""
    joint = slider_joint(topos[0])
    if spec.linkage is not None:  # the Pitman-and-idler linkage: no rack line
        return None
    if joint is None:
        if spec.steering:
            raise ModelFileError(
                f"{spec.path}: steering: the corner has no rack (no slider joint); "
                "remove [steering]"
            )
        return None
    if spec.rack_line == "left_axis":
        return np.array(gl.axes[joint.axes[0]], dtype=float)
    pl = gl.point(topos[0].hardpoint_keys()[joint.point])
    pr = gr.point(topos[1].hardpoint_keys()[slider_joint(topos[1]).point]) + off
    pr[0] = 2.0 * c - pr[0]
    d = pl - pr
    if not np.linalg.norm(d) > 1e-6:
        raise ModelFileError(
            f"{spec.path}: steering.rack_line: the two tie-rod inner points coincide "
            '(on the centreline): no rack line through them; use rack_line = "left_axis"'
        )
    return d / np.linalg.norm(d)


def _add_right_wheel(tree, g: SuspensionGeometry, gr: SuspensionGeometry, carrier: str) -> None:
    """Rename the builder's wheel link and frame ``left_*``, and add the right's."""
    ren = {"wheel": "left_wheel", "wheel_centre": "left_wheel_centre"}
    links = {}
    for name, link in tree.links.items():
        link.name = ren.get(name, name)
        for v in link.visuals:
            if v.name == "tyre":
                v.name = "left_tyre"
        links[link.name] = link
    tree.links = links
    for j in tree.joints:
        j.parent, j.child = ren.get(j.parent, j.parent), ren.get(j.child, j.child)
        if j.name in ("wheel_fixed", "wheel_centre_fixed"):
            j.name = "left_" + j.name
    wc = np.array(g.hardpoints["right_wheel_centre"])
    axis = mirror_vector(gr.wheel_axis)
    tyre = Shape("right_tyre", "cylinder", wc, "wheel", gr.wheel_radius, gr.wheel_width, axis)
    tree.link("right_wheel", wc, g.bodies["right_wheel"], [tyre])
    tree.joint("right_wheel_fixed", "fixed", carrier, "right_wheel")
    tree.fixed_point(carrier, "right_wheel_centre", wc)


def _add_spring_frames(tree, geom: SuspensionGeometry, topo: Topology, topos) -> None:
    """Frames ``<side>_spring_end_top/_bottom`` at the ends of each side's coil spring.

    A spring on its own line: at the file's points on its parts (mapped from the corner
    file's as the hardpoints are: :func:`~pinsusp.axle.compose.combine_geometry`'s
    ``spring_line_points``); a spring on the slide: at the description's spring points, the
    top on the slide joint's first part and the bottom on its second (the strut tube and the
    knuckle, the leg's halves), so that their distance is the slide's length also when a
    bushed top mount moves the tube.  Each end on the side's copy of its part, or the shared
    chassis ({0}) or rack.
    """
    parts, root = {p.name for p in topo.parts}, spanning_tree(topo).root
    for side, corner_topo in zip(SIDES, topos, strict=True):
        given = geom.extras["spring_line_points"][side]
        if given is None:
            top, bottom = corner_topo.spring_points
            slide = next((j for j in corner_topo.joints
                          if corner_topo.spring_joint in j.coordinates), None)  # fmt: skip
            if not top or slide is None:
                continue
            given = (slide.parts, tuple(geom.hardpoints[f"{side}_{p}"] for p in (top, bottom)))
        for end, part, point in zip(("top", "bottom"), *given, strict=True):
            link = f"{side}_{part}" if f"{side}_{part}" in parts else part
            link = "frame0" if link == root else link  # the root's points hang on {0}
            tree.fixed_point(link, f"{side}_spring_end_{end}", point)


def _spring_frames(name: str, model) -> tuple[int, int] | None:
    """The side's :attr:`Side.spring` frames (top, bottom), or None (no spring points)."""
    ends = (f"{name}_spring_end_top", f"{name}_spring_end_bottom")
    if not all(model.existFrame(e) for e in ends):
        return None
    return tuple(model.getFrameId(e) for e in ends)


def _side(name, corner, model, carrier, p8_height, r0) -> Side:
    g = corner.geometry
    wc = model.getFrameId(f"{name}_wheel_centre")
    a = np.array(g.wheel_axis, dtype=float)
    a = a / np.linalg.norm(a)
    if name == "right":
        a = mirror_vector(a)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return Side(
        name=name,
        corner=corner,
        carrier=carrier,
        wheel_centre=wc,
        p8=model.getFrameId(f"{name}_p8"),
        p8_height=float(p8_height),
        spin_axis=data.oMf[wc].rotation.T @ (r0 @ a),
        radius=float(g.wheel_radius),
        outboard=1.0 if name == "left" else -1.0,
        spring=_spring_frames(name, model),
    )


def _refuse_rack_mass(spec: AxleFile, geoms, topos) -> None:
    """A corner's rack mass under the Pitman-and-idler linkage (which replaces the rack).

    Raises:
        ModelFileError: one line naming the corner file and ``bodies.<rack>``.
    """
    for path, g, t in zip((spec.corner, spec.right or spec.corner), geoms, topos, strict=True):
        rack = rack_part(t)
        if rack is not None and rack in g.bodies:
            raise ModelFileError(
                f"{path}: bodies.{rack}: the axle {spec.path} steers by the Pitman-and-idler "
                f"linkage, which replaces the corners' {rack} (its mass would be dropped); "
                f"remove [bodies.{rack}]"
            )


def load_axle(path: str | Path) -> Axle:
    """Build the :class:`Axle` of an axle file.

    Raises:
        ModelFileError: the axle file or a corner file is bad, the centreline is not
            inside the axle, a corner's rack mass under the Pitman-and-idler linkage, or the
            axle does not assemble (one line each).
    """
    spec = read_axle_file(path)
    left = load_hardpoint_file(spec.corner)
    right = left if spec.right is None else load_hardpoint_file(spec.right)
    gl, gr = left.geometry, right.geometry
    topos = (topology(gl.kind), topology(gr.kind))
    if spec.linkage is None and any(
        t.steering_joint is not None and slider_joint(t) is None for t in topos
    ):  # each corner's own driven hinge: two steering inputs, nothing joins them
        raise ModelFileError(
            f"{spec.path}: steering: the corners are steered by their own Pitman arms; an "
            'axle joins them with [steering] linkage = "pitman_idler" (docs/axle.md)'
        )
    if spec.linkage is not None:
        _refuse_rack_mass(spec, (gl, gr), topos)
    off = to0(_origin(gr) - _origin(gl))
    c = _centre(spec, gl, gr, off)
    rack = _rack_direction(spec, topos, gl, gr, off, c)
    springs = (_spring(gl, topos[0], False), _spring(gr, topos[1], True))
    name = f"{gl.kind}_axle" if gl.kind == gr.kind else f"{gl.kind}_{gr.kind}_axle"
    topo = compose(topos, springs, name)
    joint = slider_joint(topos[0])
    geom = combine_geometry(
        gl, gr, right_offset=off, centre=c, rack_direction=rack,
        rack_axis_key=None if joint is None else joint.axes[0], springs=springs, kind=name,
    )  # fmt: skip
    if spec.bar is not None:  # the bar's parts, joints and points (compose.add_anti_roll_bar)
        topo, geom = add_anti_roll_bar(
            topo, geom, spec.bar, topos, origin_iso=_origin(gl), centre=c, path=spec.path
        )
    if spec.linkage is not None:  # the Pitman arm, idler and centre link (pitman_idler)
        topo, geom = add_pitman_idler(
            topo, geom, spec.linkage, topos, gl, origin_iso=_origin(gl), centre=c, path=spec.path
        )
        joint = topo.steering_joint
    tree = urdf_tree(geom, topo)
    if spec.bar is not None and spec.bar.bushed:  # the mounts' compliant chains (bar_mounts)
        add_mount_chains(tree, geom, spec.bar)
    _add_spring_frames(tree, geom, topo, topos)
    carrier_r = f"right_{topos[1].wheel_carrier}"
    _add_right_wheel(tree, geom, gr, carrier_r)
    xml = tree.xml(spec.name, f"pinsusp axle {spec.name}: generated from {spec.path}; do not edit")
    fields = closed_loop_fields(xml, topo, gl.forces.g)
    model, cms, r0 = fields["model"], fields["constraint_models"], fields["iso_R_frame0"]
    bar = None
    if spec.bar is not None:
        names = fields["constraint_names"]
        bar = arb.locate(model, cms, names, spec.bar, r0 @ geom.axes["anti_roll_bar"], spec.path)
        bar = replace(bar, mounts=locate_mounts(model, spec.bar))
    # armature on inertialess joints, as a corner's (the bar's mount chains held for the check)
    massless.regularise(model, armature_cuts(model, cms, spec.bar), geom.bodies)
    joint_q = fields["joint_q"]
    heights = (gl.p8_reference[1], gr.p8_reference[1] + off[1])
    sides = tuple(
        _side(s, corner, model, f"{s}_{t.wheel_carrier}", h, r0)
        for s, corner, t, h in zip(SIDES, (left, right), topos, heights, strict=True)
    )
    bushings, bushed = corner_bushings(
        tuple(zip(SIDES, (left, right), strict=True)), fields["joint_q"], model.nv
    )
    axle = Axle(
        name=spec.name,
        **fields,
        file=spec,
        topology=topo,
        geometry=geom,
        sides=sides,
        centreline_y=c,
        rack_index=None if joint is None else joint_q[joint.coordinates[0]],
        rack_direction=None if rack is None else r0 @ rack,
        bar=bar,
        bushings=bushings,
        bushed=bushed,
    )
    return axle
