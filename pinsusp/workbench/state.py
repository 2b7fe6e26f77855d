"""One browser tab's design: the document as loaded, the edited one, undo/redo, targets.

Every tab has its own :class:`DesignState` (viser's ``server.gui`` and
``server.scene`` are shared by all tabs; the workbench uses ``client.gui`` and
``client.scene`` and keeps the design here).  Documents are never changed in
place: an edit makes a new one (:func:`pinsusp.study.coords.apply_offsets`,
which also drops ``report_model``: an edited geometry is not the report's).

Units: the documents are SI (m); :meth:`DesignState.changes` gives mm.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pinsusp.errors import InputError
from pinsusp.study.coords import Coordinate, apply_offsets, model_document, resolve

__all__ = ["DesignState", "changed_coordinates", "saved_text"]


def _points(doc: dict) -> dict[str, list[float]]:
    return {k: v for k, v in doc.get("hardpoints", {}).items() if isinstance(v, list)}


def changed_coordinates(loaded: dict, doc: dict) -> list[Coordinate]:
    """The hardpoint coordinates of ``doc`` that differ from ``loaded`` (nominal: loaded's)."""
    out = []
    now = _points(doc)
    for name, v0 in _points(loaded).items():
        for i, axis in enumerate("xyz"):
            if float(now[name][i]) != float(v0[i]):
                out.extend(resolve(loaded, f"{name}.{axis}"))
    return out


def saved_text(text: str, loaded: dict, doc: dict) -> str:
    """The hardpoint file of ``doc``: the loaded file's text with the changed values replaced.

    Comments and layout stay; ``report_model`` is commented out when anything changed
    (:func:`pinsusp.study.optimise.rewrite_document`, which parses the result back).
    """
    from pinsusp.study.optimise import rewrite_document

    coords = changed_coordinates(loaded, doc)
    if not coords:
        return text
    return rewrite_document(text, doc, coords)


@dataclass
class DesignState:
    """The design of one tab.

    Attributes:
        path: the hardpoint file loaded (text form, as in messages).
        text: its text (the saved file keeps its comments).
        loaded: the document as loaded.
        doc: the current, edited document.
        undo_stack: earlier documents (most recent last).
        redo_stack: undone documents (most recent last).
        previous: the previous design's curves (the ghost lines): sweep -> metric -> array.
        targets: the targets' texts (``pinsusp optimise``'s syntax).
        lock: held while the state changes (GUI callbacks run on viser's threads).
    """

    path: str
    text: str
    loaded: dict
    doc: dict
    undo_stack: list[dict] = field(default_factory=list)
    redo_stack: list[dict] = field(default_factory=list)
    previous: dict | None = None
    targets: list[str] = field(default_factory=list)
    lock: threading.RLock = field(default_factory=threading.RLock, repr=False)

    @classmethod
    def open(cls, model: str) -> DesignState:
        """Load MODEL (``macpherson``, ``double_wishbone`` or a hardpoint file path).

        Raises:
            UnknownModelError, ModelFileError: no such model, or an invalid file.
        """
        doc, path = model_document(model)
        text = Path(path).read_text(encoding="utf-8")
        return cls(path=path, text=text, loaded=doc, doc=doc)

    @property
    def stem(self) -> str:
        """The loaded file's stem (``macpherson``)."""
        return Path(self.path).stem

    def point(self, name: str) -> np.ndarray:
        """A hardpoint of the current document (ISO, m)."""
        return np.array(self.doc["hardpoints"][name], dtype=float)

    def moved(self, name: str, xyz) -> dict:
        """The current document with hardpoint ``name`` at ``xyz`` (ISO, m); state unchanged.

        Raises:
            InputError: unknown hardpoint, or a value that is not finite.
        """
        xyz = np.asarray(xyz, dtype=float)
        if xyz.shape != (3,) or not np.all(np.isfinite(xyz)):
            raise InputError(f"{name}: x, y, z must be three finite numbers, got {xyz.tolist()}")
        coords = [c for a in "xyz" for c in resolve(self.doc, f"{name}.{a}")]
        return apply_offsets(self.doc, coords, xyz - self.point(name))

    def commit(self, doc: dict) -> None:
        """Make ``doc`` the current document (undoable); a document equal to it is ignored."""
        with self.lock:
            if doc == self.doc:
                return
            self.undo_stack.append(self.doc)
            self.redo_stack.clear()
            self.doc = doc

    def undo(self) -> bool:
        """Go back one edit; whether there was one."""
        with self.lock:
            if not self.undo_stack:
                return False
            self.redo_stack.append(self.doc)
            self.doc = self.undo_stack.pop()
            return True

    def redo(self) -> bool:
        """Redo one undone edit; whether there was one."""
        with self.lock:
            if not self.redo_stack:
                return False
            self.undo_stack.append(self.doc)
            self.doc = self.redo_stack.pop()
            return True

    def changes(self) -> list[tuple[str, float, float]]:
        """(coordinate, loaded value mm, current value mm) for every changed coordinate."""
        now = _points(self.doc)
        return [
            (c.name, c.nominal * 1e3, float(now[c.path[-1]][c.index]) * 1e3)
            for c in changed_coordinates(self.loaded, self.doc)
        ]

    def saved(self) -> str:
        """The current design as hardpoint-file text (:func:`saved_text`)."""
        return saved_text(self.text, self.loaded, self.doc)
