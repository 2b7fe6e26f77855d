"""A browser for the pages: headless Chromium screenshots, display detection."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from pinsusp.errors import InputError, SimulationError

__all__ = [
    "CHROMIUM_FLAGS",
    "browser_screenshot",
    "find_chromium",
    "has_display",
    "stdout_to_stderr",
]

#: Chromium's flags for a headless render offline as root (``--headless`` apart: Playwright
#: sets it itself): no sandbox, software WebGL, none of the background connections that
#: a closed network refuses.
CHROMIUM_FLAGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--hide-scrollbars",
)


def find_chromium() -> str | None:
    """Path of a Chromium-like browser: ``$PINSUSP_CHROMIUM``, else on PATH."""
    env = os.environ.get("PINSUSP_CHROMIUM")
    if env:
        return env if shutil.which(env) else None
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    return None


def browser_screenshot(
    url: str,
    png: str | os.PathLike,
    *,
    width: int = 800,
    height: int = 600,
    budget_ms: int = 4000,
    timeout: float = 90.0,
    browser: str | None = None,
) -> Path:
    """Screenshot a page with headless Chromium (software WebGL).

    Args:
        url: the page (``http://...`` or ``file://...``).
        png: the PNG to write.
        width: window width (pixels).
        height: window height (pixels).
        budget_ms: virtual time the page gets before the shot (ms), so that
            WebGL has drawn.
        timeout: bound on the browser's run (wall time, s).
        browser: the executable (default :func:`find_chromium`).

    Raises:
        InputError: no browser found.
        SimulationError: the browser failed, timed out or wrote no PNG.
    """
    exe = browser or find_chromium()
    if exe is None:
        raise InputError("no Chromium found: install it (Debian: chromium) or set PINSUSP_CHROMIUM")
    out = Path(png).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.suppress(FileNotFoundError):
        out.unlink()
    with tempfile.TemporaryDirectory(prefix="pinsusp-chromium-") as profile:
        cmd = [
            exe,
            "--headless",
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--screenshot={out}",
            f"--window-size={int(width)},{int(height)}",
            f"--virtual-time-budget={int(budget_ms)}",
            url,
        ]
        proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
        )
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, 9)
            proc.communicate()
            raise SimulationError(f"{exe} did not finish within {timeout:g} s") from None
        finally:  # the browser's helper processes share its session
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, 9)
    if proc.returncode != 0 or not out.is_file():
        tail = err.decode("utf-8", "replace").strip().splitlines()[-1:] or [""]
        raise SimulationError(f"{exe} exited with {proc.returncode}: {tail[0]}")
    return out


def has_display() -> bool:
    """Whether a browser opened now could show a window (macOS, Windows, X11, Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


@contextlib.contextmanager
def stdout_to_stderr():
    """Send file descriptor 1 to stderr (a browser started now must not write to stdout)."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # pragma: no cover - no file descriptor 1
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
