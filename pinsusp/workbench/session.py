"""One browser tab: its design, its panel and 3D view, and the update worker.

Every edit (a typed coordinate, a gizmo drag, undo/redo, the optimiser's
result, a file opened) ends in :meth:`Session.request`: the document goes to the
tab's :class:`~pinsusp.workbench.worker.LatestWorker`, which evaluates only the
newest (:func:`pinsusp.workbench.curves.evaluate`) and then sends, in one
atomic batch, the 3D pose, the handles, the curves' data and the status.  A
design that fails keeps the last design that assembled on screen and says why.
The sensitivity panel follows on a second worker; the optimiser runs on its own
thread and can be cancelled.
"""

from __future__ import annotations

import html
import json
import math
import re
import sys
import threading
import time
import traceback
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinsusp.errors import InputError, PinsuspError
from pinsusp.workbench import curves as eng
from pinsusp.workbench.engine import CORNER_PLOTS, CornerEngine
from pinsusp.workbench.figures import meta_html
from pinsusp.workbench.panel import build_panel
from pinsusp.workbench.scene3d import CornerScene
from pinsusp.workbench.state import DesignState
from pinsusp.workbench.worker import LatestWorker

__all__ = ["PLOTS", "SENSITIVITY_ID", "Session", "sensitivity_html"]

#: The subplots: (sweep, metric).
PLOTS = CORNER_PLOTS
#: The metrics the sensitivity panel lists (``pinsusp sensitivity`` gives every one).
_SENSITIVITY_METRICS = (
    "camber", "toe", "caster", "kingpin_inclination", "scrub_radius", "trail", "bump_steer",
    "camber_gain", "motion_ratio", "roll_centre_height", "wheel_rate",
)  # fmt: skip
#: A typed value closer than this to the point is the point (the inputs round for display).
_TYPED_TOL_MM = 0.004
#: Least time between two updates sent to a tab (s): at most 20 per second (a browser
#: without a GPU draws fewer: docs/workbench.md); a drag's newest position is sent next.
_MIN_UPDATE_INTERVAL_S = 0.05
#: The sensitivity panel waits this long after a design for a newer one (s).
_SENSITIVITY_DELAY_S = 0.25
#: The hidden element holding the sensitivity panel's numbers unrounded (JSON).
SENSITIVITY_ID = "pinsusp-workbench-sensitivity"


class _SupersededError(Exception):
    """A newer edit came while the sensitivity panel was being computed."""


class _CancelledError(Exception):
    """The optimiser was cancelled from the page."""


def _targets(text: str):
    from pinsusp.study.optimise import parse_target

    return [parse_target(t) for t in re.split(r"[;\s]+", text.strip()) if t]


def sensitivity_html(point: str, xyz_mm, res) -> str:
    """The hidden element with every derivative of ``res`` per mm (display units), unrounded.

    ``data-sensitivity`` is ``{"point", "xyz_mm", "coordinates", "metrics": {metric:
    {"unit", "per_mm": [d/dx, d/dy, d/dz]}}}`` (``xyz_mm``: the point in the design
    differentiated; ``null`` for a value that is not finite).
    """
    disp, units = res.display()
    metrics = {
        m: {"unit": u, "per_mm": [float(v) if math.isfinite(v) else None for v in row]}
        for m, u, row in zip(res.metrics, units, disp, strict=True)
    }
    data = json.dumps({"point": point, "xyz_mm": [float(v) for v in xyz_mm],
                       "coordinates": list(res.coordinates), "metrics": metrics})  # fmt: skip
    return f'<div id="{SENSITIVITY_ID}" hidden data-sensitivity="{html.escape(data)}"></div>'


def _varies(text: str) -> list[tuple[str, str | None]]:
    out = []
    for item in re.split(r"[;,\s]+", text.strip()):
        if item:
            name, _, bounds = item.partition("=")
            out.append((name.strip(), bounds.strip() or None))
    return out


class Session:
    """The workbench of one tab (``client``), built on connect.

    Args:
        client: viser's ``ClientHandle``.
        state: the tab's design (its own copy).
        save_dir: where Save also writes the file (``None``: browser download only).
        engine: what the design is (:mod:`pinsusp.workbench.engine`; default a corner's).
    """

    def __init__(self, client, state: DesignState, save_dir: Path | None = None,
                 engine=None) -> None:  # fmt: skip
        self.client, self.state, self.save_dir = client, state, save_dir
        self.engine = CornerEngine() if engine is None else engine
        self.revision = 0
        self.good = None  # the last design that assembled (the engine's evaluation)
        self.last = None
        self.shown: dict | None = None  # the curves on screen
        self.error: str | None = None
        self.timings: list[float] = []  # request -> sent (s), for the benchmark
        self._requested_at = 0.0
        self._drag_origin: np.ndarray | None = None  # ISO of the world's origin in a drag
        self._cancel = threading.Event()
        self._optimiser: threading.Thread | None = None
        self._replaced: list = []  # engines an Open replaced (a worker may still hold one)
        points = eng.editable_points(state.doc)
        self.scene = CornerScene(client.scene, self.select, self.dragged)
        en = self.engine
        self.panel = build_panel(client.gui, points, en.plots, series=en.series,
                                 ranges=en.ranges, steps=en.steps,
                                 rack_label=en.rack_label)  # fmt: skip
        self.scene.selected = "tie_rod_inner" if "tie_rod_inner" in points else points[0]
        self.panel.point.value = self.scene.selected
        self._connect()
        self.worker = LatestWorker(self._update, on_error=self._failed, name="workbench-update",
                                   min_interval=_MIN_UPDATE_INTERVAL_S)  # fmt: skip
        self.sens_worker = LatestWorker(self._sensitivity, on_error=self._failed,
                                        name="workbench-sensitivity")  # fmt: skip
        self.request(state.doc)

    # ------------------------------------------------------------ wiring
    def _connect(self) -> None:
        p = self.panel
        p.point.on_update(lambda e: e.client and self.select(p.point.value))
        for axis, h in zip("xyz", (p.x, p.y, p.z), strict=True):
            h.on_update(lambda e, a=axis, h=h: e.client and self.typed(a, h.value))
        p.undo.on_click(lambda _e: self._undo_redo(self.state.undo))
        p.redo.on_click(lambda _e: self._undo_redo(self.state.redo))
        p.design_pose.on_update(lambda e: e.client and self.request_pose())
        p.travel.on_update(lambda e: e.client and self._slider())
        p.rack.on_update(lambda e: e.client and self._slider())
        p.targets.on_update(lambda e: e.client and self.set_targets(p.targets.value))
        p.optimise.on_click(lambda _e: self.start_optimiser())
        p.cancel.on_click(lambda _e: self._cancel.set())
        p.open.on_click(lambda _e: self.open(p.open_path.value))
        p.save.on_click(lambda _e: self.save())

    def close(self) -> None:
        """Stop the tab's workers and cancel its optimiser."""
        self._cancel.set()
        self.worker.close()
        self.sens_worker.close()
        for engine in (*self._replaced, self.engine):
            engine.close()

    def _failed(self, exc: BaseException) -> None:
        traceback.print_exception(exc, file=sys.stderr)
        self.panel.status.content = f"**internal error**: {' '.join(str(exc).split())}"

    # ------------------------------------------------------------ edits
    def request(self, doc: dict) -> None:
        """Evaluate ``doc`` and show it (the newest request wins)."""
        self._requested_at = time.perf_counter()
        self.worker.submit(doc)

    def request_pose(self) -> None:
        """Show the current design at the pose of the sliders."""
        self.request(self.last.doc if self.last is not None else self.state.doc)

    def _slider(self) -> None:
        self.panel.design_pose.value = False
        self.request_pose()

    def _remember(self) -> None:
        """The curves on screen become the ghost lines (the previous design)."""
        if self.shown is not None:
            self.state.previous = self.shown

    def edit(self, doc: dict) -> None:
        """Make ``doc`` the current design (undoable) and show it."""
        self._remember()
        self.state.commit(doc)
        self.request(doc)

    def typed(self, axis: str, value_mm: float) -> None:
        """A coordinate typed for the selected point (ISO, mm)."""
        name = self.scene.selected
        if name is None or not math.isfinite(value_mm):
            return
        xyz = self.state.point(name)
        i = "xyz".index(axis)
        if abs(xyz[i] * 1e3 - value_mm) < _TYPED_TOL_MM:
            return
        xyz[i] = value_mm / 1000.0
        self.edit(self.state.moved(name, xyz))

    def dragged(self, name: str, world, phase: str) -> None:
        """The gizmo moved (world m): a live edit of ``name``."""
        if not self.panel.design_pose.value or self.good is None:
            return
        if phase == "start" or self._drag_origin is None:  # fixed for the drag: the point
            self._drag_origin = self._origin(name)  # may be the world's origin itself
        iso = np.asarray(world, dtype=float) + self._drag_origin
        doc = self.state.moved(name, iso)
        if phase == "start":
            self._remember()
        elif phase == "end":
            self.state.commit(doc)
            self._drag_origin = None
        self.request(doc)

    def _origin(self, name: str) -> np.ndarray:
        """Where the world's origin is in the file's ISO frame (m), from the design on screen.

        The world has ISO 8855's axes and its origin at the corner's frame 0 (a point of the
        topology's: ``lower_arm_pivot`` for a MacPherson strut, not a hardpoint of every
        topology): the point ``name`` less its place at the design pose.
        """
        good = self.good
        model = self.engine.model(good)
        place = self.engine.frame_points(model, pin.neutral(model.model), [name])[name]
        return np.asarray(good.doc["hardpoints"][name], dtype=float) - place

    def _undo_redo(self, step) -> None:
        self._remember()
        if step():
            self.request(self.state.doc)

    def select(self, name: str) -> None:
        """Select a hardpoint: its numbers, its gizmo, its sensitivity."""
        self.scene.select(name)
        if self.panel.point.value != name:
            self.panel.point.value = name
        self._show_numbers()
        self.request_pose()

    def set_targets(self, text: str) -> None:
        """Targets typed (``pinsusp optimise``'s syntax); shown on the curves."""
        try:
            _targets(text)
        except InputError as exc:
            self.panel.optimiser.content = f"**targets**: {exc}"
            return
        self.state.targets = [t for t in re.split(r"[;\s]+", text.strip()) if t]
        self.panel.optimiser.content = ""
        self.request_pose()

    # ------------------------------------------------------------ the update
    def _update(self, doc: dict) -> None:
        last = self.last
        if last is not None and last.doc is doc:
            ev = last  # a pose, a selection, targets: the design is the one evaluated
        else:
            ev = self.engine.evaluate(doc, self.state.path)
        self.last = ev
        self.error = ev.error
        if ev.ok:
            self.good = ev
        shown = self.good
        p = self.panel
        q, pose_error = None, None
        if shown is not None:
            try:
                q = self.engine.pose(shown, p.travel.value * 1e-3, p.rack.value * 1e-3,
                                     design=p.design_pose.value)  # fmt: skip
            except InputError as exc:
                rack = self.engine.rack_label.replace(" (", f" {p.rack.value:g} ").rstrip(")")
                pose_error = f"pose travel {p.travel.value:g} mm, {rack}: {exc}"
        self.revision += 1
        with self.client.atomic():
            if shown is not None and q is not None:  # only what moved is sent
                self._draw_scene(self.engine.model(shown), q, editable=p.design_pose.value)
            self.shown = None if shown is None else self.engine.curves(shown)
            self._draw_curves()
            p.status.content = self._status(ev, pose_error)
            self._show_numbers()
            self._show_changes()
            p.meta.content = meta_html(self.revision, "ok" if self.error is None else self.error,
                                       str(self.client.client_id))  # fmt: skip
        self.client.flush()
        self.timings.append(time.perf_counter() - self._requested_at)
        if ev.ok:
            self.sens_worker.submit((doc, self.scene.selected))

    def _draw_scene(self, model, q: np.ndarray, *, editable: bool) -> None:
        self.scene.draw(self.engine.parts(model, q))
        names = eng.editable_points(self.state.doc)
        self.scene.show_handles(self.engine.frame_points(model, q, names), editable=editable)

    def _draw_curves(self) -> None:
        """Send every chart's data (the design, the ghost, the targets, the cursor)."""
        try:
            targets = _targets(" ".join(self.state.targets))
        except InputError:
            targets = []
        p = self.panel
        cursor = {"travel": float(p.travel.value), "rack": float(p.rack.value)}
        good = self.good
        p.ride.content = self.engine.ride_text(good)
        for key, chart in p.charts.items():
            data = self.engine.chart_data(
                key, self.shown, self.state.previous, targets, cursor[key[0]]
            )
            if data is not None:
                chart.data = data

    def _status(self, ev, pose_error: str | None) -> str:
        if ev.ok:
            text = self.engine.assembles_text
            by_reason: dict[str, list[str]] = {}
            for name, reason in self.engine.absent(ev).items():
                by_reason.setdefault(reason, []).append(name)
            for reason, names in by_reason.items():
                text += f"  \nabsent: {', '.join(names)} ({reason})"
        else:
            text = f"**this design {ev.error}**; showing the last design that assembles"
        if pose_error:
            text += f"  \n**{pose_error}**"
        if not self.panel.design_pose.value:
            text += "  \nhandles read-only away from the design pose (tick *design pose*)"
        return text

    def _show_numbers(self) -> None:
        name = self.scene.selected
        if name is None:
            return
        xyz = self.state.point(name) * 1e3
        for h, v in zip((self.panel.x, self.panel.y, self.panel.z), xyz, strict=True):
            if abs(h.value - v) >= _TYPED_TOL_MM:
                h.value = float(v)
        self.panel.undo.disabled = not self.state.undo_stack
        self.panel.redo.disabled = not self.state.redo_stack

    def _show_changes(self) -> None:
        rows = self.state.changes()
        if not rows:
            self.panel.changes.content = "none: the design is the file's"
            return
        lines = ["| coordinate | file (mm) | now (mm) | change (mm) |", "|---|---:|---:|---:|"]
        lines += [f"| {n} | {a:.3f} | {b:.3f} | {b - a:+.3f} |" for n, a, b in rows]
        self.panel.changes.content = "\n".join(lines)

    def _superseded(self) -> bool:
        """Whether an update or a newer sensitivity request waits or runs."""
        return self.sens_worker.has_pending() or not self.worker.idle(0.0)

    def _sensitivity(self, request) -> None:
        doc, point = request
        time.sleep(_SENSITIVITY_DELAY_S)  # while dragging, only the last design's
        if point is None or self._superseded():
            return

        def progress(_done: int, _total: int) -> None:
            if self._superseded():  # an edit waits: it gets the CPU, its own panel follows
                raise _SupersededError

        try:
            res = self.engine.sensitivity(doc, self.state.path, point, progress=progress)
        except _SupersededError:
            return
        except PinsuspError as exc:
            self.panel.sensitivity.content = f"{point}: {' '.join(str(exc).split())}"
            self.panel.sensitivity_data.content = ""
            return
        disp, units = res.display()
        lines = [
            f"**{point}**, per mm of x, y, z ({self.engine.sensitivity_text})",
            "",
            "| metric (per mm) | x | y | z |",
            "|---|---:|---:|---:|",
        ]
        shown = [i for i, m in enumerate(res.metrics) if m in _SENSITIVITY_METRICS]
        for i in sorted(shown, key=lambda i: -np.abs(disp[i]).max()):
            cells = " | ".join(f"{v:+.2g}" for v in disp[i])
            lines.append(f"| {res.metrics[i]} ({units[i]}) | {cells} |")
        with self.client.atomic():
            self.panel.sensitivity.content = "\n".join(lines)
            xyz_mm = np.asarray(doc["hardpoints"][point], dtype=float) * 1e3
            self.panel.sensitivity_data.content = sensitivity_html(point, xyz_mm, res)

    # ------------------------------------------------------------ optimiser
    def start_optimiser(self) -> None:
        """Run ``pinsusp optimise`` on the current design (targets, vary) in a thread."""
        if self._optimiser is not None and self._optimiser.is_alive():
            return
        p = self.panel
        try:
            targets = _targets(p.targets.value)
            varies = _varies(p.vary.value)
            if not targets:
                raise InputError("type at least one target, e.g. bump_steer=0@-50:50")
        except InputError as exc:
            p.optimiser.content = f"**optimiser**: {exc}"
            return
        self._cancel.clear()
        p.optimise.disabled, p.cancel.disabled = True, False
        p.progress.value = 0.0
        p.optimiser.content = f"running on {self.engine.optimiser_text} ..."
        doc = self.state.doc
        run = threading.Thread(target=self._optimise, args=(doc, varies, targets), daemon=True)
        self._optimiser = run
        run.start()

    def _optimise(self, doc, varies, targets, max_evaluations: int = 200) -> None:
        from pinsusp.study.optimise import optimise

        p = self.panel

        def progress(n: int, cost: float) -> None:
            if self._cancel.is_set():
                raise _CancelledError
            p.progress.value = min(100.0, 100.0 * n / max_evaluations)
            p.optimiser.content = f"evaluation {n} (at most {max_evaluations}), cost {cost:.4g}"

        message = "**optimiser**: internal error (on the server's stderr)"
        try:
            res = optimise(doc, self.state.path, varies, targets,
                           settings=self.engine.kc_settings,
                           max_evaluations=max_evaluations, progress=progress)  # fmt: skip
        except _CancelledError:
            message = "cancelled: the design is unchanged"
        except PinsuspError as exc:
            message = f"**optimiser**: {' '.join(str(exc).split())}"
        else:
            self.edit(res.document)  # the design is the result before the page says done
            moved = ", ".join(
                f"{c} {d * 1e3:+.3f} mm" for c, d in zip(res.coordinates, res.offsets, strict=True)
            )
            message = (
                f"done: cost {res.cost_before:.4g} -> {res.cost_after:.4g} in "
                f"{res.evaluations} evaluations; {moved} (undo to go back)"
            )
            p.progress.value = 100.0
        finally:  # the run is over before the page is told: a click then starts a new one
            self._optimiser = None
            p.optimise.disabled, p.cancel.disabled = False, True
            p.optimiser.content = message

    # ------------------------------------------------------------ files
    def open(self, path: str) -> None:
        """Open a file on the server (the tab's design starts again from it).

        A hardpoint file of the design's kind; on an axle also an axle file whose
        corner is of that kind with the same steering slider (the engine's
        :meth:`reopen`).  Anything else is said in the File folder.
        """
        try:
            state, engine = self.engine.reopen(path.strip())
        except PinsuspError as exc:
            self.panel.saved.content = f"**open**: {' '.join(str(exc).split())}"
            return
        if state.doc.get("kind") != self.state.doc.get("kind"):
            if engine is not self.engine:
                engine.close()
            self.panel.saved.content = "**open**: a file of another kind needs a new workbench"
            return
        if engine is not self.engine:
            self._replaced.append(self.engine)
            self.engine = engine
        state.targets = self.state.targets
        self.state = state
        self.shown, self.last = None, None  # the next update is of the new file's design
        corner = "" if state.path == path.strip() else f" (its corner {state.path})"
        self.panel.saved.content = f"opened {path.strip()}{corner}"
        self.select(eng.editable_points(state.doc)[0])

    def save_text(self) -> str:
        """The current design as a hardpoint file.

        Raises:
            InputError: the design does not assemble.
        """
        if self.last is not None and not self.last.ok and self.last.doc is self.state.doc:
            raise InputError(f"not saved: this design {self.last.error}")
        return self.state.saved()

    def save(self) -> Path | None:
        """Save: a browser download, and the file in ``save_dir`` if set; returns that path."""
        from pinsusp.io import atomic_write

        try:
            text = self.save_text()
        except InputError as exc:
            self.panel.saved.content = f"**{exc}**"
            return None
        name = f"{self.state.stem}-workbench.toml"
        written = None
        if self.save_dir is not None:
            written = atomic_write(self.save_dir / name, lambda fh: fh.write(text))
        self.client.send_file_download(name, text.encode("utf-8"), save_immediately=True)
        self.panel.saved.content = f"saved {name}" + (f" and {written}" if written else "")
        return written
