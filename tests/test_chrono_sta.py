"""Chrono's ``SemiTrailingArm`` template in (issue 21 s. 1): ``pinsusp convert`` and its model.

The model is ``models/chrono_semi_trailing_arm.toml``, the converter's output of Chrono's
generic ``SemiTrailingArm.json`` (``tests/data/chrono/``, BSD-3-Clause, commit in the README).
The kinematic reference is ``tests/reference/hinge.py`` (the arm rotated rigidly about the
line of its two chassis pivots, Rodrigues + brentq, reading the TOML with ``tomllib``), the
one ``tests/test_semi_trailing_arm.py`` uses; its tolerance 1e-9 (m, rad) and why the
arithmetic leaves of order 1e-12 below it are that file's docstring.  Chrono's side is
written here from ``ChSemiTrailingArm.cpp`` (point names, the arm's body axes), not read from
the converter.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from reference.frames import iso_to_0
from reference.hinge import HingeReference

import pinsusp
from pinsusp.analysis.kc import run_kc
from pinsusp.cli import main
from pinsusp.corner import chrono
from pinsusp.corner.hardpoint_file import read_hardpoint_file

ROOT = Path(__file__).resolve().parents[1]
FILE = ROOT / "models" / "chrono_semi_trailing_arm.toml"
SOURCE = ROOT / "tests" / "data" / "chrono" / "SemiTrailingArm.json"
COMMIT = "0b19f60e41634b078f974dfbe2ba6f745594fe0c"
TRAVEL = (-0.05, 0.05)  # m, contact-point travel from the design pose
TOL = 1e-9  # m and rad (the issue's; tests/test_semi_trailing_arm.py says why)


def _doc() -> dict:
    return json.loads(SOURCE.read_text())


def test_design_points_are_chronos():
    """The model's design hardpoints equal Chrono's points to 1e-12 m, its hinge Chrono's axis.

    TA_I is the origin (``inner_pivot``, o1), TA_O ``outer_pivot``, SPRING_C/SPRING_A the spring
    leg's ends, SHOCK_C/SHOCK_A the [damper]'s (chassis to arm, Chrono's damping), SPINDLE the
    wheel centre; the hinge axis is TA_O - TA_I (Chrono's revolute z axis) to 1e-15.
    """
    doc = _doc()
    geom, _ = read_hardpoint_file(FILE)
    arm = doc["Trailing Arm"]
    origin = np.array(arm["Location Chassis Inner"], dtype=float)
    expect = {
        "o1": origin,
        "outer_pivot": arm["Location Chassis Outer"],
        "spring_top": doc["Spring"]["Location Chassis"],
        "spring_lower": doc["Spring"]["Location Arm"],
        "wheel_centre": doc["Spindle"]["COM"],
    }
    for name, p in expect.items():
        assert np.max(np.abs(np.array(geom.hardpoints[name]) - iso_to_0(p, origin))) < 1e-12, name
    (line,) = geom.extras["line_elements"]
    assert line.parts == ("chassis", "arm") and line.damping == doc["Shock"]["Damping Coefficient"]
    for p, key in zip(line.points, ("Location Chassis", "Location Arm"), strict=True):
        assert np.max(np.abs(p - iso_to_0(doc["Shock"][key], origin))) < 1e-12
    hinge = np.subtract(arm["Location Chassis Outer"], origin)
    hinge /= np.linalg.norm(hinge)
    assert np.max(np.abs(np.array(geom.axes["arm"]) - iso_to_0(hinge, 0.0))) < 1e-15
    f = geom.forces
    assert f.ks == doc["Spring"]["Spring Coefficient"]  # l0: solved for the corner load (below)


@pytest.mark.parametrize("native", ["1", "0"], ids=["native", "python"])
def test_kinematics_equal_the_hinge_rotation(native, monkeypatch):
    """Camber, toe (rad) and the wheel centre (m) over y = -50..50 mm equal the hinge rotation.

    To 1e-9, on 21 points of the K&C travel sweep from the design pose, with the C++ sweep and
    the Python loop.  Not trivial: camber moves by more than 40 mrad and toe by more than
    20 mrad over the sweep (measured 48.2 and 30.3; the generic arm's hinge is 14.9 deg from
    lateral in plan view and rises 9.1 deg outboard).
    """
    monkeypatch.setenv("PINSUSP_NATIVE", native)
    cols = run_kc(pinsusp.load(FILE), travel=TRAVEL, start="design", steps=21).travel.columns
    assert abs(cols["y"][0] - TRAVEL[0]) < 1e-12 and abs(cols["y"][-1] - TRAVEL[1]) < 1e-12
    ref = HingeReference(tomllib.loads(FILE.read_text()))
    ms = [ref.metrics(y) for y in cols["y"]]
    wc = np.column_stack([cols[f"wheel_centre_{a}"] for a in "xyz"])
    diff = {
        "camber": float(np.max(np.abs(cols["camber"] - [m["camber"] for m in ms]))),
        "toe": float(np.max(np.abs(cols["toe"] - [m["toe"] for m in ms]))),
        "wheel_centre": float(np.max(np.abs(wc - [m["wheel_centre"] for m in ms]))),
    }
    print(
        f"\nlargest |pinsusp - hinge rotation| ({native=}):",
        {k: f"{v:.2g}" for k, v in diff.items()},
    )
    assert max(diff.values()) < TOL, diff
    assert np.ptp(cols["camber"]) > 0.04 and np.ptp(cols["toe"]) > 0.02


def test_the_comparison_sees_a_tenth_of_a_millimetre():
    """A reference with TA_O 0.1 mm higher differs from pinsusp's toe by more than 1e-7 rad.

    So the 1e-9 comparison above can fail.
    """
    cols = run_kc(pinsusp.load(FILE), travel=TRAVEL, start="design", steps=3).travel.columns
    moved = HingeReference(tomllib.loads(FILE.read_text()), {"outer_pivot": [0.0, 0.0, 1e-4]})
    toe = np.array([moved.metrics(y)["toe"] for y in cols["y"]])
    assert np.max(np.abs(toe - cols["toe"])) > 1e-7


def test_the_arm_inertia_is_chronos_turned_to_iso_axes():
    """The arm's tensor is Chrono's diagonal in the arm's body axes, turned to ISO axes.

    The axes as ChSemiTrailingArm.cpp sets them (written here): u = TA_O - TA_I, w =
    (TA_O - TA_S) x (TA_I - TA_S), v = w x u, normalised.  Each is an eigenvector of the
    converted tensor with Chrono's moment (Ixx, Iyy, Izz) to 1e-12 relative; the COM is TA_CM.
    """
    doc = _doc()
    arm = doc["Trailing Arm"]
    to, ti, ts = (np.array(arm[f"Location {k}"], dtype=float)
                  for k in ("Chassis Outer", "Chassis Inner", "Spindle"))  # fmt: skip
    w = np.cross(to - ts, ti - ts)
    w /= np.linalg.norm(w)
    u = (to - ti) / np.linalg.norm(to - ti)
    body = read_hardpoint_file(FILE)[0].bodies["arm"]
    i_iso = np.array(body.inertia)[np.ix_([2, 0, 1], [2, 0, 1])]  # {0} -> ISO
    scale = sum(arm["Inertia"])
    for axis, moment in zip((u, np.cross(w, u), w), arm["Inertia"], strict=True):
        assert np.linalg.norm(i_iso @ axis - moment * axis) < 1e-12 * scale
    origin = np.array(arm["Location Chassis Inner"], dtype=float)
    assert np.max(np.abs(np.array(body.com) - iso_to_0(arm["COM"], origin))) < 1e-12
    assert body.mass == arm["Mass"]


def test_the_shipped_file_is_a_fresh_conversion(capsys, tmp_path):
    """models/chrono_semi_trailing_arm.toml is ``pinsusp convert --corner-load 4000``'s output.

    Byte for byte, with the description naming the Chrono repository, path and commit and
    why 4000 N (docs/chrono.md); Chrono's Free Length is what the defaults write.
    """
    description = (
        "Project Chrono's generic suspension data/vehicle/generic/suspension/"
        f"SemiTrailingArm.json (https://github.com/projectchrono/chrono at commit {COMMIT}, "
        "BSD-3-Clause), converted by pinsusp convert --corner-load 4000: Chrono's file gives "
        "no sprung mass share, so a passenger car's corner load (2.5-7 kN, the wheel load of a "
        "1630 kg car), as docs/chrono.md says"
    )
    out = tmp_path / "sta.toml"
    argv = ["convert", str(SOURCE), "--corner-load", "4000", "--name", "chrono_semi_trailing_arm",
            "--description", description, "--out", str(out)]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    capsys.readouterr()
    assert FILE.read_text() == out.read_text()
    plain = tomllib.loads(chrono.convert_file(SOURCE).text)
    assert plain["spring"]["free_length"] == _doc()["Spring"]["Free Length"]


def test_every_unused_field_is_named_and_the_tension_said():
    """One note names exactly the unused leaves; the spring's tension note gives k (L - l0).

    Unused: Type, Spindle.Radius, Spindle.Width, Trailing Arm.Radius, Axle.Inertia, and a
    field planted in the file; no used field.  The generic spring is 0.4 m long against a
    free length of 0.356 m: it pulls 350000 x 0.044 = 15400 N (printed with 6 digits).
    """
    doc = _doc()
    doc["Vendor Extra"] = {"Colour": "red"}
    conv = chrono.convert_document(doc, where="SemiTrailingArm.json")
    (unused,) = [n for n in conv.notes if n.startswith("not used by pinsusp: ")]
    named = [part.split(" (", 1)[0] for part in unused.split(": ", 1)[1].split("; ")]
    assert named == ["Type", "Spindle.Radius", "Spindle.Width", "Trailing Arm.Radius",
                     "Axle.Inertia", "Vendor Extra.Colour"], named  # fmt: skip
    note = next(n for n in conv.notes if "TENSION" in n)
    pulling = float(note.split("pulling ")[1].split(" N")[0])
    s = doc["Spring"]
    force = s["Spring Coefficient"] * (math.dist(s["Location Chassis"], s["Location Arm"])
                                       - s["Free Length"])  # fmt: skip
    assert abs(pulling - force) < 1e-5 * force, note
    text = " ".join(conv.notes)
    assert "no rack (mobility 1" in text and "0.1 kg each (--link-mass)" in text


def test_link_mass_and_tyre_options_reach_the_file(tmp_path):
    """--link-mass sets both spring-leg parts' mass; --tyre-mass/-rate/-radius reach the file."""
    opts = chrono.Options(link_mass=0.25, tyre_mass=20.0, tyre_rate=2.5e5, tyre_radius=0.3)
    doc = tomllib.loads(chrono.convert_file(SOURCE, opts).text)
    assert doc["bodies"]["spring_leg_upper"]["mass"] == 0.25
    assert doc["bodies"]["spring_leg_lower"]["mass"] == 0.25
    assert doc["bodies"]["wheel"]["mass"] == 21.0  # the Spindle's 1 kg + the tyre's 20
    assert doc["tyre"]["stiffness"] == 2.5e5 and doc["wheel"]["radius"] == 0.3


def test_kc_on_the_json_and_ride_on_the_model_run(cli_json):
    """``pinsusp kc SemiTrailingArm.json`` and ``pinsusp ride`` on the model: one JSON object.

    kc on Chrono's file as MODEL: no rack sweep, the notes carried, the spring's tension a
    warning naming --corner-load.  ride needs a corner load (the spring pulls: the default
    sprung mass is negative); with --corner-load 4000 N the static tyre load is 4000 N to
    1e-6 N and the loops stay closed below 1e-9 m.
    """
    kc = cli_json("kc", str(SOURCE), notes=True)
    assert kc["kind"] == "semi_trailing_arm" and kc["rack_sweep"] is None and kc["notes"]
    assert any("--corner-load" in w for w in kc["warnings"])
    assert np.all(np.isfinite(np.array(kc["travel_sweep"]["camber"], dtype=float)))
    ride = cli_json("ride", str(FILE), "--road", "bump", "--height", "0.02",
                    "--length", "0.5", "--speed", "10", "--duration", "0.3",
                    "--corner-load", "4000", notes=True)  # fmt: skip
    m = ride["metrics"]
    assert ride["kind"] == "semi_trailing_arm" and abs(ride["static_tyre_load"] - 4000) < 1e-6
    assert m["max_constraint_residual"] < 1e-9 and math.isfinite(m["rms_body_acceleration"])


def test_a_spindle_point_on_the_hinge_is_one_line_exit_2(capsys, tmp_path):
    """TA_S on the hinge line (no arm plane for Chrono's body axes): one stderr line, exit 2."""
    doc = _doc()
    arm = doc["Trailing Arm"]
    mid = np.add(arm["Location Chassis Outer"], arm["Location Chassis Inner"]) / 2
    arm["Location Spindle"] = mid.tolist()
    src = tmp_path / "sta.json"
    src.write_text(json.dumps(doc))
    code = main(["convert", str(src), "--out", str(tmp_path / "x.toml")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "Location Spindle" in err, err
    assert not (tmp_path / "x.toml").exists()
