"""Regenerate the README's workbench screenshot, docs/images/workbench.png.

Starts ``pinsusp workbench macpherson``'s server in this process on a free port, opens the
page in headless Chromium (Playwright, Debian's chromium or ``$PINSUSP_CHROMIUM``), types a
new z for tie_rod_inner (the previous curves stay as grey ghost lines), waits for the
sensitivity panel, and stores the screenshot with a 256-colour palette (a small file).
viser's "software WebGL" notice is hidden for the picture.

Usage::

    python scripts/workbench_screenshot.py [--out docs/images/workbench.png] [--z 80]
"""

from __future__ import annotations

import argparse
import socket
import sys
import tempfile
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Write the PNG; returns the exit code."""
    from PIL import Image
    from playwright.sync_api import sync_playwright

    from pinsusp.viz.browser import find_chromium
    from pinsusp.workbench import probe
    from pinsusp.workbench.app import Workbench

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="docs/images/workbench.png")
    ap.add_argument("--z", type=float, default=80.0, help="tie_rod_inner z typed (mm)")
    ap.add_argument("--width", type=int, default=1400)
    ap.add_argument("--height", type=int, default=860)
    args = ap.parse_args(argv)
    exe = find_chromium()
    if exe is None:
        print("no Chromium: install Debian's chromium or set PINSUSP_CHROMIUM", file=sys.stderr)
        return 2
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with Workbench("macpherson", port=port) as wb, sync_playwright() as pw:
        browser = probe.launch(pw, exe)
        page = browser.new_page(viewport={"width": args.width, "height": args.height})
        blocked: list[str] = []
        probe.local_only(page, blocked)
        page.goto(wb.url)
        probe.wait_revision(page, 0, 120.0)
        page.add_style_tag(content=".mantine-Notifications-root { display: none !important; }")
        probe.timed_number_edit(page, "z (mm)", args.z)
        page.wait_for_function(
            "(z) => document.body.innerText.includes('tie_rod_inner') &&"
            " document.body.innerText.includes('per mm of x, y, z')",
            arg=args.z,
            timeout=120_000,
        )
        page.wait_for_timeout(1500)  # the 3D view's last frame
        with tempfile.TemporaryDirectory(prefix="pinsusp-shot-") as tmp:
            raw = Path(tmp, "workbench.png")
            page.screenshot(path=str(raw))
            img = Image.open(raw).convert("RGB")
            img.quantize(colors=256, method=Image.Quantize.FASTOCTREE).save(out, optimize=True)
        browser.close()
    if blocked:
        print(f"requests not to 127.0.0.1 (blocked): {blocked}", file=sys.stderr)
        return 1
    print(f"wrote {out} ({out.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
