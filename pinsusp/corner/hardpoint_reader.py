"""Hardpoint files, reading: the format's vocabulary, parsing and typed, checked access.

The file format is documented in :mod:`pinsusp.corner.hardpoint_file`, which turns a
parsed document into a geometry.  This module holds what every reader of such a
document shares (the bushing tables of :mod:`pinsusp.corner.bushing_file` too): the
keys and kinds, :func:`parse_document` (TOML or JSON, one-line errors), the
:class:`Reader` whose typed accessors raise a one-line
:class:`~pinsusp.errors.ModelFileError` naming the key, the ISO 8855 -> {0} axis
permutation and the checks of single values (coincident hardpoints, physical inertias).
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pinsusp.corner import geometry as geo
from pinsusp.corner import topologies
from pinsusp.errors import ModelFileError
from pinsusp.io import read_input

__all__ = [
    "COINCIDENT",
    "FORMAT_VERSION",
    "HARDPOINT_KEYS",
    "INERTIA_RTOL",
    "KINDS",
    "OPTIONAL_HARDPOINTS",
    "PERM",
    "FileInfo",
    "Reader",
    "check_coincident",
    "check_inertia",
    "file_kind",
    "inertia_to0",
    "parse_document",
    "to0",
]

#: The hardpoint-file format version pinsusp reads.
FORMAT_VERSION = 1

#: The kinds a file may give: the described topologies (:mod:`pinsusp.corner.topologies`).
KINDS = topologies.names()

#: File key -> internal hardpoint name ({0},
#: :data:`pinsusp.corner.geometry.HARDPOINT_NAMES`), per kind: each description's
#: :meth:`~pinsusp.corner.topologies.Topology.hardpoint_keys`.
HARDPOINT_KEYS = {kind: t.hardpoint_keys() for kind, t in topologies.TOPOLOGIES.items()}
OPTIONAL_HARDPOINTS = ("steering_arm_root", "spindle_root")

#: Hardpoints closer than this are "coincident" (m).
COINCIDENT = 1e-4
#: An inertia tensor may break positive semi-definiteness and the triangle inequality of
#: its principal moments by this fraction of its trace (rounding of the data: a tensor
#: written with 7 significant digits, or stored as float32, is off by up to a few 1e-7 of
#: its trace); beyond it the tensor is refused.
INERTIA_RTOL = 1e-6
#: Permutation taking ISO indices to {0} indices: X0 = y_iso, Y0 = z_iso, Z0 = x_iso.
PERM = (1, 2, 0)


@dataclass(frozen=True)
class FileInfo:
    """What a hardpoint file says about itself.

    Attributes:
        path: the file.
        name: the model name (``name`` key or the file's stem).
        kind: a described topology (:mod:`pinsusp.corner.topologies`).
        description: free text ('' if absent).
        report_model: the report model the file claims to be, or ``None``.
    """

    path: str
    name: str
    kind: str
    description: str
    report_model: str | None


class Reader:
    """Typed access to a parsed document with one-line errors naming the key."""

    def __init__(self, doc: dict, where: str) -> None:
        self.doc = doc
        self.where = where

    def fail(self, key: str, problem: str) -> ModelFileError:
        """The one-line error ``<where>: <key>: <problem>`` (to raise)."""
        return ModelFileError(f"{self.where}: {key}: {problem}")

    def table(self, key: str, *, required: bool = True) -> dict:
        """The table at dotted ``key`` (``{}`` if absent and not required)."""
        val = self._get(self.doc, key)
        if val is None:
            if required:
                raise self.fail(key, "missing table")
            return {}
        if not isinstance(val, dict):
            raise self.fail(key, f"must be a table, got {type(val).__name__}")
        return val

    @staticmethod
    def _get(doc: dict, key: str):
        node = doc
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                return None
            node = node[part]
        return node

    def check_keys(self, key: str, table: dict, allowed) -> None:
        """Refuse any key of ``table`` (at ``key``) that is not in ``allowed``."""
        allowed = set(allowed)
        for k in table:
            if k not in allowed:
                full = f"{key}.{k}" if key else k
                raise self.fail(full, f"unknown key (valid here: {', '.join(sorted(allowed))})")

    def number(
        self,
        key: str,
        *,
        required: bool = True,
        default: float | None = None,
        minimum: float | None = None,
        positive: bool = False,
    ) -> float | None:
        """The finite number at ``key`` (``default`` if absent and not required)."""
        val = self._get(self.doc, key)
        if val is None:
            if required:
                raise self.fail(key, "missing number")
            return default
        return self._float(key, val, minimum=minimum, positive=positive)

    def _float(self, key: str, val, *, minimum=None, positive=False) -> float:
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise self.fail(key, f"must be a number, got {val!r}")
        x = float(val)
        if not math.isfinite(x):
            raise self.fail(key, f"not a finite number ({val!r})")
        if positive and not x > 0.0:
            raise self.fail(key, f"must be positive, got {x!r}")
        if minimum is not None and x < minimum:
            raise self.fail(key, f"must be at least {minimum!r}, got {x!r}")
        return x

    def vector(self, key: str, *, required: bool = True) -> np.ndarray | None:
        """The 3-vector of finite numbers at ``key`` (``None`` if absent and not required)."""
        val = self._get(self.doc, key)
        if val is None:
            if required:
                raise self.fail(key, "missing (a list of 3 numbers)")
            return None
        if not isinstance(val, list) or len(val) != 3:
            raise self.fail(key, f"must be a list of 3 numbers, got {val!r}")
        return np.array([self._float(f"{key}[{i}]", v) for i, v in enumerate(val)])

    def string(self, key: str, *, required: bool = True, choices=None) -> str | None:
        """The string at ``key``, one of ``choices`` if given (``None`` if absent)."""
        val = self._get(self.doc, key)
        if val is None:
            if required:
                raise self.fail(key, "missing string")
            return None
        if not isinstance(val, str):
            raise self.fail(key, f"must be a string, got {val!r}")
        if choices is not None and val not in choices:
            raise self.fail(key, f"must be one of {', '.join(choices)}, got {val!r}")
        return val


def parse_document(path: Path) -> dict:
    """Parse a TOML or JSON file into a dict (one-line errors)."""
    try:
        raw = read_input(path)
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read hardpoint file: {exc.strerror or exc}") from None
    try:
        if path.suffix.lower() == ".json":
            doc = json.loads(raw.decode("utf-8"))
        else:
            doc = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ModelFileError(f"{path}: not UTF-8 text") from None
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
        msg = " ".join(str(exc).split())
        raise ModelFileError(f"{path}: not valid {kind}: {msg}") from None
    if not isinstance(doc, dict):
        raise ModelFileError(f"{path}: the document must be a table (a JSON object)")
    return doc


def to0(v_iso) -> np.ndarray:
    """An ISO vector in {0} axes (a permutation: exact)."""
    return np.array([v_iso[1], v_iso[2], v_iso[0]], dtype=float)


def inertia_to0(diag, products) -> tuple[geo.Vec3, geo.Vec3, geo.Vec3]:
    """ISO inertia tensor (diagonal + products) in {0} axes (a permutation: exact)."""
    ixx, iyy, izz = diag
    ixy, ixz, iyz = products
    i_iso = ((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz))
    return tuple(tuple(float(i_iso[PERM[i]][PERM[j]]) for j in range(3)) for i in range(3))


def check_coincident(rd: Reader, named: dict[str, np.ndarray]) -> None:
    """Refuse two named points closer than :data:`COINCIDENT` (the first key is named)."""
    keys = list(named)
    for i, a in enumerate(keys):
        for b in keys[i + 1 :]:
            d = float(np.linalg.norm(named[a] - named[b]))
            if d < COINCIDENT:
                raise rd.fail(
                    a,
                    f"coincides with {b} (distance {d:.3g} m; hardpoints must be "
                    f"at least {COINCIDENT:g} m apart)",
                )


def check_inertia(rd: Reader, key: str, diag, products) -> None:
    """Refuse an inertia tensor that is not positive semi-definite or breaks the triangle rule.

    Both are accepted within :data:`INERTIA_RTOL` of the trace (rounding of the data).
    """
    i_iso = np.array(inertia_to0(diag, products))
    ev = np.linalg.eigvalsh(i_iso)
    tol = INERTIA_RTOL * float(np.sum(np.abs(ev)))
    moments = ", ".join(f"{x:.6g}" for x in ev)
    if ev[0] < -tol:
        raise rd.fail(key, f"not positive semi-definite (principal moments {moments} kg m^2)")
    a, b, c = ev
    if a + b < c - tol:
        raise rd.fail(
            key,
            f"violates the triangle inequality: principal moments {moments} kg m^2, "
            f"{a:.6g} + {b:.6g} < {c:.6g} by {c - a - b:.3g}, more than the rounding "
            f"tolerance {INERTIA_RTOL:g} of the trace ({tol:.3g})",
        )


def file_kind(path: str | Path) -> str | None:
    """What a model file is by its content: ``"vehicle"``, ``"axle"``, ``"corner"``, or None.

    A vehicle file has a ``wheelbase`` and ``[front]`` and ``[rear]`` tables each naming an
    ``axle``; an axle file a ``corner`` key; a corner (hardpoint) file a ``kind`` or
    ``hardpoints`` key; the name is not looked at.  Anything unreadable, or none of these (a
    Chrono file, an empty one), is None: the caller's reader then says why.
    """
    p = Path(path)
    if not p.is_file():
        return None
    try:
        doc = parse_document(p)
    except ModelFileError:
        return None
    ends = [doc.get(k) for k in ("front", "rear")]  # pinsusp.vehicle.file.AXLES
    if "wheelbase" in doc and all(isinstance(t, dict) and "axle" in t for t in ends):
        return "vehicle"
    if "corner" in doc:
        return "axle"
    return "corner" if "kind" in doc or "hardpoints" in doc else None
