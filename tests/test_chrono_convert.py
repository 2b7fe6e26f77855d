"""Project Chrono's suspension files in (issue 21 s. 1): ``pinsusp convert`` and its models.

The source files are Chrono's public generic suspensions (``tests/data/chrono/``, BSD-3-Clause,
the commit named in their README).  The kinematics are compared with the independent
point-constraint solve of ``tests/reference/point_solver.py`` (it reads the converted TOML
with ``tomllib`` and knows nothing of pinsusp's model) at the tolerance of
``tests/test_point_solver.py``, 1e-9 m and rad, whose docstring says what the arithmetic
leaves below it (URDF text with 12 significant digits, sweeps stopped at a 1e-12 m residual:
of order 1e-11 rad).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from reference.point_solver import PointSolver, read_corner

import pinsusp
from pinsusp.analysis.kc import Sweeper, kc_constants, run_sweep
from pinsusp.cli import main
from pinsusp.corner import chrono
from pinsusp.corner.hardpoint_reader import HARDPOINT_KEYS
from pinsusp.model import kinematics

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "chrono"
#: Chrono file -> (shipped model, the commit of projectchrono/chrono the file is from)
SHIPPED = {
    "MacPhersonStrut.json": ("chrono_macpherson", "24ceac108e46526d1b4b416aa36be9bf51f3e7e5"),
    "DoubleWishbone.json": ("chrono_double_wishbone", "c9b2e70f6b78714a2c4e345b941a64a2934ba9d8"),
}
FILES = tuple(SHIPPED)
#: Chrono file -> the corner load its shipped model was converted with (N, --corner-load):
#: Chrono's generic strut spring is in tension at the design pose (docs/chrono.md).
CORNER_LOADS = {"MacPhersonStrut.json": 4000.0}
TOL = 1e-9  # m and rad: tests/test_point_solver.py's (its docstring justifies it)
TRAVEL = np.linspace(-0.05, 0.05, 11)  # contact-point travel from the design pose (m)
RACKS = (-0.02, 0.0, 0.02)  # rack travel s (m)


def shipped_description(source: str) -> str:
    """The description the shipped model of ``source`` carries (repository, path, commit)."""
    commit = SHIPPED[source][1]
    how = "with its defaults"
    if source in CORNER_LOADS:
        how = (
            f"--corner-load {CORNER_LOADS[source]:g}: Chrono's file gives no sprung mass share, "
            "so a passenger car's corner load (2.5-7 kN, the wheel load of a 1630 kg car), as "
            "docs/chrono.md says"
        )
    return (
        f"Project Chrono's generic suspension data/vehicle/generic/suspension/{source} "
        f"(https://github.com/projectchrono/chrono at commit {commit}, BSD-3-Clause), "
        f"converted by pinsusp convert {how}"
    )


def _doc(name: str) -> dict:
    return json.loads((DATA / name).read_text())


def _iso_to_0(v) -> np.ndarray:
    """ISO (x, y, z) to pinsusp's {0} axes (X0 = y, Y0 = z, Z0 = x: docs/model.md)."""
    return np.array([v[1], v[2], v[0]], dtype=float)


@pytest.fixture(scope="module", params=FILES)
def converted(request, tmp_path_factory):
    """One Chrono file converted with the defaults and written, with its model loaded."""
    conv = chrono.convert_file(DATA / request.param)
    path = tmp_path_factory.mktemp("chrono") / f"{Path(request.param).stem}.toml"
    path.write_text(conv.text)
    return request.param, conv, path, pinsusp.load(path)


def _chrono_points(name: str) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """File key -> Chrono's point (ISO, m), written from Chrono's templates, and the origin."""
    d = _doc(name)
    arm = d.get("Control Arm") or d["Lower Control Arm"]
    pts = {
        "lower_ball_joint": arm["Location Upright"],
        "tie_rod_inner": d["Tierod"]["Location Chassis"],
        "tie_rod_outer": d["Tierod"]["Location Upright"],
    }
    if d["Template"] == "MacPhersonStrut":
        pts["strut_top"] = d["Spring"]["Location Chassis"]  # Chrono's strut universal joint
    else:
        uca = d["Upper Control Arm"]
        pts["upper_ball_joint"] = uca["Location Upright"]
        pts["upper_arm_pivot"] = (
            np.add(uca["Location Chassis Front"], uca["Location Chassis Back"]) / 2
        )
        pts["spring_top"] = d["Spring"]["Location Chassis"]
        pts["spring_lower"] = d["Spring"]["Location Arm"]
    origin = np.add(arm["Location Chassis Front"], arm["Location Chassis Back"]) / 2
    pts["lower_arm_pivot"] = origin
    return {k: np.asarray(v, dtype=float) for k, v in pts.items()}, origin


def test_design_hardpoints_are_chronos_points(converted):
    """The loaded model's design hardpoints are Chrono's points in pinsusp's frame, to 1e-12 m.

    pinsusp's frame: ISO axes permuted to {0}, origin at the lower arm's Front/Back midpoint
    (Chrono's revolute joint); the wheel centre is Chrono's Spindle COM.  The mapping is written
    here from Chrono's templates, not read from the converter.  Also the solved design pose
    (s = y = 0, Pinocchio) puts the wheel centre there, to 1e-11 m (its URDF has 12 digits).
    """
    name, _, _, susp = converted
    pts, origin = _chrono_points(name)
    keys = HARDPOINT_KEYS[susp.kind]
    hp = susp.geometry.hardpoints
    worst = max(
        float(np.max(np.abs(np.asarray(hp[keys[k]]) - _iso_to_0(p - origin))))
        for k, p in pts.items()
    )
    centre = _iso_to_0(np.asarray(_doc(name)["Spindle"]["COM"]) - origin)
    worst = max(worst, float(np.max(np.abs(np.asarray(hp["wheel_centre"]) - centre))))
    assert worst < 1e-12, (name, worst)
    data = pinsusp.create_data(susp)
    q = kinematics.solve(susp, data, 0.0, 0.0)
    cols = run_sweep(
        Sweeper(susp, data, kc_constants(susp)),
        "travel",
        [0.0],
        q,
        dict.fromkeys(
            ("y", "wheel_centre_x", "wheel_centre_y", "wheel_centre_z", "contact_y"), 0.0
        ),
    ).columns
    got = np.array([cols[f"wheel_centre_{a}"][0] for a in "xyz"])
    iso = np.asarray(_doc(name)["Spindle"]["COM"]) - origin
    assert np.max(np.abs(got - iso)) < 1e-11, (name, got - iso)


def test_kinematics_equal_the_point_solve(converted):
    """Camber, toe (rad), wheel centre and contact point (m) equal the point solve to 1e-9.

    Over y = -50..50 mm from the design pose at s = -20, 0, 20 mm.  The sweep is not trivial:
    camber moves by more than 20 mrad and toe by more than 50 mrad over it (at s = 0).
    """
    name, _, path, susp = converted
    data = pinsusp.create_data(susp)
    sweeper = Sweeper(susp, data, kc_constants(susp))
    zero = dict.fromkeys(
        ("y", "wheel_centre_x", "wheel_centre_y", "wheel_centre_z", "contact_y"), 0.0
    )
    cols = [
        run_sweep(sweeper, "travel", TRAVEL, kinematics.solve(susp, data, s, 0.0), zero).columns
        for s in RACKS
    ]
    pin = {k: np.concatenate([c[k] for c in cols]) for k in cols[0]}
    targets = np.column_stack([pin["s"], pin["y"]])
    assert np.max(np.abs(pin["y"] - np.tile(TRAVEL, len(RACKS)))) < 1e-12
    solver = PointSolver(read_corner(path))
    ref = [solver.metrics(x, s) for x, (s, _) in zip(solver.sweep(targets), targets, strict=True)]
    diff = {
        "camber": np.max(np.abs(pin["camber"] - [m["camber"] for m in ref])),
        "toe": np.max(np.abs(pin["toe"] - [m["toe"] for m in ref])),
        "wheel_centre": np.max(
            np.abs(
                np.column_stack([pin[f"wheel_centre_{a}"] for a in "xyz"])
                - [m["wheel_centre"] for m in ref]
            )
        ),
        "contact": np.max(
            np.abs(
                np.column_stack([pin[f"contact_{a}"] for a in "xyz"]) - [m["contact"] for m in ref]
            )
        ),
    }
    print(f"\n{name}: largest |pinsusp - point solve|:", {k: f"{v:.2g}" for k, v in diff.items()})
    assert max(diff.values()) < TOL, (name, diff)
    assert np.ptp(pin["camber"]) > 2e-2 and np.ptp(pin["toe"]) > 5e-2, name


def _leaves(node: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in node.items():
        out += _leaves(v, f"{prefix}{k}.") if isinstance(v, dict) else [f"{prefix}{k}"]
    return out


#: The fields a conversion uses (the rest must be named as unused): Chrono's readers' keys.
USED = {
    "Name",
    "Template",
    "Camber Angle (deg)",
    "Toe Angle (deg)",
    "Spindle.Mass",
    "Spindle.COM",
    "Spindle.Inertia",
    "Upright.Mass",
    "Upright.COM",
    "Upright.Inertia",
    "Upright.Moments of Inertia",
    "Upright.Products of Inertia",
    "Strut.Mass",
    "Strut.Inertia",
    "Tierod.Location Chassis",
    "Tierod.Location Upright",
    "Spring.Location Chassis",
    "Spring.Location Upright",
    "Spring.Location Arm",
    "Spring.Spring Coefficient",
    "Spring.Free Length",
    "Spring.Preload",  # Chrono's force P - k (L - L0): folded into the free length
    "Shock.Location Chassis",
    "Shock.Location Upright",
    "Shock.Location Arm",
    "Shock.Damping Coefficient",
    *(
        f"{arm}.{k}"
        for arm in ("Control Arm", "Upper Control Arm", "Lower Control Arm")
        for k in (
            "Mass",
            "COM",
            "Inertia",
            "Moments of Inertia",
            "Products of Inertia",
            "Location Chassis Front",
            "Location Chassis Back",
            "Location Upright",
        )
    ),
}


@pytest.mark.parametrize("name", FILES)
def test_every_unused_field_is_named_in_a_note(name):
    """Each field of the file that the model does not use appears in the notes, by its key.

    Also a field planted in the file (unknown to Chrono and to the converter) is named, and no
    used field is (a planted ``Spring.Preload`` is used: Chrono applies it): the "not used"
    note lists exactly the file's leaves outside :data:`USED`.
    """
    doc = _doc(name)
    doc["Spring"]["Preload"] = 100.0
    doc["Vendor Extra"] = {"Colour": "red"}
    conv = chrono.convert_document(doc, where=name)
    unused_note = [n for n in conv.notes if n.startswith("not used by pinsusp: ")]
    assert len(unused_note) == 1
    named = [part.split(" (", 1)[0] for part in unused_note[0].split(": ", 1)[1].split("; ")]
    expected = [k for k in _leaves(doc) if k not in USED]
    assert named == expected, (named, expected)
    assert "Vendor Extra.Colour" in named and "Axle.Inertia" in named
    assert "Spring.Preload" not in named  # applied: tests/test_chrono_files.py


def test_the_strut_spring_is_in_tension_and_says_so(tmp_path):
    """The generic strut's spring pulls at the design pose, is converted as it is, and says so.

    |SPRING_C - SPRING_U| = 0.340 m against a free length of 0.306 m: the note's force is
    k (L - l0) to 1e-5 relative (printed with 6 digits), L from the file's points; the model
    keeps k, l0 and the spring's length (to 1e-12 m).
    """
    d = _doc("MacPhersonStrut.json")
    length = math.dist(d["Spring"]["Location Chassis"], d["Spring"]["Location Upright"])
    k, l0 = d["Spring"]["Spring Coefficient"], d["Spring"]["Free Length"]
    assert abs(length - 0.340) < 1e-3 and l0 == 0.306
    conv = chrono.convert_file(DATA / "MacPhersonStrut.json")
    note = next(n for n in conv.notes if "TENSION" in n)
    pulling = float(note.split("pulling ")[1].split(" N")[0])
    assert abs(pulling - k * (length - l0)) < 1e-5 * k * (length - l0), note
    susp = pinsusp.load(_write(tmp_path, conv.text, "mps"))
    f = susp.geometry.forces
    assert (f.ks, f.l0) == (k, l0)
    p1, o2 = (np.asarray(susp.geometry.hardpoints[x]) for x in ("p1", "o2"))
    assert abs(np.linalg.norm(o2 - p1) - f.l7 - length) < 1e-12  # the spring keeps its length


def _write(folder: Path, text: str, stem: str) -> Path:
    p = folder / f"{stem}.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("name", FILES)
def test_arm_inertias_are_rotated_not_changed(tmp_path, name):
    """The lower arm's tensor is Chrono's body-frame tensor turned into ISO axes.

    Checked by invariants: its principal moments are Chrono's (made physical: the DWB arms'
    break the triangle rule and are raised, the note says by how much) to 1e-12 relative, and
    the arm plane's normal (Chrono's body z) is a principal axis with Chrono's Izz.
    """
    d = _doc(name)
    arm = d.get("Control Arm") or d["Lower Control Arm"]
    moments = np.array(arm.get("Inertia") or arm["Moments of Inertia"], dtype=float)
    conv = chrono.convert_document(d, where=name)
    susp = pinsusp.load(_write(tmp_path, conv.text, "arm"))
    i0 = np.array(susp.geometry.bodies["lower_arm"].inertia)
    i_iso = i0[np.ix_([2, 0, 1], [2, 0, 1])]  # {0} -> ISO
    f, b, u = (
        np.asarray(arm[k])
        for k in ("Location Chassis Front", "Location Chassis Back", "Location Upright")
    )
    normal = np.cross(b - u, f - u)
    normal /= np.linalg.norm(normal)
    short = moments[2] - moments[0] - moments[1]
    if short > 0:
        moments = moments + np.array([short / 2, short / 2, 0.0])
        assert f"{short / 2:.6g} kg m^2" in " ".join(conv.notes)
    got = np.sort(np.linalg.eigvalsh(i_iso))
    assert np.max(np.abs(got - np.sort(moments))) < 1e-12 * moments.sum()
    assert np.linalg.norm(i_iso @ normal - moments[2] * normal) < 1e-12 * moments.sum()


def test_the_shock_is_a_damper_on_chronos_line(tmp_path):
    """DWB: Chrono's shock is pinsusp's damper on its own line, its rate unchanged.

    The converted model's line damper runs between Chrono's Shock.Location Chassis and
    Location Arm (to 1e-15 m at the design pose), on the chassis and the lower arm, with
    Chrono's Damping Coefficient; the spring leg carries no damper (spring.damping 0).
    """
    import pinocchio as pin

    from pinsusp.model.elements import FrameSpringDamper
    from pinsusp.model.forces import force_model

    d = _doc("DoubleWishbone.json")
    susp = pinsusp.load(
        _write(tmp_path, chrono.convert_file(DATA / "DoubleWishbone.json").text, "dwb")
    )
    fm = force_model(susp)
    (line,) = fm.lines
    assert fm.cs == 0.0 and line.damping == d["Shock"]["Damping Coefficient"]
    model, data = susp.model, susp.model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    origin = susp.geometry.extras["origin_iso"]
    for joint, point, key in ((line.joint_a, line.point_a, "Location Chassis"),
                              (line.joint_b, line.point_b, "Location Arm")):  # fmt: skip
        p = FrameSpringDamper._point(model, data, joint, point)[0] + origin
        np.testing.assert_allclose(p, d["Shock"][key], rtol=0, atol=1e-15)
    assert line.joint_a == 0 and model.names[line.joint_b] == "lower_arm_theta"


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


@pytest.mark.parametrize(
    "content,needle",
    [
        ("{not json", "not valid JSON"),
        ('{"Name": "x"}', 'no "Template" key'),
        ('{"Template": "Bogus"}', "unknown template 'Bogus'"),
        ('{"Template": "MultiLink"}', "Upper Arm.Location Chassis Front: missing"),
        ('{"Template": "SemiTrailingArm"}', "Trailing Arm.Location Chassis Outer: missing"),
        ("drop:Tierod.Location Upright", "Tierod.Location Upright: missing"),
        ("drop:Spring.Spring Coefficient", "Spring.Spring Coefficient: missing"),
        ("set:Spring.Curve Data=[[0, 0], [1, -1]]", "Curve Data: the rate at the design"),
        ("set:Spring.Curve Data=[[0, 0], [0, 1]]", "Curve Data: has two rows at the same"),
        ("set:Spring.Curve Data=[[0, 0], [1]]", "Curve Data: row 2 is not 2 numbers"),
        ("set:Spindle.COM=[1, 2]", "Spindle.COM: must be a list of 3 numbers"),
    ],
)
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, content, needle):
    """Bad input is one stderr line naming it, exit 2, and no output file.

    Not JSON, no Template, an unknown or an unsupported template, a missing or malformed field.
    """
    if content.startswith(("drop:", "set:")):
        doc = _doc("MacPhersonStrut.json")
        op, rest = content.split(":", 1)
        key, _, value = rest.partition("=")
        part, field = key.split(".")
        if op == "drop":
            del doc[part][field]
        else:
            doc[part][field] = json.loads(value)
            if field == "Curve Data":
                del doc[part]["Spring Coefficient"]
        content = json.dumps(doc)
    src = tmp_path / "in.json"
    src.write_text(content)
    out = tmp_path / "out.toml"
    code, stdout, err = _run(capsys, "convert", src, "--out", out)
    assert code == 2 and stdout == "" and len(err.splitlines()) == 1, err
    assert err.startswith("pinsusp: error: ") and needle in err and "in.json" in err, err
    assert not out.exists()


def test_convert_json_and_special_outputs(capsys, tmp_path):
    """--json prints one object (notes, output path); a FIFO as --out is refused, not replaced."""
    out = tmp_path / "m.toml"
    code, stdout, err = _run(
        capsys, "convert", DATA / "DoubleWishbone.json", "--out", out, "--json"
    )
    assert code == 0 and err == ""
    payload = json.loads(stdout)
    assert payload["out"] == str(out) and payload["kind"] == "double_wishbone"
    again = chrono.convert_file(DATA / "DoubleWishbone.json", chrono.Options(name="m"))
    assert payload["notes"] == list(again.notes)
    assert out.read_text().startswith("# pinsusp hardpoint file converted")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    code, _, err = _run(capsys, "convert", DATA / "DoubleWishbone.json", "--out", fifo)
    assert code == 2 and len(err.splitlines()) == 1 and "fifo" in err
    assert fifo.exists() and not fifo.is_file()


@pytest.mark.parametrize("name", FILES)
def test_shipped_models_equal_a_fresh_conversion(capsys, tmp_path, name):
    """models/chrono_*.toml are ``pinsusp convert``'s output, byte for byte.

    With the defaults (the strut: ``--corner-load``, :data:`CORNER_LOADS`) and the description
    naming the Chrono repository, path and commit.
    """
    model, _ = SHIPPED[name]
    out = tmp_path / "fresh.toml"
    load = ["--corner-load", f"{CORNER_LOADS[name]:g}"] if name in CORNER_LOADS else []
    code, _, err = _run(capsys, "convert", DATA / name, *load, "--name", model,
                        "--description", shipped_description(name), "--out", out)  # fmt: skip
    assert code == 0, err
    assert (ROOT / "models" / f"{model}.toml").read_text() == out.read_text()


@pytest.mark.parametrize("load", [2500.0, 7000.0])
def test_convert_corner_load_makes_the_design_pose_the_equilibrium(capsys, tmp_path, load):
    """``convert --corner-load W``: the file's static equilibrium is the design pose under W.

    The written spring.free_length and tyre.preload_mass (no option needed by the reader):
    the statics (rack 0, 1e-8 N tolerance) find tyre force W to 1e-6 N and the design pose
    (contact-point travel) to 1e-9 m; without the option Chrono's strut pulls (tyre force < 0).
    """
    from pinsusp.analysis.equilibrium import static_equilibrium

    out = tmp_path / "mps.toml"
    code, _, err = _run(capsys, "convert", DATA / "MacPhersonStrut.json", "--corner-load", load,
                        "--out", out)  # fmt: skip
    assert code == 0, err
    eq = static_equilibrium(pinsusp.load(out), rack=0.0, tol=1e-8)
    assert abs(eq.tyre_force - load) < 1e-6 and abs(eq.travel) < 1e-9, (eq.tyre_force, eq.travel)
    plain = _write(tmp_path, chrono.convert_file(DATA / "MacPhersonStrut.json").text, "plain")
    assert static_equilibrium(pinsusp.load(plain), rack=0.0, tol=1e-8).tyre_force < 0.0


@pytest.mark.parametrize("name", FILES)
def test_kc_and_ride_run_on_the_shipped_models(capsys, name):
    """``pinsusp kc`` and ``pinsusp ride`` run on both shipped models (one JSON object each).

    With the defaults: the strut's file carries its corner load (Chrono's spring pulled at
    the design pose: the default sprung mass was negative and ``ride`` refused it).
    """
    model = ROOT / "models" / f"{SHIPPED[name][0]}.toml"
    code, out, err = _run(capsys, "kc", model, "--steps", "5", "--json")
    assert code == 0, err
    kc = json.loads(out)
    assert len(kc["travel_sweep"]["camber"]) == 5
    code, out, err = _run(
        capsys,
        "ride",
        model,
        "--road",
        "bump",
        "--height",
        "0.02",
        "--length",
        "0.5",
        "--speed",
        "10",
        "--duration",
        "0.3",
        "--json",
    )
    assert code == 0, err
    ride = json.loads(out)
    m = ride["metrics"]
    assert ride["sprung_mass"] > 0 and m["max_constraint_residual"] < 1e-9
    assert math.isfinite(m["rms_body_acceleration"]) and m["energy_balance"]["relative"] < 1e-3


def test_camber_and_toe_turn_the_spin_axis_as_chrono_does(tmp_path):
    """With camber 2 deg and toe 0.5 deg, pinsusp's design spin axis is Chrono's spindle y axis.

    Chrono turns the left spindle by Rz(-toe) Rx(-camber) (ChDoubleWishbone, written out here
    from its rotation matrices): its y axis and pinsusp's wheel axis agree to 1e-15, and the
    wheel body's largest principal axis (the spin inertia) lies along it to 1e-12 rad.
    """
    d = _doc("DoubleWishbone.json")
    d["Camber Angle (deg)"], d["Toe Angle (deg)"] = 2.0, 0.5
    c, t = math.radians(2.0), math.radians(0.5)
    rz = np.array([[math.cos(-t), -math.sin(-t), 0], [math.sin(-t), math.cos(-t), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(-c), -math.sin(-c)], [0, math.sin(-c), math.cos(-c)]])
    chrono_y = (rz @ rx)[:, 1]
    susp = pinsusp.load(_write(tmp_path, chrono.convert_document(d, where="x.json").text, "ct"))
    axis0 = np.asarray(susp.geometry.wheel_axis)
    assert np.max(np.abs(np.array([axis0[2], axis0[0], axis0[1]]) - chrono_y)) < 1e-15
    i0 = np.array(susp.geometry.bodies["wheel"].inertia)
    _, v = np.linalg.eigh(i0[np.ix_([2, 0, 1], [2, 0, 1])])
    assert np.linalg.norm(np.cross(v[:, 2], chrono_y)) < 1e-12


@pytest.mark.parametrize("name", FILES)
def test_hardpoint_document_is_the_written_file(name):
    """``hardpoint_document`` (for a loader taking MODEL.json) builds the shipped model's geometry.

    Same hardpoints (to 1e-15 m, both parsed from the same decimal text), same body masses.
    """
    from pinsusp.corner.hardpoint_file import geometry_from_document

    model, _ = SHIPPED[name]
    opts = chrono.Options(name=model, description=shipped_description(name))
    doc, notes = chrono.hardpoint_document(DATA / name, opts)
    geometry, info = geometry_from_document(doc, where=name)
    shipped = pinsusp.load(ROOT / "models" / f"{model}.toml").geometry
    assert info.name == model and notes
    for k, p in shipped.hardpoints.items():
        assert np.max(np.abs(np.asarray(geometry.hardpoints[k]) - p)) < 1e-15, k
    assert {b: x.mass for b, x in geometry.bodies.items()} == {
        b: x.mass for b, x in shipped.bodies.items()
    }


def test_a_tie_rod_body_and_vehicle_frame_inertias_are_read(tmp_path):
    """A ``Tierod`` with ``Mass`` is a body of that mass; Vehicle-Frame Inertia is not rotated.

    The tie rod gets the file's mass, not --link-mass; with ``"Vehicle-Frame Inertia": true``
    the arms' tensors are taken in ISO axes: the lower arm's converted tensor equals the
    file's diagonal to 1e-15.
    """
    d = _doc("DoubleWishbone.json")
    d["Vehicle-Frame Inertia"] = True
    d["Tierod"].update({"Mass": 1.25, "Inertia": [0.01, 0.01, 0.0005]})
    d["Lower Control Arm"]["Moments of Inertia"] = [0.5, 0.4, 0.8]
    conv = chrono.convert_document(d, where="x.json")
    geometry = pinsusp.load(_write(tmp_path, conv.text, "v")).geometry
    assert geometry.bodies["tie_rod"].mass == 1.25
    assert any("Tierod.Mass 1.25 kg" in n for n in conv.notes)
    i0 = np.array(geometry.bodies["lower_arm"].inertia)
    i_iso = i0[np.ix_([2, 0, 1], [2, 0, 1])]
    assert np.max(np.abs(i_iso - np.diag([0.5, 0.4, 0.8]))) < 1e-15
    assert "Vehicle-Frame Inertia" not in " ".join(n for n in conv.notes if "not used" in n)


def test_comments_are_read_as_chrono_reads_them(tmp_path):
    """``//`` and ``/* */`` comments (Chrono's RapidJSON reader takes them) change nothing.

    A ``//`` inside a string stays; a JSON error after a comment still names its line.
    """
    text = (DATA / "MacPhersonStrut.json").read_text()
    commented = "// generic strut\n/* a\n block */" + text.replace(
        '"Generic MacPherson Strut",', '"Generic MacPherson Strut", // the name'
    )
    src = tmp_path / "MacPhersonStrut.json"
    src.write_text(commented)
    assert chrono.convert_file(src).text == chrono.convert_file(DATA / "MacPhersonStrut.json").text
    assert chrono.strip_comments('{"a": "x // y"} // z') == '{"a": "x // y"}     '
    src.write_text("// one\n/* two\n */ {,}")
    with pytest.raises(chrono.ChronoFileError, match="line 3"):
        chrono.read_chrono(src)
