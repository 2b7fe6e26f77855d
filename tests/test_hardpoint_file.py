"""Hardpoint files: the shipped report models round-trip, validation gives one-line errors."""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.errors import ModelFileError
from pinsusp.model import coordinates, kinematics
from pinsusp.model.suspension import load_hardpoint_file

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("macpherson", "double_wishbone")


def _doc(name: str) -> dict:
    with open(ROOT / "models" / f"{name}.toml", "rb") as fh:
        return tomllib.load(fh)


def _write(tmp_path: Path, doc: dict, name: str = "corner.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path


@pytest.fixture(scope="module", params=MODELS)
def pair(request):
    """(registry model, the same model from its shipped hardpoint file)."""
    name = request.param
    return pinsusp.load(name), pinsusp.load(ROOT / "models" / f"{name}.toml")


def test_shipped_file_builds_identical_urdf(pair):
    """The shipped file's URDF text is byte-for-byte the registry model's."""
    ref, mine = pair
    assert mine.urdf == ref.urdf


def test_shipped_file_same_bodies_and_forces(pair):
    """Masses, COMs, inertias and force elements equal the report's exactly (atol 1e-15)."""
    ref, mine = pair
    assert set(mine.geometry.bodies) == set(ref.geometry.bodies)
    for name, body in ref.geometry.bodies.items():
        other = mine.geometry.bodies[name]
        assert other.mass == body.mass
        np.testing.assert_allclose(other.com, body.com, rtol=0, atol=1e-15)
        np.testing.assert_allclose(other.inertia, body.inertia, rtol=0, atol=1e-15)
    assert mine.geometry.forces == ref.geometry.forces
    np.testing.assert_allclose(
        [mine.model.inertias[j].mass for j in range(mine.model.njoints)],
        [ref.model.inertias[j].mass for j in range(ref.model.njoints)],
        rtol=0,
        atol=0,
    )


def test_shipped_file_same_report_chart_and_params(pair):
    """Design report coordinates agree to 1e-12; the file attaches the report's parameters."""
    ref, mine = pair
    np.testing.assert_allclose(mine.chart.design_q, ref.chart.design_q, rtol=0, atol=1e-12)
    assert mine.params == ref.params
    assert mine.name == ref.name
    assert mine.source.endswith(f"{ref.name}.toml")


def test_shipped_file_same_kinematics(pair):
    """At seeded random (s, y) the file's model has the same q and hardpoints (atol 1e-12)."""
    ref, mine = pair
    d_ref, d_mine = pinsusp.create_data(ref), pinsusp.create_data(mine)
    rng = np.random.default_rng(11)
    q_ref = q_mine = None
    for s, y in rng.uniform(-0.05, 0.05, size=(5, 2)):
        q_ref = kinematics.solve(ref, d_ref, s, y, q_ref)
        q_mine = kinematics.solve(mine, d_mine, s, y, q_mine)
        np.testing.assert_allclose(q_mine, q_ref, rtol=0, atol=1e-12)
        hp_ref = kinematics.hardpoints(ref, d_ref, q_ref)
        hp_mine = kinematics.hardpoints(mine, d_mine, q_mine)
        for k, v in hp_ref.items():
            np.testing.assert_allclose(hp_mine[k], v, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            coordinates.report_q(mine, d_mine, q_mine),
            coordinates.report_q(ref, d_ref, q_ref),
            rtol=0,
            atol=1e-12,
        )


@pytest.mark.parametrize("name", MODELS)
def test_default_centres_of_mass_follow_model_md(name):
    """Without com (and p3, p6) keys the docs/model.md COM rules give the report's COMs (1e-12)."""
    doc = _doc(name)
    for body in doc["bodies"].values():
        del body["com"]
    del doc["hardpoints"]["steering_arm_root"]
    geom, _ = geometry_from_document(doc)
    ref = pinsusp.load(name).geometry
    for k, body in ref.bodies.items():
        np.testing.assert_allclose(geom.bodies[k].com, body.com, rtol=0, atol=1e-12)
    np.testing.assert_allclose(geom.hardpoints["p3"], ref.hardpoints["p3"], rtol=0, atol=1e-12)


def _iso(v) -> list[float]:
    """A {0} vector as ISO 8855 (x = Z0, y = X0, z = Y0): the inverse of the file's permutation."""
    return [float(v[2]), float(v[0]), float(v[1])]


def _document_of(geom) -> dict:
    """The hardpoint document of a registry geometry: its own design-pose values, exactly."""
    keys = {
        "macpherson": ("lower_arm_pivot", "lower_ball_joint", "strut_top", "tie_rod_inner",
                       "tie_rod_outer", "steering_arm_root", "spindle_root"),
        "double_wishbone": ("lower_arm_pivot", "lower_ball_joint", "upper_arm_pivot",
                            "upper_ball_joint", "spring_top", "spring_lower", "tie_rod_inner",
                            "tie_rod_outer", "steering_arm_root", "spindle_root"),
    }[geom.kind]  # fmt: skip
    internal = {
        "lower_arm_pivot": "o1", "lower_ball_joint": "p1", "strut_top": "o2",
        "upper_arm_pivot": "o2", "upper_ball_joint": "p2", "spring_top": "o3",
        "spring_lower": "p7", "tie_rod_inner": "p5", "tie_rod_outer": "p4",
        "steering_arm_root": "p3", "spindle_root": "p6",
    }  # fmt: skip
    fe = geom.forces
    doc = {
        "kind": geom.kind,
        "hardpoints": {k: _iso(geom.hardpoints[internal[k]]) for k in keys},
        "axes": {"lower_arm_hinge": _iso(geom.axes["lower_arm"]), "rack": _iso(geom.rack_axis)},
        "wheel": {
            "contact_point": _iso(geom.hardpoints["p8"]),
            "radius": geom.wheel_radius,
            "travel_reference": _iso(geom.p8_reference),
        },
        "spring": {
            "stiffness": fe.ks,
            "damping": fe.cs,
            "free_length": fe.l0,
            "dead_length": fe.l7,
        },
        "tyre": {"stiffness": fe.kt, "damping": fe.ct, "preload_mass": fe.tyre_preload_mass},
        "vehicle": {"gravity": fe.g},
        "bodies": {
            n: {
                "mass": b.mass,
                "com": _iso(b.com),
                "inertia": [b.inertia[2][2], b.inertia[0][0], b.inertia[1][1]],
            }
            for n, b in geom.bodies.items()
        },
    }
    if geom.kind == "double_wishbone":
        r1 = np.array(geom.upper_arm_frame)
        doc["axes"]["upper_arm_hinge"] = _iso(r1[:, 2])
        doc["axes"]["upper_arm_reference"] = _iso(r1[:, 0])
    return doc


@pytest.mark.parametrize("name", MODELS)
def test_registry_geometry_as_a_document_rebuilds_it_exactly(name):
    """A registry geometry's own values, read as a document, rebuild it bit for bit.

    The registry model's design-pose points, directions, bodies and forces, written
    as a hardpoint document (ISO, exact), give every hardpoint, joint axis, the
    upper-arm frame and every body of the registry model with exact equality: both
    derive their joints in the one assembly (pinsusp.corner.assembly).
    """
    ref = pinsusp.load(name).geometry
    geom, _ = geometry_from_document(_document_of(ref))
    assert geom.hardpoints == ref.hardpoints
    assert geom.axes == ref.axes
    assert geom.upper_arm_frame == ref.upper_arm_frame
    assert geom.rack_axis == ref.rack_axis and geom.wheel_axis == ref.wheel_axis
    for n, body in ref.bodies.items():
        assert geom.bodies[n].com == body.com and geom.bodies[n].inertia == body.inertia
    assert geom.forces == ref.forces and geom.p8_reference == ref.p8_reference


@pytest.mark.parametrize("name", MODELS)
def test_json_file_equals_toml_file(tmp_path, name):
    """The same document as JSON builds the same URDF as the TOML file."""
    path = _write(tmp_path, _doc(name), f"{name}.json")
    assert load_hardpoint_file(path).urdf == pinsusp.load(name).urdf


@pytest.mark.parametrize("name", MODELS)
def test_any_origin(tmp_path, name):
    """Translating every position of the file leaves the kinematics unchanged (atol 1e-12)."""
    doc = _doc(name)
    del doc["report_model"]
    shift = np.array([1.25, -0.5, 0.3])

    def move(v):
        return (np.array(v) + shift).tolist()

    for k, v in doc["hardpoints"].items():
        doc["hardpoints"][k] = move(v)
    for k in ("contact_point", "travel_reference"):
        doc["wheel"][k] = move(doc["wheel"][k])
    for body in doc["bodies"].values():
        body["com"] = move(body["com"])
    mine = load_hardpoint_file(_write(tmp_path, doc))
    ref = pinsusp.load(name)
    assert mine.params is None
    d_ref, d_mine = pinsusp.create_data(ref), pinsusp.create_data(mine)
    q_ref = kinematics.solve(ref, d_ref, 0.02, -0.03)
    q_mine = kinematics.solve(mine, d_mine, 0.02, -0.03)
    np.testing.assert_allclose(q_mine, q_ref, rtol=0, atol=1e-12)
    for k, v in kinematics.hardpoints(ref, d_ref, q_ref).items():
        np.testing.assert_allclose(
            kinematics.hardpoints(mine, d_mine, q_mine)[k], v, rtol=0, atol=1e-12
        )


def test_load_and_info_accept_a_path(cli):
    """``pinsusp.load(path)`` and ``pinsusp info FILE --json`` accept a hardpoint file."""
    path = ROOT / "models" / "double_wishbone.toml"
    assert pinsusp.load(str(path)).kind == "double_wishbone"
    out = cli("info", path, "--json")
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info["kind"] == "double_wishbone"
    assert info["source"] == str(path)
    assert info["mobility"] == 2 and info["jacobian_rank"] == info["constraint_rows"]


def _del(section, key):
    def f(doc):
        del doc[section][key]

    return f


def _set(path, value):
    def f(doc):
        node = doc
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value

    return f


def _mirror(doc):
    doc.pop("report_model")
    for k, v in doc["hardpoints"].items():
        doc["hardpoints"][k] = [v[0], -v[1], v[2]]
    w = doc["wheel"]["contact_point"]
    doc["wheel"]["contact_point"] = [w[0], -w[1], w[2]]


def _hinge_through_p1(doc):
    doc.pop("report_model")
    doc["axes"]["lower_arm_hinge"] = doc["hardpoints"]["lower_ball_joint"]


#: (mutation, words the one-line message must contain)
BAD = {
    "missing key": (_del("hardpoints", "strut_top"), ["hardpoints.strut_top", "missing"]),
    "missing table": (_del("bodies", "wheel"), ["bodies.wheel", "missing"]),
    "unknown key": (_set(["wheel", "radus"], 0.3), ["wheel.radus", "unknown key"]),
    "nan": (
        _set(["hardpoints", "lower_ball_joint"], [0.0, float("nan"), 0.1]),
        ["hardpoints.lower_ball_joint[1]", "finite"],
    ),
    "inf": (_set(["spring", "stiffness"], float("inf")), ["spring.stiffness", "finite"]),
    "not a number": (_set(["wheel", "radius"], "0.35"), ["wheel.radius", "number"]),
    "short vector": (_set(["axes", "rack"], [1.0, 0.0]), ["axes.rack", "3 numbers"]),
    "zero direction": (_set(["axes", "rack"], [0.0, 0.0, 0.0]), ["axes.rack", "non-zero"]),
    "negative stiffness": (_set(["tyre", "stiffness"], -1.0), ["tyre.stiffness", "positive"]),
    "negative mass": (_set(["bodies", "knuckle", "mass"], -2.0), ["bodies.knuckle.mass"]),
    "bad inertia": (
        _set(["bodies", "tie_rod", "inertia"], [0.1, 0.1, 0.5]),
        ["bodies.tie_rod.inertia", "triangle"],
    ),
    "coincident": (
        _set(["hardpoints", "tie_rod_inner"], [0.0, 0.30740566, 0.0958424]),
        ["hardpoints.lower_ball_joint", "hardpoints.tie_rod_inner", "coincides"],
    ),
    "both wheel points": (_set(["wheel", "centre"], [0.0, 0.4, 0.0]), ["wheel", "exactly one"]),
    "right-hand corner": (_mirror, ["left-hand corner"]),
    "dead length": (_set(["spring", "dead_length"], 0.6), ["spring.dead_length", "shorter"]),
    "vertical tie rod": (
        _set(["hardpoints", "tie_rod_inner"], [-0.10509604907653544, 0.27070906532813, -0.2]),
        ["hardpoints.tie_rod_outer", "vertical", "singular"],
    ),
    "bad kind": (_set(["kind"], "trailing_arm"), ["kind", "trailing_arm"]),
    "report mismatch": (
        _set(["hardpoints", "strut_top"], [0.011, 0.136, 0.498]),
        ["report_model", "hardpoints.strut_top"],
    ),
    "cannot assemble": (_hinge_through_p1, ["cannot assemble", "axes.lower_arm_hinge"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_invalid_files_give_one_line_errors_naming_the_key(tmp_path, case):
    """Each malformed MPS file raises ModelFileError: one line, naming the file and the key."""
    mutate, words = BAD[case]
    doc = copy.deepcopy(_doc("macpherson"))
    mutate(doc)
    path = _write(tmp_path, doc)
    with pytest.raises(ModelFileError) as err:
        load_hardpoint_file(path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(str(path))
    for w in words:
        assert w in msg, msg


def test_dwb_specific_validation(tmp_path):
    """DWB-only refusals, one line naming the key.

    A missing upper-arm hinge, a lateral spring leg, a psi reference along the
    hinge and a dead length longer than the spring leg.
    """
    doc = _doc("double_wishbone")
    del doc["axes"]["upper_arm_hinge"]
    with pytest.raises(ModelFileError, match=r"axes\.upper_arm_hinge: missing"):
        load_hardpoint_file(_write(tmp_path, doc))
    doc = _doc("double_wishbone")
    del doc["report_model"]
    doc["hardpoints"]["spring_top"] = [0.0, 0.6, 0.07395213650654285]
    with pytest.raises(ModelFileError, match=r"hardpoints\.spring_top: .*lateral"):
        load_hardpoint_file(_write(tmp_path, doc))
    doc = _doc("double_wishbone")
    doc["axes"]["upper_arm_reference"] = doc["axes"]["upper_arm_hinge"]
    with pytest.raises(ModelFileError, match=r"axes\.upper_arm_reference: is parallel"):
        load_hardpoint_file(_write(tmp_path, doc))
    doc = _doc("double_wishbone")
    doc["spring"]["dead_length"] = 0.5
    with pytest.raises(ModelFileError, match=r"spring\.dead_length: .*shorter than the spring leg"):
        load_hardpoint_file(_write(tmp_path, doc))


def test_unreadable_and_malformed_files(tmp_path):
    """A missing file and invalid TOML give one-line ModelFileErrors naming the file."""
    with pytest.raises(ModelFileError, match="cannot read"):
        load_hardpoint_file(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "macpherson"\n[hardpoints\n', encoding="utf-8")
    with pytest.raises(ModelFileError, match="not valid TOML") as err:
        load_hardpoint_file(bad)
    assert "\n" not in str(err.value)


def test_cli_exit_code_for_a_bad_file(cli, tmp_path):
    """``pinsusp info BAD.toml`` exits 2 with one stderr line naming the key."""
    text = (ROOT / "models" / "macpherson.toml").read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("radius = 0.35", "radius = nan"), encoding="utf-8")
    out = cli("info", bad)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "wheel.radius" in lines[0], out.stderr


def test_static_camber_and_toe_set_the_spin_axis():
    """static_camber_deg / static_toe_deg give the design spin axis by plain trigonometry."""
    doc = _doc("macpherson")
    del doc["report_model"]
    doc["wheel"]["static_camber_deg"] = -1.5
    doc["wheel"]["static_toe_deg"] = 0.25
    geom, _ = geometry_from_document(doc)
    a0 = np.array(geom.wheel_axis)  # {0}: X0 lateral, Y0 up, Z0 forward
    cam, toe = np.radians(-1.5), np.radians(0.25)
    np.testing.assert_allclose(np.arcsin(-a0[1]), cam, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.arctan2(a0[2], a0[0]), toe, rtol=0, atol=1e-15)
    # the contact point stays where the file says; the wheel centre is R above it in the plane
    wc, p8 = np.array(geom.hardpoints["wheel_centre"]), np.array(geom.hardpoints["p8"])
    np.testing.assert_allclose(np.linalg.norm(wc - p8), geom.wheel_radius, rtol=1e-15, atol=0)
    np.testing.assert_allclose((wc - p8) @ a0, 0.0, rtol=0, atol=1e-15)


def test_tilted_hinge_report_coordinates_round_trip(tmp_path):
    """Report coordinates round-trip for a DWB whose lower-arm hinge is tilted 5 degrees.

    pin_q(report_q(q)) == q (atol 1e-12) with the hinge off Z0 (anti-dive geometry).
    """
    from pinsusp.model import coordinates, kinematics

    doc = _doc("double_wishbone")
    del doc["report_model"]
    a = np.radians(5.0)
    doc["axes"]["lower_arm_hinge"] = [float(np.cos(a)), 0.0, float(np.sin(a))]
    susp = load_hardpoint_file(_write(tmp_path, doc))
    data = pinsusp.create_data(susp)
    for s, y in ((0.0, 0.0), (0.02, -0.03), (-0.01, 0.04)):
        q = kinematics.solve(susp, data, s, y)
        rq = coordinates.report_q(susp, data, q)
        np.testing.assert_allclose(coordinates.pin_q(susp, rq, q), q, rtol=0, atol=1e-12)
