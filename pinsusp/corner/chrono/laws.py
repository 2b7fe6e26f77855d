"""Chrono's spring and shock force laws to pinsusp's linear spring and damper, with notes.

Chrono builds each ``ChLinkTSDA`` force from its JSON object (``ReadTSDAFunctorJSON`` in
``src/chrono_vehicle/utils/ChUtilsJSON.cpp``; the older readers used ``Curve Data``) and
evaluates it, positive pushing the two ends apart (``ChSubsysDefs.cpp``):

- linear spring ``P - k (L - L0)`` (``Spring Coefficient``, ``Preload`` P, ``Free Length``
  L0); with a ``Damping Coefficient`` also ``- c v`` (a spring-damper);
- tabulated spring ``P - map(L - L0)`` (``Spring Curve Data``, older ``Curve Data``: rows
  [deflection (m), force (N)], tension positive, interpolated linearly);
- damper ``- c v`` (``Damping Coefficient``; with ``Degressivity Compression``/``Expansion``
  ``- c v / (1 + d |v|)``), tabulated ``- map(v)`` (``Damping Curve Data``/``Curve Data``),
  or ``- map(L, v)`` (``Map Data`` rows [v, forces at each ``Deformation``], which is the
  length: Chrono's rest length of a map is 0).

pinsusp's spring is ``k (l0 - L)`` and its damper ``- c v``.  A linear law is taken exactly
(the preload as ``l0 = L0 + P / k``); a table that is a straight line to 1e-6 of its largest
force is that line; anything else is linearised at the design pose (the rate and force of
the table there, so the design pose's force and rate are Chrono's) and a note says so with
the range of rates the table spans.
"""

from __future__ import annotations

import math

import numpy as np

from pinsusp.corner.chrono.fields import Fields

__all__ = ["LINEAR_RTOL", "damper_law", "spring_law"]

#: A table is linear when no row is further from its least-squares line than this fraction
#: of its largest |force| (the files' tables are printed with 5-8 digits).
LINEAR_RTOL = 1e-6


def _table(f: Fields, key: str, *, columns: int = 2) -> np.ndarray:
    """The rows of a table at ``key`` (at least 2, finite, the first column increasing)."""
    rows = f.get(key, "a list of [x, force] rows")
    if not (isinstance(rows, list) and len(rows) >= 2 and all(isinstance(r, list) for r in rows)):
        raise f.fail(key, f"must be a list of at least 2 rows of {columns} numbers")
    for i, r in enumerate(rows):
        if len(r) != columns or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in r
        ):
            raise f.fail(key, f"row {i + 1} is not {columns} numbers ({len(r)} entries; Chrono "
                         f"would read past its end)")  # fmt: skip
    out = np.array(rows, dtype=float)
    if not np.all(np.isfinite(out)) or not np.max(np.abs(out)) <= 1e9:
        raise f.fail(key, "holds a value that is not finite or beyond +-1e9")
    out = out[np.argsort(out[:, 0], kind="stable")]  # Chrono's interpolator sorts its points
    if not np.all(np.diff(out[:, 0]) > 0):
        raise f.fail(key, "has two rows at the same abscissa")
    return out


def _interp(x: np.ndarray, y: np.ndarray, at: float) -> tuple[float, float, bool]:
    """(value, slope, inside) of the piecewise-linear y(x) at ``at`` (end segments beyond).

    At a breakpoint the slope is the mean of the two segments meeting there.
    """
    slopes = np.diff(y) / np.diff(x)
    i = int(np.clip(np.searchsorted(x, at, side="right") - 1, 0, len(x) - 2))
    value = float(y[i] + slopes[i] * (at - x[i]))
    slope = float(slopes[i])
    hit = np.nonzero(np.isclose(x[1:-1], at, rtol=0.0, atol=1e-12))[0]
    if hit.size:
        j = int(hit[0]) + 1
        slope = float((slopes[j - 1] + slopes[j]) / 2)
    return value, slope, bool(x[0] <= at <= x[-1])


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """(intercept, slope, worst residual / max |y|) of the least-squares line through (x, y)."""
    a = np.column_stack([np.ones_like(x), x])
    (b, m), *_ = np.linalg.lstsq(a, y, rcond=None)
    scale = float(np.max(np.abs(y))) or 1.0
    return float(b), float(m), float(np.max(np.abs(a @ [b, m] - y))) / scale


def _curve(f: Fields, part: str, names: tuple[str, ...]) -> str | None:
    return next((f"{part}.{n}" for n in names if f.has(f"{part}.{n}")), None)


def spring_law(f: Fields, part: str, length: float) -> tuple[float, float, list[str]]:
    """``part``'s spring as pinsusp's (stiffness, free length) at the design ``length``.

    Args:
        f: the document's fields.
        part: ``Spring`` (or another TSDA object).
        length: the element's length at the design pose (m).

    Returns:
        (stiffness N/m, free length m, notes).

    Raises:
        ChronoFileError: no spring law, a malformed table, a rate that is not positive.
    """
    if f.has(f"{part}.Map Data"):
        raise f.fail(f"{part}.Map Data", "a spring given as a (length, speed) map is not "
                     "supported: pinsusp's spring is linear (give Spring Coefficient)")  # fmt: skip
    l0 = f.number(f"{part}.Free Length", positive=True)
    preload = f.number(f"{part}.Preload", default=0.0)
    notes: list[str] = []
    # the newest reader lets Spring Curve Data override Spring Coefficient; the older ones
    # took Spring Coefficient over their Curve Data
    chosen = _curve(f, part, ("Spring Curve Data", "Spring Coefficient", "Curve Data"))
    notes += _overridden(f, part, chosen, ("Spring Curve Data", "Spring Coefficient", "Curve Data"))
    table_key = None if chosen in (None, f"{part}.Spring Coefficient") else chosen
    if table_key is None:
        k = f.number(f"{part}.Spring Coefficient", positive=True)
        free = l0 + preload / k
    else:
        table = _table(f, table_key)
        x, y = table[:, 0], table[:, 1]
        b, m, resid = _line(x, y)
        if resid <= LINEAR_RTOL:
            k, at_design = m, b + m * (length - l0)
            notes.append(
                f"spring: {table_key} is a straight line (to {resid:.2g} of its largest "
                f"force): rate {k:.9g} N/m, force {b:.6g} N at the free length"
            )
        else:
            at_design, k, inside = _interp(x, y, length - l0)
            rates = np.diff(y) / np.diff(x)
            notes.append(
                f"spring: {table_key} is NONLINEAR (segment rates {rates.min():.6g} to "
                f"{rates.max():.6g} N/m); pinsusp's spring is linear: used the table's rate "
                f"{k:.6g} N/m and force {at_design:.6g} N at the design deflection "
                f"{length - l0:.6g} m" + ("" if inside else " (beyond the table: its end "
                "segment)") + ", so the design pose's force and rate are Chrono's; away from "
                "it they differ"
            )  # fmt: skip
        if not k > 0:
            raise f.fail(table_key, f"the rate at the design deflection is {k:.6g} N/m: "
                         "pinsusp's spring needs a positive rate")  # fmt: skip
        free = length + (preload - at_design) / k
    if preload:
        notes.append(f"spring: {part}.Preload {preload:g} N (Chrono's force P - k (L - L0)) is "
                     f"applied as the free length {free:.9g} m (Free Length {l0:g} m + "
                     "(P - table force) / k)")  # fmt: skip
    return k, free, notes


def _overridden(f: Fields, part: str, chosen: str | None, order: tuple[str, ...]) -> list[str]:
    """A NOT APPLIED note for each law of ``order`` present besides ``chosen`` (marked read)."""
    out = []
    for name in order:
        key = f"{part}.{name}"
        if chosen is not None and key != chosen and f.has(key):
            f.used.add(key)
            out.append(f"{part}: {key} NOT APPLIED: Chrono's reader takes {chosen} over it")
    return out


def damper_law(f: Fields, part: str, length: float, *, required: bool = True):
    """``part``'s damping as pinsusp's linear coefficient at the design pose.

    Args:
        f: the document's fields.
        part: ``Shock`` (or ``Spring``, whose ``Damping Coefficient`` makes it a
            spring-damper in Chrono).
        length: the element's length at the design pose (m; a ``Map Data``'s deformation).
        required: refuse an element without a damping law (else return ``None``).

    Returns:
        (damping N s/m, notes), or ``None`` when not ``required`` and there is none.
    """
    # the newest reader: Map Data over Damping Curve Data over Damping Coefficient; the older
    # ones read a Shock's Curve Data when it had no Damping Coefficient
    order = ("Map Data", "Damping Curve Data", "Damping Coefficient")
    order += ("Curve Data",) if part == "Shock" else ()
    chosen = _curve(f, part, order)
    if chosen is None:
        if not required:
            return None
        f.number(f"{part}.Damping Coefficient")  # the one-line "missing" error
    notes = _overridden(f, part, chosen, order)
    if chosen == f"{part}.Map Data":
        c, more = _map_damping(f, part, length)
    elif chosen == f"{part}.Damping Coefficient":
        c, more = f.number(chosen), []
        if not c >= 0:
            raise f.fail(chosen, f"must not be negative, got {c:g}")
        degr = [k for k in ("Degressivity Compression", "Degressivity Expansion")
                if f.has(f"{part}.{k}")]  # fmt: skip
        if len(degr) == 2:
            d = [f.number(f"{part}.{k}") for k in degr]
            more.append(f"damper: {part} is DEGRESSIVE (c v / (1 + d |v|), d = {d[0]:g} "
                        f"compression, {d[1]:g} expansion s/m); pinsusp's damper is linear: "
                        f"used its rate at v = 0, {c:g} N s/m")  # fmt: skip
    else:
        c, more = _curve_damping(f, chosen, _table(f, chosen))
    return c, notes + more


def _curve_damping(f: Fields, key: str, table: np.ndarray, where: str = "") -> tuple[float, list]:
    """A (speed, force) table's linear rate (exact, or linearised at v = 0 with a note)."""
    v, force = table[:, 0], table[:, 1]
    b, m, resid = _line(v, force)
    if resid <= LINEAR_RTOL:
        notes = [f"damper: {key}{where} is a straight line (to {resid:.2g} of its largest "
                 f"force): damping {m:.9g} N s/m"]  # fmt: skip
        if abs(b) > LINEAR_RTOL * float(np.max(np.abs(force))):
            notes.append(f"damper: {key}{where}'s force at v = 0, {b:.6g} N, NOT APPLIED")
        c = m
    else:
        _, c, _ = _interp(v, force, 0.0)
        rates = np.diff(force) / np.diff(v)
        notes = [
            f"damper: {key}{where} is NONLINEAR (segment rates {rates.min():.6g} to "
            f"{rates.max():.6g} N s/m); pinsusp's damper is linear: used the table's rate at "
            f"v = 0 (the mean of the two segments meeting there), {c:.6g} N s/m"
        ]
    if not c >= 0:
        raise f.fail(key, f"the damping rate at v = 0 is {c:.6g} N s/m: must not be negative")
    return c, notes


def _map_damping(f: Fields, part: str, length: float) -> tuple[float, list[str]]:
    """A ``Map Data`` shock: its (speed, force) curve at the design length, then linear."""
    key = f"{part}.Map Data"
    defs = f.get(f"{part}.Deformation", "the map's list of lengths")
    numbers = isinstance(defs, list) and all(
        isinstance(d, (int, float)) and not isinstance(d, bool) for d in defs
    )
    if not (numbers and len(defs) >= 2):
        raise f.fail(f"{part}.Deformation", "must be a list of at least 2 numbers")
    defs = np.array(defs, dtype=float)
    if not np.all(np.diff(defs) > 0):
        raise f.fail(f"{part}.Deformation", "must increase")
    table = _table(f, key, columns=len(defs) + 1)
    at = [_interp(defs, row[1:], length)[0] for row in table]
    curve = np.column_stack([table[:, 0], at])
    where = f" at the design length {length:.6g} m"
    if not defs[0] <= length <= defs[-1]:
        where += f" (beyond its Deformation {defs[0]:g}..{defs[-1]:g} m: the end columns' slope)"
    c, notes = _curve_damping(f, key, curve, where)
    static, _, _ = _interp(curve[:, 0], curve[:, 1], 0.0)
    if not math.isclose(static, 0.0, abs_tol=1e-9):
        notes.append(f"damper: {key} has a force {static:.6g} N at v = 0 (a spring part), "
                     "NOT APPLIED")  # fmt: skip
    return c, notes
