"""The workbench's curves as one Plotly figure (JSON text, drawn by the local plotly.js).

The figure is built here as a plain dict and serialised once per update
(``json.dumps``: floats as ``repr``, so the page holds the numbers the engine
computed, in display units; non-finite values become ``null``), which costs
well under a millisecond, where a ``plotly.graph_objects.Figure`` validates
every property.  viser's Plotly element only calls the figure's ``to_json``
(:class:`JsonFigure`).

Each subplot holds up to three traces, told apart by ``meta.role``:
``"current"`` (the design), ``"ghost"`` (the previous design) and ``"target"``
(the targets on that metric); ``meta.metric`` and ``meta.sweep`` name the
curve.  ``layout.meta`` carries the update's ``revision`` (a counter the page's
tests and the benchmark wait for), the design's status and the tab's ``token``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from pinsusp.analysis.kc_metrics import METRIC_BY_NAME

__all__ = ["COLUMNS", "JsonFigure", "curve_figure", "curves_of"]

#: Subplots per row.
COLUMNS = 3
_SHORT = {
    "camber": "camber",
    "toe": "toe",
    "bump_steer": "bump steer",
    "caster": "caster",
    "kingpin_inclination": "KPI",
    "scrub_radius": "scrub radius",
    "trail": "trail",
    "motion_ratio": "motion ratio",
    "wheel_rate": "wheel rate",
    "roll_centre_height": "roll-centre height",
    "half_track_change": "track change",
}
_CURRENT, _GHOST, _TARGET = "#1f5fbf", "#b0b0b0", "#d62728"


class JsonFigure:
    """A figure already serialised: what viser's ``add_plotly`` needs (``to_json``)."""

    def __init__(self, text: str) -> None:
        self.text = text

    def to_json(self) -> str:
        """The figure's JSON text."""
        return self.text


def curves_of(result, plots) -> dict:
    """(sweep, metric) -> (abscissa mm, values in display units) of a :class:`KCResult`."""
    out = {}
    for sweep, metric in plots:
        sw = result.travel if sweep == "travel" else result.rack
        x = np.asarray(sw.columns[sw.abscissa]) * 1e3
        y = np.asarray(sw.columns[metric]) * METRIC_BY_NAME[metric].scale
        out[(sweep, metric)] = (x, y)
    return out


def _list(a) -> list:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(a, dtype=float)]


def _axis(i: int, n: int) -> tuple[list[float], list[float]]:
    rows = math.ceil(n / COLUMNS)
    r, c = divmod(i, COLUMNS)
    gx, gy = 0.08, 0.07
    w = (1.0 - gx * (COLUMNS - 1)) / COLUMNS
    h = (1.0 - gy * (rows - 1)) / rows
    x0 = c * (w + gx)
    y1 = 1.0 - r * (h + gy)
    return [x0, x0 + w], [y1 - h, y1]


def _trace(i: int, x, y, role: str, sweep: str, metric: str, **style) -> dict:
    k = "" if i == 0 else str(i + 1)
    return {
        "type": "scatter",
        "x": _list(x),
        "y": _list(y),
        "xaxis": f"x{k}",
        "yaxis": f"y{k}",
        "name": f"{metric} ({role})",
        "meta": {"role": role, "sweep": sweep, "metric": metric},
        "hovertemplate": "%{x:.1f} mm: %{y:.4g}<extra></extra>",
        **style,
    }


def curve_figure(
    plots,
    current: dict | None,
    ghost: dict | None,
    at_ride: dict | None,
    targets,
    cursor: tuple[float, float],
    *,
    revision: int,
    status: str,
    token: str = "",
) -> str:
    """The figure's JSON text.

    Args:
        plots: (sweep, metric) per subplot, in order.
        current: :func:`curves_of` of the design (``None``: nothing to draw).
        ghost: :func:`curves_of` of the previous design, or ``None``.
        at_ride: metric -> value at the ride height (SI), or ``None``.
        targets: :class:`~pinsusp.study.optimise.Target` list.
        cursor: (travel mm, rack mm) of the pose shown.
        revision: the update's number (``layout.meta.revision``).
        status: ``"ok"`` or the failure sentence (``layout.meta.status``).
        token: names the tab's session (``layout.meta.token``).
    """
    data, layout, shapes, notes = [], {}, [], []
    n = len(plots)
    for i, (sweep, metric) in enumerate(plots):
        m = METRIC_BY_NAME[metric]
        key = (sweep, metric)
        if ghost is not None and key in ghost:
            gx, gy = ghost[key]
            data.append(_trace(i, gx, gy, "ghost", sweep, metric,
                               mode="lines", line={"color": _GHOST, "width": 1.5,
                                                   "dash": "dash"}))  # fmt: skip
        if current is not None:
            cx, cy = current[key]
            data.append(_trace(i, cx, cy, "current", sweep, metric,
                               mode="lines", line={"color": _CURRENT, "width": 2}))  # fmt: skip
        for t in targets:
            if t.metric != metric or sweep != "travel":
                continue
            if t.value is not None:
                style = {"mode": "markers", "marker": {"color": _TARGET, "size": 8, "symbol": "x"}}
                data.append(_trace(i, [0.0], [t.value], "target", sweep, metric, **style))
            else:
                style = {"mode": "lines", "line": {"color": _TARGET, "dash": "dot"}}
                data.append(_trace(i, t.travel_mm, t.curve, "target", sweep, metric, **style))
        k = "" if i == 0 else str(i + 1)
        xd, yd = _axis(i, n)
        against = "travel (mm)" if sweep == "travel" else "rack (mm)"
        bottom = i >= n - COLUMNS
        layout[f"xaxis{k}"] = {"domain": xd, "anchor": f"y{k}", "zeroline": False,
                               "title": {"text": against if bottom else ""}}  # fmt: skip
        layout[f"yaxis{k}"] = {"domain": yd, "anchor": f"x{k}", "zeroline": False}
        value = "" if at_ride is None else f": {at_ride[metric] * m.scale:.4g}"
        notes.append({
            "text": f"{_SHORT.get(metric, metric)} ({m.display_unit}){value}",
            "xref": "paper", "yref": "paper", "x": xd[0], "y": yd[1],
            "xanchor": "left", "yanchor": "bottom", "showarrow": False, "font": {"size": 11},
        })  # fmt: skip
        pos = cursor[0] if sweep == "travel" else cursor[1]
        shapes.append({"type": "line", "xref": f"x{k}", "yref": f"y{k} domain",
                       "x0": pos, "x1": pos, "y0": 0, "y1": 1,
                       "line": {"color": "#555", "width": 1}})  # fmt: skip
    layout.update(
        showlegend=False,
        margin={"l": 40, "r": 10, "t": 24, "b": 36},
        font={"size": 10},
        annotations=notes,
        shapes=shapes,
        meta={"revision": int(revision), "status": status, "token": token},
        paper_bgcolor="white",
        plot_bgcolor="white",
    )
    return json.dumps({"data": data, "layout": layout, "config": {"displayModeBar": False}})
