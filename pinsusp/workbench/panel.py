"""One tab's controls: built into ``client.gui`` (never the shared ``server.gui``).

:func:`build_panel` adds the widgets and returns them as a :class:`Panel`; the
session (:mod:`pinsusp.workbench.session`) attaches the callbacks.  Lengths are
shown in mm, ISO 8855 axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinsusp.workbench.curves import SETTINGS
from pinsusp.workbench.figures import chart_series, chart_title, meta_html

__all__ = ["CHART_HEIGHT", "CURVE_PANEL_WIDTH", "Panel", "build_panel"]

#: Height of one curve's chart (px): six charts and a tab bar in a 900 px high window.
CHART_HEIGHT = 90
#: Width of each of the two curve panels docked left (px).
CURVE_PANEL_WIDTH = 310


@dataclass
class Panel:
    """The widgets of one tab (viser GUI handles)."""

    title: object
    status: object
    point: object
    x: object
    y: object
    z: object
    design_pose: object
    travel: object
    rack: object
    undo: object
    redo: object
    changes: object
    sensitivity: object
    sensitivity_data: object
    targets: object
    vary: object
    optimise: object
    cancel: object
    progress: object
    optimiser: object
    open_path: object
    open: object
    save: object
    saved: object
    ride: object
    meta: object
    charts: dict


def _charts(gui, plots, series, ranges) -> dict:
    """Two panels docked left, half of the curves each (uPlot charts)."""
    half = (len(plots) + 1) // 2
    charts = {}
    for k, group in reversed(list(enumerate((plots[:half], plots[half:])))):
        panel = gui.add_panel()  # docked left, the last one added at the edge
        with panel.add_tab(f"Curves {k + 1}/2"):
            for sweep, metric in group:
                lo, hi = (v * 1e3 for v in ranges[sweep])
                opts = series(sweep)
                empty = (np.array([lo, hi]), *(np.full(2, np.nan) for _ in opts[1:]))
                charts[(sweep, metric)] = gui.add_uplot(
                    empty, opts, title=chart_title(sweep, metric),
                    height=CHART_HEIGHT, legend={"show": False},
                    cursor={"show": False},
                    scales={"x": {"time": False}, "y": {"auto": True}},
                    axes=({"size": 28}, {"size": 44}),
                )  # fmt: skip
        panel.dock_left()
        panel.set_width(CURVE_PANEL_WIDTH)
    return charts


def build_panel(gui, points: list[str], plots, *, series=chart_series, ranges=None,
                steps: int = SETTINGS.steps, rack_label: str = "rack (mm)") -> Panel:  # fmt: skip
    """Add the workbench's widgets to ``gui`` (a tab's ``client.gui``).

    Args:
        gui: the tab's GUI API.
        points: the editable hardpoints (the dropdown's options).
        plots: the curves, (sweep, metric) each, in order.
        series: sweep -> a chart's series options (the corner's: ``chart_series``).
        ranges: sweep -> (least, greatest) abscissa (m); default the corner's sweeps'.
        steps: the points of each sweep.
        rack_label: the steering slider's label (its unit the slider's: mm, or deg).
    """
    ranges = ranges or {"travel": SETTINGS.travel, "rack": SETTINGS.rack}
    t_lo, t_hi = (v * 1e3 for v in ranges["travel"])
    r_lo, r_hi = (v * 1e3 for v in ranges["rack"])
    t_step = (t_hi - t_lo) / (steps - 1)  # the sliders move along the sweeps' points
    r_step = (r_hi - r_lo) / (steps - 1)
    charts = _charts(gui, plots, series, ranges)
    title = gui.add_markdown("**pinsusp workbench**")
    meta = gui.add_html(meta_html(0, "loading", ""))
    status = gui.add_markdown("loading ...")
    ride = gui.add_markdown("at ride height: ...")
    with gui.add_folder("Hardpoint (ISO 8855, mm)"):
        point = gui.add_dropdown("point", tuple(points), initial_value=points[0])
        x = gui.add_number("x (mm)", 0.0, step=0.01)
        y = gui.add_number("y (mm)", 0.0, step=0.01)
        z = gui.add_number("z (mm)", 0.0, step=0.01)
        undo = gui.add_button("Undo", disabled=True)
        redo = gui.add_button("Redo", disabled=True)
    with gui.add_folder("Pose"):
        design_pose = gui.add_checkbox("design pose (edit)", True)
        travel = gui.add_slider("travel (mm)", t_lo, t_hi, t_step, 0.0)
        rack = gui.add_slider(rack_label, r_lo, r_hi, r_step, 0.0)
    with gui.add_folder("Changes against the file"):
        changes = gui.add_markdown("none")
    with gui.add_folder("Sensitivity of the point"):
        sensitivity = gui.add_markdown("...")
        sensitivity_data = gui.add_html("")  # the numbers unrounded, hidden (session.py)
    with gui.add_folder("Targets and optimiser", expand_by_default=False):
        targets = gui.add_text("targets", "", hint="e.g. bump_steer=0@-50:50 camber_gain=-20")
        vary = gui.add_text("vary", "tie_rod_inner.z=-30:30mm", hint="NAME.AXIS=LO:HIunit, ...")
        optimise = gui.add_button("Optimise")
        cancel = gui.add_button("Cancel", disabled=True)
        progress = gui.add_progress_bar(0.0, animated=False)
        optimiser = gui.add_markdown("")
    with gui.add_folder("File", expand_by_default=False):
        open_path = gui.add_text(
            "hardpoint file",
            "",
            hint="a path on the server: a hardpoint file (on an axle, or an axle file)",
        )
        open_ = gui.add_button("Open")
        save = gui.add_button("Save")
        saved = gui.add_markdown("")
    return Panel(
        title=title, status=status, point=point, x=x, y=y, z=z, design_pose=design_pose,
        travel=travel, rack=rack, undo=undo, redo=redo, changes=changes,
        sensitivity=sensitivity, sensitivity_data=sensitivity_data, targets=targets,
        vary=vary, optimise=optimise, cancel=cancel,
        progress=progress, optimiser=optimiser, open_path=open_path, open=open_, save=save,
        saved=saved, ride=ride, meta=meta, charts=charts,
    )  # fmt: skip
