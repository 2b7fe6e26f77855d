"""Paths shared by the commands: the input file is no folder, two outputs not one path."""

from __future__ import annotations

__all__ = ["check_distinct", "check_input_file", "output_path"]


def check_input_file(path: str | None) -> None:
    """Refuse a folder given as the file a command reads (every command's MODEL or FILE).

    Called once for every command as its arguments are parsed
    (:class:`pinsusp.cli.common.Parser`); a missing path or a built-in model's name is left
    to the command's reader (it says "not found", or lists the names).

    Raises:
        InputError: ``path`` is a folder (one line naming it).
    """
    from pathlib import Path

    from pinsusp.errors import InputError
    from pinsusp.io import input_file_problem

    if path and Path(path).is_dir():
        raise InputError(input_file_problem(path, "file"))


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
