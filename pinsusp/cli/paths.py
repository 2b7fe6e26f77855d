"""Output paths shared by the commands: two options may not name one path."""

from __future__ import annotations

__all__ = ["check_distinct", "output_path"]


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
