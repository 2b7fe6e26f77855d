"""Axle rig figures: the axle sheet (one page per test), one PNG per panel, the front view.

Every figure is drawn from a test's JSON object (its ``columns``,
:mod:`pinsusp.viz.axle_columns`), so any axle test is plotted without code of its
own; both sides are on every panel (left solid, right dashed).  Files, in the
folder given (each written atomically: a reader never sees half a file):

- ``<axle>_<test>_<quantity>.png``: one per panel;
- ``<axle>_<test>_roll_centre_front_view.png``: the roll-centre migration
  (:mod:`pinsusp.viz.axle_front`), when the test has the roll-centre columns;
- the sheet: ``<stem>.pdf`` with one page per test (the panels and the front view)
  and ``<axle>_<test>_sheet.png`` per page; ``<stem>`` is ``<axle>_<test>_sheet``
  for one test, ``<axle>_sheet`` for several.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages

from pinsusp.axle.side_kc import METRICS as CORNER_METRICS
from pinsusp.io import atomic_write, save_figure
from pinsusp.viz.axle_columns import (
    BarPanel,
    Panel,
    bar_panels,
    display_unit,
    panels,
    test_tag,
    test_text,
)
from pinsusp.viz.axle_front import draw_front_view, has_front_view
from pinsusp.viz.plots import curve, plt

__all__ = [
    "SHEET_CORNER",
    "draw_page",
    "draw_panel",
    "sheet_panels",
    "write_axle_figures",
    "write_plots",
    "write_sheet",
]

#: Panels per row of a sheet page.
COLUMNS = 4
_BAR_TITLE = "ISO 8855; lateral outboard +, camber top outboard +, toe-in +"
_STYLE = {"left": {}, "right": {"ls": "--"}, "axle": {"color": "k"}}
#: The corner's per-side K&C panels (pinsusp.axle.side_kc) a sheet page carries; the
#: others (wheel-centre and track changes the point panels already show, spring length,
#: ...) are in the PNG-per-panel set only, so that a page stays readable.
SHEET_CORNER = ("caster", "kingpin_inclination", "scrub_radius", "trail", "bump_steer",
                "camber_gain", "motion_ratio", "wheel_rate")  # fmt: skip
_OFF_SHEET = {*CORNER_METRICS, "wheel_rate"} - {"steer", *SHEET_CORNER}


def _panels(payload: dict) -> list:
    """A sweep's curve panels, or a single-point test's bar panels."""
    return panels(payload) or bar_panels(payload)


def _draw_bars(ax, panel: BarPanel) -> None:
    """A bar pair (left, right) per quantity."""
    x = np.arange(len(panel.labels))
    ax.bar(x - 0.2, panel.left, 0.4, label="left")
    ax.bar(x + 0.2, panel.right, 0.4, label="right", hatch="//")
    ax.set_xticks(x, panel.labels, rotation=25, ha="right", fontsize=6)
    ax.set_ylabel(panel.ylabel, fontsize=7)
    ax.tick_params(axis="y", labelsize=7)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=6)
    ax.set_title(_BAR_TITLE, fontsize=7)


def draw_panel(ax, panel: Panel | BarPanel, *, small: bool = True) -> None:
    """Draw a panel's curves (both sides, or the axle's one), or its bars, on ``ax``."""
    if isinstance(panel, BarPanel):
        _draw_bars(ax, panel)
        return
    (label, y), *more = panel.curves
    curve(ax, panel.x, y, panel.xlabel, panel.ylabel, label=label, **_STYLE[label])
    for label, y in more:
        ax.plot(panel.x, y, lw=1.4, label=label, **_STYLE[label])
    if len(panel.curves) > 1:
        ax.legend(fontsize=6)
    if not small:
        ax.xaxis.label.set_fontsize(9)
        ax.yaxis.label.set_fontsize(9)
        ax.tick_params(labelsize=8)


def _header(payload: dict) -> str:
    rack, angle = payload.get("rack_travel_m"), payload.get("pitman_arm_angle_rad")
    at = "" if rack is None else f" at rack travel s = {1e3 * rack:g} mm"
    if angle is not None:
        at = f" at Pitman arm angle s = {math.degrees(angle):g} deg"
    conv = payload.get("conventions", "")
    conv = conv if isinstance(conv, str) else "the conventions: the --json object's 'conventions'"
    lines = textwrap.wrap(f"{payload.get('frame', 'ISO 8855')}; {conv}", 170)
    if len(lines) > 2:
        lines = [*lines[:1], lines[1][:150] + " ... (the --json object's 'conventions')"]
    return "\n".join([f"{payload.get('axle', 'axle')}: {test_text(payload)}{at}", *lines])


def sheet_panels(ps: list) -> list:
    """The panels a sheet page draws: all but the corner columns outside :data:`SHEET_CORNER`."""
    return [
        p for p in ps if isinstance(p, BarPanel) or display_unit(p.columns[0])[0] not in _OFF_SHEET
    ]


def draw_page(fig, payload: dict) -> list:
    """Draw one test's sheet page on ``fig``; returns the panels' axes (front view last)."""
    every = _panels(payload)
    ps = sheet_panels(every)
    bars = bool(ps) and isinstance(ps[0], BarPanel)
    front = has_front_view(payload)
    rows = max(1, math.ceil((len(ps) + (2 if front else 0)) / COLUMNS))
    height = 1.2 + 3.0 * rows
    fig.set_size_inches(16.0, height)
    # fixed margins (inches): tight_layout's search costs seconds on a page of panels
    grid = fig.add_gridspec(rows, COLUMNS, left=0.05, right=0.99, top=1.0 - 1.05 / height,
                            bottom=(1.0 if bars else 0.55) / height, wspace=0.28,
                            hspace=0.6 if bars else 0.42)  # fmt: skip
    axes = []
    for i, p in enumerate(ps):
        ax = fig.add_subplot(grid[i // COLUMNS, i % COLUMNS])
        draw_panel(ax, p)
        axes.append(ax)
    if front:
        i = len(ps)
        r, c = i // COLUMNS, i % COLUMNS
        span = grid[r, c : c + 2] if c + 2 <= COLUMNS else grid[r + 1, 0:2]
        ax = fig.add_subplot(span)
        draw_front_view(ax, payload, title=False)
        ax.set_title("roll-centre migration, front view", fontsize=8)
        axes.append(ax)
    head = _header(payload)
    if len(ps) < len(every):
        first, *rest = head.split("\n")
        head = "\n".join([f"{first} ({len(every) - len(ps)} more panels: the PNG files)", *rest])
    fig.suptitle(head, fontsize=9, y=1.0 - 0.1 / height, va="top")
    return axes


def write_plots(payload: dict, folder) -> list[Path]:
    """One PNG per panel and the front view (module docstring); returns the paths."""
    out = Path(folder)
    name, tag = payload.get("axle", "axle"), test_tag(payload)
    paths = []
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.12, top=0.88)
    for p in _panels(payload):
        ax.clear()
        draw_panel(ax, p, small=False)
        bars = isinstance(p, BarPanel)
        fig.subplots_adjust(bottom=0.3 if bars else 0.12)
        what = _BAR_TITLE if bars else f"ISO 8855; {', '.join(p.columns)}"
        ax.set_title(f"{name}: {test_text(payload)}\n{what}", fontsize=8)
        paths.append(save_figure(fig, out / f"{name}_{tag}_{p.key}.png", dpi=100))
    plt.close(fig)
    if has_front_view(payload):
        fig, ax = plt.subplots(figsize=(8.5, 4.4))
        draw_front_view(ax, payload)
        fig.tight_layout()
        paths.append(save_figure(fig, out / f"{name}_{tag}_roll_centre_front_view.png", dpi=100))
        plt.close(fig)
    return paths


def write_sheet(payloads: list[dict], folder) -> list[Path]:
    """The axle sheet: one PDF page per test and one PNG per page; returns the paths."""
    out = Path(folder)
    name = payloads[0].get("axle", "axle")
    tags = [test_tag(p) for p in payloads]
    stem = f"{name}_{tags[0]}_sheet" if len(payloads) == 1 else f"{name}_sheet"
    figs = []
    try:
        for payload in payloads:
            fig = plt.figure()
            draw_page(fig, payload)
            figs.append(fig)

        def write(fh) -> None:
            with PdfPages(fh) as pdf:
                for fig in figs:
                    pdf.savefig(fig)

        paths = [atomic_write(out / f"{stem}.pdf", write, binary=True)]
        for fig, tag in zip(figs, tags, strict=True):
            paths.append(save_figure(fig, out / f"{name}_{tag}_sheet.png", dpi=80))
    finally:
        for fig in figs:
            plt.close(fig)
    return paths


def write_axle_figures(payloads: list[dict], folder) -> dict[str, list[str]]:
    """Every test's PNGs, then the sheet, into ``folder``: ``{"sheet": [...], "plots": [...]}``."""
    plots = [p for payload in payloads for p in write_plots(payload, folder)]
    sheet = write_sheet(payloads, folder)
    return {"sheet": [str(p) for p in sheet], "plots": [str(p) for p in plots]}
