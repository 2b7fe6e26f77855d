"""Axle files: two corners, the vehicle's centreline and the steering (TOML, docs/axle.md).

An axle file names a corner hardpoint file and where the vehicle's x-z plane
(the centreline) lies; the right corner is the left one mirrored in that plane,
or a second file (written, like every pinsusp hardpoint file, as a left-hand
corner in the same ISO frame as ``corner``, and mirrored in the same plane)::

    name = "macpherson_axle"          # optional, default the file's stem
    corner = "macpherson.toml"        # relative to the axle file
    centreline_y = -0.317             # m, ISO y of the x-z plane in the corner file's frame
    # track = 1.5                     # m, instead of centreline_y: between the contact points
    # right = "macpherson_right.toml" # optional, instead of mirroring the left
    wheelbase = 2.6                   # m, optional (Ackermann, later)

    [steering]                        # absent: no steering wheel ratio (or no rack)
    rack_ratio = 0.055                # m of rack travel per steering-wheel revolution
    rack_line = "tie_rod_inner"       # or "left_axis": the rack's line (docs/axle.md)

    # or, instead of the rack (docs/axle.md, "Pitman arm and idler"):
    # [steering]
    # linkage = "pitman_idler"        # Pitman arm (driven, left) + idler arm + centre link
    # pitman_pivot = [-0.25, 0.0, 0.03]  # m; default: the corner's Pitman arm, if it has one
    # pitman_axis = [0.05, 0.0, 0.99875]
    # pitman_arm_end = [-0.4, 0.01, 0.02]
    # idler_pivot / idler_axis / idler_arm_end: mirror images, default the Pitman arm's
    # box_ratio = 20.0                # hand-wheel angle per Pitman arm angle (optional)
    # centre_link_mass = 1.0          # kg (default)

    [anti_roll_bar]                   # optional; m, the left corner file's ISO frame
    mount = [-0.27, 0.05, 0.02]       # the left bar bushing, on the bar's axis
    arm_end = [-0.02, 0.20, 0.03]     # the left arm's end: the drop link's bar end
    link_end = [-0.02, 0.235, 0.29]   # the drop link's other end (a ball joint) ...
    attach = "knuckle"                # ... on this part of the corner's description
    rate_nm_per_deg = 20.0            # torsional rate of the bar, arm to arm
    drop_link_mass = 0.3              # kg, optional (default 0: massless, armature)
    mount_radial_n_per_m = 2.0e6      # optional: each mount bushing's radial rate (default rigid)
    mount_axial_n_per_m = 5.0e5       # optional: its axial rate, along the bar (default rigid)
    # right_mount, right_arm_end, right_link_end: optional, the right side's points written
    # as their mirror image (left-hand points, as a `right` corner file); default the left's

The right side of the bar is the left mirrored in the centreline plane, or, point by
point, the mirror of ``right_mount`` / ``right_arm_end`` / ``right_link_end`` (a bar that
differs left and right); its axis is the line through the two mounts (lateral when the
mounts are mirror images).

Every problem is a one-line :class:`~pinsusp.errors.ModelFileError` (exit 2)
naming the file and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pinsusp.corner.hardpoint_reader import COINCIDENT, Reader, parse_document
from pinsusp.errors import ModelFileError

__all__ = [
    "BAR_KEYS",
    "BAR_POINTS",
    "LINKAGES",
    "PITMAN_KEYS",
    "RACK_LINES",
    "AntiRollBarFile",
    "AxleFile",
    "PitmanIdlerFile",
    "read_axle_file",
]

#: The rack-line choices: the line through the two tie-rod inner points, or the left
#: corner's rack axis through its tie-rod inner point (docs/axle.md, "The rack").
RACK_LINES = ("tie_rod_inner", "left_axis")

_KEYS = (
    "name", "description", "corner", "right", "centreline_y", "track", "wheelbase", "steering",
    "anti_roll_bar",
)  # fmt: skip

#: The steering linkages of ``[steering] linkage`` (docs/axle.md, "Pitman arm and idler").
LINKAGES = ("rack", "pitman_idler")

#: The ``[steering]`` keys of the Pitman-and-idler linkage (points m, ISO, the left corner
#: file's frame; the idler's written as their mirror image, a left-hand point).
PITMAN_KEYS = (
    "pitman_pivot", "pitman_axis", "pitman_arm_end", "idler_pivot", "idler_axis",
    "idler_arm_end", "box_ratio", "centre_link_mass",
)  # fmt: skip

#: The ``[anti_roll_bar]`` keys (docs/axle.md).
BAR_KEYS = (
    "mount", "arm_end", "link_end", "attach", "rate_nm_per_deg", "drop_link_mass",
    "mount_radial_n_per_m", "mount_axial_n_per_m", "right_mount", "right_arm_end",
    "right_link_end",
)  # fmt: skip

#: The bar's points; ``right_<point>`` gives the right side's (as its mirror image).
BAR_POINTS = ("mount", "arm_end", "link_end")


@dataclass(frozen=True)
class AntiRollBarFile:
    """What an axle file's ``[anti_roll_bar]`` says (the left side; the right is its mirror).

    Attributes:
        mount: the left bar bushing on the bar's axis (m, ISO, the left corner file's frame).
        arm_end: the left arm's end, the drop link's bar end (m, same frame).
        link_end: the drop link's other end (m, same frame), a ball joint on ``attach``.
        attach: the corner part (a part name of the corner's description) ``link_end`` is on.
        rate: the bar's torsional rate, arm to arm (N m/rad; the file gives N m/deg).
        drop_link_mass: kg (0: massless).
        mount_radial: each mount bushing's radial rate (N/m, both directions normal to the
            bar's axis), or ``None``: rigid (no radial freedom at the mount).
        mount_axial: each mount bushing's axial rate (N/m, along the bar's axis), or
            ``None``: rigid.
        right: the right side's points by name (``mount``, ``arm_end``, ``link_end``) as
            their mirror image (left-hand, the same frame), where the file gives them;
            the others are the left's.
    """

    mount: tuple[float, float, float]
    arm_end: tuple[float, float, float]
    link_end: tuple[float, float, float]
    attach: str
    rate: float
    drop_link_mass: float
    mount_radial: float | None = None
    mount_axial: float | None = None
    right: dict = field(default_factory=dict)

    def side_point(self, side: str, key: str) -> tuple[float, float, float]:
        """A side's point (the right's as its mirror image): ``right_<key>`` or the left's."""
        return self.right.get(key, getattr(self, key)) if side == "right" else getattr(self, key)

    @property
    def bushed(self) -> bool:
        """The mounts are compliant in some direction (a rate is given)."""
        return self.mount_radial is not None or self.mount_axial is not None


@dataclass(frozen=True)
class PitmanIdlerFile:
    """What ``[steering] linkage = "pitman_idler"`` says (m, ISO, the left corner file's frame).

    The ``pitman_*`` points and axis are the left side's (the steering box); the ``idler_*``
    ones are the right side's written as their mirror image (left-hand values, as a right
    corner file), default the Pitman arm's (a symmetric linkage).  ``None``: the default
    from the corner (:func:`pinsusp.axle.compose.add_pitman_idler`).

    Attributes:
        pitman_pivot: a point on the steering box's output shaft (the Pitman arm's hinge).
        pitman_axis: the shaft's direction (positive Pitman arm angle: right hand about it).
        pitman_arm_end: the Pitman arm's end, the centre link's ball joint.
        idler_pivot: a point on the idler arm's hinge axis (mirror image).
        idler_axis: the idler hinge's direction (mirror image).
        idler_arm_end: the idler arm's end, the centre link's other ball (mirror image).
        box_ratio: hand-wheel angle per Pitman arm angle, or ``None``.
        centre_link_mass: kg (a slender rod between the arm ends).
    """

    pitman_pivot: tuple | None
    pitman_axis: tuple | None
    pitman_arm_end: tuple | None
    idler_pivot: tuple | None
    idler_axis: tuple | None
    idler_arm_end: tuple | None
    box_ratio: float | None
    centre_link_mass: float

    def pitman(self, key: str) -> tuple | None:
        """The Pitman arm's ``pivot``, ``axis`` or ``arm_end`` as given (``None``: default)."""
        return {"pivot": self.pitman_pivot, "axis": self.pitman_axis,
                "arm_end": self.pitman_arm_end}[key]  # fmt: skip

    def idler(self, key: str) -> tuple | None:
        """The idler's ``pivot``, ``axis`` or ``arm_end`` as given (mirror image; ``None``)."""
        return {"pivot": self.idler_pivot, "axis": self.idler_axis,
                "arm_end": self.idler_arm_end}[key]  # fmt: skip


@dataclass(frozen=True)
class AxleFile:
    """What an axle file says.

    Attributes:
        path: the axle file.
        name: the axle's name.
        corner: the left corner's hardpoint file (resolved path).
        right: the right corner's file (its mirror image, a left-hand corner), or
            ``None``: the left corner mirrored.
        centreline_y: ISO y of the vehicle's x-z plane in the corner file's frame (m),
            or ``None`` when ``track`` is given.
        track: distance between the two design contact points (m), or ``None``.
        wheelbase: m, or ``None``.
        rack_ratio: m of rack travel per steering-wheel revolution, or ``None``.
        rack_line: one of :data:`RACK_LINES`.
        steering: the file has a ``[steering]`` table.
        bar: the ``[anti_roll_bar]`` table, or ``None``: no bar.
        linkage: the Pitman-and-idler steering linkage, or ``None``: a rack (or none).
    """

    path: str
    name: str
    corner: Path
    right: Path | None
    centreline_y: float | None
    track: float | None
    wheelbase: float | None
    rack_ratio: float | None
    rack_line: str
    steering: bool
    bar: AntiRollBarFile | None = None
    linkage: PitmanIdlerFile | None = None


def _corner_path(rd: Reader, base: Path, key: str, required: bool) -> Path | None:
    text = rd.string(key, required=required)
    if text is None:
        return None
    p = (base / text) if not Path(text).is_absolute() else Path(text)
    if not p.is_file():
        why = _not_a_file(p) or "not found"
        raise rd.fail(key, f"corner file {text!r} {why} (looked for {p})")
    return p


def _not_a_file(p: Path) -> str | None:
    """What ``p`` is when it is not a regular file: a folder, a device; ``None``: missing."""
    if p.is_dir():
        return "is a folder"
    if p.exists():
        return "is not a regular file (device, FIFO or socket)"
    return None


def read_axle_file(path: str | Path) -> AxleFile:
    """Read and check an axle file (the corners are loaded later, :func:`pinsusp.axle.load`).

    Raises:
        ModelFileError: one line naming the file and the key.
    """
    p = Path(path)
    if not p.is_file():
        why = _not_a_file(p)
        raise ModelFileError(
            f"{p}: {why}, not an axle file" if why else f"{p}: axle file not found"
        )
    doc = parse_document(p)
    if "corner" not in doc:  # an empty file, or one of another kind: say which key is missing
        raise ModelFileError(
            f"{p}: no 'corner' key: not an axle file (an axle file names its corner "
            'hardpoint file, corner = "FILE.toml"; docs/axle.md)'
        )
    rd = Reader(doc, str(p))
    rd.check_keys("", doc, _KEYS)
    steering = rd.table("steering", required=False)
    kind = rd.string("steering.linkage", required=False, choices=LINKAGES) or LINKAGES[0]
    allowed = ("linkage", "rack_ratio", "rack_line") if kind == "rack" else ("linkage",)
    rd.check_keys("steering", steering, allowed + (PITMAN_KEYS if kind != "rack" else ()))
    base = p.parent
    centre = rd.number("centreline_y", required=False)
    track = rd.number("track", required=False, positive=True)
    if (centre is None) == (track is None):
        raise rd.fail("centreline_y", "give exactly one of centreline_y and track (m)")
    return AxleFile(
        path=str(p),
        name=rd.string("name", required=False) or p.stem,
        corner=_corner_path(rd, base, "corner", True),
        right=_corner_path(rd, base, "right", False),
        centreline_y=centre,
        track=track,
        wheelbase=rd.number("wheelbase", required=False, positive=True),
        rack_ratio=rd.number("steering.rack_ratio", required=False, positive=True),
        rack_line=rd.string("steering.rack_line", required=False, choices=RACK_LINES)
        or RACK_LINES[0],
        steering=bool(steering),
        bar=_bar(rd),
        linkage=_linkage(rd) if kind == "pitman_idler" else None,
    )


def _linkage(rd: Reader) -> PitmanIdlerFile:
    """The Pitman-and-idler keys of ``[steering]`` (reach checks: the model's)."""

    def vec(key: str, axis: bool = False) -> tuple | None:
        v = rd.vector(f"steering.{key}", required=False)
        if v is None:
            return None
        if axis and not float(np.linalg.norm(v)) > 1e-9:
            raise rd.fail(f"steering.{key}", "a zero direction")
        return tuple(float(x) for x in v)

    return PitmanIdlerFile(
        pitman_pivot=vec("pitman_pivot"),
        pitman_axis=vec("pitman_axis", True),
        pitman_arm_end=vec("pitman_arm_end"),
        idler_pivot=vec("idler_pivot"),
        idler_axis=vec("idler_axis", True),
        idler_arm_end=vec("idler_arm_end"),
        box_ratio=rd.number("steering.box_ratio", required=False, positive=True),
        centre_link_mass=rd.number(
            "steering.centre_link_mass", required=False, default=1.0, positive=True
        ),
    )


def _bar(rd: Reader) -> AntiRollBarFile | None:
    """The ``[anti_roll_bar]`` table (checks that need the centreline: the model's)."""
    if "anti_roll_bar" not in rd.doc:
        return None
    table = rd.table("anti_roll_bar")
    rd.check_keys("anti_roll_bar", table, BAR_KEYS)
    pts = {k: rd.vector(f"anti_roll_bar.{k}") for k in BAR_POINTS}
    right = {k: rd.vector(f"anti_roll_bar.right_{k}") for k in BAR_POINTS if f"right_{k}" in table}
    for prefix, side in (("", pts), ("right_", {**pts, **right})):
        length = float(np.linalg.norm(side["link_end"] - side["arm_end"]))
        if not length >= COINCIDENT:
            raise rd.fail(
                f"anti_roll_bar.{prefix}link_end",
                f"coincides with {prefix}arm_end (a drop link of length "
                f"{length:.3g} m; at least {COINCIDENT:g} m)",
            )
    arm = pts["arm_end"] - pts["mount"]
    radius = float(np.hypot(arm[0], arm[2]))  # the mirrored bar's axis is ISO y
    if not radius >= COINCIDENT:
        raise rd.fail(
            "anti_roll_bar.arm_end",
            f"lies on the bar's axis (the lateral line through mount; arm radius {radius:.3g} m)",
        )
    return AntiRollBarFile(
        mount=tuple(float(x) for x in pts["mount"]),
        arm_end=tuple(float(x) for x in pts["arm_end"]),
        link_end=tuple(float(x) for x in pts["link_end"]),
        attach=rd.string("anti_roll_bar.attach"),
        rate=math.degrees(rd.number("anti_roll_bar.rate_nm_per_deg", positive=True)),
        drop_link_mass=rd.number("anti_roll_bar.drop_link_mass", required=False, default=0.0,
                                 minimum=0.0),
        mount_radial=rd.number("anti_roll_bar.mount_radial_n_per_m", required=False,
                               positive=True),
        mount_axial=rd.number("anti_roll_bar.mount_axial_n_per_m", required=False,
                              positive=True),
        right={k: tuple(float(x) for x in v) for k, v in right.items()},
    )  # fmt: skip
