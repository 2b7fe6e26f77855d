"""Paths shared by the commands: the input file is no folder, two outputs not one path."""

from __future__ import annotations

__all__ = [
    "ACCEPTS",
    "check_distinct",
    "check_file_kind",
    "check_input_file",
    "output_path",
]

#: The kinds of file (:func:`pinsusp.corner.hardpoint_reader.file_kind`) each command takes
#: as its MODEL/FILE; a command not named takes a corner file (a hardpoint file, a Chrono
#: file or a built-in name).
ACCEPTS = {
    "axle": ("axle",),
    "vehicle": ("vehicle",),
    "ride": ("corner", "vehicle"),
    "modes": ("corner", "vehicle"),
    "frf": ("corner", "vehicle"),
    "workbench": ("corner", "axle"),
}
#: The command that takes each kind of file (for the message naming it).
_COMMAND_OF = {"axle": "pinsusp axle", "vehicle": "pinsusp vehicle", "corner": "pinsusp kc"}


def check_input_file(path: str | None) -> None:
    """Refuse a folder or a device given as the file a command reads (any MODEL or FILE).

    Called once for every command as its arguments are parsed
    (:class:`pinsusp.cli.common.Parser`); a missing path or a built-in model's name is left
    to the command's reader (it says "not found", or lists the names).

    Raises:
        InputError: ``path`` is a folder, a device, a FIFO or a socket (``/dev/null``: it
            was called an unknown model's name), one line naming it.
    """
    from pathlib import Path

    from pinsusp.errors import InputError
    from pinsusp.io import input_file_problem

    if path and Path(path).exists() and not Path(path).is_file():
        raise InputError(input_file_problem(path, "file"))


def check_file_kind(path: str | None, command: str) -> None:
    """Refuse a file of a kind ``command`` does not take (an axle file given to ``kc``, ...).

    Raises:
        InputError: one line naming the file, its kind and the command that takes it.
    """
    from pinsusp.corner.hardpoint_reader import file_kind
    from pinsusp.errors import InputError

    kind = file_kind(path) if path else None
    accepts = ACCEPTS.get(command, ("corner",))
    if kind is None or kind in accepts:
        return

    def a(k: str) -> str:
        return f"{'an' if k == 'axle' else 'a'} {k} file"

    takes = " or ".join(a(k) for k in accepts)
    raise InputError(
        f"{path}: is {a(kind)}; pinsusp {command} takes {takes} "
        f"({_COMMAND_OF[kind]} takes this one)"
    )


def output_path(text: str) -> str:
    """An argparse type for an output file or folder: any path but the empty one.

    Raises:
        argparse.ArgumentTypeError: ``text`` is empty (argparse names the option).
    """
    if not text.strip():
        import argparse

        raise argparse.ArgumentTypeError(f"empty path {text!r}: give a file or folder name")
    return text


def check_distinct(**paths) -> None:
    """Refuse two outputs at one path (one would replace the other, or a folder the file).

    Raises:
        InputError: two of the given options (name -> path or None) name the same path.
    """
    import os

    from pinsusp.errors import InputError

    seen: dict[str, str] = {}
    for option, path in paths.items():
        if not path:
            continue
        key = os.path.realpath(path)
        if key in seen:
            raise InputError(f"--{seen[key]} and --{option} name the same path {path!r}")
        seen[key] = option
