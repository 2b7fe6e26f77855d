"""The workbench's engine: a hardpoint document's model, its K&C sweeps and poses.

Everything here is the library as it is: :func:`pinsusp.model.suspension.build`
and :func:`~pinsusp.model.suspension.check_assembly` (what ``pinsusp.load`` of
the document written to a file does), :func:`pinsusp.analysis.kc.run_kc` with
the settings of :data:`SETTINGS` (``pinsusp kc FILE --steps 51`` gives the same
curves), :func:`pinsusp.model.kinematics.solve` for a pose, and
:func:`pinsusp.study.sensitivity.local_sensitivity` for the sensitivity panel.
A design that fails is an :class:`Evaluation` with ``error`` set to one sentence
that names the sweep and the point that cannot be reached.

Units: SI (m, rad) in every array; the figures convert for display.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from pinsusp.analysis.kc import KCResult, run_kc
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.corner.topologies import topology
from pinsusp.errors import InputError, PinsuspError, UnreachableError
from pinsusp.model import kinematics
from pinsusp.model.suspension import Suspension, build, check_assembly, create_data
from pinsusp.study.coords import linkage_coordinates
from pinsusp.study.evaluate import KCSettings

__all__ = [
    "RACK_CURVES",
    "SETTINGS",
    "TRAVEL_CURVES",
    "Evaluation",
    "editable_points",
    "evaluate",
    "frame_points",
    "pose",
    "sensitivity",
]

#: The sweeps of every design: ``pinsusp kc``'s ranges and start pose, 51 points each.
SETTINGS = KCSettings(travel=(-0.08, 0.08), rack=(-0.05, 0.05), steps=51, start="equilibrium")
#: The curves against wheel travel (metric names of :data:`pinsusp.analysis.kc.METRICS`).
TRAVEL_CURVES = (
    "camber",
    "toe",
    "bump_steer",
    "caster",
    "kingpin_inclination",
    "scrub_radius",
    "trail",
    "motion_ratio",
    "wheel_rate",
    "roll_centre_height",
    "half_track_change",
)
#: The curves against rack travel.
RACK_CURVES = ("toe",)


@dataclass
class Evaluation:
    """One design, evaluated.

    Attributes:
        doc: the document.
        susp: its model (``None`` when it could not be built).
        result: its K&C sweeps (``None`` when they failed).
        error: why it failed, one sentence (``None`` when it did not).
        seconds: wall time of the model build and sweeps (s).
    """

    doc: dict
    susp: Suspension | None
    result: KCResult | None
    error: str | None
    seconds: float

    @property
    def ok(self) -> bool:
        """Whether the design assembled over both sweeps."""
        return self.error is None


def _words(exc: Exception) -> str:
    """A failure in words: which sweep fails, where (mm), over which ranges."""
    t_lo, t_hi = (v * 1e3 for v in SETTINGS.travel)
    r_lo, r_hi = (v * 1e3 for v in SETTINGS.rack)
    ranges = f"travel {t_lo:g}..{t_hi:g} mm from ride height, rack {r_lo:g}..{r_hi:g} mm"
    text = " ".join(str(exc).split())
    if isinstance(exc, UnreachableError):
        sweep = text.split(":", 1)[0] if text.startswith(("travel sweep", "rack sweep")) else ""
        where = f"s = {exc.s * 1e3:.1f} mm, y = {exc.y * 1e3:.1f} mm (from the design pose)"
        if sweep:
            return f"does not assemble over the {sweep} ({ranges}): unreachable at {where}"
        return f"does not assemble: unreachable at {where} ({ranges})"
    return f"does not assemble ({ranges}): {text}"


def evaluate(doc: dict, where: str, on_assembled=None) -> Evaluation:
    """Build the document's model and run its sweeps (:data:`SETTINGS`).

    Never raises for a design that fails: the :class:`Evaluation` says why.

    Args:
        doc: a parsed hardpoint document.
        where: its name in messages.
        on_assembled: called with the model once it assembles at the design pose, before
            the sweeps (the 3D view can be sent while they run).
    """
    t0 = time.perf_counter()
    susp = None
    try:
        geometry, info = geometry_from_document(doc, where=where)
        if geometry.bushings:  # the linkage must assemble with its joints ideal
            ideal = build(replace(geometry, bushings=()), name=info.name, source=where)
            check_assembly(ideal, where)
            susp = build(geometry, name=info.name, source=where)
        else:
            susp = build(geometry, name=info.name, source=where)
            check_assembly(susp, where)
        if on_assembled is not None:
            on_assembled(susp)
        s = SETTINGS
        # rack None: kc's default steering range, the description's (SETTINGS.rack for a rack)
        result = run_kc(susp, travel=s.travel, rack=None, steps=s.steps, start=s.start)
    except (PinsuspError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return Evaluation(doc, susp, None, _words(exc), time.perf_counter() - t0)
    return Evaluation(doc, susp, result, None, time.perf_counter() - t0)


def pose(ev: Evaluation, travel: float, rack: float, *, design: bool) -> np.ndarray:
    """The configuration shown: the design pose, or (travel from ride height, rack) (m).

    Raises:
        InputError: the pose cannot be reached (an unreachable (s, y)).
    """
    susp = ev.susp
    if design or ev.result is None:
        return pin.neutral(susp.model)
    res = ev.result
    k = int(np.argmin(np.abs(res.travel.columns["travel"] - travel)))
    q0 = res.travel.q[k]
    try:
        return kinematics.solve(susp, create_data(susp), rack, res.start_y + travel, q0)
    except (PinsuspError, ArithmeticError, np.linalg.LinAlgError) as exc:
        raise InputError(" ".join(str(exc).split())) from None


def frame_points(susp: Suspension, q: np.ndarray, names) -> dict[str, np.ndarray]:
    """World positions (m) of the hardpoints ``names`` at ``q``.

    Each at the model frame its topology description names for the file key
    (:meth:`~pinsusp.corner.topologies.description.Topology.hardpoint_keys`).
    """
    frames = topology(susp.kind).hardpoint_keys()
    data = susp.model.createData()
    pin.framesForwardKinematics(susp.model, data, q)
    out = {}
    for n in names:
        f = frames.get(n)
        if f is not None and susp.model.existFrame(f):
            out[n] = data.oMf[susp.model.getFrameId(f)].translation.copy()
    return out


def editable_points(doc: dict) -> list[str]:
    """The hardpoints a user may move: those of ``all`` (:mod:`pinsusp.study.coords`)."""
    frames = topology(doc["kind"]).hardpoint_keys()
    names: list[str] = []
    for c in linkage_coordinates(doc):
        head = c.name.rsplit(".", 1)[0]
        if head not in names and head in frames:
            names.append(head)
    return names


def sensitivity(doc: dict, where: str, point: str, progress=None):
    """``pinsusp sensitivity``'s numbers for one hardpoint's x, y, z (default step, 51 points).

    ``progress`` is called with (done, total) after each coordinate (it may raise to stop).

    Returns:
        The :class:`~pinsusp.study.sensitivity.SensitivityResult`.

    Raises:
        InputError: a perturbed corner fails.
    """
    from pinsusp.study.sensitivity import local_sensitivity

    names = [f"{point}.{a}" for a in "xyz"]
    return local_sensitivity(
        doc, where, names, at="equilibrium", settings=SETTINGS, progress=progress
    )
