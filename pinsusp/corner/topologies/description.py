"""The vocabulary of a topology description: parts, hardpoints, axes, joints.

A topology description says what a corner *is*, as data: its rigid parts, the
hardpoints by their file role names (the keys of a hardpoint file's
``[hardpoints]``, plus ``wheel.centre`` / ``wheel.contact_point`` /
``wheel.travel_reference``) with the part that owns each one's tolerance, and
the joints between parts.  It is the seed of issue 20's descriptions: the
tolerance re-assembly (:mod:`pinsusp.corner.reassembly`) reads nothing else,
and a later builder can derive from it the spanning tree (the chassis is the
root; every joint joins ``parts[0]``, nearer the chassis, to ``parts[1]``),
the loop cuts (the joints left over once every part is reached once) and the
URDF.  Everything is frozen dataclasses of strings and numbers; nothing here
computes.

Frames: a part's frame is the ISO 8855 vehicle frame at the design pose (x
forward, y left, z up, m), carried with the part; so a part's nominal points
and directions are the file's numbers, and a hardpoint's tolerance "in the
frame of the part that owns it" is the file's offset applied to that part's
copy of the point.

Joint types (the conditions the re-assembly imposes, between the two parts'
copies of the named points and axes):

- ``"ball"``: spherical at ``point``: the two copies of the point coincide.
- ``"hinge"``: revolute about ``axis`` through ``point``: the point and the
  axis direction of both parts coincide.
- ``"universal"``: two revolute axes at ``point``: the point coincides, and
  ``axis`` (fixed in ``parts[0]``) stays perpendicular to the second axis,
  fixed in ``parts[1]`` and perpendicular to ``axis`` and to the line from
  ``point`` to ``toward`` at the design pose.
- ``"prismatic"``: sliding along ``axis`` (fixed in ``parts[1]``), no relative
  rotation: ``parts[0]``'s copy of ``point`` lies on the line through
  ``parts[1]``'s copy along the axis.
- ``"slider"``: a prismatic joint whose travel is a driven coordinate (the
  rack); a re-assembly holds it at its nominal travel, so the two parts keep
  their nominal relative pose.

An :class:`Axis` is a fixed ISO direction (``vector``), a file direction
(``key``, an ``[axes]`` entry; a tolerance moves points, never a file
direction) or the line between two hardpoints (``through``: between the
copies of the part that carries the axis, the joint's child).

Deriving the rest (a later session's builder): the parts are the bodies of
the open tree (their ``bodies`` the file's ``[bodies.<name>]``), the chassis
its root; a spanning tree keeps one joint into every part and every other
joint is a loop cut (a ball joint: Pinocchio's CONTACT_3D).  Today's models
reach the MPS knuckle through the strut and cut the lower ball joint and the
outer tie-rod joint, and reach the DWB knuckle through the lower ball joint and
cut the upper ball joint, the outer tie-rod joint and the spring leg's ball
joint; the descriptions carry those cuts and today's joint order as hints
(``cuts``, ``tree_joints``; issue 20 allows them), which today's hand-written
builder (:mod:`pinsusp.model.suspension`) reads.

Besides parts and joints a description carries the per-kind facts the rest of
the package reads instead of branching on the kind's name (the fields from
``geometry_points`` on, documented in :class:`Topology`): the internal point
names, the bodies, the bushable mounts, the kingpin's upper point, the slide
that carries the spring.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["JOINT_TYPES", "Axis", "Hardpoint", "Joint", "Part", "Topology"]

#: The joint types a description may use (see the module docstring).
JOINT_TYPES = ("ball", "hinge", "universal", "prismatic", "slider")


@dataclass(frozen=True)
class Part:
    """A rigid part.

    Attributes:
        name: the part's name (``chassis`` is the fixed root of every topology).
        bodies: the ``[bodies.<name>]`` keys rigidly in this part (the knuckle
            carries ``knuckle`` and ``wheel``).
        role: one line saying what it is.
    """

    name: str
    bodies: tuple[str, ...] = ()
    role: str = ""


@dataclass(frozen=True)
class Hardpoint:
    """A hardpoint by its file role name and the part that owns its tolerance.

    Attributes:
        name: the file key (``strut_top``; ``wheel.centre`` for the wheel).
        owner: the part in whose frame the point's tolerance moves it; every
            other part that carries a copy (a joint partner) keeps its nominal copy.
        role: one line saying what it is.
        symbol: the internal name of a ``[hardpoints]`` key (the report's symbol,
            a key of ``SuspensionGeometry.hardpoints`` and a frame of the model:
            ``o2``); ``None`` for the wheel points and bushing points.
    """

    name: str
    owner: str
    role: str = ""
    symbol: str | None = None


@dataclass(frozen=True)
class Axis:
    """A direction: exactly one of ``vector``, ``key``, ``through``.

    Attributes:
        vector: a fixed ISO direction.
        key: an ``[axes]`` key of the file (``lower_arm_hinge``, ``rack``).
        through: (from, to) hardpoint names: the direction from one to the other.
    """

    vector: tuple[float, float, float] | None = None
    key: str | None = None
    through: tuple[str, str] | None = None


@dataclass(frozen=True)
class Joint:
    """A joint between two parts.

    Attributes:
        name: the joint's name.
        type: one of :data:`JOINT_TYPES`.
        parts: (parent, child): the parent is the part nearer the chassis.
        point: the hardpoint at the joint (ball centre, hinge point, the
            universal's centre, the point on a prismatic line).
        axis: the joint's axis (hinge, universal's first, prismatic), or ``None``.
        toward: universal only: the hardpoint the child's link runs to.
    """

    name: str
    type: str
    parts: tuple[str, str]
    point: str
    axis: Axis | None = None
    toward: str | None = None


@dataclass(frozen=True)
class Topology:
    """One suspension topology.

    Attributes:
        name: the file's ``kind``.
        parts: every part, the chassis first.
        hardpoints: every hardpoint a file of this kind may give, with its owner.
        joints: the joints.
        wheel_carrier: the part that carries the wheel (its spin axis is fixed
            in it: the file's static camber and toe at the design pose).
        travel: the wheel-travel coordinate that fixes the corner's remaining
            freedom once the driven joints are held: the height (ISO z) of the
            wheel's contact point, the lowest point of its circle.
        toe_link: the part whose length sets the toe (the tie rod), and the
            hardpoint at its adjustable end: ``(part, hardpoint)``; a toe
            re-alignment moves that end along the link.
        axis_keys: the ``[axes]`` keys a file of this kind may give
            (``upper_arm_reference`` optional, the others required).
        geometry_points: the internal hardpoint names of the corner's geometry
            (``SuspensionGeometry.hardpoints``, frame {0}), which are also the
            model's named hardpoint frames, in today's order.
        body_names: the bodies of the open tree (the ``[bodies.<name>]`` keys of a
            file; every part's ``bodies``), in today's order.
        bushing_points: the ``[hardpoints]`` keys that place arm bushings (a
            bushed file's extra points).
        bushing_mounts: the bushable chassis-side connections: (bushing name, the
            mount it frees: ``lower_arm``, ``upper_arm``, ``strut_top`` or ``rack``).
        kingpin_top: the internal point at the kingpin's upper end (the axis
            from ``p1`` to it is the knuckle's x2: the strut top ``o2`` of a
            MacPherson strut, the upper ball joint ``p2`` of a double wishbone).
        slide_name: what the spring's slide is called in a message
            (``strut``, ``spring leg``).
        spring_joint: the model's prismatic joint that carries the spring and
            damper (its travel is the slide length).
        spring_points: (top, bottom) internal points whose distance is the slide's
            design length.
        spring_sites: (top, bottom) model frames between which an export draws
            the spring (MJCF sites).
        chain_parent: the part the knuckle's 3-revolute ball-joint chain hangs
            from in the model's tree: ``chassis`` or ``lower_arm`` (the report
            chart undoes the lower arm's rotation).
        coil_radius: visual only: the drawn spring's coil radius (m).
        tree_joints: hint: the model's movable joints in the URDF's document
            order, as today's builder writes them (Pinocchio orders its q by its
            own traversal of the tree).
        cuts: hint: the model's loop cuts, (name, (frame on the knuckle or leg
            side, frame on the other body)), as today's models cut them.
    """

    name: str
    parts: tuple[Part, ...]
    hardpoints: tuple[Hardpoint, ...]
    joints: tuple[Joint, ...]
    wheel_carrier: str
    travel: str = "contact point height"
    toe_link: tuple[str, str] | None = None
    axis_keys: tuple[str, ...] = ()
    geometry_points: tuple[str, ...] = ()
    body_names: tuple[str, ...] = ()
    bushing_points: tuple[str, ...] = ()
    bushing_mounts: tuple[tuple[str, str], ...] = ()
    kingpin_top: str = ""
    slide_name: str = ""
    spring_joint: str = ""
    spring_points: tuple[str, str] = ("", "")
    spring_sites: tuple[str, str] = ("", "")
    chain_parent: str = "chassis"
    coil_radius: float = 0.05
    tree_joints: tuple[str, ...] = ()
    cuts: tuple[tuple[str, tuple[str, str]], ...] = ()

    def part(self, name: str) -> Part:
        """The part called ``name``."""
        return next(p for p in self.parts if p.name == name)

    def owner(self, hardpoint: str) -> str:
        """The part that owns ``hardpoint``'s tolerance."""
        return next(h.owner for h in self.hardpoints if h.name == hardpoint)

    def hardpoint_keys(self) -> dict[str, str]:
        """``[hardpoints]`` file key -> internal name, for the keys that have one."""
        return {h.name: h.symbol for h in self.hardpoints if h.symbol is not None}
