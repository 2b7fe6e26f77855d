"""``pinsusp export MODEL --format mjcf|urdf --out FILE``: the corner for MuJoCo, or its URDF.

The URDF is the open tree pinsusp parses (:attr:`pinsusp.model.suspension.Suspension.urdf`,
design pose = neutral configuration); URDF cannot hold a closed loop, so the loop cuts are
named in the JSON (``loop_cuts``) and left to the reader, as pinsusp adds them in code.
"""

from __future__ import annotations

from pinsusp.cli.common import add_model_arguments, emit, finite_float, positive_within
from pinsusp.cli.negative import allow_negative_numbers
from pinsusp.limits import MJCF_MIN_TIMESTEP

__all__ = ["FORMATS", "register"]

#: Export formats.
FORMATS = ("mjcf", "urdf")


def _export_urdf(args) -> int:
    """``export --format urdf``: the tree's URDF text, as pinsusp parses it."""
    from pinsusp.io import atomic_write, check_writable
    from pinsusp.model.suspension import load

    check_writable(args.out)
    susp = load(args.model)
    text = susp.urdf
    atomic_write(args.out, lambda fh: fh.write(text))
    model = susp.model
    payload = {
        "model": susp.name,
        "kind": susp.kind,
        "source": susp.source,
        "format": "urdf",
        "out": args.out,
        "bytes": len(text.encode("utf-8")),
        "nq": model.nq,
        "nv": model.nv,
        "joints": [model.names[j] for j in range(1, model.njoints)],
        "loop_cuts": list(susp.constraint_names),
        "absent": {
            "loops": "URDF describes a tree: the loop cuts (loop_cuts) are added by the "
            "reader, as pinsusp.model.suspension does"
        },
    }

    def text_out() -> str:
        return (
            f"wrote {args.out} ({payload['bytes']} bytes): URDF of {susp.name}'s open tree, "
            f"nq {model.nq}, nv {model.nv}; loop cuts to add: {', '.join(payload['loop_cuts'])}"
        )

    emit(args, payload, text_out)
    return 0


def _cmd_export(args) -> int:
    if args.format == "urdf":
        return _export_urdf(args)
    from pinsusp.export import mjcf
    from pinsusp.io import atomic_write, check_writable
    from pinsusp.model.suspension import load

    options = dict(
        rack=args.rack, solref=tuple(args.solref), solimp=tuple(args.solimp),
        timestep=args.timestep, integrator=args.integrator, damper=not args.no_damper,
    )  # fmt: skip
    solref, solimp = mjcf.check_options(**{k: v for k, v in options.items() if k != "damper"})
    check_writable(args.out)
    susp = load(args.model)
    text = mjcf.mjcf_xml(susp, **options)
    atomic_write(args.out, lambda fh: fh.write(text))
    layout = mjcf.mjcf_layout(susp, rack=args.rack)
    joints = [{"name": j.name, "type": j.kind} for b in layout for j in b.joints]
    size = {"ball": (4, 3), "hinge": (1, 1), "slide": (1, 1)}
    payload = {
        "model": susp.name,
        "kind": susp.kind,
        "source": susp.source,
        "format": args.format,
        "out": args.out,
        "bytes": len(text.encode("utf-8")),
        "rack": args.rack,
        "damper": not args.no_damper,
        "solref": solref,
        "solimp": solimp,
        "timestep": args.timestep,
        "integrator": args.integrator,
        "nq": sum(size[j["type"]][0] for j in joints),
        "nv": sum(size[j["type"]][1] for j in joints),
        "bodies": [b.name for b in layout],
        "joints": joints,
        "connects": list(susp.constraint_names),
        "equality_rows": 3 * len(susp.constraint_names),
        "point_inertia": mjcf.POINT_INERTIA,
        "keyframes": ["free_fall"] if args.rack == "free" else [],
    }

    def text_out() -> str:
        return (
            f"wrote {args.out} ({payload['bytes']} bytes): MJCF of {susp.name}, "
            f"nq {payload['nq']}, nv {payload['nv']}, {len(layout)} bodies, "
            f"connects {', '.join(payload['connects'])} ({payload['equality_rows']} rows), "
            f"rack {args.rack}, solref {' '.join(f'{x:g}' for x in solref)}, "
            f"solimp {' '.join(f'{x:g}' for x in solimp)}, timestep {args.timestep:g} s, "
            f"{args.integrator}"
        )

    emit(args, payload, text_out)
    return 0


def register(sub) -> None:
    """Add ``pinsusp export MODEL --format mjcf --out FILE [options]``."""
    from pinsusp.export.options import (
        DEFAULT_INTEGRATOR,
        DEFAULT_SOLIMP,
        DEFAULT_SOLREF,
        DEFAULT_TIMESTEP,
        INTEGRATORS,
        RACK_MODES,
    )

    sp = sub.add_parser(
        "export",
        help="write the closed-loop corner for another engine (MuJoCo MJCF), or its URDF",
        description="Write the corner as MuJoCo MJCF: ball/hinge/slide joints, the loop "
        "closures as equality connects, the spring and damper as a spatial tendon, the tyre "
        "as a passive (zero-gain, affine-bias) actuator, gravity -z. --format urdf writes the "
        "open tree pinsusp parses (the loop cuts are listed, not in the file); the other "
        "options are MJCF's.",
    )
    allow_negative_numbers(sp)
    add_model_arguments(sp)
    sp.add_argument(
        "--format", choices=FORMATS, default="mjcf", help="output format (mjcf, default; or urdf)"
    )
    sp.add_argument("--out", required=True, metavar="FILE", help="the file to write (.xml, .urdf)")
    sp.add_argument(
        "--rack", choices=RACK_MODES, default="free",
        help="free: massless rack, no force (the report's free fall); held: fixed at s = 0",
    )  # fmt: skip
    sp.add_argument(
        "--solref", type=finite_float, nargs=2, default=DEFAULT_SOLREF,
        metavar=("TIMECONST", "DAMPRATIO"),
        help="connect softness: time constant (s) and damping ratio of the constraint error, "
        "or -stiffness -damping (default %(default)s; MuJoCo's own is 0.02 1)",
    )  # fmt: skip
    sp.add_argument(
        "--solimp", type=finite_float, nargs="+", default=DEFAULT_SOLIMP,
        metavar="X",
        help="connect impedance: dmin dmax width [midpoint power], the fraction of the "
        "constraint force applied (default %(default)s; MuJoCo's own is 0.9 0.95 0.001 0.5 2)",
    )  # fmt: skip
    sp.add_argument(
        "--timestep", default=DEFAULT_TIMESTEP, metavar="H",
        type=positive_within(MJCF_MIN_TIMESTEP, None, " s", "pinsusp.limits.MJCF_MIN_TIMESTEP"),
        help=f"MuJoCo time step (s, default %(default)s, at least {MJCF_MIN_TIMESTEP:g}); "
        "must be at most half the solref time constant",
    )  # fmt: skip
    sp.add_argument(
        "--integrator", choices=INTEGRATORS, default=DEFAULT_INTEGRATOR,
        help="MuJoCo integrator (default %(default)s)",
    )  # fmt: skip
    sp.add_argument(
        "--no-damper", action="store_true",
        help="leave out the strut/leg damper and the tyre damper",
    )  # fmt: skip
    sp.set_defaults(func=_cmd_export)
