"""``pinsusp convert FILE.json --out FILE.toml``: a Project Chrono suspension file in.

Reads a Chrono::Vehicle suspension JSON file (templates ``MacPhersonStrut``,
``DoubleWishbone``, ``MultiLink``, ``SemiTrailingArm``, :mod:`pinsusp.corner.chrono`),
writes the equivalent hardpoint file atomically (never replacing a non-regular file) after checking
that pinsusp builds it, and prints the conversion's notes (``--json``: one
object with the notes and the output path).
"""

from __future__ import annotations

from pinsusp.cli.common import emit, non_negative, positive
from pinsusp.cli.corner_load import corner_load
from pinsusp.cli.paths import output_path
from pinsusp.limits import TYRE_RATE_MIN

__all__ = ["register", "with_corner_load"]


def _amount(text: str) -> float:
    """A positive finite number within 1e9 (pinsusp.corner.chrono.MAX_ABS)."""
    import argparse

    val = positive(text)
    if val > 1e9:
        raise argparse.ArgumentTypeError(f"{text!r} is beyond 1e9 (no suspension's value)")
    return val


def _tyre_rate(text: str) -> float:
    """A tyre vertical rate (N/m) from TYRE_RATE_MIN (pinsusp.limits) to 1e9."""
    import argparse

    val = _amount(text)
    if val < TYRE_RATE_MIN:
        raise argparse.ArgumentTypeError(
            f"must be at least {TYRE_RATE_MIN:g} N/m (pinsusp.limits.TYRE_RATE_MIN: a car "
            f"tyre's is 1.5e5-3e5 N/m), got {text!r}"
        )
    return val


def _mass(text: str) -> float:
    """A non-negative finite mass within 1e9 kg."""
    return 0.0 if non_negative(text) == 0.0 else _amount(text)


def _check_builds(text: str, out: str):
    """The written file must load: parse it and build the model as ``pinsusp.load`` would.

    Returns:
        The built :class:`~pinsusp.model.suspension.Suspension`.
    """
    import tomllib
    from pathlib import Path

    from pinsusp.corner.hardpoint_file import geometry_from_document
    from pinsusp.model.suspension import build, check_assembly

    geometry, info = geometry_from_document(tomllib.loads(text), where=out, stem=Path(out).stem)
    susp = build(geometry, name=info.name, source=out)
    check_assembly(susp, out)
    return susp


def _set_key(lines: list[str], table: str, key: str, line: str) -> None:
    """Put ``line`` (``key = ...``) in ``[table]`` of ``lines``: replace the key's, or append."""
    start = lines.index(f"[{table}]")
    end = next((i for i in range(start + 1, len(lines)) if not lines[i].strip()), len(lines))
    at = next((i for i in range(start + 1, end) if lines[i].startswith(f"{key} = ")), None)
    if at is None:
        lines.insert(end, line)
    else:
        lines[at] = line


def with_corner_load(text: str, susp, load: float) -> tuple[str, str]:
    """The converted ``text`` carrying corner load ``load`` (N), and the note saying so.

    A hardpoint file carries a corner load as ``spring.free_length`` and
    ``tyre.preload_mass`` (:func:`pinsusp.analysis.corner_load.corner_load_suspension`
    solves both: the design pose is then the static equilibrium with tyre force ``load``),
    so that ``ride``, ``modes`` and ``frf`` run on the file without ``--corner-load``.
    """
    from pinsusp.analysis.corner_load import corner_load_suspension
    from pinsusp.corner.chrono.text import comment

    solved, info = corner_load_suspension(susp, load)
    fe = solved.geometry.forces
    note = (
        f"corner load: {load:g} N (--corner-load; a Chrono suspension file has none): "
        f"spring.free_length {fe.l0:.6g} m solved (Chrono's Free Length {info.file_free_length:g}"
        f" m, the tension note's) so that the design pose is the static equilibrium, the "
        f"spring pushing {info.spring_force:.6g} N there; tyre.preload_mass "
        f"{fe.tyre_preload_mass:.6g} kg (the tyre deflected {load:g} N / kt = "
        f"{1e3 * info.tyre_deflection:.4g} mm at the design pose)"
    )
    lines = text.split("\n")
    _set_key(
        lines,
        "spring",
        "free_length",
        f"free_length = {fe.l0!r}  # m, solved for the corner load {load:g} N",
    )
    _set_key(lines, "tyre", "preload_mass", f"preload_mass = {fe.tyre_preload_mass!r}  # kg: the "
             f"tyre carries the corner load {load:g} N at the design pose")  # fmt: skip
    head = lines.index("") if lines[0].startswith("#") else 0
    lines[head:head] = comment(note, "# - ", "#   ")
    return "\n".join(lines), note


def _cmd_convert(args) -> int:
    from dataclasses import replace
    from pathlib import Path

    from pinsusp.corner import chrono
    from pinsusp.io import atomic_write, check_writable

    check_writable(args.out)
    options = chrono.Options(
        tyre_rate=args.tyre_rate,
        tyre_damping=args.tyre_damping,
        tyre_radius=args.tyre_radius,
        tyre_mass=args.tyre_mass,
        link_mass=args.link_mass,
        name=args.name or Path(args.out).stem,
        description=args.description or "",
    )
    conv = chrono.convert_file(args.model, options)
    susp = _check_builds(conv.text, args.out)
    if args.corner_load is not None:
        text, note = with_corner_load(conv.text, susp, args.corner_load)
        conv = replace(conv, text=text, notes=(*conv.notes, note))
        _check_builds(conv.text, args.out)
    atomic_write(args.out, lambda fh: fh.write(conv.text))
    payload = {
        "source": args.model,
        "template": conv.template,
        "kind": conv.kind,
        "out": args.out,
        "notes": list(conv.notes),
    }

    def text_out() -> str:
        head = f"wrote {args.out}: {conv.kind} from the Chrono {conv.template} file {args.model}"
        return "\n".join([head, *(f"note: {n}" for n in conv.notes)])

    emit(args, payload, text_out)
    return 0


def register(sub) -> None:
    """Add ``pinsusp convert FILE.json --out FILE.toml [options]``."""
    from pinsusp.corner.chrono import Options

    d = Options()
    sp = sub.add_parser(
        "convert",
        help="convert a Project Chrono suspension file (.json) into a hardpoint file",
        description="Convert a Project Chrono::Vehicle suspension file (templates "
        "MacPhersonStrut, DoubleWishbone, MultiLink, SemiTrailingArm) into a pinsusp hardpoint "
        "file; print what was changed, defaulted or left out (docs/chrono.md).",
    )
    sp.add_argument("model", metavar="FILE.json", help="the Chrono suspension file")
    sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sp.add_argument(
        "--out", required=True, type=output_path, metavar="FILE.toml", help="the file to write"
    )
    sp.add_argument(
        "--tyre-rate", type=_tyre_rate, default=d.tyre_rate, metavar="N/m",
        help=f"tyre vertical rate (default %(default)s: Chrono's generic Fiala tyre; at "
        f"least {TYRE_RATE_MIN:g})",
    )  # fmt: skip
    sp.add_argument(
        "--tyre-damping", type=_amount, default=d.tyre_damping, metavar="N s/m",
        help="tyre vertical damping (default %(default)s: the Fiala tyre)",
    )  # fmt: skip
    sp.add_argument(
        "--tyre-radius", type=_amount, default=d.tyre_radius, metavar="M",
        help="tyre radius in m (default %(default)s: the Fiala tyre; the spindle's Radius "
        "is not the tyre's)",
    )  # fmt: skip
    sp.add_argument(
        "--tyre-mass", type=_mass, default=d.tyre_mass, metavar="KG",
        help="wheel and tyre mass added to the spindle (default %(default)s: the Fiala tyre)",
    )  # fmt: skip
    sp.add_argument(
        "--link-mass", type=_mass, default=d.link_mass, metavar="KG",
        help="mass of each part Chrono models massless: tie rod, spring-leg parts "
        "(default %(default)s; 0: massless, docs/model.md 'Massless links')",
    )  # fmt: skip
    sp.add_argument(
        "--corner-load", type=corner_load, default=None, metavar="N",
        help="static tyre force at the design pose (N): write the spring.free_length and "
        "tyre.preload_mass that make the design pose the static equilibrium under it "
        "(default: Chrono's Free Length, the tyre carrying the wheel's weight)",
    )  # fmt: skip
    sp.add_argument("--name", help="the model name (default: the output file's stem)")
    sp.add_argument("--description", help="the file's description (default: names the source)")
    sp.set_defaults(func=_cmd_convert)
