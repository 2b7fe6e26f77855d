"""``pinsusp sensitivity MODEL``: which hardpoint moves which K&C metric (central differences)."""

from __future__ import annotations

import sys

from pinsusp.cli.common import (
    add_model_arguments,
    add_steps_argument,
    add_travel_argument,
    emit,
    positive,
)
from pinsusp.cli.paths import output_path

__all__ = ["register"]


def _write_csv(res, path) -> None:
    import csv

    from pinsusp.io import atomic_write

    disp, units = res.display()

    def write(fh) -> None:
        w = csv.writer(fh)
        w.writerow(["metric", "coordinate", "derivative_si", "display_per_mm", "display_unit"])
        for i, m in enumerate(res.metrics):
            for j, c in enumerate(res.coordinates):
                w.writerow([m, c, repr(float(res.derivatives[i, j])),
                            repr(float(disp[i, j])), f"{units[i]}/mm"])  # fmt: skip

    atomic_write(path, write)


def _cmd_sensitivity(args) -> int:
    from pathlib import Path

    from pinsusp.io import check_writable
    from pinsusp.study.coords import model_document
    from pinsusp.study.evaluate import KCSettings
    from pinsusp.study.sensitivity import local_sensitivity, ranked_text

    if args.csv:
        check_writable(args.csv)
    if args.plots:
        check_writable(args.plots, directory=True)
    doc, where = model_document(args.model)
    from importlib.util import find_spec

    bar = None
    if not args.json and sys.stderr.isatty() and find_spec("tqdm"):
        from tqdm import tqdm

        bar = tqdm(total=1, unit="coordinate", file=sys.stderr, desc="sensitivity")

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.total = total
            bar.update(done - bar.n)

    try:
        res = local_sensitivity(
            doc,
            where,
            args.coordinates or ["all"],
            at=args.at,
            step=args.step * 1e-3,
            metrics=args.metrics,
            settings=KCSettings(travel=tuple(args.travel), steps=args.steps),
            progress=progress,
            variant_convention=args.convention,
            realign_toe=args.realign_toe,
        )
    finally:
        if bar is not None:
            bar.close()
    payload = res.as_dict()
    written = []
    if args.csv:
        _write_csv(res, args.csv)
        payload["csv"] = args.csv
        written.append(args.csv)
    if args.plots:
        from pinsusp.study.plots import heatmap

        disp, units = res.display()
        path = Path(args.plots) / f"{Path(where).stem}_sensitivity_{res.at}.png"
        heatmap(disp, res.metrics, res.coordinates, path,
                f"{Path(where).stem} ({res.variants}): d metric / d coordinate at the "
                f"{res.at} pose (h = {args.step:g} mm)", units)  # fmt: skip
        from pinsusp.study.plots import curve_sensitivity

        path2 = Path(args.plots) / f"{Path(where).stem}_sensitivity_curves_{res.at}.png"
        curve_sensitivity(res, path2, f"{Path(where).stem} ({res.variants}): curve "
                          "sensitivities over the "
                          f"travel sweep ({res.at} start, h = {args.step:g} mm)")  # fmt: skip
        payload["plots"] = [str(path), str(path2)]
        written += [str(path), str(path2)]
    emit(args, payload, lambda: ranked_text(res) + "".join(f"\nwrote {w}" for w in written))
    return 0


def register(sub) -> None:
    """Add ``pinsusp sensitivity MODEL [--metrics ...] [--at equilibrium|design] ...``."""
    sp = sub.add_parser(
        "sensitivity",
        help="d(K&C metric)/d(hardpoint coordinate) by central differences, ranked",
        description="Central differences of every K&C metric at the start pose (and of the "
        "travel-sweep curves of toe, camber and track change) with respect to hardpoint "
        "coordinates of the file. Default: at the static equilibrium of each perturbed corner "
        "(ride height solved again). Variants follow the design-intent convention by default "
        "(a designer moves points on the drawing: static camber and toe at the design pose "
        "stay the file's); --convention as-built re-assembles each perturbed corner from "
        "rigid parts, as a built car (docs/studies.md).",
    )
    add_model_arguments(sp)
    sp.add_argument("--metrics", nargs="+", metavar="METRIC", help="metrics (default all)")
    sp.add_argument(
        "--coordinates",
        nargs="+",
        metavar="NAME.AXIS",
        help="coordinates (default all: every linkage hardpoint coordinate)",
    )
    sp.add_argument(
        "--at",
        choices=("equilibrium", "design"),
        default="equilibrium",
        help="pose the metrics are read at (default equilibrium)",
    )
    sp.add_argument(
        "--step",
        type=positive,
        default=0.1,
        metavar="MM",
        help="central-difference step h (mm, default 0.1; from 1e-4 to below 10)",
    )
    add_travel_argument(sp, "travel sweep of the curves (m)")
    add_steps_argument(sp, "points per sweep", default=51)
    sp.add_argument(
        "--convention",
        choices=("design-intent", "as-built"),
        default="design-intent",
        help="how a perturbed corner is made (default design-intent: the point moved on the "
        "drawing, static camber and toe kept; as-built: re-assembled from rigid parts)",
    )
    sp.add_argument(
        "--realign-toe",
        action="store_true",
        help="as built: re-align each corner's static toe by the tie-rod length",
    )
    sp.add_argument("--csv", type=output_path, metavar="FILE", help="write every derivative as CSV")
    sp.add_argument("--plots", type=output_path, metavar="DIR", help="write the heat map (PNG)")
    sp.set_defaults(func=_cmd_sensitivity)
