"""An axle test's columns as plot panels: both sides on each panel, units and conventions.

Built from the JSON object of any axle test (``payload(run)`` of
:mod:`pinsusp.axle.rig` or :mod:`pinsusp.axle.steer_report`, or any later
test's), never from the test's name: every numeric column pair
``left_<quantity>_<unit>`` / ``right_<quantity>_<unit>`` becomes one panel with
both sides, every other numeric column that varies one panel of its own, all
against the **abscissa**: ``payload["abscissa"]`` if the test names one, else
the first column whose values rise or fall strictly (parallel, opposite: the left
wheel's travel ``y_left_m``; single: the swept side's; steer: the rack travel
``s_m``).  Units come from the name's suffix (``_rad`` -> deg, ``_m`` -> mm,
``_rad_per_m`` -> deg/mm, ``_rad_per_rad`` -> deg/deg, ...).  The steering
coordinate s is the test's (``s_m``: rack travel, shown in mm; ``s_rad``: an angle
such as a Pitman arm's, shown in deg, named by the object's ``steering_input``), and
so is the unit of the per-side ``steering_ratio`` = d steer / ds (:func:`steering_unit`).
A side's point coordinates (``<point>_x_m``, ``_y_m``, ``_z_m``) are drawn as changes
from the reference pose (the abscissa's zero, or the first point when the range does
not hold it), the lateral one positive **outboard** on both sides (the half-track change); the
instant centres are left to the front view (:mod:`pinsusp.viz.axle_front`: they go
to infinity).  Conventions as docs/axle.md: ISO 8855, camber + top outboard and
toe + toe-in on both sides, steer + to the left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pinsusp.axle.side_kc import METRICS as CORNER_METRICS
from pinsusp.model.kc_columns import METRIC_BY_NAME

__all__ = [
    "SIDES",
    "BarPanel",
    "Panel",
    "abscissa",
    "bar_panels",
    "display_unit",
    "panels",
    "reference_index",
    "steering_unit",
    "test_tag",
    "test_text",
    "values",
]

SIDES = ("left", "right")
_DEG = 180.0 / math.pi

#: Name suffix -> (scale to the display unit, display unit); the longest match wins.
_UNITS = (
    ("_rad_per_rad", 1.0, "deg/deg"),
    ("_rad_per_m", _DEG * 1e-3, "deg/mm"),
    ("_N_m_per_deg", 1.0, "N m/deg"),
    ("_Nm_per_deg", 1.0, "N m/deg"),
    ("_deg_per_deg", 1.0, "deg/deg"),
    ("_N_per_m", 1e-3, "N/mm"),
    ("_N_m", 1.0, "N m"),
    ("_nm", 1.0, "N m"),
    ("_Nm", 1.0, "N m"),
    ("_percent", 1.0, "%"),
    ("_rad", _DEG, "deg"),
    ("_deg", 1.0, "deg"),
    ("_m", 1e3, "mm"),
    ("_N", 1.0, "N"),
)

#: Quantity -> (axis label with its convention, or the label and a display override).
_LABELS: dict[str, str | tuple[str, float, str]] = {
    "camber": "camber (deg, top outboard +)",
    "toe": "toe (deg, toe-in +)",
    "steer": "road-wheel steer δ (deg, ISO + left)",
    "steer_rate": "dδ/ds ({unit})",
    "mean_steer": "mean steer (δL + δR)/2 (deg, + left)",
    "inner_steer": "inner angle into the turn δi (deg)",
    "outer_steer": "outer angle into the turn δo (deg)",
    "toe_out_on_turns": "toe-out on turns δi − δo (deg)",
    "ackermann_inner_ideal": "Ackermann inner angle δi,ideal (deg)",
    "ackermann": "Ackermann (%, 100 ideal, 0 parallel)",
    "turning_circle_kerb_to_kerb": ("turning circle, kerb to kerb (m)", 1.0, "m"),
    "hand_wheel_angle": "hand-wheel angle θ (deg, + steers left)",
    "steering_ratio": "overall steering ratio θ/δm (-)",
    "roll_centre_height": "roll-centre height (mm, above the contact-point line)",
    "roll_centre_lateral": "roll-centre lateral (mm, from the centreline, + left)",
    "force_roll_centre_height": "force-based roll-centre height (mm)",
    "force_roll_centre_lateral": "force-based roll-centre lateral (mm, + left)",
    "camber_ground": "camber to the ground (deg, top outboard +)",
    "toe_ground": "toe to the ground (deg, toe-in +)",
    "roll_camber": "roll camber (deg/deg of body roll)",
    "roll_steer": "roll steer (deg/deg of body roll)",
}

#: The abscissa columns' axis labels.
_ABSCISSA = {
    "y_left_m": "left wheel travel y_L (mm, bump +)",
    "y_right_m": "right wheel travel y_R (mm, bump +)",
    "s_m": "rack travel s (mm, + to the vehicle's left)",
    "roll_angle_rad": "body roll angle φ (deg)",
}

#: How the tests describe themselves on a page (display text only; any other test: its name).
_TEST_TEXT = {
    "parallel": "parallel wheel travel (y_R = y_L)",
    "opposite": "opposite wheel travel (y_R = −y_L: left up, right down)",
    "single": "single wheel travel ({swept} moving, {held} held at y = 0)",
    "steer": "steering test (both wheels at their design heights)",
}

#: Columns not drawn as panels: the driven inputs and the check; also an axle point's
#: world ``<p>_y_m`` / ``<p>_z_m`` where ``<p>_lateral_m`` / ``<p>_height_m`` exist (the
#: roll centres: drawn as height and lateral, and in the front view; not a side's columns).
_SKIP = {"s_m", "s_rad", "y_left_m", "y_right_m", "closure_residual_m"}
_AS = {"_y_m": "_lateral_m", "_z_m": "_height_m"}

#: Panels first in this order, the rest in column order.
_FIRST = ("camber", "toe", "steer", "wheel_centre_y", "contact_y", "roll_centre_height",
          "roll_centre_lateral", "ackermann", "toe_out_on_turns")  # fmt: skip


@dataclass(frozen=True)
class Panel:
    """One panel: the curves of a quantity against the abscissa (display units).

    Attributes:
        key: the file-name part (``camber``, ``wheel_centre_y``, ``roll_centre_height``).
        ylabel: the axis label, with unit and convention.
        xlabel: the abscissa's label.
        x: the abscissa (display unit).
        curves: (label, values) per curve: ``left``/``right``, or the axle's one.
        columns: the columns drawn, in curve order.
    """

    key: str
    ylabel: str
    xlabel: str
    x: np.ndarray
    curves: tuple[tuple[str, np.ndarray], ...]
    columns: tuple[str, ...]


@dataclass(frozen=True)
class BarPanel:
    """One panel of a single-point test: per quantity of one unit, a left and a right bar.

    Attributes:
        key: the file-name part (the display unit's name: ``mm``, ``deg``, ``N``).
        ylabel: the axis label.
        labels: the quantities, one bar pair each.
        left: the left side's values (display unit).
        right: the right side's (a lateral change outboard +, as :class:`Panel`'s).
        columns: the entries drawn, left then right per quantity.
    """

    key: str
    ylabel: str
    labels: tuple[str, ...]
    left: np.ndarray
    right: np.ndarray
    columns: tuple[str, ...]


def display_unit(name: str) -> tuple[str, float, str]:
    """(quantity, scale, display unit) of a column name (``left_`` / ``right_`` removed)."""
    for side in SIDES:
        if name.startswith(side + "_"):
            name = name[len(side) + 1 :]
    for suffix, scale, unit in _UNITS:
        if name.endswith(suffix):
            return name[: -len(suffix)], scale, unit
    return name, 1.0, "-"


def steering_unit(payload: dict) -> str:
    """The unit of the test's steering coordinate s: ``rad`` (an angle) or ``m`` (a rack).

    From the object's ``steering_unit``, its ``s_rad`` column or its
    ``pitman_arm_angle_rad`` entry; otherwise ``m``.
    """
    unit = payload.get("steering_unit")
    if unit in ("m", "rad"):
        return unit
    angle = "s_rad" in payload.get("columns", {}) or "pitman_arm_angle_rad" in payload
    return "rad" if angle else "m"


def _abscissa_label(payload: dict, name: str, unit: str) -> str:
    """The abscissa's axis label: :data:`_ABSCISSA`'s, an angle s by its input's name."""
    if name in _ABSCISSA:
        return _ABSCISSA[name]
    if name == "s_rad":
        what = payload.get("steering_input") or "steering angle"
        return f"{what} s ({unit}, + steers left)"
    return f"{display_unit(name)[0].replace('_', ' ')} ({unit})"


def values(col) -> np.ndarray | None:
    """A column as floats (``None`` -> NaN), or ``None``: not numeric."""
    if any(isinstance(v, (str, bool)) for v in col):
        return None
    return np.array([np.nan if v is None else float(v) for v in col], dtype=float)


def abscissa(payload: dict) -> str:
    """The column the test sweeps (module docstring).

    Raises:
        ValueError: no column rises or falls strictly.
    """
    cols = payload["columns"]
    named = payload.get("abscissa")
    if named in cols:
        return named
    for name, col in cols.items():
        v = values(col)
        if v is None or len(v) < 2 or not np.all(np.isfinite(v)):
            continue
        d = np.diff(v)
        if np.all(d > 0) or np.all(d < 0):
            return name
    raise ValueError(f"axle test {payload.get('test')!r}: no swept column to plot against")


def reference_index(x: np.ndarray) -> int:
    """The point nearest the abscissa's zero (the design pose when the range holds it)."""
    return int(np.argmin(np.abs(x)))


def test_tag(payload: dict) -> str:
    """The test's part of file names: its name, and the swept side when one is held."""
    test = str(payload.get("test", "test"))
    return f"{test}_{payload['swept_side']}" if payload.get("held_side") else test


def test_text(payload: dict) -> str:
    """The test described in words, for a page's title."""
    test = str(payload.get("test", "test"))
    text = _TEST_TEXT.get(test, f"{test} test")
    return text.format(swept=payload.get("swept_side"), held=payload.get("held_side"))


def _label(quantity: str, scale: float, unit: str) -> tuple[str, float, str]:
    known = _LABELS.get(quantity)
    if isinstance(known, tuple):
        return known
    text = (known or "{what} ({unit})").format(what=quantity.replace("_", " "), unit=unit)
    return text, scale, unit


def _point_change(quantity: str, unit: str) -> tuple[str, str] | None:
    """(point, axis) of a side's point coordinate in m (``wheel_centre_y``), else ``None``."""
    if unit != "mm" or quantity[-2:] not in ("_x", "_y", "_z"):
        return None
    return quantity[:-2], quantity[-1]


_AXIS_TEXT = {"x": "ISO + forward", "y": "outboard +", "z": "ISO + up"}


#: A side's corner K&C columns (pinsusp.axle.side_kc) take the corner's labels, or these.
_CORNER = {*CORNER_METRICS, "wheel_rate"} - {"steer"}
_CORNER_LABELS = {
    "wheel_rate": "wheel rate dFz/dy, tyre removed (N/mm)",
    "roll_centre_height": "one-side roll-centre height (mm, as pinsusp kc)",
    "steering_ratio": "d steer / d rack (deg/mm, ISO + left)",
    "camber_gain": "dγ/dy, camber gain (deg/m)",
    "bump_steer": "d toe/dy, bump steer (deg/m)",
}
#: The per-side steering ratio's label when s is an angle (its column keeps the corner's
#: ``_rad_per_m`` name; its values are rad of steer per rad of s).
_STEERING_RATIO_ANGLE = "d steer / ds (deg/deg, ISO + left)"


def _side_panel(cols, quantity, names, x, xlabel, ref, key, s_unit="m") -> Panel:
    _, scale, unit = display_unit(names[0])
    ylabel, scale, unit = _label(quantity, scale, unit)
    if quantity == "steering_ratio" and s_unit == "rad":  # d steer / ds, s an angle
        ylabel, scale, unit = _STEERING_RATIO_ANGLE, 1.0, "deg/deg"
    elif quantity in _CORNER:  # the corner's display unit and label (pinsusp kc's)
        m = METRIC_BY_NAME[quantity]
        scale, unit = m.scale, m.display_unit
        ylabel = _CORNER_LABELS.get(quantity, f"{m.label} ({unit})")
    point = _point_change(quantity, unit)
    curves = []
    for side, name in zip(SIDES, names, strict=True):
        v = values(cols[name]) * scale
        if point is not None:
            v = v - v[ref]
            if point[1] == "y" and side == "right":
                v = -v
        curves.append((side, v))
    if point is not None:
        what = point[0].replace("_", " ")
        ylabel = f"{what} {point[1]} change (mm, {_AXIS_TEXT[point[1]]})"
    return Panel(key, ylabel, xlabel, x, tuple(curves), tuple(names))


def panels(payload: dict) -> list[Panel]:
    """The panels of a test (module docstring), in drawing order; none without ``columns``."""
    if "columns" not in payload:
        return []
    cols = payload["columns"]
    xname = abscissa(payload)
    _, xs, xu = display_unit(xname)
    x = values(cols[xname]) * xs
    xlabel = _abscissa_label(payload, xname, xu)
    s_unit = steering_unit(payload)
    ref = reference_index(x)
    out: list[Panel] = []
    sided = tuple(f"{s}_" for s in SIDES)
    axle_level = {display_unit(n)[0] for n in cols if not n.startswith(sided)}
    for name, col in cols.items():
        if name == xname or name in _SKIP:
            continue
        if not name.startswith(sided) and any(
            name.endswith(k) and name[: -len(k)] + v in cols for k, v in _AS.items()
        ):
            continue
        v = values(col)
        if v is None or not np.any(np.isfinite(v)):
            continue
        if name.startswith("left_"):
            other = "right_" + name[5:]
            quantity = display_unit(name)[0]
            if other in cols and values(cols[other]) is not None and "instant_centre" not in name:
                key = f"{quantity}_per_side" if quantity in axle_level else quantity
                panel = _side_panel(cols, quantity, (name, other), x, xlabel, ref, key, s_unit)
                out.append(panel)
            continue
        if name.startswith("right_") or np.all(v == v[0]):
            continue
        quantity, scale, unit = display_unit(name)
        ylabel, scale, _ = _label(quantity, scale, unit)
        out.append(Panel(quantity, ylabel, xlabel, x, (("axle", v * scale),), (name,)))
    rank = {k: i for i, k in enumerate(_FIRST)}
    return sorted(out, key=lambda p: rank.get(p.key, len(rank)))


def _scalar_table(payload: dict) -> dict:
    """The object's first table of per-side numbers (``left_*`` / ``right_*`` -> value)."""
    for v in payload.values():
        if (
            isinstance(v, dict)
            and v
            and all(
                k.startswith(("left_", "right_")) and isinstance(x, (int, float))
                for k, x in v.items()
            )
        ):
            return v
    return {}


def bar_panels(payload: dict) -> list[BarPanel]:
    """A test of one point (no ``columns``, e.g. a static load): its per-side numbers as bars.

    The first table of ``left_<quantity>_<unit>`` / ``right_...`` numbers in the
    object gives one panel per display unit, a bar pair per quantity.
    """
    table = _scalar_table(payload)
    groups: dict[str, list] = {}
    for name in table:
        other = "right_" + name[5:]
        if not name.startswith("left_") or other not in table:
            continue
        quantity, scale, unit = display_unit(name)
        lateral = _point_change(quantity, unit) is not None and quantity.endswith("_y")
        sign = -1.0 if lateral else 1.0
        groups.setdefault(unit, []).append(
            (quantity, scale * table[name], sign * scale * table[other], name, other)
        )
    return [
        BarPanel(
            unit.replace("/", "_per_"),
            f"per side ({unit})",
            tuple(g[0].replace("_", " ") for g in rows),
            np.array([g[1] for g in rows]),
            np.array([g[2] for g in rows]),
            tuple(c for g in rows for c in g[3:]),
        )
        for unit, rows in groups.items()
    ]
