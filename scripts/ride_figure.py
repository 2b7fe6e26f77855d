"""Regenerate the README's ride figure, docs/images/ride_macpherson_bump.png.

Runs the README's ride example in-process,
``pinsusp ride macpherson --road bump --height 0.05 --length 0.5 --speed 10 --plots DIR``
(its defaults: the one-sided tyre, the rig's tyre damping), and stores its time-history
plot with a 256-colour palette (small files for the repository).

Usage::

    python scripts/ride_figure.py [--out docs/images/ride_macpherson_bump.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from pinsusp.cli import main as pinsusp_main

#: The README's example (the command line after ``pinsusp``).
EXAMPLE = ["ride", "macpherson", "--road", "bump", "--height", "0.05", "--length", "0.5",
           "--speed", "10"]  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """Write the figure; returns the exit code."""
    from PIL import Image

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="docs/images/ride_macpherson_bump.png", help="PNG path")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="pinsusp-ride-") as tmp:
        code = pinsusp_main([*EXAMPLE, "--plots", tmp])
        if code:
            return code
        raw = Path(tmp, "macpherson_ride_bump_time.png")
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        img = Image.open(raw).convert("RGB")
        img.quantize(colors=256, method=Image.Quantize.FASTOCTREE).save(out, optimize=True)
        print(f"wrote {out} ({out.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
