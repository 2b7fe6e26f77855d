"""``pinsusp view MODEL``: watch a run in MeshCat, live or as a standalone HTML file."""

from __future__ import annotations

import contextlib
import sys
import time

from pinsusp.cli.common import (
    add_model_arguments,
    emit,
    non_negative,
    one_line,
    port,
    positive,
    positive_within,
)
from pinsusp.errors import InputError, SimulationError
from pinsusp.limits import VIEW_SPEED_RANGE

__all__ = ["register"]

#: States a simulated run keeps for the animation (evenly thinned beyond).
KEEP_ROWS = 50_000


def _cmd_view(args) -> int:
    """``pinsusp view``: simulate or replay, then serve the page or write the HTML."""
    from pinsusp.dynamics.simulate import free_fall_start, simulate
    from pinsusp.io import check_writable
    from pinsusp.model.suspension import load
    from pinsusp.viz.viewer import (
        FPS,
        export_html,
        keyframes_from_result,
        read_csv_keyframes,
    )

    if args.csv is not None and args.damper:
        raise InputError("--damper applies to a simulation, not to a --csv replay")
    if args.html is not None and args.port is not None:
        raise InputError("--port applies to the live page, not to --html")
    if args.html is not None and args.wait is not None:
        raise InputError("--wait applies to the live page, not to --html")
    if args.html is not None:
        check_writable(args.html)
    susp = load(args.model)
    error = None
    if args.csv is not None:
        keys = read_csv_keyframes(susp, args.csv, speed=args.speed, duration=args.duration)
        span = float(keys.t[-1]) - float(keys.t[0])
        if args.duration is not None and span < args.duration * (1 - 1e-9):
            print(
                f"pinsusp: note: {args.csv} holds t = {keys.t[0]:g} to {keys.t[-1]:g} s; "
                f"replaying {span:g} s, not the {args.duration:g} s of --duration",
                file=sys.stderr,
            )
    else:
        # a bushed corner's stiff modes: DOP853 (RK4 at 1 ms is at or beyond its stable step)
        s0, y0 = free_fall_start(susp)
        result = simulate(
            susp, damper=args.damper, duration=2.0 if args.duration is None else args.duration,
            s0=s0, y0=y0,
            keep_rows=KEEP_ROWS, progress=not args.json and sys.stderr.isatty(),
            integrator="adaptive" if susp.geometry.bushings else "rk4",
        )  # fmt: skip
        error = result.error
        keys = keyframes_from_result(result, susp, speed=args.speed)
    payload = {
        "model": susp.name,
        "kind": susp.kind,
        "source": "csv" if args.csv else "simulation",
        "csv": str(args.csv) if args.csv else None,
        "damper": None if args.csv else bool(args.damper),
        "speed": float(args.speed),
        "t0": float(keys.t[0]),
        "t1": float(keys.t[-1]),
        "frames": len(keys),
        "fps": FPS,
        "playback_s": (float(keys.t[-1]) - float(keys.t[0])) / float(args.speed),
        "completed": error is None,
        "error": None if error is None else one_line(error),
    }
    head = (
        f"{susp.name}: {len(keys)} frames, t = {keys.t[0]:g} to {keys.t[-1]:g} s, "
        f"played at {args.speed:g} x real time"
    )
    if error is not None:
        print(f"pinsusp: warning: {one_line(error)} (showing the run up to there)", file=sys.stderr)
    if args.html is not None:
        info = export_html(susp, keys, args.html, speed=args.speed)
        payload.update(
            html=str(args.html),
            bytes=info["bytes"],
            url=None,
            port=None,
            port_requested=None,
            browser=False,
            wait_s=None,
        )
        emit(
            args,
            payload,
            lambda: (
                f"{head}\n  wrote {args.html} ({info['bytes']} bytes): open it in any browser; "
                f"append #t=0.5 to its URL to pause at t = 0.5 s"
            ),
        )
    else:
        _serve_and_wait(args, susp, keys, payload, head)
    if error is not None:
        raise error
    return 0


def _serve_and_wait(args, susp, keys, payload: dict, head: str) -> None:
    import zmq

    from pinsusp.viz.viewer import (
        DEFAULT_PORT,
        DEFAULT_WAIT,
        LiveViewer,
        draw,
        has_display,
        stdout_to_stderr,
    )

    wait = DEFAULT_WAIT if args.wait is None else float(args.wait)
    with LiveViewer(args.port, first_port=DEFAULT_PORT) as live:
        if live.port_changed:
            print(
                f"pinsusp: port {DEFAULT_PORT} is in use; serving on port {live.port} instead",
                file=sys.stderr,
            )
        try:
            draw(live.visualizer, susp, keys, speed=args.speed)
        except zmq.ZMQError:
            raise SimulationError(
                f"the MeshCat server did not answer within {live.timeout:g} s"
            ) from None
        opened = False
        if not args.no_browser:
            if has_display():
                import webbrowser

                with contextlib.suppress(Exception), stdout_to_stderr():
                    opened = bool(webbrowser.open(live.url, new=2))
            if not opened:
                print(
                    "pinsusp: no browser to open (no display); open the URL yourself",
                    file=sys.stderr,
                )
        payload.update(
            html=None,
            bytes=None,
            url=live.url,
            port=live.port,
            port_requested=live.requested_port,
            browser=opened,
            wait_s=wait,
        )
        emit(
            args,
            payload,
            lambda: f"{head}\n  MeshCat page: {live.url}\n  serving for {wait:g} s (Ctrl-C stops)",
        )
        deadline = time.monotonic() + wait
        try:
            while (left := deadline - time.monotonic()) > 0:
                time.sleep(min(0.2, left))
        except KeyboardInterrupt:
            pass


def register(sub) -> None:
    """Add ``pinsusp view MODEL [...]``."""
    from pinsusp.viz.defaults import DEFAULT_PORT, DEFAULT_WAIT

    sp = sub.add_parser(
        "view", help="watch a free fall (or a --csv trajectory) in MeshCat, or write --html"
    )
    add_model_arguments(sp)
    sp.add_argument("--damper", action="store_true", help="include strut/leg and tyre dampers")
    sp.add_argument(
        "--duration",
        type=positive,
        default=None,
        metavar="T",
        help="simulated time (s, default 2), or how much of --csv to replay",
    )
    sp.add_argument(
        "--speed",
        type=positive_within(*VIEW_SPEED_RANGE, " x real time", "pinsusp.limits.VIEW_SPEED_RANGE"),
        default=1.0,
        metavar="X",
        help="playback speed, a factor of real time (default 1, from "
        f"{VIEW_SPEED_RANGE[0]:g} to {VIEW_SPEED_RANGE[1]:g})",
    )
    sp.add_argument("--csv", metavar="FILE", help="replay a CSV written by 'pinsusp simulate'")
    sp.add_argument("--html", metavar="FILE", help="write a standalone HTML animation (no server)")
    sp.add_argument(
        "--no-browser",
        action="store_true",
        help="do not open a browser: print the URL and serve for --wait seconds",
    )
    sp.add_argument(
        "--port",
        type=port,
        default=None,
        metavar="N",
        help=f"web port on 127.0.0.1 (default: the first free from {DEFAULT_PORT}; 0: one the "
        "OS picks, printed, and in --json's url and port)",
    )
    sp.add_argument(
        "--wait",
        type=non_negative,
        default=None,
        metavar="S",
        help=f"how long to serve the live page (s, default {DEFAULT_WAIT:g})",
    )
    sp.set_defaults(func=_cmd_view)
