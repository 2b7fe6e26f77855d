"""Vehicle files: two axle files, the wheelbase, masses, centre of gravity, brakes and drive.

A vehicle file (TOML, docs/vehicle.md) names a front and a rear axle file
(:mod:`pinsusp.axle.file`) and what the anti-geometry needs::

    name = "mps_sta_vehicle"            # optional, default the file's stem
    wheelbase = 2.6                     # m, between the front and rear design contact points

    [front]
    axle = "macpherson_axle.toml"       # relative to the vehicle file
    brakes = "outboard"                 # or "inboard" (on the chassis: force at the wheel centre)
    drive = "inboard"                   # where a driving force acts: "inboard" (half-shafts,
                                        # at the wheel centre) or "outboard" (hub motors)
    unsprung_mass = 45.0                # kg per wheel

    [rear]
    axle = "semi_trailing_arm_axle.toml"
    unsprung_mass = 40.0

    [mass]
    sprung = 1250.0                     # kg
    pitch_inertia = 1800.0              # kg m^2 about the sprung CG (optional, default
    roll_inertia = 450.0                # m_s a b and m_s (0.4 t)^2: pinsusp.vehicle.multibody)

    [cg]                                # the whole vehicle's centre of gravity (sprung + unsprung)
    x = -1.10                           # m: vehicle frame, ISO x forward from the front axle line
    z = 0.55                            # m above the ground

    [brakes]
    front_fraction = 0.68               # the front axle's share of the braking force

    [drive]
    layout = "rear"                     # front | rear | all
    front_fraction = 0.4                # layout "all" only: the front axle's share of the drive

    [setup]
    springs = "ride_height"             # or "as_files" (optional, default "ride_height")

Every problem is a one-line :class:`~pinsusp.errors.ModelFileError` (exit 2)
naming the file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pinsusp.corner.hardpoint_reader import Reader, file_kind, parse_document
from pinsusp.errors import ModelFileError
from pinsusp.io import input_file_problem

__all__ = [
    "AXLES",
    "DRIVE_LAYOUTS",
    "MOUNTS",
    "SPRINGS",
    "AxleSpec",
    "VehicleFile",
    "is_vehicle_file",
    "read_vehicle_file",
]

#: The two axles, front first.
AXLES = ("front", "rear")
#: Where a brake or a drive unit is mounted: on the wheel carrier or on the chassis.
MOUNTS = ("outboard", "inboard")
#: The driven axles.
DRIVE_LAYOUTS = ("front", "rear", "all")

_KEYS = (
    "name", "description", "wheelbase", "front", "rear", "mass", "cg", "brakes", "drive", "setup"
)  # fmt: skip
#: ``[setup] springs``: the preloads solved for the ride height (default) or the files'.
SPRINGS = ("ride_height", "as_files")
_AXLE_KEYS = ("axle", "brakes", "drive", "unsprung_mass")


@dataclass(frozen=True)
class AxleSpec:
    """What a vehicle file says about one axle.

    Attributes:
        position: ``front`` or ``rear``.
        path: the axle file (resolved).
        brakes: ``outboard`` (the braking force at the contact patch) or ``inboard``
            (at the wheel centre: the brake torque reacts on the chassis).
        drive: ``inboard`` (half-shafts: the driving force at the wheel centre) or
            ``outboard`` (a hub motor: at the contact patch).
        unsprung_mass: kg per wheel.
    """

    position: str
    path: Path
    brakes: str
    drive: str
    unsprung_mass: float


@dataclass(frozen=True)
class VehicleFile:
    """What a vehicle file says.

    Attributes:
        path: the vehicle file.
        name: the vehicle's name.
        description: free text.
        wheelbase: m.
        axles: the (front, rear) :class:`AxleSpec`.
        sprung_mass: kg.
        cg_x: m, the whole vehicle's centre of gravity in the vehicle frame (ISO x
            forward from the front axle line: behind it is negative).
        cg_z: m above the ground.
        brake_front_fraction: the front axle's share of the braking force.
        drive_layout: one of :data:`DRIVE_LAYOUTS`.
        drive_front_fraction: the front axle's share of the driving force (1, 0, or
            the file's value for ``all``).
        pitch_inertia: the sprung mass' pitch inertia about its CG (kg m^2), or ``None``:
            the default of :mod:`pinsusp.vehicle.multibody`.
        roll_inertia: its roll inertia about its CG (kg m^2), or ``None``: likewise.
        springs: ``[setup] springs`` (:data:`SPRINGS`): ``ride_height`` (the springs'
            and tyres' preloads solved so the car rests at its design pose,
            :mod:`pinsusp.vehicle.setup`) or ``as_files`` (the corner files').
    """

    path: str
    name: str
    description: str
    wheelbase: float
    axles: tuple[AxleSpec, AxleSpec]
    sprung_mass: float
    cg_x: float
    cg_z: float
    brake_front_fraction: float
    drive_layout: str
    drive_front_fraction: float
    pitch_inertia: float | None = None
    roll_inertia: float | None = None
    springs: str = "ride_height"

    @property
    def total_mass(self) -> float:
        """Sprung mass plus the four unsprung masses (kg)."""
        return self.sprung_mass + 2.0 * sum(a.unsprung_mass for a in self.axles)


def _fraction(rd: Reader, key: str, required: bool) -> float | None:
    x = rd.number(key, required=required)
    if x is not None and not 0.0 <= x <= 1.0:
        raise rd.fail(key, f"must be a fraction from 0 to 1, got {x!r}")
    return x


def _axle(rd: Reader, base: Path, position: str) -> AxleSpec:
    rd.check_keys(position, rd.table(position), _AXLE_KEYS)
    text = rd.string(f"{position}.axle")
    p = base / text if not Path(text).is_absolute() else Path(text)
    if not p.is_file():
        raise rd.fail(f"{position}.axle", f"axle file {text!r} not found (looked for {p})")
    return AxleSpec(
        position=position,
        path=p,
        brakes=rd.string(f"{position}.brakes", required=False, choices=MOUNTS) or "outboard",
        drive=rd.string(f"{position}.drive", required=False, choices=MOUNTS[::-1]) or "inboard",
        unsprung_mass=rd.number(f"{position}.unsprung_mass", minimum=0.0),
    )


def is_vehicle_file(path: str | Path) -> bool:
    """True when ``path`` is a readable TOML file that is a vehicle file by its content.

    A vehicle file has a ``wheelbase`` and ``[front]`` and ``[rear]`` tables with an
    ``axle`` key (a corner or an axle file has none of them); the name is not looked at.
    Anything unreadable is not a vehicle file (the caller's loader then says why).
    """
    return file_kind(path) == "vehicle"


def read_vehicle_file(path: str | Path) -> VehicleFile:
    """Read and check a vehicle file (the axles are loaded later, :func:`load_vehicle`).

    Raises:
        ModelFileError: one line naming the file and the key.
    """
    p = Path(path)
    problem = input_file_problem(p, "vehicle file")
    if problem is not None:
        raise ModelFileError(problem)
    doc = parse_document(p)
    rd = Reader(doc, str(p))
    rd.check_keys("", doc, _KEYS)
    for key, allowed in (
        ("mass", ("sprung", "pitch_inertia", "roll_inertia")),
        ("cg", ("x", "z")),
        ("brakes", ("front_fraction",)),
        ("drive", ("layout", "front_fraction")),
    ):
        rd.check_keys(key, rd.table(key), allowed)
    rd.check_keys("setup", rd.table("setup", required=False), ("springs",))
    wheelbase = rd.number("wheelbase", positive=True)
    cg_x, cg_z = rd.number("cg.x"), rd.number("cg.z", positive=True)
    if not -wheelbase < cg_x < 0.0:
        raise rd.fail(
            "cg.x",
            f"must lie between the axles (-wheelbase = {-wheelbase!r} < x < 0 m), got {cg_x!r}",
        )
    layout = rd.string("drive.layout", choices=DRIVE_LAYOUTS)
    split = _fraction(rd, "drive.front_fraction", required=False)
    if layout != "all" and split is not None:
        raise rd.fail("drive.front_fraction", f"applies to layout 'all' only (layout {layout!r})")
    if layout == "all" and split is None:
        raise rd.fail("drive.front_fraction", "missing number (layout 'all' needs the split)")
    return VehicleFile(
        path=str(p),
        name=rd.string("name", required=False) or p.stem,
        description=rd.string("description", required=False) or "",
        wheelbase=wheelbase,
        axles=(_axle(rd, p.parent, "front"), _axle(rd, p.parent, "rear")),
        sprung_mass=rd.number("mass.sprung", positive=True),
        cg_x=cg_x,
        cg_z=cg_z,
        brake_front_fraction=_fraction(rd, "brakes.front_fraction", required=True),
        drive_layout=layout,
        drive_front_fraction={"front": 1.0, "rear": 0.0}.get(layout, split),
        pitch_inertia=rd.number("mass.pitch_inertia", required=False, positive=True),
        roll_inertia=rd.number("mass.roll_inertia", required=False, positive=True),
        springs=rd.string("setup.springs", required=False, choices=SPRINGS) or SPRINGS[0],
    )
