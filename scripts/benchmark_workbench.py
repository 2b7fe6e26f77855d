"""Benchmark the workbench in the browser: edit -> curves on screen, and updates per second.

Starts the workbench on a free port in this process, opens it in headless Chromium
(Playwright, Debian's ``/usr/bin/chromium`` or ``$PINSUSP_CHROMIUM``, software WebGL) and:

- types ``--edits`` values of tie_rod_inner's z (mm) into the page, one at a time; each is
  timed in the page (``performance.now``) from the input event to the end of the frame that
  shows both the new curves and the new 3D pose (:func:`pinsusp.workbench.probe.frame_clock`:
  when that frame's main-thread work, the WebGL read-back included, is done), with the
  charts' and the 3D view's frames apart, and the old measure (two animation frames after
  the new revision is seen: one or two frames late); also the server's part (request ->
  batch sent);
- drags tie_rod_inner's gizmo 20 mm up: the mouse presses it, ``--drag-messages`` pointer
  moves follow one an animation frame in the page (:func:`pinsusp.workbench.probe.
  drag_per_frame`, as a browser delivers a moving mouse's), the mouse releases it; counting
  the charts' redraws in the page (distinct updates drawn).  ``--mouse-drag``: each move
  by the mouse instead, sent once the page took the previous one
  (:func:`pinsusp.workbench.probe.drag`; a round trip to the driver a move).

``--dpr X`` opens the page with viser's ``?fixedDpr=X`` (the 3D view's device-pixel ratio;
default: the browser's, 1 here).  The load average is read before and after.

Prints p50, p95 and max of each latency and the redraws per second (``--json``: one object).
The workbench's targets: p95 <= 100 ms per edit, >= 10 updates per second while dragging.

Usage: python scripts/benchmark_workbench.py [MODEL] [--edits N] [--drag-messages M] [--dpr X]
       [--mouse-drag] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import time

import numpy as np


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stats(ms) -> dict:
    a = np.asarray(ms if len(ms) else [np.nan], dtype=float)
    return {
        "n": len(a),
        "p50_ms": float(np.percentile(a, 50)),
        "p95_ms": float(np.percentile(a, 95)),
        "max_ms": float(a.max()),
    }


def bench(model: str, *, edits: int, drag_messages: int, width: int, height: int,
          dpr: float | None = None, mouse_drag: bool = False) -> dict:  # fmt: skip
    """Run the edits and the drag; return the measurements."""
    load_before = os.getloadavg()[0]
    from playwright.sync_api import sync_playwright

    from pinsusp.viz.browser import find_chromium
    from pinsusp.workbench import probe
    from pinsusp.workbench.app import Workbench

    exe = find_chromium()
    if exe is None:
        raise SystemExit("no Chromium: install Debian's chromium or set PINSUSP_CHROMIUM")
    wb = Workbench(model, port=_free_port())
    blocked: list[str] = []
    try:
        with sync_playwright() as pw:
            browser = probe.launch(pw, exe)
            page = browser.new_page(viewport={"width": width, "height": height})
            probe.local_only(page, blocked)
            probe.frame_clock(page)
            t0 = time.perf_counter()
            page.goto(wb.url + ("" if dpr is None else f"?fixedDpr={dpr:g}"))
            fig = probe.wait_revision(page, 0, 120.0)
            load_s = time.perf_counter() - t0
            session = next(
                s for s in wb.sessions.values() if str(s.client.client_id) == fig["meta"]["token"]
            )
            session.timings.clear()
            z0 = session.state.point("tie_rod_inner")[2] * 1e3
            edits_done = []
            for k in range(edits):
                value = round(z0 + 0.5 * (1 + k % 10), 3)
                edits_done.append(probe.timed_number_edit(page, "z (mm)", value))
            server_ms = [t * 1e3 for t in session.timings]
            probe.count_redraws(page)
            t0 = time.perf_counter()
            if mouse_drag:
                probe.drag(page, session, (0.0, 0.0, 0.02), steps=drag_messages, pause_s=0.0)
            else:
                probe.drag_per_frame(page, session, (0.0, 0.0, 0.02), steps=drag_messages)
            drag_s = time.perf_counter() - t0
            session.worker.idle(30.0)
            page.wait_for_timeout(1000)
            seen = probe.redraws(page)
            redraws = len(set(seen))
            browser.close()
    finally:
        wb.close()
    return {
        "model": model,
        "viewport": [width, height],
        "cpus": os.cpu_count(),
        "load_average_1min": [load_before, os.getloadavg()[0]],
        "fixed_dpr": dpr,
        "first_page_s": load_s,
        "edit_to_screen": _stats([e["ms"] for e in edits_done]),
        "edit_curves_drawn": _stats([e["curves_ms"] for e in edits_done]),
        "edit_pose_drawn": _stats([e["pose_ms"] for e in edits_done if e["pose_ms"] is not None]),
        "edit_two_frames_after": _stats([e["two_frames_ms"] for e in edits_done]),
        "edit_server_part": _stats(server_ms),
        "drag": {
            "messages": drag_messages,
            "moves": "mouse" if mouse_drag else "one a frame in the page",
            "seconds": drag_s,
            "redraws": redraws,
            "redraws_per_s": redraws / drag_s,
        },
        "blocked_requests": blocked,
    }


def main() -> None:
    """Run the benchmark and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("model", nargs="?", default="macpherson")
    ap.add_argument("--edits", type=int, default=40)
    ap.add_argument("--drag-messages", type=int, default=60)
    ap.add_argument("--width", type=int, default=1400)
    ap.add_argument("--height", type=int, default=900)
    ap.add_argument("--dpr", type=float, default=None, help="viser's ?fixedDpr= for the 3D view")
    ap.add_argument("--mouse-drag", action="store_true", help="each drag move by the mouse")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = bench(args.model, edits=args.edits, drag_messages=args.drag_messages,
                width=args.width, height=args.height, dpr=args.dpr,
                mouse_drag=args.mouse_drag)  # fmt: skip
    if args.json:
        print(json.dumps(res))
        return
    e, s, d = res["edit_to_screen"], res["edit_server_part"], res["drag"]
    w, h = res["viewport"]
    la = res["load_average_1min"]
    dpr = "" if res["fixed_dpr"] is None else f", fixedDpr {res['fixed_dpr']:g}"
    print(f"{res['model']}: {res['cpus']} CPUs, load average {la[0]:.1f} -> {la[1]:.1f}, "
          f"viewport {w}x{h}{dpr}; first page {res['first_page_s']:.1f} s")  # fmt: skip
    print(f"edit -> curves and 3D pose on screen ({e['n']} edits): p50 {e['p50_ms']:.0f} ms, "
          f"p95 {e['p95_ms']:.0f} ms, max {e['max_ms']:.0f} ms (target p95 <= 100 ms)")  # fmt: skip
    for key, what in (
        ("edit_curves_drawn", "the charts' frame done"),
        ("edit_pose_drawn", "the 3D view's frame done"),
        ("edit_two_frames_after", "the old measure: 2 frames after the revision"),
    ):
        x = res[key]
        print(f"  {what}: p50 {x['p50_ms']:.0f} ms, p95 {x['p95_ms']:.0f} ms")
    print(f"  of which the server (evaluate, send): p50 {s['p50_ms']:.0f} ms, "
          f"p95 {s['p95_ms']:.0f} ms, max {s['max_ms']:.0f} ms")  # fmt: skip
    print(f"drag: {d['messages']} pointer moves ({d['moves']}) in {d['seconds']:.1f} s, "
          f"{d['redraws']} redraws, {d['redraws_per_s']:.1f} updates/s (target >= 10)")  # fmt: skip
    if res["blocked_requests"]:
        print(f"requests not to 127.0.0.1 (blocked): {res['blocked_requests']}")


if __name__ == "__main__":
    main()
