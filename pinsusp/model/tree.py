"""The spanning tree and the loop cuts of a topology description (issue 20 §1).

A :class:`~pinsusp.corner.topologies.description.Topology` lists parts and the
joints between them; a Pinocchio model is an open tree of joints from the
chassis plus loop closures.  :func:`spanning_tree` derives which joints the
tree keeps and which it cuts, from the description alone (no geometry):

- every joint other than a ball joint goes into the tree first (Pinocchio 4.1
  holds a loop cut only as a ball joint, ``CONTACT_3D``, or a weld,
  ``CONTACT_6D``; the descriptions have no welds), then the ball joints, each
  group in the description's ``joints`` order, skipping those hinted ``cut``;
  a joint whose two parts are already joined is a loop cut;
- a cut that is not a ball joint, a part the chassis does not reach, a tree
  joint listed child first or with the wrong number of coordinates are each a
  one-line :class:`~pinsusp.errors.InputError` naming the joint or part;
- the tree's joints are written in the ``tree_order`` hint's order, else depth
  first from the chassis, each part's joints in ``joints`` order;
- each cut is named by its point's internal name (``p4``) and joins the frame of
  the child part at that point to the parent part's (``("p4", "tie_rod_p4")``);
  a part without a frame at a cut's point gets one named ``<part>_<point>``.

The model's mobility before bushings is ``len(coordinates) - 3 * len(cuts)``
(one coordinate per tree joint axis, three equations per ball cut) when the
loop equations are independent.
"""

from __future__ import annotations

from dataclasses import dataclass

from pinsusp.corner.topologies.description import Frame, Joint, Topology
from pinsusp.errors import InputError

__all__ = ["COORDINATE_COUNT", "Cut", "SpanningTree", "cuts", "point_name", "spanning_tree"]

#: Joint type -> the number of tree coordinates (URDF joints) it becomes.
COORDINATE_COUNT = {
    "hinge": 1, "prismatic": 1, "slider": 1, "driven_hinge": 1, "universal": 2, "ball": 3,
}  # fmt: skip

#: The joint types a bushing mount may free (:attr:`Joint.mount`).
_BUSHABLE = ("hinge", "ball", "universal", "slider")


@dataclass(frozen=True)
class Cut:
    """A loop cut: a ball joint left out of the tree.

    Attributes:
        name: the internal name of the joint's point (``p4``): the constraint's name.
        joint: the description's joint.
        frames: (the child part's frame at the point, the parent part's frame).
    """

    name: str
    joint: Joint
    frames: tuple[str, str]


@dataclass(frozen=True, eq=False)
class SpanningTree:
    """A topology's open tree and its loop cuts.

    Attributes:
        topology: the description.
        joints: the tree's joints in the URDF's writing order (parents first).
        cuts: the loop cuts, in ``joints`` order of the description.
        frames: part name -> its named frames (the description's, then any a
            cut needs that the description does not give).
        points: joint name -> the internal name of its point.
    """

    topology: Topology
    joints: tuple[Joint, ...]
    cuts: tuple[Cut, ...]
    frames: dict[str, tuple[Frame, ...]]
    points: dict[str, str]

    @property
    def coordinates(self) -> tuple[str, ...]:
        """The model's movable joints of the ideal (unbushed) tree, in writing order."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def root(self) -> str:
        """The root part (the chassis)."""
        return self.topology.parts[0].name


def point_name(topo: Topology, hardpoint: str) -> str:
    """The internal name of a joint's point (a file key), e.g. ``tie_rod_outer`` -> ``p4``.

    Raises:
        InputError: the hardpoint has no internal name (one line).
    """
    symbol = topo.hardpoint_keys().get(hardpoint)
    if symbol is None:
        raise InputError(
            f"topology {topo.name!r}: joint point {hardpoint!r} is no hardpoint with an "
            "internal name (Hardpoint.symbol)"
        )
    return symbol


def _fail(topo: Topology, what: str) -> InputError:
    return InputError(f"topology {topo.name!r}: {what}")


def _check_joint(topo: Topology, j: Joint, parts: set[str]) -> None:
    if j.type not in COORDINATE_COUNT:
        raise _fail(
            topo, f"joint {j.name!r} has type {j.type!r}; types: {', '.join(COORDINATE_COUNT)}"
        )
    for p in j.parts:
        if p not in parts:
            raise _fail(topo, f"joint {j.name!r} joins {p!r}, which is no part")
    if j.cut and j.type != "ball":
        raise _fail(
            topo, f"joint {j.name!r} ({j.type}) is hinted cut; only a ball joint can be cut"
        )


def _kept(topo: Topology) -> tuple[list[Joint], list[Joint]]:
    """(tree joints, cut joints): Kruskal over the parts, non-ball joints first."""
    group = {p.name: p.name for p in topo.parts}

    def find(p: str) -> str:
        while group[p] != p:
            p = group[p]
        return p

    order = [j for j in topo.joints if j.type != "ball"]
    order += [j for j in topo.joints if j.type == "ball" and not j.cut]
    tree, cut = [], [j for j in topo.joints if j.cut]
    for j in order:
        a, b = find(j.parts[0]), find(j.parts[1])
        if a == b:
            if j.type != "ball":
                raise _fail(
                    topo,
                    f"joint {j.name!r} ({j.type}) closes a loop; only a ball joint can be a "
                    "loop cut (Pinocchio 4.1 holds cuts as CONTACT_3D/CONTACT_6D)",
                )
            cut.append(j)
        else:
            group[b] = a
            tree.append(j)
    cut.sort(key=topo.joints.index)
    return tree, cut


def _oriented(topo: Topology, tree: list[Joint]) -> dict[str, Joint]:
    """Part -> the tree joint that reaches it; every joint must list its parent first."""
    root = topo.parts[0].name
    into: dict[str, Joint] = {}
    reached, frontier = {root}, [root]
    while frontier:
        part = frontier.pop(0)
        for j in tree:
            if j.parts[0] == part and j.parts[1] not in reached:
                into[j.parts[1]] = j
            elif j.parts[1] == part and j.parts[0] not in reached:
                raise _fail(
                    topo,
                    f"joint {j.name!r} lists {j.parts[0]!r} first, but the tree reaches it "
                    f"through {j.parts[1]!r}; list the part nearer the chassis first",
                )
            else:
                continue
            reached.add(j.parts[1])
            frontier.append(j.parts[1])
    for p in topo.parts:
        if p.name not in reached:
            raise _fail(topo, f"part {p.name!r} is not joined to the chassis")
    return into


def _writing_order(topo: Topology, tree: list[Joint], into: dict[str, Joint]) -> tuple[Joint, ...]:
    if not topo.tree_order:
        out: list[Joint] = []

        def visit(part: str) -> None:
            for j in topo.joints:
                if j in tree and j.parts[0] == part:
                    out.append(j)
                    visit(j.parts[1])

        visit(topo.parts[0].name)
        return tuple(out)
    by_name = {j.name: j for j in tree}
    if sorted(topo.tree_order) != sorted(by_name):
        raise _fail(
            topo,
            f"tree_order {list(topo.tree_order)} is not the tree's joints {sorted(by_name)}",
        )
    done = {topo.parts[0].name}
    for name in topo.tree_order:
        j = by_name[name]
        if j.parts[0] not in done:
            raise _fail(
                topo, f"tree_order lists {name!r} before the joint that reaches {j.parts[0]!r}"
            )
        done.add(j.parts[1])
    return tuple(by_name[n] for n in topo.tree_order)


def _check_tree_joint(topo: Topology, j: Joint, part) -> None:
    n = COORDINATE_COUNT[j.type]
    if len(j.coordinates) != n or len(j.axes) != n:
        raise _fail(
            topo,
            f"joint {j.name!r} ({j.type}) is in the tree and needs {n} coordinates and axes; "
            f"it gives {len(j.coordinates)} and {len(j.axes)}",
        )
    if j.mount and j.type not in _BUSHABLE:
        raise _fail(topo, f"joint {j.name!r} ({j.type}) has a bushing mount; only {_BUSHABLE}")
    if part.origin and j.type not in ("prismatic", "slider"):
        raise _fail(
            topo,
            f"part {part.name!r} sets origin {part.origin!r} but turns on joint {j.name!r}; "
            "only a sliding part's link may sit off its joint",
        )


#: id(topology) -> (topology, its tree): derived once per description object (a
#: frozen description's hash walks every field; the builder runs once per variant).
_TREES: dict[int, tuple[Topology, SpanningTree]] = {}


def spanning_tree(topo: Topology) -> SpanningTree:
    """The open tree and the loop cuts of ``topo`` (see the module docstring).

    Raises:
        InputError: one line naming the joint or part: a loop closed by a joint
            that is not a ball, an unreachable part, a joint listed child first,
            a tree joint's coordinates, a bad ``tree_order``.
    """
    cached = _TREES.get(id(topo))
    if cached is not None and cached[0] is topo:
        return cached[1]
    tree = _derive(topo)
    _TREES[id(topo)] = (topo, tree)
    return tree


def _derive(topo: Topology) -> SpanningTree:
    if not topo.parts or topo.parts[0].name != "chassis":
        raise _fail(topo, "the first part must be the chassis (the tree's root)")
    parts = {p.name: p for p in topo.parts}
    for j in topo.joints:
        _check_joint(topo, j, set(parts))
    tree, cut = _kept(topo)
    into = _oriented(topo, tree)
    for part, j in into.items():
        _check_tree_joint(topo, j, parts[part])
    names = [c for j in tree for c in j.coordinates]
    if len(set(names)) != len(names):
        raise _fail(topo, f"the tree's coordinates repeat a name: {names}")
    frames = {p.name: p.frames for p in topo.parts}
    cuts_: list[Cut] = []
    for j in cut:
        x = point_name(topo, j.point)
        pair = []
        for part in (j.parts[1], j.parts[0]):
            found = [f.name for f in frames[part] if f.point == x]
            if not found:
                frames[part] += (Frame(f"{part}_{x}", x),)
                found = [f"{part}_{x}"]
            pair.append(found[0])
        cuts_.append(Cut(x, j, (pair[0], pair[1])))
    if len({c.name for c in cuts_}) != len(cuts_):
        raise _fail(topo, f"two loop cuts at one point: {[c.joint.name for c in cuts_]}")
    points = {j.name: point_name(topo, j.point) for j in tree}
    return SpanningTree(topo, _writing_order(topo, tree, into), tuple(cuts_), frames, points)


def cuts(topo: Topology) -> tuple[tuple[str, tuple[str, str]], ...]:
    """The loop cuts as (name, (frame on the child side, frame on the parent side))."""
    return tuple((c.name, c.frames) for c in spanning_tree(topo).cuts)
