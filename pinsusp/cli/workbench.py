"""``pinsusp workbench MODEL``: the design workbench in the browser (docs/workbench.md)."""

from __future__ import annotations

import contextlib
import sys
import time

from pinsusp.cli.common import add_model_arguments, emit, port
from pinsusp.cli.paths import output_path
from pinsusp.errors import InputError

__all__ = ["DEFAULT_PORT", "register"]

#: The first port tried when ``--port`` is not given.
DEFAULT_PORT = 8788


def _save_dir(path: str | None):
    if path is None:
        return None
    from pathlib import Path

    from pinsusp.io import check_writable

    d = Path(path)
    if not d.is_dir():
        raise InputError(f"--save-dir {path!r} is not a folder")
    check_writable(d / "pinsusp-workbench-check.toml")
    return d


def _cmd_workbench(args) -> int:
    try:
        import viser  # noqa: F401
    except ImportError:
        raise InputError("the workbench needs viser: pip install -e '.[workbench]'") from None
    from pinsusp.viz.browser import has_display, stdout_to_stderr
    from pinsusp.workbench.app import Workbench

    save_dir = _save_dir(args.save_dir)
    # no --port: viser binds the first free port from DEFAULT_PORT on (no probe first)
    bench = Workbench(args.model, port=DEFAULT_PORT if args.port is None else args.port,
                      save_dir=save_dir, next_free=args.port is None)  # fmt: skip
    try:
        if args.port is None and bench.port != DEFAULT_PORT:
            print(
                f"pinsusp: port {DEFAULT_PORT} is in use; serving on port {bench.port} instead",
                file=sys.stderr,
            )
        opened = False
        if not args.no_browser and has_display():
            import webbrowser

            with contextlib.suppress(Exception), stdout_to_stderr():
                opened = bool(webbrowser.open(bench.url, new=2))
        payload = {
            "model": bench.name,
            "file": bench.state.path,
            "axle": bench.axle,
            "url": bench.url,
            "host": "127.0.0.1",
            "port": bench.port,
            "save_dir": None if save_dir is None else str(save_dir),
            "browser": opened,
        }
        emit(args, payload, lambda: f"{payload['model']}: workbench on {bench.url} (Ctrl-C stops)")
        with contextlib.suppress(KeyboardInterrupt):
            while True:
                time.sleep(0.2)
    finally:
        bench.close()
    print("pinsusp: workbench stopped", file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add ``pinsusp workbench MODEL [--port P] [--no-browser] [--save-dir DIR]``."""
    sp = sub.add_parser(
        "workbench", help="move hardpoints in the browser and watch the K&C curves change"
    )
    add_model_arguments(sp)
    sp.add_argument(
        "--port",
        type=port,
        default=None,
        metavar="P",
        help=f"port on 127.0.0.1 (default: the first free from {DEFAULT_PORT}; "
        "a given port in use is an error; 0: one the OS picks, printed, and in --json's url "
        "and port)",
    )
    sp.add_argument("--no-browser", action="store_true", help="do not open a browser")
    sp.add_argument(
        "--save-dir",
        metavar="DIR",
        type=output_path,
        help="Save also writes MODEL-workbench.toml into DIR",
    )
    sp.set_defaults(func=_cmd_workbench)
