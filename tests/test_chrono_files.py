"""Chrono suspension files beyond the generic four (issue 21 s. 1): other cars' files convert.

The files are Project Chrono's public data (``tests/data/chrono/``, BSD-3-Clause; repository,
path and commit in its README): the HMMWV's front double wishbone (a nonlinear ``Spring Curve
Data``, stops, ``Vehicle-Frame Inertia``) and its rear one with a ``Map Data`` shock, the
Polaris front double wishbone (nonlinear spring and damper curves, a ``//`` comment), the
generic ``DoubleWishboneCurve`` (linear ``Curve Data`` tables), the sedan's double wishbone (a
spring with a ``Damping Coefficient``, a shock with a ``Spring Coefficient``) and multi-link
(``Camber Angle`` without Chrono's ``(deg)``).  Chrono's side of every check is written here
from its sources (``ChUtilsJSON.cpp`` ``ReadTSDAFunctorJSON``, ``ChSubsysDefs.cpp``, the
templates' ``InitializeSide``), not read from the converter.

Kinematics: the independent point-constraint solve (``tests/reference/point_solver.py``,
reading the converted TOML; no Pinocchio) at travels and rack positions the other Chrono
tests do not use, to 1e-9 m and rad (``tests/test_point_solver.py``'s tolerance, whose
docstring says why the arithmetic leaves of order 1e-11 below it).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from point_solve_compare import differences, reference_columns, sweeps
from reference.point_solver import PointSolver, read_corner

import pinsusp
from pinsusp.cli import main
from pinsusp.corner import chrono

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "chrono"
#: converted file -> the fields of it that pinsusp does not use (Chrono's readers' keys)
UNUSED = {
    "HMMWV_DoubleWishboneFront.json": ["Spring.Minimum Length", "Spring.Maximum Length"],
    "Polaris_Front_DoubleWishbone.json": [],
    "DoubleWishboneCurve.json": [],
    "Sedan_DoubleWishbone.json": ["Shock.Spring Coefficient"],
    "Sedan_MultiLink.json": ["Camber Angle", "Toe Angle"],
}
FILES = tuple(UNUSED)
TOL = 1e-9  # m and rad (tests/test_point_solver.py's)
TRAVEL = np.linspace(-0.065, 0.055, 7)  # contact-point travel from the pose (m)
RACKS = (-0.031, 0.017)  # rack travel s (m) of the travel sweeps
RACK_SWEEP = np.linspace(-0.028, 0.028, 5)
TRAVELS = (-0.037, 0.043)  # wheel travel y (m) of the rack sweeps


def _doc(name: str) -> dict:
    return chrono.read_chrono(DATA / name)


def _convert(doc: dict, tmp_path: Path, stem: str = "c") -> tuple[chrono.Conversion, Path]:
    conv = chrono.convert_document(doc, where=f"{stem}.json")
    path = tmp_path / f"{stem}.toml"
    path.write_text(conv.text)
    return conv, path


@pytest.mark.parametrize("name", FILES)
def test_kinematics_equal_the_point_solve(tmp_path, name):
    """Camber, toe (rad), wheel centre and contact point (m) equal the point solve to 1e-9.

    Travel sweeps over y = -65..55 mm at s = -31 and 17 mm, and rack sweeps over s = +-28 mm
    at y = -37 and 43 mm (the multi-link has no rack: travel at s = 0 only).  Not trivial:
    camber moves by more than 10 mrad over them.
    """
    _, path = _convert(_doc(name), tmp_path)
    susp = pinsusp.load(path)
    steered = susp.kind != "multi_link"
    racks, travels = (RACKS, TRAVELS) if steered else ((0.0,), ())
    pin = sweeps(susp, racks, TRAVEL, travels, RACK_SWEEP)
    targets = np.column_stack([pin["s"], pin["y"]])
    solver = PointSolver(read_corner(path))
    diff = differences(pin, reference_columns(solver, solver.sweep(targets), targets))
    print(f"\n{name}: largest |pinsusp - point solve|:", {k: f"{v:.2g}" for k, v in diff.items()})
    assert max(diff.values()) < TOL, (name, diff)
    assert np.ptp(pin["camber"]) > 1e-2, name


@pytest.mark.parametrize("name", FILES)
def test_every_field_is_used_or_named(name):
    """The "not used" note names exactly Type, the visual sizes, Axle.Inertia and UNUSED[name]."""
    doc = _doc(name)
    conv = chrono.convert_document(doc, where=name)
    (unused,) = [n for n in conv.notes if n.startswith("not used by pinsusp: ")]
    named = {part.split(" (", 1)[0] for part in unused.split(": ", 1)[1].split("; ")}
    visual = {f"{p}.Radius" for p, v in doc.items() if isinstance(v, dict) and "Radius" in v}
    expected = {"Type", "Spindle.Width", "Axle.Inertia", *visual, *UNUSED[name]}
    assert named == expected, named ^ expected


def _spring(doc: dict) -> tuple[float, float]:
    s = doc["Spring"]
    return math.dist(s["Location Chassis"], s["Location Arm"]), s["Free Length"]


def test_a_linear_curve_is_its_slope(tmp_path):
    """``Curve Data`` tables that are straight lines are the linear spring and damper they are.

    The generic DoubleWishboneCurve: spring 36915 N per 0.1 m (369150 N/m), shock 45000 N per
    2 m/s (22500 N s/m), to 1e-9 relative; the free length is the file's.
    """
    _, path = _convert(_doc("DoubleWishboneCurve.json"), tmp_path)
    geometry = pinsusp.load(path).geometry
    f = geometry.forces
    assert math.isclose(f.ks, 369150.0, rel_tol=1e-9) and math.isclose(f.l0, 0.356, rel_tol=1e-12)
    (line,) = geometry.extras["line_elements"]
    assert math.isclose(line.damping, 22500.0, rel_tol=1e-9)


def test_the_preload_is_the_free_length(tmp_path):
    """``Spring.Preload`` P: Chrono's force P - k (L - L0) is pinsusp's k (l0 - L) at every L.

    So l0 = L0 + P / k, to 1e-12 m (generic DoubleWishbone with P = 2500 N planted).
    """
    doc = _doc("DoubleWishbone.json")
    doc["Spring"]["Preload"] = 2500.0
    _, path = _convert(doc, tmp_path)
    f = pinsusp.load(path).geometry.forces
    k, l0 = doc["Spring"]["Spring Coefficient"], doc["Spring"]["Free Length"]
    for length in (0.2, 0.3, 0.4):
        assert abs(f.ks * (f.l0 - length) - (2500.0 - k * (length - l0))) < 1e-12 * k


def test_a_nonlinear_curve_keeps_chronos_force_and_rate_at_design(tmp_path):
    """HMMWV front: the linear spring has the table's force and rate at the design length.

    Chrono's force is -map(L - L0), the table interpolated linearly (np.interp here); the
    rate is the slope of the table's segment at the design deflection (-92.7 mm: the
    -0.1..-0.08 segment, 1047545.55 N/m).  Both to 1e-9 relative; a note says NONLINEAR.
    """
    doc = _doc("HMMWV_DoubleWishboneFront.json")
    conv, path = _convert(doc, tmp_path)
    f = pinsusp.load(path).geometry.forces
    length, l0 = _spring(doc)
    table = np.array(doc["Spring"]["Spring Curve Data"])
    chrono_force = -np.interp(length - l0, table[:, 0], table[:, 1])
    assert math.isclose(f.ks * (f.l0 - length), chrono_force, rel_tol=1e-9)
    assert math.isclose(f.ks, (52791.592 - 31840.681) / 0.02, rel_tol=1e-9)
    assert any("Spring Curve Data is NONLINEAR" in n for n in conv.notes)


def test_a_spring_with_damping_is_a_spring_damper(tmp_path):
    """Sedan DWB: the Spring's Damping Coefficient damps the spring's line.

    Chrono's reader makes that spring a LinearSpringDamper; the Shock's damping acts on its
    own line: 10000 N s/m each.
    """
    _, path = _convert(_doc("Sedan_DoubleWishbone.json"), tmp_path)
    geometry = pinsusp.load(path).geometry
    (line,) = geometry.extras["line_elements"]
    assert geometry.forces.cs == 10000.0 and line.damping == 10000.0


def test_a_map_shock_is_read_at_the_design_length(capsys, tmp_path):
    """HMMWV rear ``Map Data``: a short row is refused; a full map is read at the design length.

    The file's row 3 is one force short (Chrono reads past it): one stderr line, exit 2.  With
    the row completed, the damping is the map's slope at v = 0 at the design length
    (bilinear, written here), the mean of compression and rebound, to 1e-9.
    """
    src = DATA / "HMMWV_DoubleWishboneRear_mapShock.json"
    code = main(["convert", str(src), "--out", str(tmp_path / "x.toml")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "Map Data: row 3" in err, err
    doc = _doc(src.name)
    shock = doc["Shock"]
    shock["Map Data"][2].append(0.0)
    _, path = _convert(doc, tmp_path)
    (line,) = pinsusp.load(path).geometry.extras["line_elements"]
    length = math.dist(shock["Location Chassis"], shock["Location Arm"])
    rows = np.array(shock["Map Data"])
    at = np.array([np.interp(length, shock["Deformation"], r[1:]) for r in rows])
    v = rows[:, 0]
    expect = ((at[2] - at[1]) / (v[2] - v[1]) + (at[3] - at[2]) / (v[3] - v[2])) / 2
    assert math.isclose(line.damping, expect, rel_tol=1e-9), (line.damping, expect)


def _iso(inertia0) -> np.ndarray:
    return np.array(inertia0)[np.ix_([2, 0, 1], [2, 0, 1])]  # {0} -> ISO


def test_only_the_double_wishbone_reads_vehicle_frame_inertia(tmp_path):
    """Only Chrono's DoubleWishbone reads ``Vehicle-Frame Inertia``, and not for its tie rod.

    The MacPhersonStrut reader ignores the flag: the arm's tensor stays in its body frame (its
    plane's normal a principal axis with Izz, to 1e-12) and the flag is named as not used.  A
    DWB tie-rod body's inertia is in the rod's frame whatever the flag (``SetInertiaXX``): the
    rod's axis is a principal axis with the third moment.
    """
    doc = _doc("MacPhersonStrut.json")
    doc["Vehicle-Frame Inertia"] = True
    conv, path = _convert(doc, tmp_path, "mps")
    arm = doc["Control Arm"]
    f, b, u = (
        np.asarray(arm[f"Location {k}"]) for k in ("Chassis Front", "Chassis Back", "Upright")
    )
    normal = np.cross(b - u, f - u)
    normal /= np.linalg.norm(normal)
    i_iso = _iso(pinsusp.load(path).geometry.bodies["lower_arm"].inertia)
    assert np.linalg.norm(i_iso @ normal - arm["Inertia"][2] * normal) < 1e-12
    assert any("Vehicle-Frame Inertia (Chrono reads it for DoubleWishbone only" in n
               for n in conv.notes)  # fmt: skip
    doc = _doc("DoubleWishbone.json")
    doc["Vehicle-Frame Inertia"] = True
    doc["Tierod"].update({"Mass": 1.5, "Inertia": [0.02, 0.02, 0.001], "Radius": 0.01})
    _, path = _convert(doc, tmp_path, "dwb")
    axis = np.subtract(doc["Tierod"]["Location Upright"], doc["Tierod"]["Location Chassis"])
    axis /= np.linalg.norm(axis)
    i_iso = _iso(pinsusp.load(path).geometry.bodies["tie_rod"].inertia)
    assert np.linalg.norm(i_iso @ axis - 0.001 * axis) < 1e-12


@pytest.mark.parametrize("name", ["Sedan_MultiLink.json", "DoubleWishboneCurve.json"])
def test_equilibrium_runs_on_the_file(cli_json, name):
    """``pinsusp equilibrium FILE.json`` runs: one JSON object with the notes.

    No NaN (cli_json), the static residual force below 1e-6 N and a positive tyre force.
    """
    out = cli_json("equilibrium", str(DATA / name), notes=True)
    assert out["notes"] and out["residual_force"] < 1e-6 and out["tyre_force"] > 0


def test_which_law_chrono_takes_when_two_are_given(tmp_path):
    """Two laws in one element: the one Chrono's newest reader takes, the other NOT APPLIED.

    ``Spring Curve Data`` overrides ``Spring Coefficient`` (ReadTSDAFunctorJSON tests it
    last); ``Damping Curve Data`` overrides ``Damping Coefficient``.  A degressive damper
    (``Degressivity Compression``/``Expansion``) is its rate at v = 0, ``Damping
    Coefficient``.
    """
    doc = _doc("DoubleWishbone.json")
    doc["Spring"]["Spring Curve Data"] = [[-0.1, -20000.0], [0.1, 20000.0]]
    doc["Shock"]["Damping Curve Data"] = [[-1.0, -5000.0], [1.0, 5000.0]]
    conv, path = _convert(doc, tmp_path)
    geometry = pinsusp.load(path).geometry
    (line,) = geometry.extras["line_elements"]
    assert math.isclose(geometry.forces.ks, 2e5, rel_tol=1e-12)
    assert math.isclose(line.damping, 5000.0, rel_tol=1e-12)
    text = " ".join(conv.notes)
    assert "Spring.Spring Coefficient NOT APPLIED" in text
    assert "Shock.Damping Coefficient NOT APPLIED" in text
    doc = _doc("DoubleWishbone.json")
    doc["Shock"].update({"Degressivity Compression": 2.0, "Degressivity Expansion": 3.0})
    conv, path = _convert(doc, tmp_path, "degressive")
    (line,) = pinsusp.load(path).geometry.extras["line_elements"]
    assert line.damping == doc["Shock"]["Damping Coefficient"]
    assert any("DEGRESSIVE" in n for n in conv.notes)


def test_a_right_side_file_is_one_line_exit_2(capsys, tmp_path):
    """A file with the points mirrored to y < 0 (a right side) is refused, naming Spindle.COM.

    Chrono's files give the left side and Chrono mirrors them (y -> -y) for the right.
    """
    doc = _doc("Sedan_DoubleWishbone.json")
    for part in doc.values():
        if isinstance(part, dict):
            for key, v in part.items():
                if key == "COM" or key.startswith("Location"):
                    part[key] = [v[0], -v[1], v[2]]
    src = tmp_path / "right.json"
    src.write_text(json.dumps(doc))
    code = main(["convert", str(src), "--out", str(tmp_path / "right.toml")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "Spindle.COM: y = -0.7979" in err, err


def test_the_tension_warning_names_the_chrono_files_key(capsys):
    """A Chrono file's spring in tension: the warning names the key that file has.

    The Sedan double wishbone's spring is 1.5 mm past its free length at the design pose;
    the warning must point at its ``"Free Length"``, not at ``spring.free_length``, a key
    that only a converted hardpoint file has.
    """
    assert main(["equilibrium", str(DATA / "Sedan_DoubleWishbone.json")]) == 0
    warn = [ln for ln in capsys.readouterr().err.splitlines() if "in tension" in ln]
    assert warn and '"Free Length"' in warn[0] and "pinsusp convert" in warn[0]
