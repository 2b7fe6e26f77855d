"""Files and JSON: atomic writes, writability checks, JSON values.

Every file pinsusp writes goes through :func:`atomic_write` (or
:func:`save_figure`): the content is written to a temporary file in the target's
folder and renamed over the target, so a reader never sees half a file and an
interrupted run leaves the old file (or none).  Only regular files are ever
replaced: a device node, FIFO or socket at the target is refused
(:class:`~pinsusp.errors.OutputError`), and a symbolic link is written through
to the file it points at (the link stays a link).

:func:`check_writable` is called before any long work, so that a run never
ends in an unwritable path.
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from pinsusp.errors import OutputError

__all__ = [
    "MAX_INPUT_BYTES",
    "atomic_write",
    "check_writable",
    "input_file_problem",
    "json_value",
    "read_input",
    "save_figure",
    "signals_held",
    "write_target",
]

#: The largest input file pinsusp reads (hardpoint files, road profiles), bytes.
MAX_INPUT_BYTES = 256 * 2**20


def json_value(obj: Any) -> Any:
    """A JSON-serialisable copy of ``obj`` (numpy arrays and scalars to lists and numbers).

    JSON has no inf or nan: they are written as the strings ``"inf"``, ``"-inf"``
    and ``"nan"`` (never clipped, never ``null``).
    """
    if isinstance(obj, dict):
        return {str(k): json_value(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_value(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_value(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        if math.isfinite(v):
            return v
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def fixed(value: float, spec: str) -> str:
    """``format(value, spec)``, with a value that rounds to zero written as 0 (never "-0.000")."""
    text = format(value, spec)
    if text.lstrip().startswith("-") and float(text) == 0.0:
        text = format(0.0, spec)
    return text


def write_target(path: str | os.PathLike) -> Path:
    """The regular file that writing ``path`` replaces (symbolic links followed).

    Raises:
        OutputError: the path is empty, a folder, or an existing non-regular file
            (device, FIFO, socket).
    """
    if str(path) == "":
        raise OutputError("output path is empty")
    p = Path(path)
    target = Path(os.path.realpath(p)) if p.is_symlink() else p
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise OutputError(f"cannot write {str(p)!r}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(f"output file {str(p)!r} is a folder")
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(f"output file {str(p)!r} is not a regular file (device, FIFO or socket)")
    return target


def read_input(path: str | os.PathLike, *, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of an input file; only a regular file of at most ``max_bytes`` is read.

    A FIFO would block the read forever and a device such as ``/dev/zero`` never
    ends: both are refused before opening, as is a folder.

    Raises:
        OSError: the file cannot be read, is not a regular file, or is too large
            (``strerror`` says which, for the caller's one-line message).
    """
    st = os.stat(path)
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "Is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise OSError(errno.EINVAL, "not a regular file (device, FIFO or socket)")
    if st.st_size > max_bytes:
        raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes")
    with open(path, "rb") as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise OSError(errno.EFBIG, f"larger than {max_bytes} bytes")
    return data


def input_file_problem(path: str | os.PathLike, kind: str) -> str | None:
    """Why ``path`` cannot be read as a ``kind`` file, as one line naming it (``None``: it can).

    The one wording of every reader and command for a folder, a device and a missing file:
    ``"models: is a folder, not a vehicle file"``.

    Args:
        path: the input path.
        kind: what it should be (``"vehicle file"``, ``"file"``).
    """
    p = Path(path)
    if p.is_file():
        return None
    article = "an" if kind[:1].lower() in "aeiou" else "a"
    if p.is_dir():
        return f"{p}: is a folder, not {article} {kind}"
    if p.exists():
        return f"{p}: is not a regular file (device, FIFO or socket), not {article} {kind}"
    return f"{p}: {kind} not found"


def _probe_folder(folder: Path, shown: str) -> None:
    """Create and remove a temporary file in ``folder`` (access checks lie for root)."""
    if not folder.is_dir():
        raise OutputError(f"cannot write {shown!r}: folder {str(folder)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".pinsusp-probe.")
    except OSError as exc:
        raise OutputError(
            f"cannot write {shown!r}: folder {str(folder)!r}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def check_writable(path: str | os.PathLike, *, directory: bool = False) -> Path:
    """Fail early (:class:`~pinsusp.errors.OutputError`) when an output cannot be written.

    A file's folder must exist and accept a new file; a ``directory`` may be
    created if its parent exists (it is created here, so that a later failure
    cannot come from it).

    Args:
        path: the file (or, with ``directory``, the folder) to be written.
        directory: the path is a folder.

    Returns:
        The path as given.
    """
    if str(path) == "":
        raise OutputError("output path is empty")
    p = Path(path)
    if not directory:
        target = write_target(p)
        _probe_folder(target.parent, str(p))
        return p
    if p.exists() and not p.is_dir():
        raise OutputError(f"output folder {str(p)!r} exists and is not a folder")
    if not p.exists():
        if not p.parent.is_dir():
            raise OutputError(f"cannot write {str(p)!r}: folder {str(p.parent)!r} does not exist")
        try:
            p.mkdir()
        except OSError as exc:
            raise OutputError(f"cannot create folder {str(p)!r}: {exc.strerror or exc}") from None
    _probe_folder(p, str(p))
    return p


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM for the block (in the main thread): delivered at its end.

    Two parts.  The thread's mask blocks them: threads started in the block, and the
    processes they spawn, inherit it (a LocalCluster started here has workers that never
    see the terminal's Ctrl-C).  And the Python handlers are replaced by one that only
    records the signal: a signal sent to the process goes to any thread that does not
    block it (OpenBLAS's or pyarrow's pools, started before the block), and CPython then
    runs the Python handler in the main thread whatever the main thread's mask, so the
    mask alone let a Ctrl-C raise inside the block.  A recorded signal is raised again in
    this thread once the handlers are back (a KeyboardInterrupt at the block's end, or
    whatever the handler outside the block does).  Blocks nest.  Outside the main thread
    (where Python delivers no signals) the block holds nothing.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(
        signal, "pthread_sigmask"
    ):
        yield
        return
    held: list[int] = []
    handlers = {s: signal.signal(s, lambda signum, _f: held.append(signum))
                for s in (signal.SIGINT, signal.SIGTERM)}  # fmt: skip
    old = signal.pthread_sigmask(signal.SIG_BLOCK, set(handlers))
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for s, handler in handlers.items():  # None: not installed from Python
            signal.signal(s, signal.SIG_DFL if handler is None else handler)
        for s in dict.fromkeys(held):
            signal.raise_signal(s)


def _open_temp(target: Path, binary: bool) -> tuple[IO, str]:
    """A new temporary file beside ``target`` (mode 0666 minus the umask): (handle, name)."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        return os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": ""})), tmp
    except BaseException:
        os.close(fd)
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write(
    path: str | os.PathLike, write: Callable[[IO], None], *, binary: bool = False
) -> Path:
    """Write a file atomically: ``write(fh)`` into a temporary file, then rename.

    The file gets the mode ``open()`` would give it (0666 minus the umask), not
    the temporary file's 0600.  A symbolic link is written through to its
    target; a non-regular file is never replaced.  Ctrl-C (or SIGTERM) at any
    point leaves no temporary file and the target as it was, or (once renamed)
    the whole new file: the temporary file is created with the signals held
    (:func:`signals_held`), inside the block that removes it, and removed with
    them held.

    Args:
        path: the file to write.
        write: called with the open temporary file (text with ``newline=""``, or
            binary).
        binary: open the temporary file in binary mode.

    Returns:
        The path as given.

    Raises:
        OutputError: the file cannot be written (the message names it).
    """
    target = write_target(path)
    fh = tmp = None
    try:
        # a signal held here is raised at the block's end, inside the try: the file is removed
        with signals_held():
            fh, tmp = _open_temp(target, binary)
        with fh:
            write(fh)
        os.replace(tmp, target)
        tmp = None  # renamed: nothing to remove
    except BaseException as exc:
        with signals_held():
            if fh is not None:
                with contextlib.suppress(OSError):
                    fh.close()
            if tmp is not None:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
        raise
    return Path(path)


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 110, fmt: str = "png") -> Path:
    """Save a matplotlib figure atomically (PNG by default, or ``fmt`` such as ``"pdf"``)."""
    return atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi), binary=True)
