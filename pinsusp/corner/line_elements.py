"""Dampers on their own lines: a hardpoint file's ``[damper]`` (docs/model.md#force-elements).

Today's corners carry the spring and the damper on one slide (the strut, the spring
leg: the description's ``spring_joint``).  A file may give the damper its own two
points instead::

    [damper]
    top = [-0.06, 0.16, 0.47]       # ISO, m: on the first part (default the chassis)
    bottom = [-0.05, 0.33, 0.08]    # ISO, m: on the second part
    damping = 11000.0               # N s/m, along the line top - bottom
    parts = ["chassis", "lower_arm"]  # optional: the description's damper_parts

The damper then acts along the line between its two points (a
:class:`~pinsusp.model.elements.FrameSpringDamper` with no spring) while the spring
stays on the slide; ``spring.damping`` (default 0 when ``[damper]`` is given) is a
damper on the slide besides it.  The points are fixed in the named parts (their
copies at the design pose); a hardpoint tolerance does not move them.  The ride's travel
stops may act on the damper's line (``[rig] stops_on = "damper"``, their lengths then the
damper's, eye to eye: :class:`pinsusp.ride.forces.Stops`, docs/model.md#damper-line-stops).

The spring may have its own line too: ``[spring]``'s optional ``top``, ``bottom`` and
``parts`` (the same keys and defaults as ``[damper]``) put the coil spring (its
``stiffness``, ``free_length``, ``dead_length`` and ``damping``) on the line between
them, a :class:`~pinsusp.model.elements.FrameSpringDamper` of rate k_s and rest length
l_0 + l_7 (the spring length is the line's length less ``dead_length``); the slide then
carries no spring and no damper.  Its rate, damping and rest come from the model's
``ForceElements`` when the force model is built (:func:`pinsusp.model.forces.force_model`),
so a free length solved from a corner load moves it too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinsusp.corner.hardpoint_reader import Reader, to0
from pinsusp.corner.topologies import topology

__all__ = [
    "DAMPER_KEYS",
    "SPRING_LINE_KEYS",
    "LineElement",
    "read_line_elements",
    "read_spring_line",
]

#: The keys of a file's ``[damper]``.
DAMPER_KEYS = ("top", "bottom", "damping", "parts")

#: The keys of ``[spring]`` that put the spring on its own line.
SPRING_LINE_KEYS = ("top", "bottom", "parts")

#: Two points closer than this (m) make no line.
_MIN_LENGTH = 1e-4


@dataclass(frozen=True, eq=False)
class LineElement:
    """A spring and damper between two points of two parts, in {0} at the design pose.

    Attributes:
        name: the file table it came from (``damper``).
        parts: (first, second) description part names carrying ``points``.
        points: the two points ({0}, m, origin o1), on ``parts[0]`` and ``parts[1]``.
        rate: spring rate (N/m); 0 for a damper.
        damping: damper rate (N s/m).
    """

    name: str
    parts: tuple[str, str]
    points: tuple[np.ndarray, np.ndarray]
    rate: float
    damping: float

    @property
    def design_length(self) -> float:
        """|points[0] - points[1]| (m)."""
        return float(np.linalg.norm(self.points[0] - self.points[1]))


def read_line_elements(rd: Reader, kind: str, origin: np.ndarray) -> tuple[LineElement, ...]:
    """The file's ``[damper]`` as line elements (empty without one).

    Args:
        rd: the file's reader.
        kind: its topology.
        origin: the ISO position of o1 (the model's origin).

    Raises:
        ModelFileError: a key is missing, unknown or malformed, a part is not one of the
            topology's, or the two points coincide.
    """
    table = rd.table("damper", required=False)
    if not table:
        return ()
    rd.check_keys("damper", table, DAMPER_KEYS)
    parts, points = _line(rd, "damper", table, kind, origin)
    damping = rd.number("damper.damping", minimum=0.0)
    return (LineElement(name="damper", parts=parts, points=points, rate=0.0, damping=damping),)


def read_spring_line(rd: Reader, kind: str, origin: np.ndarray) -> LineElement | None:
    """The spring's own line (``[spring]``'s ``top``/``bottom``/``parts``), or None (the slide).

    The element's ``rate`` and ``damping`` are placeholders (0): the force model takes
    them, and the rest length, from the model's ``ForceElements``.

    Raises:
        ModelFileError: only one of ``top``/``bottom`` given, a bad part, or no line.
    """
    table = rd.table("spring", required=False) or {}
    given = [k for k in SPRING_LINE_KEYS if k in table]
    if not given:
        return None
    if "top" not in table or "bottom" not in table:
        missing = "spring.top" if "top" not in table else "spring.bottom"
        raise rd.fail(missing, "is missing: a spring on its own line needs top and bottom")
    parts, points = _line(rd, "spring", table, kind, origin)
    return LineElement(name="spring", parts=parts, points=points, rate=0.0, damping=0.0)


def _line(rd: Reader, name: str, table: dict, kind: str, origin: np.ndarray):
    """((first, second) parts, (top, bottom) in {0}) of a line table ``name``."""
    topo = topology(kind)
    names = tuple(p.name for p in topo.parts)
    parts = table.get("parts", list(topo.damper_parts))
    if (
        not isinstance(parts, list)
        or len(parts) != 2
        or not all(isinstance(p, str) and p for p in parts)
    ):
        raise rd.fail(f"{name}.parts", f"must be a list of 2 part names of {kind}, got {parts!r}")
    for p in parts:
        if p not in names:
            raise rd.fail(f"{name}.parts", f"{p!r} is no part of {kind} (its parts: "
                          f"{', '.join(names)})")  # fmt: skip
    if parts[0] == parts[1]:
        raise rd.fail(f"{name}.parts", f"both ends on {parts[0]!r}: a {name} joins two parts")
    top, bottom = rd.vector(f"{name}.top"), rd.vector(f"{name}.bottom")
    if not np.linalg.norm(top - bottom) > _MIN_LENGTH:
        raise rd.fail(f"{name}.bottom", f"is within {_MIN_LENGTH * 1e3:g} mm of {name}.top: "
                      "no line")  # fmt: skip
    return (parts[0], parts[1]), (to0(top - origin), to0(bottom - origin))
