"""What a tab's session asks of the design it edits: the corner's engine.

A :class:`CornerEngine` (this module) or an
:class:`~pinsusp.workbench.axle.AxleEngine` tells the session
(:mod:`pinsusp.workbench.session`) how to evaluate an edited hardpoint document,
which curves to draw and how, the 3D parts at a pose and where the handles are.
The session's edits, undo/redo, workers and files are the same for both.

World coordinates: Pinocchio's world, the ISO 8855 chassis frame with its origin
at the (left) corner's frame 0 (``lower_arm_pivot`` of a MacPherson strut) (m).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from pinsusp.errors import InputError
from pinsusp.viz.scene import camera_view, part_poses, scene_parts
from pinsusp.workbench import curves as eng
from pinsusp.workbench import figures
from pinsusp.workbench.state import DesignState

__all__ = ["CORNER_PLOTS", "CornerEngine"]

#: The corner's charts: (sweep, metric).
CORNER_PLOTS = tuple(("travel", m) for m in eng.TRAVEL_CURVES) + tuple(
    ("rack", m) for m in eng.RACK_CURVES
)


class CornerEngine:
    """One corner: ``pinsusp kc``'s sweeps (:mod:`pinsusp.workbench.curves`)."""

    plots = CORNER_PLOTS
    #: sweep -> (least, greatest) abscissa (m) and the points of each sweep
    ranges: ClassVar[dict] = {"travel": eng.SETTINGS.travel, "rack": eng.SETTINGS.rack}
    steps = eng.SETTINGS.steps
    #: the steering slider's label (its value / 1e3 is what :meth:`pose` takes as ``rack``)
    rack_label = "rack (mm)"
    #: the sweeps of the sensitivity panel and the optimiser (``pinsusp kc``'s defaults)
    kc_settings = eng.SETTINGS
    #: what the sensitivity panel's numbers are (markdown)
    sensitivity_text = "`pinsusp sensitivity`, at ride height"
    #: what the optimiser fits (markdown)
    optimiser_text = "the corner (`pinsusp optimise`)"
    assembles_text = "the design assembles over both sweeps (51 points each)"

    def close(self) -> None:
        """Nothing to release."""

    def evaluate(self, doc: dict, where: str, on_assembled=None) -> eng.Evaluation:
        """:func:`pinsusp.workbench.curves.evaluate`."""
        return eng.evaluate(doc, where, on_assembled=on_assembled)

    def reopen(self, path: str) -> tuple[DesignState, CornerEngine]:
        """The design of the hardpoint file ``path`` (Open), and this engine.

        Raises:
            InputError: ``path`` is an axle file (its panel is another: a workbench of its own).
            UnknownModelError, ModelFileError: no such file, or an invalid one.
        """
        from pinsusp.workbench.axle import is_axle_file

        if is_axle_file(path):
            raise InputError(f"{path} is an axle file: open it in a workbench of its own "
                             f"(pinsusp workbench {path})")  # fmt: skip
        return DesignState.open(path), self

    @staticmethod
    def sensitivity(doc: dict, where: str, point: str, progress=None):
        """:func:`pinsusp.workbench.curves.sensitivity`."""
        return eng.sensitivity(doc, where, point, progress=progress)

    def pose(self, ev, travel: float, rack: float, *, design: bool) -> np.ndarray:
        """:func:`pinsusp.workbench.curves.pose`."""
        return eng.pose(ev, travel, rack, design=design)

    @staticmethod
    def model(ev):
        """The evaluation's model (what :meth:`parts` and :meth:`frame_points` take)."""
        return ev.susp

    @staticmethod
    def parts(susp, q: np.ndarray) -> list:
        """(part, world pose 4x4) of every drawn part at ``q`` (the MeshCat viewer's)."""
        parts = scene_parts(susp)
        return list(zip(parts, part_poses(susp, parts, q)[0], strict=True))

    @staticmethod
    def frame_points(susp, q: np.ndarray, names) -> dict[str, np.ndarray]:
        """:func:`pinsusp.workbench.curves.frame_points`."""
        return eng.frame_points(susp, q, names)

    @staticmethod
    def camera(susp) -> tuple:
        """(up, position, look-at) of the start camera (m)."""
        view = camera_view(susp)
        return view["up"], view["centre"] + 1.3 * view["position"], view["centre"]

    @staticmethod
    def curves(ev) -> dict:
        """:func:`pinsusp.workbench.figures.curves_of` of the evaluation."""
        return figures.curves_of(ev.result, CORNER_PLOTS)

    @staticmethod
    def absent(ev) -> dict[str, str]:
        """Metric -> why the design has none."""
        return ev.result.absent

    @staticmethod
    def ride_text(ev) -> str:
        """The line of values at ride height (``ev`` ``None``: not yet)."""
        return figures.ride_height_text(CORNER_PLOTS, None if ev is None else ev.result.at_start)

    @staticmethod
    def series(sweep: str) -> tuple[dict, ...]:
        """:func:`pinsusp.workbench.figures.chart_series`."""
        return figures.chart_series(sweep)

    @staticmethod
    def chart_data(key, current, ghost, targets, cursor_mm: float):
        """:func:`pinsusp.workbench.figures.chart_data`."""
        return figures.chart_data(key, current, ghost, targets, cursor_mm)
