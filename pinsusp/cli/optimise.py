"""``pinsusp optimise MODEL --vary NAME.AXIS[=LO:HI] ... --target METRIC=CURVE|VALUE ...``."""

from __future__ import annotations

import argparse

from pinsusp.cli.common import (
    add_model_arguments,
    add_rack_argument,
    add_steps_argument,
    add_travel_argument,
    emit,
    pos_int,
)
from pinsusp.cli.paths import output_path

__all__ = ["register"]


def _vary(text: str) -> tuple[str, str | None]:
    name, sep, bounds = text.partition("=")
    if not name.strip() or (sep and not bounds.strip()):
        raise argparse.ArgumentTypeError(f"expected NAME.AXIS[=LO:HI], got {text!r}")
    return name.strip(), (bounds.strip() if sep else None)


def _cmd_optimise(args) -> int:
    import sys

    from pinsusp.io import check_writable
    from pinsusp.study.coords import model_document
    from pinsusp.study.optimise import optimise, parse_target

    targets = [parse_target(t) for t in args.target]
    check_writable(args.output)
    if args.plot is not None:
        check_writable(args.plot)
    doc, where = model_document(args.model)
    from importlib.util import find_spec

    bar = None
    if not args.json and sys.stderr.isatty() and find_spec("tqdm"):
        from tqdm import tqdm

        bar = tqdm(total=args.max_evaluations, unit="eval", file=sys.stderr, desc="optimise")

    def progress(n: int, cost: float) -> None:
        if bar is not None:
            bar.update(n - bar.n)
            bar.set_postfix(cost=f"{cost:.3g}")

    try:
        res = _run(optimise, doc, where, targets, args, progress)
    finally:
        if bar is not None:
            bar.close()
    _finish(args, doc, where, targets, res)
    return 0


def _run(optimise, doc, where, targets, args, progress):
    from pinsusp.study.evaluate import KCSettings

    return optimise(doc, where, args.vary, targets, progress=progress,
                   settings=KCSettings(travel=tuple(args.travel), rack=tuple(args.rack),
                                       steps=args.steps, start=args.start),
                   max_evaluations=args.max_evaluations, variant_convention=args.convention,
                   realign_toe=args.realign_toe)  # fmt: skip


def _finish(args, doc, where, targets, res) -> None:
    from pathlib import Path

    from pinsusp.analysis.kc_metrics import METRIC_BY_NAME
    from pinsusp.io import atomic_write
    from pinsusp.model.variant import CONVENTION_KEY, DESIGN_INTENT, convention_text
    from pinsusp.study.coords import resolve
    from pinsusp.study.optimise import changed_values, rewrite_document
    from pinsusp.study.plots import before_after

    words = convention_text(args.convention, args.realign_toe)
    if args.convention == DESIGN_INTENT:
        coords = [c for name, _ in args.vary for c in resolve(doc, name)]
    else:  # the re-assembled corner: every value that moved
        coords = changed_values(doc, res.document)
    text = rewrite_document(Path(where).read_text(encoding="utf-8"), res.document, coords,
                            insert_missing=args.convention != DESIGN_INTENT)  # fmt: skip
    atomic_write(args.output, lambda fh: fh.write(text))
    if args.plot:
        curves = []
        for t in targets:
            m = METRIC_BY_NAME[t.metric]
            tgt = None if t.travel_mm is None else (t.travel_mm, t.curve)
            curves.append(
                (
                    t.metric,
                    res.before.travel.columns["travel"] * 1e3,
                    res.before.travel.columns[t.metric] * m.scale,
                    res.after.travel.columns["travel"] * 1e3,
                    res.after.travel.columns[t.metric] * m.scale,
                    tgt,
                    m.display_unit,
                )
            )
        before_after(
            curves,
            Path(args.plot),
            f"{Path(where).stem}: before / after optimisation ({args.start} pose, "
            f"{args.convention})",
        )
    payload = {
        "model": where,
        "output": args.output,
        "plot": args.plot,
        "convention": args.convention,
        "realign_toe": args.realign_toe,
        CONVENTION_KEY: words,
        "coordinates": res.coordinates,
        "bounds": [list(b) for b in res.bounds],
        "file_values": res.nominal.tolist(),
        "offsets_from_file": res.offsets.tolist(),
        "optimised_values": res.values.tolist(),
        "targets": [t.text for t in targets],
        "cost_before": res.cost_before,
        "cost_after": res.cost_after,
        "evaluations": res.evaluations,
        "non_assembling_evaluations": res.failures,
        "success": res.success,
        "message": res.message,
        "units": "values and offsets in m (ISO 8855), optimised = file + offset; bounds are "
        "offsets; cost in display units squared",
    }

    def text_out() -> str:
        lines = [
            f"{where}: optimised {len(res.coordinates)} coordinates for "
            f"{len(targets)} targets ({res.evaluations} evaluations, "
            f"{res.failures} did not assemble); cost {res.cost_before:.4g} -> "
            f"{res.cost_after:.4g}: {res.message}"
        ]
        for c, o, v, f in zip(res.coordinates, res.offsets, res.values, res.nominal, strict=True):
            lines.append(
                f"  {c} = {v * 1e3:.3f} mm (offset {o * 1e3:+.3f} mm from the file's "
                f"{f * 1e3:.3f} mm)"
            )
        for t in targets:
            m = METRIC_BY_NAME[t.metric]
            if t.value is not None:
                lines.append(
                    f"  {t.metric}: target {t.value:g} {m.display_unit}, before "
                    f"{res.before.at_start[t.metric] * m.scale:.5g}, after "
                    f"{res.after.at_start[t.metric] * m.scale:.5g}"
                )
        lines.append(f"variants: {words}")
        lines.append(f"wrote {args.output}" + (f" and {args.plot}" if args.plot else ""))
        return "\n".join(lines)

    emit(args, payload, text_out)


def register(sub) -> None:
    """Add ``pinsusp optimise MODEL --vary ... --target ... [--output FILE] [--plot FILE]``."""
    sp = sub.add_parser(
        "optimise",
        help="move hardpoints (bounded least squares) to meet K&C targets; writes a TOML",
        description="Bounded least squares (scipy) on hardpoint offsets to meet target values "
        "(METRIC=VALUE at the start pose, display units) or curves over the travel sweep "
        "(METRIC=CONST@LO:HI in mm, or METRIC=FILE.csv with travel_mm,value rows), with a "
        "penalty wherever the linkage does not assemble over the whole sweep ranges.",
    )
    add_model_arguments(sp)
    sp.add_argument(
        "--vary",
        type=_vary,
        action="append",
        required=True,
        metavar="NAME.AXIS[=LO:HI]",
        help="coordinate to move, offset bounds with a unit (default -20:20mm)",
    )
    sp.add_argument(
        "--target",
        action="append",
        required=True,
        metavar="METRIC=VALUE|CURVE",
        help="e.g. camber_gain=-20, bump_steer=0@-50:50, toe=curve.csv",
    )
    sp.add_argument(
        "--output",
        type=output_path,
        default="optimised.toml",
        metavar="FILE",
        help="the optimised hardpoint file (default optimised.toml)",
    )
    sp.add_argument("--plot", type=output_path, metavar="FILE", help="before/after curves (PNG)")
    add_travel_argument(sp, "travel sweep that must assemble (m)")
    add_rack_argument(sp, "rack sweep that must assemble (m)")
    add_steps_argument(sp, "points per sweep (default 51)", default=51, metavar=None)
    sp.add_argument(
        "--start",
        choices=("equilibrium", "design"),
        default="equilibrium",
        help="start pose (default equilibrium)",
    )
    sp.add_argument(
        "--convention",
        choices=("design-intent", "as-built"),
        default="design-intent",
        help="how a design is made (default design-intent: the designer moves points on the "
        "drawing, static camber and toe kept; as-built: each design re-assembled from rigid "
        "parts, and the file written is the re-assembled corner)",
    )
    sp.add_argument(
        "--realign-toe",
        action="store_true",
        help="as built: re-align each design's static toe by the tie-rod length",
    )
    sp.add_argument(
        "--max-evaluations",
        type=pos_int,
        default=400,
        metavar="N",
        help="limit of model evaluations (default 400)",
    )
    sp.set_defaults(func=_cmd_optimise)
