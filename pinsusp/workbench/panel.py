"""One tab's controls: built into ``client.gui`` (never the shared ``server.gui``).

:func:`build_panel` adds the widgets and returns them as a :class:`Panel`; the
session (:mod:`pinsusp.workbench.session`) attaches the callbacks.  Lengths are
shown in mm, ISO 8855 axes.
"""

from __future__ import annotations

from dataclasses import dataclass

from pinsusp.workbench.curves import SETTINGS

__all__ = ["CURVE_ASPECT", "Panel", "build_panel"]

#: Height / width of the curves figure.
CURVE_ASPECT = 1.25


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
    figure: object


def build_panel(gui, points: list[str], figure) -> Panel:
    """Add the workbench's widgets to ``gui`` (a tab's ``client.gui``).

    Args:
        gui: the tab's GUI API.
        points: the editable hardpoints (the dropdown's options).
        figure: the first curves figure (:class:`~pinsusp.workbench.figures.JsonFigure`).
    """
    t_lo, t_hi = (v * 1e3 for v in SETTINGS.travel)
    r_lo, r_hi = (v * 1e3 for v in SETTINGS.rack)
    curves = gui.add_panel()
    with curves.add_tab("Curves"):
        fig = gui.add_plotly(figure, aspect=CURVE_ASPECT)
    curves.dock_left()
    curves.set_width(620)
    title = gui.add_markdown("**pinsusp workbench**")
    status = gui.add_markdown("loading ...")
    with gui.add_folder("Hardpoint (ISO 8855, mm)"):
        point = gui.add_dropdown("point", tuple(points), initial_value=points[0])
        x = gui.add_number("x (mm)", 0.0, step=0.01)
        y = gui.add_number("y (mm)", 0.0, step=0.01)
        z = gui.add_number("z (mm)", 0.0, step=0.01)
        undo = gui.add_button("Undo", disabled=True)
        redo = gui.add_button("Redo", disabled=True)
    with gui.add_folder("Pose"):
        design_pose = gui.add_checkbox("design pose (edit)", True)
        travel = gui.add_slider("travel (mm)", t_lo, t_hi, 0.5, 0.0)
        rack = gui.add_slider("rack (mm)", r_lo, r_hi, 0.5, 0.0)
    with gui.add_folder("Changes against the file"):
        changes = gui.add_markdown("none")
    with gui.add_folder("Sensitivity of the point"):
        sensitivity = gui.add_markdown("...")
    with gui.add_folder("Targets and optimiser", expand_by_default=False):
        targets = gui.add_text("targets", "", hint="e.g. bump_steer=0@-50:50 camber_gain=-20")
        vary = gui.add_text("vary", "tie_rod_inner.z=-30:30mm", hint="NAME.AXIS=LO:HIunit, ...")
        optimise = gui.add_button("Optimise")
        cancel = gui.add_button("Cancel", disabled=True)
        progress = gui.add_progress_bar(0.0, animated=False)
        optimiser = gui.add_markdown("")
    with gui.add_folder("File", expand_by_default=False):
        open_path = gui.add_text("hardpoint file", "")
        open_ = gui.add_button("Open")
        save = gui.add_button("Save")
        saved = gui.add_markdown("")
    return Panel(
        title=title, status=status, point=point, x=x, y=y, z=z, design_pose=design_pose,
        travel=travel, rack=rack, undo=undo, redo=redo, changes=changes,
        sensitivity=sensitivity, targets=targets, vary=vary, optimise=optimise, cancel=cancel,
        progress=progress, optimiser=optimiser, open_path=open_path, open=open_, save=save,
        saved=saved, figure=fig,
    )  # fmt: skip
