"""A Chrono document to a :class:`Conversion`: the hardpoint file's text and the notes."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from pinsusp.corner.chrono.fields import ChronoFileError, Fields, is_chrono_document, read_chrono
from pinsusp.corner.chrono.multi_link import read_multi_link
from pinsusp.corner.chrono.parts import spindle_frame, unit
from pinsusp.corner.chrono.semi_trailing_arm import read_semi_trailing_arm
from pinsusp.corner.chrono.templates import NOT_YET_SUPPORTED, READERS, TEMPLATES, Options
from pinsusp.corner.chrono.text import comment, hardpoint_text
from pinsusp.corner.topologies import topology

__all__ = [
    "Conversion",
    "convert_document",
    "convert_file",
    "hardpoint_document",
]

#: Chrono template -> its reader (:data:`TEMPLATES` lists them).
_READERS = {**READERS, "MultiLink": read_multi_link, "SemiTrailingArm": read_semi_trailing_arm}

#: Fields no part of pinsusp's model uses, and why.
_UNUSED_WHY = {
    "Axle.Inertia": "the driveline shaft's spin inertia (pinsusp's wheel does not spin)",
    "Spindle.Radius": "Chrono's visual spindle cylinder, not the tyre (--tyre-radius)",
    "Spindle.Width": "Chrono's visual spindle cylinder",
    "Type": "always Suspension",
    "Spring.Minimum Length": "NOT APPLIED: Chrono's bump stop (its fixed ADAMS/Car curve "
    "below this length)",
    "Spring.Maximum Length": "NOT APPLIED: Chrono's rebound stop (its fixed ADAMS/Car curve "
    "beyond this length)",
    "Shock.Free Length": "a damper's rest length has no effect",
    "Shock.Spring Coefficient": "NOT APPLIED: Chrono's newest reader would make the shock a "
    "second spring (with Shock.Free Length), its older ones ignore it: pinsusp has one spring",
    "Shock.Preload": "NOT APPLIED: only a spring carries a preload",
    "Shock.Minimum Length": "NOT APPLIED: stops on the shock",
    "Shock.Maximum Length": "NOT APPLIED: stops on the shock",
    "Vehicle-Frame Inertia": "Chrono reads it for DoubleWishbone only: this template's "
    "inertias are in the body frames whatever it says",
    "Camber Angle": "Chrono reads 'Camber Angle (deg)': ignored by Chrono too (0 used)",
    "Toe Angle": "Chrono reads 'Toe Angle (deg)': ignored by Chrono too (0 used)",
    "Tierod.Inertia": "read only with Tierod.Mass",
}


@dataclass(frozen=True)
class Conversion:
    """A converted file.

    Attributes:
        kind: the pinsusp kind.
        template: Chrono's template.
        text: the hardpoint file (TOML).
        notes: one line each: what was changed, defaulted or left out.
    """

    kind: str
    template: str
    text: str
    notes: tuple[str, ...] = field(default=())


def _contact_point(centre, spin: np.ndarray, radius: float) -> np.ndarray:
    """The wheel's lowest point: ``radius`` below the centre along the wheel plane's up."""
    a = spin[:, 1]
    up = unit(np.array([0.0, 0.0, 1.0]) - a[2] * a)
    return centre - radius * up


def convert_document(doc: dict, *, where: str = "<document>", options: Options | None = None):
    """Convert a parsed Chrono suspension document.

    Args:
        doc: the parsed JSON object.
        where: how to name the document in messages and in the file (its file name).
        options: what the file lacks (:class:`Options`).

    Returns:
        A :class:`Conversion` (the TOML text and the notes).

    Raises:
        ChronoFileError: not a Chrono suspension file, an unknown or unsupported
            template, a missing or malformed field (one line naming it).
    """
    opts = Options() if options is None else options
    if not is_chrono_document(doc):
        raise ChronoFileError(f'{where}: not a Chrono suspension file (no "Template" key)')
    f = Fields(doc, where)
    template = f.get("Template", "")
    if not isinstance(template, str):
        raise f.fail("Template", f"must be a string, got {template!r}")
    if template in NOT_YET_SUPPORTED:
        raise f.fail("Template", f"{template!r} is not yet supported (converted: "
                     f"{', '.join(TEMPLATES)})")  # fmt: skip
    if template not in TEMPLATES:
        known = f"converted: {', '.join(TEMPLATES)}"
        if NOT_YET_SUPPORTED:
            known += f"; not yet: {', '.join(NOT_YET_SUPPORTED)}"
        raise f.fail("Template", f"unknown template {template!r} ({known})")
    title = f.get("Name", "a string") if f.has("Name") else ""
    corner = _READERS[template](f, opts)
    camber, toe = (f.number(k, default=0.0) for k in ("Camber Angle (deg)", "Toe Angle (deg)"))
    centre = corner.bodies["wheel"].com
    spin = spindle_frame(math.radians(camber), math.radians(toe))
    extra = {"camber_deg": camber, "toe_deg": toe, "centre": centre,
             "contact": _contact_point(centre, spin, opts.tyre_radius)}  # fmt: skip
    notes = [_frame_note(corner), *corner.notes, *_last_notes(f)]
    if not opts.description:
        text = f"Converted from the Chrono {template} file {where} ({title or 'no Name'})"
        opts = replace(opts, description=text)
    header = [
        "# pinsusp hardpoint file converted from a Project Chrono::Vehicle suspension file",
        f"# ({where}, template {template}) by `pinsusp convert`.  The format:",
        "# pinsusp/corner/hardpoint_file.py; the conversion: docs/chrono.md.",
        "# Notes of the conversion:",
        *(line for n in notes for line in comment(n, "# - ", "#   ")),
        "",
    ]
    return Conversion(
        corner.kind, template, hardpoint_text(corner, opts, header, extra), tuple(notes)
    )


def _frame_note(corner) -> str:
    key = next(k for k, sym in topology(corner.kind).hardpoint_keys().items() if sym == "o1")
    at = ", ".join(f"{x:.6g}" for x in corner.hardpoints[key])
    return (
        "frame: Chrono's suspension frame, left side (ISO 8855: x forward, y left, z up, "
        "origin on the vehicle centreline): points written unchanged; pinsusp's origin is "
        f"{key} ({at}) m ({corner.origin_why})"
    )


def _last_notes(f: Fields) -> list[str]:
    """The inertias made physical, and every field not used (named, with why)."""
    out = []
    if f.raised:
        out.append(
            "inertia: not a rigid body's (two principal moments sum to less than the third, "
            "which pinsusp refuses): the two smaller raised by half the shortfall each, axes "
            "and largest kept: " + ", ".join(f.raised)
        )
    why = [f"{k} ({_UNUSED_WHY.get(k, _why(k))})" for k in f.unused()]
    if why:
        out.append("not used by pinsusp: " + "; ".join(why))
    return out


def _why(key: str) -> str:
    """Why a field not in :data:`_UNUSED_WHY` is not used."""
    if key.endswith(".Radius"):
        return "a visual radius"
    if "Bushing" in key:
        return "NOT APPLIED: Chrono's bushings are not converted (pinsusp's are [bushings])"
    return "not a field this converter knows"


def convert_file(path, options: Options | None = None) -> Conversion:
    """Read and convert a Chrono suspension file (:func:`read_chrono`, :func:`convert_document`).

    The file is named by its base name in the text, so that the conversion of
    one file is the same text wherever it lies.
    """
    from pathlib import Path

    return convert_document(read_chrono(path), where=Path(path).name, options=options)


def hardpoint_document(path, options: Options | None = None) -> tuple[dict, tuple[str, ...]]:
    """A Chrono file as a parsed hardpoint document, and the conversion's notes.

    For a loader that takes a Chrono file as MODEL: the document is what
    :func:`pinsusp.corner.hardpoint_file.geometry_from_document` reads.  Without
    ``options`` the defaults of :class:`Options`, the model named by the file's
    stem (as ``pinsusp convert FILE.json --out FILE.toml`` names it).
    """
    import tomllib
    from pathlib import Path

    if options is None:
        options = Options(name=Path(path).stem)
    conv = convert_file(path, options)
    return tomllib.loads(conv.text), conv.notes
