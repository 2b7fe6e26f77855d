"""Topology descriptions: one per shipped suspension kind, as data.

:data:`TOPOLOGIES` maps a hardpoint file's ``kind`` to its
:class:`~pinsusp.corner.topologies.description.Topology` (the format is
documented in :mod:`pinsusp.corner.topologies.description`);
:func:`topology` looks one up (an unknown kind is a one-line
:class:`~pinsusp.errors.InputError`), :func:`names` lists them.  Adding a
topology is one new module here (built from
:mod:`~pinsusp.corner.topologies.blocks` where it shares a block) and one entry in
:data:`TOPOLOGIES`.
"""

from __future__ import annotations

from pinsusp.corner.topologies import (
    double_wishbone,
    double_wishbone_pitman,
    five_link,
    macpherson,
    multi_link,
    pullrod_rocker,
    pushrod_rocker,
    semi_trailing_arm,
)
from pinsusp.corner.topologies.description import (
    JOINT_TYPES,
    Axis,
    Hardpoint,
    Joint,
    Part,
    Topology,
)
from pinsusp.errors import InputError

__all__ = [
    "JOINT_TYPES",
    "TOPOLOGIES",
    "Axis",
    "Hardpoint",
    "Joint",
    "Part",
    "Topology",
    "names",
    "topology",
]

#: kind -> description.
TOPOLOGIES: dict[str, Topology] = {
    t.name: t
    for t in (
        macpherson.TOPOLOGY,
        double_wishbone.TOPOLOGY,
        five_link.TOPOLOGY,
        semi_trailing_arm.TOPOLOGY,
        multi_link.TOPOLOGY,
        pushrod_rocker.TOPOLOGY,
        pullrod_rocker.TOPOLOGY,
        double_wishbone_pitman.TOPOLOGY,
    )
}


def names() -> tuple[str, ...]:
    """The described kinds, in registry order (the valid ``kind`` values of a file)."""
    return tuple(TOPOLOGIES)


def topology(kind: str) -> Topology:
    """The description of ``kind``.

    Raises:
        InputError: an unknown topology (one line listing the known ones).
    """
    try:
        return TOPOLOGIES[kind]
    except (KeyError, TypeError):
        raise InputError(f"unknown topology {kind!r}; described: {', '.join(TOPOLOGIES)}") from None
