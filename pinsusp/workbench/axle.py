"""The workbench on an axle file: both corners, edits of the left one (the right mirrors it).

The design edited is the axle's (left) corner file, a hardpoint document as for a
corner.  An evaluation is what ``pinsusp axle`` gives for the edited files: the
edited corner is written (as Save writes it, :meth:`DesignState.saved`) with the
axle file pointing at it into the tab's own temporary folder, and
:func:`pinsusp.axle.load_axle` and :func:`pinsusp.axle.rig.run_test` (``parallel``,
:data:`TRAVEL`, :data:`STEPS` points: ``pinsusp axle FILE --steps 51``) run on
them; the curves are the per-side columns of :func:`pinsusp.axle.rig.pose_columns`
(``left_camber_rad``, ``right_toe_rad``, ...; the columns of ``--json``).  A
separate ``right`` corner file, if the axle has one, is not edited.

The pose slider moves the axle's steering coordinate: a rack's travel (mm, -50..50),
or an angle such as the Pitman-idler linkage's Pitman arm angle (deg on the slider,
rad underneath; over the axle description's ``steering_range``, -0.35..0.35 rad):
:attr:`AxleEngine.rack_label`.

Each chart holds, against the wheel travel of both sides (mm): the ghost and
current curves of the left and of the right side (series ``ghost_left``,
``ghost_right``, ``left``, ``right``), the targets on the left side (``target``,
``target_value``), the cursor and the undrawn ``extent``
(:mod:`pinsusp.workbench.figures` says why).

The studies (sensitivity, optimiser) are of the edited left corner alone, as
``pinsusp sensitivity`` and ``pinsusp optimise`` take it (neither takes an axle
file): :data:`KC_SETTINGS`, from the design pose over the axle's travel, whose
K&C curves are the axle's left columns (to ~1e-10 on the shipped axles; the
roll-centre height excepted: the axle's is of both sides).  A target names a
K&C metric (``bump_steer=0@-50:50``) and refers to the left corner, the design
edited; the right follows as its mirror image.
"""

from __future__ import annotations

import functools
import json
import math
import re
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pinocchio as pin

from pinsusp.analysis.kc_metrics import METRIC_BY_NAME
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle, rig, side_kc
from pinsusp.axle.compose import SIDES
from pinsusp.axle.file import read_axle_file
from pinsusp.corner.topologies import topology
from pinsusp.errors import InputError, PinsuspError
from pinsusp.study.evaluate import KCSettings
from pinsusp.viz.axle_viewer import axle_camera, axle_parts, axle_poses
from pinsusp.workbench import figures
from pinsusp.workbench.state import saved_text

__all__ = [
    "AXLE_PLOTS",
    "KC_SETTINGS",
    "STEPS",
    "TRAVEL",
    "AxleEngine",
    "AxleEvaluation",
    "Steering",
    "axle_chart_data",
    "axle_series",
    "is_axle_file",
    "steering_of",
]

#: ``pinsusp axle``'s default test and travel (m, both sides together), 51 points.
TEST, TRAVEL, STEPS = "parallel", (-0.05, 0.05), 51
#: A rack's slider range (m) when its description gives none.
RACK = (-0.05, 0.05)
#: The left corner's sweeps for the studies: from the design pose (the axle's design
#: height) over the axle's travel (``pinsusp sensitivity CORNER --at design --travel
#: -0.05 0.05``; ``pinsusp optimise CORNER --start design --travel -0.05 0.05``).
KC_SETTINGS = KCSettings(travel=TRAVEL, rack=RACK, steps=STEPS, start="design")
#: The charts: every one against both sides' wheel travel.
AXLE_PLOTS = tuple(
    ("travel", m)
    for m in (
        "camber", "toe", "bump_steer", "caster", "kingpin_inclination", "scrub_radius",
        "trail", "motion_ratio", "roll_centre_height", "half_track_change",
    )
)  # fmt: skip
_LEFT, _RIGHT = "#1f5fbf", "#e07b00"
_CORNER_KEYS = ("corner", "right")


def is_axle_file(model: str) -> bool:
    """Whether MODEL is a path to an axle file (a ``corner`` key: ``file_kind``)."""
    from pinsusp.corner.hardpoint_reader import file_kind

    return file_kind(model) == "axle"


@dataclass(frozen=True)
class Steering:
    """An axle's steering coordinate, as the workbench's slider needs it.

    Attributes:
        unit: ``m`` (a rack), ``rad`` (an angle, e.g. a Pitman arm's), ``""``: none.
        label: what it is called (``rack travel``, ``Pitman arm angle``).
        range: (least, greatest) of the description's ``steering_range`` (SI;
            ``None``: it gives none, as a rack's).
    """

    unit: str
    label: str
    range: tuple[float, float] | None


def steering_of(path: str | Path) -> Steering:
    """The steering coordinate of the axle file ``path``, built once per file version.

    The first call builds the axle (:func:`pinsusp.axle.load_axle`, docs/workbench.md; a file
    that does not build raises here); later ones for the same file, unchanged
    (path, size, modification time), reuse it: every tab's engine asks.

    Raises:
        PinsuspError: the axle cannot be built.
    """
    p = Path(path).resolve()
    st = p.stat()
    return _steering(str(p), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=16)
def _steering(path: str, _size: int, _mtime_ns: int) -> Steering:
    axle = load_axle(path)
    given = axle.topology.steering_range
    span = None if given is None else (float(given[0]), float(given[1]))
    return Steering(axle.steering_unit, axle.steering_input, span)


def _pointed(text: str, paths: dict[str, Path]) -> str:
    """The axle file's text with its corner keys set to ``paths`` (absolute)."""
    for key, path in paths.items():
        pattern = rf"(?m)^(\s*{key}\s*=\s*)(\"[^\"\n]*\"|'[^'\n]*')"
        text, n = re.subn(pattern, lambda m, p=path: m.group(1) + json.dumps(str(p)), text)
        if n != 1:
            raise InputError(f"axle file: cannot point its {key!r} key at the edited corner")
    return text


@dataclass
class AxleEvaluation:
    """One design of the axle's corner, evaluated.

    Attributes:
        doc: the corner document.
        axle: the axle built of it (``None`` when it could not be).
        poses: the sweep's solved poses (``None`` when it failed).
        columns: their columns (:func:`pinsusp.axle.rig.pose_columns`; SI).
        error: why it failed, one sentence (``None`` when it did not).
        seconds: wall time of the build and the sweep (s).
    """

    doc: dict
    axle: object
    poses: list | None
    columns: dict | None
    error: str | None
    seconds: float

    @property
    def ok(self) -> bool:
        """Whether the axle assembled over the sweep."""
        return self.error is None


class AxleEngine:
    """An axle file's engine (the session's, :mod:`pinsusp.workbench.engine`).

    Args:
        axle_path: the axle file.
        corner_text: its (left) corner file's text, as loaded (or of a hardpoint file
            of the same kind opened in its place).
        corner_loaded: that file's document, as loaded.
    """

    plots = AXLE_PLOTS
    #: sweep -> (least, greatest) of its slider in display units / 1e3 (the panel's mm:
    #: a rack's m; an angle's deg / 1e3), set per axle in ``__init__``
    ranges: ClassVar[dict] = {"travel": TRAVEL, "rack": RACK}
    #: the steering slider's label; its unit is the slider's display unit
    rack_label = "rack (mm)"
    steps = STEPS
    kc_settings = KC_SETTINGS
    #: what the sensitivity panel's numbers are (markdown)
    sensitivity_text = (
        "of the left corner alone (`pinsusp sensitivity CORNER --at design --travel "
        "-0.05 0.05`; it takes no axle file), at the design height"
    )
    #: what the optimiser fits (markdown)
    optimiser_text = (
        "the left corner alone (`pinsusp optimise CORNER --start design --travel -0.05 0.05`): "
        "the targets are on the left curves"
    )
    assembles_text = "the axle assembles over the parallel-travel sweep (51 points)"

    def __init__(self, axle_path: str, corner_text: str, corner_loaded: dict) -> None:
        self.path = Path(axle_path)
        self.spec = read_axle_file(self.path)
        self.text = self.path.read_text(encoding="utf-8")
        self.corner_text, self.corner_loaded = corner_text, corner_loaded
        self.steering_info = steering_of(self.path)
        self.angle = self.steering_info.unit == "rad"  # the steering coordinate is an angle
        if self.angle:
            lo, hi = self.steering_info.range
            self.ranges = {"travel": TRAVEL, "rack": (1e-3 * math.degrees(lo),
                                                      1e-3 * math.degrees(hi))}  # fmt: skip
            self.rack_label = f"{self.steering_info.label} (deg)"
        self.folder = Path(tempfile.mkdtemp(prefix="pinsusp-workbench-axle-"))

    def close(self) -> None:
        """Remove the temporary folder."""
        shutil.rmtree(self.folder, ignore_errors=True)

    def reopen(self, path: str) -> tuple:
        """Open: (the design, its engine) of a hardpoint file or an axle file ``path``.

        A hardpoint file becomes this axle's (left) corner; an axle file is that axle,
        its corner file the design.  The page's charts and sliders stay, so the new
        axle's steering slider must be this one's (unit and range).

        Raises:
            InputError: an axle with another steering slider.
            PinsuspError: the file cannot be loaded, or the axle built.
        """
        from pinsusp.workbench.state import DesignState

        if not is_axle_file(path):
            state = DesignState.open(path)
            return state, AxleEngine(str(self.path), state.text, state.loaded)
        state = DesignState.open(str(read_axle_file(path).corner))
        if steering_of(path) != self.steering_info:
            raise InputError(f"{path}: its steering ({steering_of(path).label}) is not this "
                             "axle's; open it in a workbench of its own")  # fmt: skip
        return state, AxleEngine(path, state.text, state.loaded)

    def sensitivity(self, doc: dict, where: str, point: str, progress=None):
        """``pinsusp sensitivity`` of the left corner ``doc`` for ``point``'s x, y, z.

        At the design pose, the curves over the axle's travel (:data:`KC_SETTINGS`).
        """
        from pinsusp.study.sensitivity import local_sensitivity

        names = [f"{point}.{a}" for a in "xyz"]
        return local_sensitivity(doc, where, names, at="design", settings=KC_SETTINGS,
                                 progress=progress)  # fmt: skip

    def write(self, doc: dict) -> Path:
        """Write the edited corner and the axle file pointing at it; the axle file's path."""
        corner = self.folder / self.spec.corner.name
        corner.write_text(saved_text(self.corner_text, self.corner_loaded, doc), encoding="utf-8")
        paths = {"corner": corner}
        if self.spec.right is not None:
            paths["right"] = self.spec.right.resolve()
        axle = self.folder / self.path.name
        axle.write_text(_pointed(self.text, paths), encoding="utf-8")
        return axle

    def evaluate(self, doc: dict, where: str, on_assembled=None) -> AxleEvaluation:
        """``pinsusp axle`` of the edited files; never raises for a design that fails."""
        t0 = time.perf_counter()
        axle = None
        try:
            axle = load_axle(self.write(doc))
            if on_assembled is not None:
                on_assembled(axle)
            run = rig.run_test(axle, TEST, TRAVEL, STEPS)
        except (PinsuspError, ArithmeticError, np.linalg.LinAlgError) as exc:
            text = " ".join(str(exc).split()).replace(str(self.folder) + "/", "")
            return AxleEvaluation(doc, axle, None, None, f"does not assemble: {text}",
                                  time.perf_counter() - t0)  # fmt: skip
        cols = rig.pose_columns(run.poses, axle.steering_unit)
        return AxleEvaluation(doc, axle, run.poses, cols, None, time.perf_counter() - t0)

    def steering(self, rack: float) -> float:
        """The steering coordinate (SI: m, or rad) of the slider's value / 1e3 ``rack``."""
        return math.radians(rack * 1e3) if self.angle else rack

    def pose(self, ev: AxleEvaluation, travel: float, rack: float, *, design: bool) -> np.ndarray:
        """The design pose, or both wheels at ``travel`` (m) and the slider's ``rack``.

        ``rack`` is the steering slider's value / 1e3 (:meth:`steering`).

        Raises:
            InputError: the pose cannot be reached.
        """
        axle = ev.axle
        if design or ev.poses is None:
            return pin.neutral(axle.model)
        ys = np.array([p.target[1] for p in ev.poses])
        q0 = ev.poses[int(np.argmin(np.abs(ys - travel)))].q
        s = self.steering(rack) if axle.rack_index is not None else 0.0
        try:
            return ak.solve(axle, ak.create_data(axle), (s, travel, travel), q0)
        except (PinsuspError, ArithmeticError, np.linalg.LinAlgError) as exc:
            raise InputError(" ".join(str(exc).split())) from None

    @staticmethod
    def model(ev: AxleEvaluation):
        """The evaluation's axle."""
        return ev.axle

    @staticmethod
    def parts(axle, q: np.ndarray) -> list:
        """(part, world pose) of both corners, the rack and the bar (the axle viewer's)."""
        parts = axle_parts(axle)
        return list(zip(parts, axle_poses(axle, parts, [q])[0], strict=True))

    @staticmethod
    def frame_points(axle, q: np.ndarray, names) -> dict[str, np.ndarray]:
        """World positions (m) of the left corner's hardpoints ``names`` at ``q``."""
        frames = topology(axle.sides[0].corner.kind).hardpoint_keys()
        data = axle.model.createData()
        pin.framesForwardKinematics(axle.model, data, q)
        out = {}
        for n in names:
            f = frames.get(n)
            if f is not None and axle.model.existFrame(f"left_{f}"):
                out[n] = data.oMf[axle.model.getFrameId(f"left_{f}")].translation.copy()
        return out

    @staticmethod
    def camera(axle) -> tuple:
        """(up, position, look-at) of the start camera (m)."""
        view = axle_camera(axle)
        return np.array([0.0, 0.0, 1.0]), view["centre"] + view["position"], view["centre"]

    @staticmethod
    def curves(ev: AxleEvaluation) -> dict:
        """(sweep, metric) -> (travel mm, left, right in display units)."""
        cols = ev.columns
        x = np.asarray(cols["y_left_m"], dtype=float) * 1e3
        out = {}
        for key in AXLE_PLOTS:
            metric = key[1]
            ys = []
            for side in SIDES:
                col = cols.get(side_kc.column_name(side, metric))
                ys.append(None if col is None else _floats(col) * METRIC_BY_NAME[metric].scale)
            if all(y is not None for y in ys):
                out[key] = (x, *ys)
        return out

    @staticmethod
    def absent(ev: AxleEvaluation) -> dict[str, str]:
        """Column -> why the axle has none."""
        return side_kc.absent(ev.axle)

    @staticmethod
    def ride_text(ev: AxleEvaluation | None) -> str:
        """The values at the design height (both wheels at 0 mm), left / right."""
        if ev is None:
            return "at the design height: ..."
        curves = AxleEngine.curves(ev)
        parts = []
        for key in AXLE_PLOTS:
            if key not in curves:
                continue
            x, yl, yr = curves[key]
            k = int(np.argmin(np.abs(x)))
            unit = METRIC_BY_NAME[key[1]].display_unit
            unit = "" if unit == "-" else f" {unit}"
            name = figures.chart_title(*key).split(" (")[0]
            left, right = (round(float(v), 9) + 0.0 for v in (yl[k], yr[k]))  # no -0, no 1e-12
            parts.append(f"{name} **{left:.4g}** / **{right:.4g}**{unit}")
        return "at the design height, left / right: " + " · ".join(parts)

    @staticmethod
    def series(sweep: str) -> tuple[dict, ...]:
        """:func:`axle_series`."""
        return axle_series(sweep)

    @staticmethod
    def chart_data(key, current, ghost, targets, cursor_mm: float):
        """:func:`axle_chart_data`."""
        return axle_chart_data(key, current, ghost, cursor_mm, targets)


def _floats(col) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in col], dtype=float)


#: The series of an axle chart after the abscissa (uPlot's labels).
AXLE_ROLES = (
    "ghost_left", "ghost_right", "left", "right", "target", "target_value", "cursor", "extent",
)  # fmt: skip


def axle_series(sweep: str) -> tuple[dict, ...]:
    """The series options of an axle chart (the same for every update): x, then AXLE_ROLES."""
    base = {"points": {"show": False}, "auto": False}
    ghost = {"stroke": "#a0a0a0", "width": 1.5, "dash": (6, 4), **base}
    target, value = (
        {k: v for k, v in s.items() if k != "label"} for s in figures.chart_series(sweep)[3:5]
    )  # the corner's target styles
    style = (
        ghost,
        ghost,
        {"stroke": _LEFT, "width": 2, **base},
        {"stroke": _RIGHT, "width": 2, "dash": (8, 3), **base},
        target,
        value,
        {"stroke": "rgba(0,0,0,0)", "width": 0, "auto": False,
         "points": {"show": True, "size": 9, "stroke": "#222222", "fill": "#ffffff",
                    "width": 2}},
        {"stroke": "rgba(0,0,0,0)", "width": 0, "points": {"show": False}},
    )  # fmt: skip
    roles = ({"label": role, **st} for role, st in zip(AXLE_ROLES, style, strict=True))
    return ({"label": f"{sweep} (mm)"}, *roles)


def axle_chart_data(key, current: dict | None, ghost: dict | None, cursor_mm: float,
                    targets=()):  # fmt: skip
    """The data of an axle chart: x, then the series of :data:`AXLE_ROLES`; ``None``: none.

    ``targets`` (:class:`~pinsusp.study.optimise.Target` list) are drawn as on a
    corner's chart (:func:`pinsusp.workbench.figures.chart_data`) on the left side's.
    """
    if current is None or key not in current:
        return None
    x, yl, yr = (np.asarray(a, dtype=float) for a in current[key])
    gl, gr = yl, yr
    if ghost is not None and key in ghost and len(ghost[key][0]) == len(x):
        gl, gr = (np.asarray(a, dtype=float) for a in ghost[key][1:])
    _, _, _, t, v, c, _ = figures.chart_data(key, {key: (x, yl)}, None, targets, cursor_mm)
    shown = np.concatenate([gl, gr, yl, yr, t, v])
    shown = shown[np.isfinite(shown)]
    lo, hi = (float(shown.min()), float(shown.max())) if shown.size else (0.0, 1.0)
    return (x, gl, gr, yl, yr, t, v, c, np.linspace(lo, hi, len(x)))
