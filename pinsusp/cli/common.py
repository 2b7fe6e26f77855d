"""What every command shares: the parser class, argument types, output.

Errors of the parser are :class:`~pinsusp.errors.InputError` (exit code 2)
with one line; :func:`emit` prints either exactly one JSON object (``--json``)
or the command's text.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from pinsusp.cli.paths import check_file_kind, check_input_file
from pinsusp.errors import InputError, InterruptedRunError
from pinsusp.limits import KC_MAX_POINTS, KC_RACK_DEFAULT, KC_TRAVEL_DEFAULT, MAX_EVERY

__all__ = [
    "MAX_POINTS",
    "RACK_DEFAULT",
    "TRAVEL_DEFAULT",
    "Parser",
    "add_model_arguments",
    "add_rack_argument",
    "add_steps_argument",
    "add_travel_argument",
    "emit",
    "finite_float",
    "keep_model_notes",
    "non_negative",
    "one_line",
    "output_folder",
    "port",
    "pos_int",
    "positive",
    "positive_within",
    "remove_created_folders",
    "report_q_absent",
    "stopped_line",
    "stride",
    "sweep_points",
    "warn",
]

#: The K&C sweeps' defaults and bound (m, m, points): pinsusp.limits' (one definition,
#: which pinsusp.analysis.kc's ``run_kc`` reads too).
TRAVEL_DEFAULT = KC_TRAVEL_DEFAULT
RACK_DEFAULT = KC_RACK_DEFAULT
MAX_POINTS = KC_MAX_POINTS


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors and ``--opt=VALUE VALUE`` for multi-value options.

    An error is an :class:`~pinsusp.errors.InputError` (exit code 2) that names
    the subcommand once (``kinematics: argument --rack: ...``; the caller adds
    ``pinsusp: error:``).  An option taking several values accepts its first one
    after ``=`` (``--travel=-0.5 0.5``), the form a negative first value may use;
    ``--travel -0.5 0.5`` works too, since no option looks like a negative number.
    """

    def error(self, message: str):
        """Raise the parse error as a one-line InputError."""
        command = self.prog.split(" ", 1)[1] if " " in self.prog else ""
        raise InputError(f"{command}: {message}" if command else message)

    def parse_known_args(self, args: Sequence[str] | None = None, namespace=None):
        """Parse as argparse does, after splitting ``--opt=V1`` of multi-value options.

        The file a command reads (its positional ``model``) may not be a folder
        (:func:`~pinsusp.cli.paths.check_input_file`), nor a file of a kind the command
        does not take (:func:`~pinsusp.cli.paths.check_file_kind`: an axle file to ``kc``).
        """
        if args is None:
            args = sys.argv[1:]
        ns, rest = super().parse_known_args(self._split_multi_value(list(args)), namespace)
        check_input_file(getattr(ns, "model", None))
        if " " in self.prog:  # a command's parser: its MODEL/FILE is of a kind it takes
            check_file_kind(getattr(ns, "model", None), self.prog.split(" ", 1)[1])
        return ns, rest

    def _split_multi_value(self, args: list[str]) -> list[str]:
        out: list[str] = []
        for k, tok in enumerate(args):
            if tok == "--":
                return out + args[k:]
            name, eq, value = tok.partition("=")
            action = self._option_string_actions.get(name) if eq and tok.startswith("--") else None
            if action is not None and action.nargs not in (None, "?", 0, 1):
                out += [name, value]
            else:
                out.append(tok)
        return out


def finite_float(text: str) -> float:
    """A finite number."""
    try:
        val = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(val):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return val


def _bounded(text: str, *, positive: bool) -> float:
    val = finite_float(text)
    if val < 0 or (positive and val == 0):
        need = "a positive" if positive else "a non-negative"
        raise argparse.ArgumentTypeError(f"must be {need} finite number: {text!r}")
    return val


def positive(text: str) -> float:
    """A finite number > 0."""
    return _bounded(text, positive=True)


def non_negative(text: str) -> float:
    """A finite number >= 0."""
    return _bounded(text, positive=False)


def positive_within(
    low: float | None, high: float | None, unit: str, why: str = ""
) -> Callable[[str], float]:
    """An argparse type: a positive finite number from ``low`` to ``high`` (None: no bound).

    The bounds are :mod:`pinsusp.limits`' (``MJCF_MIN_TIMESTEP``, ...); the message names
    them with ``unit`` and ``why`` (argparse adds the option: ``argument --timestep: ...``).
    """

    def check(text: str) -> float:
        val = positive(text)
        if (low is not None and val < low) or (high is not None and val > high):
            span = (
                f"from {low:g} to {high:g}" if low is not None and high is not None
                else f"at least {low:g}" if low is not None else f"at most {high:g}"
            )  # fmt: skip
            tail = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(f"must be {span}{unit}{tail}, got {text!r}")
        return val

    return check


def pos_int(text: str) -> int:
    """A whole number >= 1."""
    try:
        val = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if val < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer: {text!r}")
    return val


def stride(text: str) -> int:
    """A recording stride ``--every N``: a whole number, 1 to :data:`pinsusp.limits.MAX_EVERY`."""
    n = pos_int(text)
    if n > MAX_EVERY:
        raise argparse.ArgumentTypeError(f"at most {MAX_EVERY:.0e} steps: {text!r}")
    return n


def port(text: str) -> int:
    """A TCP port number, 0-65535 (0: a free port the OS picks)."""
    try:
        val = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= val <= 65535:
        raise argparse.ArgumentTypeError(
            f"must be a port number in 0-65535 (0: any free): {text!r}"
        )
    return val


def sweep_points(text: str) -> int:
    """A point count per sweep from 1 to :data:`MAX_POINTS`."""
    n = pos_int(text)
    if n > MAX_POINTS:
        raise argparse.ArgumentTypeError(f"at most {MAX_POINTS} points per sweep: {text!r}")
    return n


def _add_range(sp: argparse.ArgumentParser, flag: str, help: str, default) -> None:
    sp.add_argument(
        flag, type=finite_float, nargs=2, default=default, metavar=("MIN", "MAX"), help=help
    )


def add_travel_argument(
    sp: argparse.ArgumentParser, help: str, *, default: tuple | None = TRAVEL_DEFAULT
) -> None:
    """``--travel MIN MAX``: the wheel-travel range of a K&C sweep (m, finite numbers).

    The one declaration of kc, optimise, study and sensitivity; ``help`` and
    ``default`` (``None``: the command takes it from elsewhere) are the command's.
    """
    _add_range(sp, "--travel", help, default)


def add_rack_argument(
    sp: argparse.ArgumentParser, help: str, *, default: tuple | None = RACK_DEFAULT
) -> None:
    """``--rack MIN MAX``: the rack-travel range s of a K&C sweep (m, finite numbers).

    As :func:`add_travel_argument`: one declaration, the command's ``help`` and ``default``.
    """
    _add_range(sp, "--rack", help, default)


def add_steps_argument(
    sp: argparse.ArgumentParser, help: str, *, default: int | None, metavar: str | None = "N"
) -> None:
    """``--steps N``: points per K&C sweep, 1 to :data:`MAX_POINTS` (:func:`sweep_points`).

    ``help``, ``default`` and ``metavar`` (``None``: argparse's ``STEPS``) are the
    command's, so that its ``--help`` reads as before.
    """
    sp.add_argument("--steps", type=sweep_points, default=default, metavar=metavar, help=help)


def add_model_arguments(
    sp: argparse.ArgumentParser,
    model_help: str = "macpherson, double_wishbone, or a .toml/.json hardpoint file",
) -> None:
    """The positional ``model`` and ``--json``, shared by every command."""
    sp.add_argument("model", help=model_help)
    sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sp.set_defaults(takes_model=True)  # keep_model_notes: MODEL may be a Chrono file


#: Folders :func:`output_folder` created in this command (removed again, if still empty,
#: when the command fails: an interrupted or failed run leaves no empty --plots folder).
_CREATED: list[Path] = []


def output_folder(path: str, *, parents: bool = False) -> Path:
    """Check (early) that an output folder can be written, creating it if it is missing.

    The folders created here are remembered: :func:`remove_created_folders` (called
    by :func:`pinsusp.cli.main` when a command fails) removes those left empty.

    Args:
        path: the folder.
        parents: also create its missing parent folders.

    Raises:
        OutputError: an empty path, a file in the way, an unwritable place.
    """
    from pinsusp.io import check_writable

    p = Path(path)
    missing = []
    if str(path):
        q = p
        while not q.exists() and q.parent != q and len(missing) < 64:
            missing.append(q)
            q = q.parent
    if parents:
        for folder in reversed(missing[1:]):
            with contextlib.suppress(OSError):  # check_writable names the failure
                folder.mkdir()
                _CREATED.append(folder)
    check_writable(path, directory=True)  # not p: Path("") is "."
    if missing:
        _CREATED.append(p)
    return p


def remove_created_folders(*, keep: bool = False) -> None:
    """Remove the folders :func:`output_folder` created that are still empty (newest first).

    Args:
        keep: forget them instead (the command succeeded).
    """
    while _CREATED:
        folder = _CREATED.pop()
        if not keep:
            with contextlib.suppress(OSError):  # not empty: it holds what was written
                folder.rmdir()


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line."""
    return " ".join(str(exc).split())


def stopped_line(t: float, files: list[str]) -> str:
    """The stderr line of a ride interrupted at ``t`` whose kept rows are written to ``files``."""
    kept = (
        f"the rows up to it are written to {', '.join(files)}"
        if files
        else "the metrics of the rows up to it are printed (no output file was asked for)"
    )
    return f"pinsusp: error: {InterruptedRunError.at(t, kept=kept)}"


def emit(args: argparse.Namespace, payload: dict, text: Callable[[], str]) -> None:
    """Print one JSON object (``args.json``) or the text ``text()``, then flush."""
    from pinsusp.io import json_value  # numpy: not needed for --help

    if _NOTES:  # once: a second emit of the command has none
        for note in _NOTES:
            print(f"pinsusp: note: {note}", file=sys.stderr)
        payload = {**payload, "notes": list(_NOTES)} if "notes" not in payload else payload
        _NOTES.clear()
    line = json.dumps(json_value(payload), allow_nan=False) if args.json else text()
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


#: The conversion notes of this command's MODEL when it is a Chrono suspension file
#: (:func:`keep_model_notes`); :func:`emit` prints them and lists them as ``notes``.
_NOTES: list[str] = []


def keep_model_notes(args: argparse.Namespace) -> None:
    """Keep the conversion notes of a Chrono suspension file given as MODEL for :func:`emit`.

    :func:`emit` prints them once with the command's output, one stderr line
    each ``pinsusp: note: ...`` (as :func:`warn` prints a warning), and lists
    them in the JSON object as ``notes``; a command that fails prints only its
    error.  The notes are those of ``pinsusp.load``
    (:func:`pinsusp.corner.chrono.hardpoint_document`).  A command without
    MODEL (:func:`add_model_arguments`), or whose MODEL is no Chrono file, has none.

    Raises:
        ModelFileError: the Chrono file cannot be converted (one line naming the field).
    """
    _NOTES.clear()
    model = getattr(args, "model", None)
    if not getattr(args, "takes_model", False) or not isinstance(model, str):
        return
    from pinsusp.corner import chrono

    if chrono.is_chrono_file(model):
        _NOTES.extend(chrono.hardpoint_document(model)[1])


def report_q_absent(payload: dict, kind: str, keys: Sequence[str]) -> dict:
    """Name the report coordinates ``absent`` when the topology has none (no empty lists).

    A corner the report defines no coordinates for (its chart's ``names`` is empty:
    the five-link, the semi-trailing arm) has ``payload["report_q_names"] == []``; then
    ``report_q_names`` and the value lists ``keys`` are removed and
    ``payload["absent"]["report_q"]`` says why.  Otherwise ``payload`` is unchanged.

    Returns:
        ``payload`` (changed in place).
    """
    if payload.get("report_q_names", ()) != []:
        return payload
    for key in ("report_q_names", *keys):
        payload.pop(key, None)
    payload.setdefault("absent", {})["report_q"] = f"the report defines no coordinates for a {kind}"
    return payload


def warn(payload: dict, warnings: list[str]) -> None:
    """Print each warning as one stderr line and list them in the JSON payload."""
    for w in warnings:
        print(f"pinsusp: warning: {w}", file=sys.stderr)
    payload["warnings"] = list(warnings)
