"""Local sensitivity: d(K&C metric) / d(hardpoint coordinate) by central differences.

Variants follow the design-intent convention by default
(:data:`pinsusp.model.variant.CONVENTION`; a designer moves points on the
drawing): the wheel axis of every perturbed document is rebuilt from the
file's static camber and toe, so at the design pose camber and toe do not move
with any hardpoint (their derivatives there are 0).  With
``variant_convention="as-built"`` every perturbed corner is re-assembled from
rigid parts (:mod:`pinsusp.corner.reassembly`), so the derivatives are those
of a built car (a tolerance tilts the knuckle).  Pose (the default,
``at="equilibrium"``): each perturbed document is a new corner whose static
equilibrium (ride height, rack centred) is solved again; the metric is read at
that equilibrium, so the derivative of ``toe`` is the change of the toe met on
the way from the design pose to the new ride height (bump steer times the ride
height change), not a re-alignment.  With ``at="design"`` the metrics are read
at the design pose of the file (s = 0, the file's geometry).  Curves (the
travel sweep of a metric) are differentiated at fixed wheel travel *from the
start pose*.

A coordinate ``c`` (m) is moved by ±h in the document (everything else in the
file, including explicit centres of mass and the travel reference, stays), and
d f / d c = (f(c + h) - f(c - h)) / (2 h): truncation error O(h^2 f'''), the
kinematics are solved to 1e-12 m, so the rounding error is ~1e-12 / h.  The
default h = 0.1 mm gives both well below 1e-6 of a typical derivative (the
tests compare h with h/2 and with analytic derivatives).  Scalars of the file
(``spring.stiffness``) use h = 1e-4 x |value|.

Units: SI per SI in arrays and JSON (rad/m, m/m, ...); tables and the heat map
in display units per mm (deg/mm, mm/mm).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pinsusp.errors import InputError
from pinsusp.limits import SENSITIVITY_STEP_RANGE
from pinsusp.model.variant import CONVENTION, CONVENTION_KEY, DESIGN_INTENT, convention_text
from pinsusp.study.coords import Coordinate, resolve
from pinsusp.study.evaluate import CornerEvaluator, KCSettings, start_metrics

__all__ = ["SensitivityResult", "local_sensitivity", "ranked_text"]


@dataclass
class SensitivityResult:
    """Derivatives of every metric with respect to every coordinate.

    Attributes:
        model: the document's name.
        at: ``"equilibrium"`` or ``"design"``.
        metrics: metric names (rows).
        coordinates: coordinate names (columns).
        steps: h per coordinate (m or SI).
        derivatives: metrics x coordinates, SI per SI.
        nominal: metric values of the unperturbed corner (SI).
        travel: the travel sweep's abscissa (m, from the start pose).
        curves: metric -> coordinates x points: d curve / d coordinate (SI per SI).
        convention: the pose convention in one sentence.
        variant_convention: how the variants are built, in words
            (:func:`pinsusp.model.variant.convention_text`).
        variants: the convention's name (``design-intent`` or ``as-built``).
        absent: metric -> why the corner has none (no kingpin, no rack); those metrics
            are left out of ``metrics`` and ``curves``, never NaN.
    """

    model: str
    at: str
    metrics: list[str]
    coordinates: list[str]
    steps: list[float]
    derivatives: np.ndarray
    nominal: dict
    travel: np.ndarray
    curves: dict = field(default_factory=dict)
    convention: str = ""
    variant_convention: str = CONVENTION
    variants: str = DESIGN_INTENT
    absent: dict = field(default_factory=dict)

    def display(self) -> tuple[np.ndarray, list[str]]:
        """Derivatives in display units per mm (lengths) and the row units."""
        from pinsusp.analysis.kc_metrics import METRIC_BY_NAME

        scale = np.array([METRIC_BY_NAME[m].scale for m in self.metrics])[:, None]
        per = np.array([1e-3 if c.endswith((".x", ".y", ".z")) else 1.0 for c in self.coordinates])
        return self.derivatives * scale * per[None, :], [
            METRIC_BY_NAME[m].display_unit for m in self.metrics
        ]

    def as_dict(self) -> dict:
        """JSON-ready dict (SI per SI, plus display units per mm)."""
        from pinsusp.analysis.kc_metrics import METRIC_BY_NAME

        disp, units = self.display()
        return {
            "model": self.model,
            "at": self.at,
            "convention": self.convention,
            "variants": self.variants,
            CONVENTION_KEY: self.variant_convention,
            "coordinates": self.coordinates,
            "steps": self.steps,
            "metrics": self.metrics,
            "units": {m: f"{METRIC_BY_NAME[m].unit}/m" for m in self.metrics},
            "derivatives": {
                m: dict(zip(self.coordinates, self.derivatives[i].tolist(), strict=True))
                for i, m in enumerate(self.metrics)
            },
            "display_per_mm": {
                m: {
                    "unit": f"{units[i]}/mm",
                    **dict(zip(self.coordinates, disp[i].tolist(), strict=True)),
                }
                for i, m in enumerate(self.metrics)
            },
            "nominal": self.nominal,
            "absent": dict(self.absent),
            "travel_sweep": {
                "travel": self.travel.tolist(),
                "derivatives": {
                    m: dict(zip(self.coordinates, v.tolist(), strict=True))
                    for m, v in self.curves.items()
                },
            },
        }


def _convention(at: str, variants: str = DESIGN_INTENT) -> str:
    if variants != DESIGN_INTENT:
        angles = "toe and camber those of the re-assembled corner"
    elif at == "equilibrium":
        angles = "toe and camber move only by the travel from the design pose to it"
    else:
        angles = "toe and camber from the file"
    if at == "equilibrium":
        return (
            "at the static equilibrium of each perturbed corner (ride height solved again, rack "
            f"centred; {angles}); curves at fixed wheel travel from that pose; central "
            "differences on the hardpoint document"
        )
    return (
        f"at the design pose of each perturbed file (s = 0, file geometry; {angles}); curves at "
        "fixed wheel travel from the design pose; central differences"
    )


def local_sensitivity(
    doc: dict,
    where: str,
    names=("all",),
    *,
    at: str = "equilibrium",
    step: float = 1e-4,
    metrics=None,
    curve_metrics=("toe", "camber", "bump_steer", "camber_gain", "half_track_change"),
    settings: KCSettings | None = None,
    progress=None,
    variant_convention: str = DESIGN_INTENT,
    realign_toe: bool = False,
) -> SensitivityResult:
    """Central-difference derivatives of the K&C metrics with respect to coordinates.

    Args:
        doc: the parsed hardpoint document.
        where: its name in messages.
        names: coordinate names (``all``, ``NAME.AXIS``, scalar keys).
        at: ``"equilibrium"`` or ``"design"``.
        step: h for lengths (m); scalars use ``step`` relative to their value.
        metrics: metric names (default every metric at the start pose the corner has:
            one it lacks, e.g. caster without a kingpin, is listed in the result's
            ``absent`` with the reason; naming it is an InputError with that reason).
        curve_metrics: metrics whose travel-sweep curve is differentiated too (those
            the corner lacks are left out).
        settings: sweep settings (travel range, steps); ``start`` is set from ``at``.
        progress: called with (done, total) after each coordinate.
        variant_convention: ``"design-intent"`` (default) or ``"as-built"``
            (:data:`pinsusp.model.variant.CONVENTIONS`).
        realign_toe: as built, re-align each variant's static toe by the tie-rod length.

    Raises:
        InputError: bad names, step or ``at``; a perturbed corner that fails.
    """
    from pinsusp.analysis.kc_metrics import METRIC_BY_NAME

    if at not in ("equilibrium", "design"):
        raise InputError(f"--at must be equilibrium or design, got {at!r}")
    lo, hi = SENSITIVITY_STEP_RANGE
    if not (lo <= step < hi):
        raise InputError(
            f"--step must be from {lo * 1e3:g} mm to below {hi * 1e3:g} mm, got {step * 1e3:g} mm"
        )
    coords: list[Coordinate] = []
    for n in names:
        for c in resolve(doc, n):
            if c.name not in {k.name for k in coords}:
                coords.append(c)
    valid = start_metrics()
    named = bool(metrics)
    metrics = list(metrics or valid)
    for m in list(metrics) + list(curve_metrics):
        if m not in METRIC_BY_NAME or (m in metrics and m not in valid):
            raise InputError(f"unknown metric {m!r}; valid: {', '.join(valid)}")
    base = settings or KCSettings()
    settings = KCSettings(travel=base.travel, rack=base.rack, steps=base.steps, start=at)
    ev = CornerEvaluator(doc, tuple(coords), settings, where,
                         convention=variant_convention, realign_toe=realign_toe)  # fmt: skip
    d = len(coords)
    h = [step if c.unit == "m" else step * max(abs(c.nominal), 1e-12) for c in coords]
    from pinsusp.errors import PinsuspError

    try:
        res0 = ev.kc(np.zeros(d))
    except (ArithmeticError, np.linalg.LinAlgError) as exc:  # a PinsuspError says it itself
        raise PinsuspError(f"{where}: the file's own corner fails: {exc}") from None
    absent = {m: r for m, r in res0.absent.items() if m in metrics or m in curve_metrics}
    if named and (lacking := [m for m in metrics if m in absent]):
        raise InputError(f"{where} has no {lacking[0]}: {absent[lacking[0]]}")
    metrics = [m for m in metrics if m not in absent]
    curve_metrics = tuple(m for m in curve_metrics if m not in absent)
    travel = res0.travel.columns["travel"]
    der = np.empty((len(metrics), d))
    curves = {m: np.empty((d, len(travel))) for m in curve_metrics}
    for j, c in enumerate(coords):
        vals = []
        for sign in (1.0, -1.0):
            off = np.zeros(d)
            off[j] = sign * h[j]
            try:
                vals.append(ev.kc(off))
            except (PinsuspError, ArithmeticError, np.linalg.LinAlgError) as exc:
                raise InputError(
                    f"{c.name} moved by {sign * h[j]:+.3g}: {' '.join(str(exc).split())}; "
                    "try a smaller --step"
                ) from None
        plus, minus = vals
        for i, m in enumerate(metrics):
            der[i, j] = (plus.at_start[m] - minus.at_start[m]) / (2.0 * h[j])
        for m in curve_metrics:
            curves[m][j] = (plus.travel.columns[m] - minus.travel.columns[m]) / (2.0 * h[j])
        if progress is not None:
            progress(j + 1, d)
    return SensitivityResult(
        model=where,
        at=at,
        metrics=metrics,
        coordinates=[c.name for c in coords],
        steps=h,
        derivatives=der,
        nominal={m: float(res0.at_start[m]) for m in metrics},
        travel=np.asarray(travel, dtype=float),
        curves=curves,
        convention=_convention(at, variant_convention),
        variant_convention=convention_text(variant_convention, realign_toe),
        variants=variant_convention,
        absent=absent,
    )


def ranked_text(res: SensitivityResult, *, top: int = 5) -> str:
    """The "what moves this" table: per metric, the coordinates by |derivative|, largest first."""
    disp, units = res.display()
    lines = [
        f"{res.model}: local sensitivity {res.convention}.",
        f"variants: {res.variant_convention}.",
        f"step h = {res.steps[0] * 1e3:g} mm; values in display units per mm of the coordinate "
        "(ISO 8855 axes)",
        "",
    ]
    for i, m in enumerate(res.metrics):
        order = np.argsort(-np.abs(disp[i]))[:top]
        cells = ", ".join(f"{res.coordinates[j]} {disp[i, j]:+.4g}" for j in order)
        lines.append(f"{m:22s} [{units[i]}/mm]  {cells}")
    lines += [f"{m:22s} absent: {reason}" for m, reason in res.absent.items()]
    return "\n".join(lines)
