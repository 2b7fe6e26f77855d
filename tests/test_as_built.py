"""Tolerance studies as built: rigid parts re-assembled (pinsusp.corner.reassembly).

The hand calculations below are first-order kinematics of the shipped corners, written
from their hardpoints here (numpy only); each test states what it neglects and bounds it.
"""

from __future__ import annotations

import ast
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from pinsusp.cli import main
from pinsusp.corner.bushing_file import BUSHING_HARDPOINTS
from pinsusp.corner.geometry import BODY_NAMES
from pinsusp.corner.hardpoint_reader import HARDPOINT_KEYS
from pinsusp.corner.reassembly import as_built_document, reassemble
from pinsusp.corner.topologies import JOINT_TYPES, TOPOLOGIES, topology
from pinsusp.errors import InputError, ModelFileError
from pinsusp.study.coords import linkage_coordinates, model_document, resolve
from pinsusp.study.evaluate import CornerEvaluator, KCSettings
from pinsusp.study.runner import run_samples
from pinsusp.study.tolerance import StudySpec, prepare

ROOT = Path(__file__).resolve().parents[1]
MODELS = ["macpherson", "double_wishbone"]
FILES = [*MODELS, str(ROOT / "models" / "macpherson_bushed.toml"),
         str(ROOT / "models" / "double_wishbone_bushed.toml")]  # fmt: skip
FAST = KCSettings(travel=(-0.03, 0.03), rack=(-0.02, 0.02), steps=9)


def _doc(model: str) -> dict:
    return model_document(model)[0]


def _p(doc: dict, name: str) -> np.ndarray:
    return np.array(doc["hardpoints"][name], dtype=float)


def _random_offsets(doc: dict, tol: float, seed: int) -> dict:
    """±tol uniform on every linkage coordinate, as a study's `all` (name -> ISO vector)."""
    rng = np.random.default_rng(seed)
    out: dict = {}
    for c in linkage_coordinates(doc):
        out.setdefault(c.path[-1], np.zeros(3))[c.index] = rng.uniform(-tol, tol)
    return out


# --- the descriptions -------------------------------------------------------------------


@pytest.mark.parametrize("kind", MODELS)
def test_description_covers_every_file_key(kind):
    """Every hardpoint key a file of the kind may give is described, with its owner.

    The owner is one of the parts; every joint joins two described parts with a known type
    and a described point; every part's bodies are the kind's bodies, each in one part.
    """
    t = topology(kind)
    parts = {p.name for p in t.parts}
    names = {h.name for h in t.hardpoints}
    keys = set(HARDPOINT_KEYS[kind]) | set(BUSHING_HARDPOINTS[kind])
    keys |= {"wheel.centre", "wheel.contact_point", "wheel.travel_reference"}
    assert names == keys
    assert all(h.owner in parts for h in t.hardpoints)
    for j in t.joints:
        assert j.type in JOINT_TYPES and set(j.parts) <= parts and j.point in names
        assert (j.axis is None) == (j.type == "ball")
    bodies = [b for p in t.parts for b in p.bodies]
    assert sorted(bodies) == sorted(BODY_NAMES[kind])
    assert t.wheel_carrier in parts and t.toe_link[0] in parts


def test_unknown_topology_is_one_line():
    """An unknown kind is an InputError of one line naming it and the described ones."""
    with pytest.raises(InputError, match=r"unknown topology 'multilink'; described: mac") as e:
        topology("multilink")
    assert "\n" not in str(e.value)


def test_reassembly_never_branches_on_a_topology_name():
    """pinsusp/corner/reassembly.py holds no string constant naming a topology."""
    tree = ast.parse((ROOT / "pinsusp" / "corner" / "reassembly.py").read_text(encoding="utf-8"))
    consts = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)}
    assert not consts & set(TOPOLOGIES)


# --- the re-assembly --------------------------------------------------------------------


@pytest.mark.parametrize("model", FILES)
def test_zero_offsets_reproduce_the_nominal_design(model):
    """No offsets: no step is taken, and the document is the file's.

    Its hardpoints, wheel point, static camber and toe and bodies are the file's to 1e-12
    (m, deg; they are in fact equal); the variant's K&C at the design pose equals the
    design-intent variant's to 1e-12.
    """
    doc, where = model_document(model)
    new, ab = as_built_document(doc, {})
    assert ab.iterations == 0 and ab.residual == 0.0
    for k, v in doc["hardpoints"].items():
        assert np.max(np.abs(np.subtract(new["hardpoints"][k], v))) <= 1e-12, k
    for k in ("contact_point", "centre", "travel_reference"):
        if k in doc["wheel"]:
            assert np.max(np.abs(np.subtract(new["wheel"][k], doc["wheel"][k]))) <= 1e-12
    for k in ("static_camber_deg", "static_toe_deg"):
        assert abs(new["wheel"].get(k, 0.0) - doc["wheel"].get(k, 0.0)) <= 1e-12
    assert new["bodies"] == doc["bodies"]
    settings = KCSettings(travel=(-0.01, 0.01), rack=(-0.01, 0.01), steps=5, start="design")
    coords = tuple(resolve(doc, "tie_rod_inner.z"))
    a = CornerEvaluator(doc, coords, settings, where, convention="as-built")(np.zeros(1))
    b = CornerEvaluator(doc, coords, settings, where)(np.zeros(1))
    for k, v in b.items():
        assert np.max(np.abs(np.asarray(a[k]) - np.asarray(v))) <= 1e-12, k


def _knuckle_points(doc, kind) -> list[str]:
    t = topology(kind)
    carried = {j.point for j in t.joints if t.wheel_carrier in j.parts and j.type == "ball"}
    own = {h.name for h in t.hardpoints if h.owner == t.wheel_carrier}
    own &= set(doc["hardpoints"])
    return sorted(carried | own)


@pytest.mark.parametrize(("model", "seed"), list(itertools.product(FILES, (1, 2))))
def test_reassembled_parts_are_rigid_and_joined(model, seed):
    """±0.5 mm on every linkage coordinate: the parts stay rigid and joined, to 1e-12 m.

    Offsets uniform, seeded.  The solver's conditions hold to 1e-12, and, checked here from
    the written points alone (not from the solver's poses):

    - the knuckle is rigid: the pairwise distances of its points (its joint points and
      those it owns, the wheel centre) and their products with the wheel axis are those of
      its nominal copies (its own points offset, its partners' nominal), to 1e-12 m;
    - each arm turns about its hinge: its ball joint's distance from the pivot and its
      projection on the hinge axis are those of its copies;
    - the tie rod keeps its length; the contact point keeps its height; the strut top (MPS)
      lies on the knuckle's strut line at the nominal copy's distance;
    - the written document builds and assembles (the variant machinery's check).
    """
    doc, where = model_document(model)
    kind = doc["kind"]
    t = topology(kind)
    off = _random_offsets(doc, 5e-4, seed)
    new, ab = as_built_document(doc, off)
    assert ab.residual < 1e-12
    hp = {k: np.array(v, float) for k, v in new["hardpoints"].items()}
    hp["wheel.centre"] = ab.points["wheel.centre"]

    def copy(part, name):
        nominal = ab.wheel.centre if name == "wheel.centre" else _p(doc, name)
        return nominal + (off.get(name, 0.0) if t.owner(name) == part else 0.0)

    pts = [*_knuckle_points(doc, kind), "wheel.centre"]
    for a, b in itertools.combinations(pts, 2):
        got = np.linalg.norm(hp[a] - hp[b])
        want = np.linalg.norm(copy("knuckle", a) - copy("knuckle", b))
        assert abs(got - want) <= 1e-12, (a, b)
        along = ab.wheel.axis @ (copy("knuckle", a) - copy("knuckle", b))
        assert abs(ab.wheel_axis @ (hp[a] - hp[b]) - along) <= 1e-12
    for j in t.joints:
        if j.type != "hinge":
            continue
        arm = j.parts[1]
        axis = np.array(doc["axes"][j.axis.key], float)
        axis /= np.linalg.norm(axis)
        for other in (k.point for k in t.joints if arm in k.parts and k is not j):
            d_got, d_want = hp[other] - hp[j.point], copy(arm, other) - copy(arm, j.point)
            assert abs(np.linalg.norm(d_got) - np.linalg.norm(d_want)) <= 1e-12
            assert abs(axis @ d_got - axis @ d_want) <= 1e-12
    rod = np.linalg.norm(hp["tie_rod_outer"] - hp["tie_rod_inner"])
    assert abs(rod - np.linalg.norm(_p(doc, "tie_rod_outer") - _p(doc, "tie_rod_inner"))) <= 1e-12
    assert abs(ab.points["wheel.contact_point"][2] - ab.wheel.contact[2]) <= 1e-12
    if "strut_top" in hp:
        line = hp["strut_top"] - hp["lower_ball_joint"]
        u0 = _p(doc, "strut_top") - _p(doc, "lower_ball_joint")
        for name in pts:  # every knuckle point keeps its distance from the strut line
            d = hp[name] - hp["lower_ball_joint"]
            d0 = copy("knuckle", name) - _p(doc, "lower_ball_joint")
            got = np.linalg.norm(np.cross(d, line)) / np.linalg.norm(line)
            want = np.linalg.norm(np.cross(d0, u0)) / np.linalg.norm(u0)
            assert abs(got - want) <= 1e-12, name
    from pinsusp.model.variant import variant_from_document

    variant_from_document(CornerEvaluator(doc, (), FAST, where).builder(), new, where=where)


def test_strut_top_lateral_offset_tilts_the_knuckle_about_the_lower_ball_joint():
    """MPS, strut top moved laterally by δ = ±0.5 mm: camber changes by u_z δ / L.

    Hand calculation: with the lower ball joint p1 held, the knuckle's copy of the strut
    top must follow the offset's share perpendicular to the strut (the rest slides along
    it), so the knuckle turns about p1 by ω = u × δ / L (u the unit strut axis p1 -> o2,
    L = |o2 - p1| = 436.4 mm); camber, the spin axis's tilt about x, changes by
    -ω_x = u_z δ / L (the issue's δ / L times u_z = 0.919, the strut's share in the lateral
    plane: 0.0604 deg for 0.5 mm).  Neglected, to first order:

    - the lower arm's own motion: holding the travel coordinate (the contact point's
      height), the tilt lifts the contact point by (ω × (c8 - p1))_z, so p1 moves on its
      arm's circle (tangent e_hinge × (p1 - o1)) by d1 with d1_z equal and opposite; d1's
      share perpendicular to the strut tilts the knuckle by |d1_⊥| / L more;
    - the steer the tie rod imposes: ω moves the steering arm, the tie rod keeps its
      length, so the knuckle turns by φ about the strut axis, which tilts the spin axis
      about x by φ u_x;

    and (δ / L)^2 for the second order.  The tolerance is the sum of the three (5.9e-5 rad,
    5.6 % of the change); the camber change measured is 5.3-5.5 % below u_z δ / L.
    """
    doc = _doc("macpherson")
    o1, p1, o2 = (_p(doc, k) for k in ("lower_arm_pivot", "lower_ball_joint", "strut_top"))
    p4, p5 = _p(doc, "tie_rod_outer"), _p(doc, "tie_rod_inner")
    hinge = np.array(doc["axes"]["lower_arm_hinge"], float)
    hinge /= np.linalg.norm(hinge)
    length = np.linalg.norm(o2 - p1)
    u = (o2 - p1) / length
    base = reassemble(doc, {})
    c8 = base.points["wheel.contact_point"]
    for d in (5e-4, -5e-4):
        delta = np.array([0.0, d, 0.0])
        got = reassemble(doc, {"strut_top": delta}).camber - base.camber
        hand = u[2] * d / length
        w = np.cross(u, delta) / length
        tangent = np.cross(hinge, p1 - o1)
        d1 = -np.cross(w, c8 - p1)[2] / tangent[2] * tangent
        arm = np.linalg.norm(d1 - (d1 @ u) * u) / length
        n = (p4 - p5) / np.linalg.norm(p4 - p5)
        phi = -(n @ (np.cross(w, p4 - p1) + d1)) / (n @ np.cross(u, p4 - p1))
        tol = arm + abs(phi * u[0]) + (d / length) ** 2
        assert abs(got - hand) <= tol, (got, hand, tol)
        assert math.copysign(1.0, got) == math.copysign(1.0, d)  # outboard top: camber +
        assert 0.9 < got / hand < 1.0  # and the neglected terms are not nothing


@pytest.mark.parametrize("model", MODELS)
def test_knuckle_point_offset_steers_the_wheel(model):
    """tie_rod_outer moved by ±1 mm in the knuckle: toe changes by -u_z (n · δ) / lever.

    The knuckle carries the point and the wheel: the tie rod (unit direction n, inner end
    fixed on the held rack) keeps its length, so the knuckle turns about its kingpin axis u
    (p1 -> strut top, MPS; p1 -> upper ball joint, DWB) by φ = -(n · δ) / (n · (u × (p4 - p1))),
    the steering-arm lever (106.8 mm MPS, 90.8 mm DWB); the spin axis, lateral, turns about
    z by φ u_z, so Δtoe = -φ u_z: moving the point outboard (+y) toes the wheel out on both
    corners (their steering arms point rearward).  Along x the MPS tie rod is nearly lateral,
    so a fore-aft offset slides along the steering arm and hardly steers (0.004 deg per mm);
    the DWB tie rod is oblique and a fore-aft offset steers by 0.35 deg per mm.  The change
    is taken as the half difference of ±1 mm (no second-order terms); neglected: the lower
    arm's motion that holds the contact height as the steer moves the contact point, and its
    knock-on through the kingpin; measured deviation <= 0.37 %, tolerance 2 %.
    """
    doc = _doc(model)
    top = "strut_top" if "strut_top" in doc["hardpoints"] else "upper_ball_joint"
    p1, p4, p5 = (_p(doc, k) for k in ("lower_ball_joint", "tie_rod_outer", "tie_rod_inner"))
    u = (_p(doc, top) - p1) / np.linalg.norm(_p(doc, top) - p1)
    n = (p4 - p5) / np.linalg.norm(p4 - p5)
    lever = n @ np.cross(u, p4 - p1)
    for ax in (0, 1):
        delta = np.zeros(3)
        delta[ax] = 1e-3
        plus = reassemble(doc, {"tie_rod_outer": delta}).toe
        minus = reassemble(doc, {"tie_rod_outer": -delta}).toe
        got = 0.5 * (plus - minus)
        hand = u[2] * (n @ delta) / lever
        assert abs(got - hand) <= 0.02 * abs(hand), (ax, got, hand)
    assert reassemble(doc, {"tie_rod_outer": [0.0, 1e-3, 0.0]}).toe < reassemble(doc, {}).toe


@pytest.mark.parametrize("model", FILES)
def test_realign_toe_restores_the_static_toe(model):
    """With --realign-toe the tie-rod length is solved so that static toe is the file's.

    The written static toe and (ideal joints) the variant's toe at its design pose equal the
    nominal within 1e-9 rad (the solve converges to 1e-13); the tie rod's length did change,
    and camber still scatters.  A bushed file's K&C at the design pose includes the bushings'
    deflections under the static loads (0.37 deg of toe on macpherson_bushed, whatever the
    convention), so there only the written static toe (of its ideal linkage) is checked.
    """
    doc, where = model_document(model)
    off = _random_offsets(doc, 5e-4, 3)
    new, ab = as_built_document(doc, off, realign_toe=True)
    _, plain = as_built_document(doc, off)
    toe0 = math.radians(doc["wheel"].get("static_toe_deg", 0.0))
    assert abs(math.radians(new["wheel"]["static_toe_deg"]) - toe0) <= 1e-9
    assert abs(plain.toe - toe0) > 1e-4 and abs(ab.toe_link_change) > 1e-5
    assert abs(ab.camber - math.radians(doc["wheel"].get("static_camber_deg", 0.0))) > 1e-5
    if "bushings" in doc:
        return
    names = [c.name for c in linkage_coordinates(doc)]
    coords = tuple(c for n in names for c in resolve(doc, n))
    x = np.array([off[c.path[-1]][c.index] for c in coords])
    settings = KCSettings(travel=(-0.01, 0.01), rack=(-0.01, 0.01), steps=5, start="design")
    ev = CornerEvaluator(doc, coords, settings, where, convention="as-built", realign_toe=True)
    assert abs(ev(x)["start.toe"] - toe0) <= 1e-9


def test_offsets_too_large_fail_in_one_line():
    """A 0.5 m strut-top offset cannot be re-assembled: a ModelFileError of one line."""
    with pytest.raises(ModelFileError, match="does not re-assemble") as e:
        reassemble(_doc("macpherson"), {"strut_top": [0.0, 0.5, 0.0]})
    assert "\n" not in str(e.value)


def test_unknown_hardpoint_offset_is_refused():
    """An offset on a name the description does not have is an InputError naming it."""
    with pytest.raises(InputError, match="'upper_ball_joint' is no hardpoint"):
        reassemble(_doc("macpherson"), {"upper_ball_joint": [0.0, 1e-3, 0.0]})


# --- studies ----------------------------------------------------------------------------


def _camber_study(tmp_path, capsys, *options) -> tuple[dict, np.ndarray, np.ndarray]:
    out = tmp_path / ("study" + "".join(options))
    args = ["study", "macpherson", "--samples", "64", "--tolerance", "strut_top.y=±0.5mm",
            "--serial", "--json", "--no-plots", "--outputs", "start.camber", "--out", str(out),
            *options]  # fmt: skip
    assert main(args) == 0
    res = json.loads(capsys.readouterr().out)
    table = pq.read_table(out / "samples.parquet")
    return res, table.column("in.strut_top.y").to_numpy(), table.column("start.camber").to_numpy()


def test_strut_top_study_shows_the_camber_scatter(tmp_path, capsys):
    """±0.5 mm uniform on strut_top.y, 64 samples, static equilibrium (the study's default).

    The offsets are uniform: their std is 0.5 mm / sqrt(3) = 0.289 mm within 4 standard
    errors of a 64-sample std (the relative standard error of a uniform sample's std is
    sqrt((9/5 - 1) / (4 n)) = 5.6 %).  As built, camber scatters as the hand calculation of
    the re-assembly says: std(camber) / std(offset) equals u_z / L within the re-assembly
    test's relative tolerance (5.6 %) plus the ride-height share, which design intent
    measures alone (its std(camber) / std(offset), about 5 % of the as-built one): the
    equilibrium's ride height moves with the spring length the offset changes, in both
    conventions.  Design intent's camber scatter is below 10 % of the as-built one.
    """
    built, x, cam = _camber_study(tmp_path, capsys)
    intent, x2, cam2 = _camber_study(tmp_path, capsys, "--convention", "design-intent")
    assert built["convention"] == "as-built" and intent["convention"] == "design-intent"
    assert np.array_equal(x, x2)
    assert abs(np.std(x, ddof=1) / (5e-4 / math.sqrt(3)) - 1.0) <= 4 * 0.056
    doc = _doc("macpherson")
    o2, p1 = _p(doc, "strut_top"), _p(doc, "lower_ball_joint")
    length = np.linalg.norm(o2 - p1)
    hand = (o2 - p1)[2] / length / length
    s_built = built["statistics"]["start.camber"]["std"] / np.std(x, ddof=1)
    s_intent = intent["statistics"]["start.camber"]["std"] / np.std(x, ddof=1)
    assert abs(s_built - hand) <= 0.056 * hand + s_intent, (s_built, hand, s_intent)
    assert s_intent < 0.1 * s_built
    assert abs(np.std(cam, ddof=1) - built["statistics"]["start.camber"]["std"]) <= 1e-15
    assert np.std(cam2, ddof=1) < 0.1 * np.std(cam, ddof=1)


@pytest.mark.parametrize("model", FILES[1:])
def test_as_built_study_runs_on_every_shipped_file(model, tmp_path):
    """DWB (two hinges, two ball joints) and the bushed files: as-built studies run.

    A ±0.5 mm study on `all` succeeds in every sample, as built (the default) and with the
    toe re-aligned.
    """
    for realign in (False, True):
        spec = StudySpec(model=model, tolerances=[("all", "±0.5mm")], samples=3, settings=FAST,
                         realign_toe=realign)  # fmt: skip
        ev, _, _, x = prepare(spec)
        assert ev.convention == "as-built"
        run = run_samples(ev, x, tmp_path / str(realign), scheduler="serial", progress=False)
        assert set(run.table.column("status").to_pylist()) == {"ok"}


@pytest.mark.slow
def test_as_built_study_is_reproducible_and_independent_of_workers(tmp_path):
    """The same seed gives the same as-built table serially (twice) and on 2 workers.

    A LocalCluster of 2 workers gives the serial table bit for bit (same machine, same code:
    each row depends on its inputs only).
    """
    spec = StudySpec(model="macpherson", tolerances=[("all", "±0.5mm")], samples=40,
                     chunk_size=10, settings=FAST, seed=5, realign_toe=True)  # fmt: skip
    ev, _, _, x = prepare(spec)
    a = run_samples(ev, x, tmp_path / "a", chunk_size=10, scheduler="serial", progress=False)
    b = run_samples(ev, x, tmp_path / "b", chunk_size=10, scheduler="serial", progress=False)
    c = run_samples(ev, x, tmp_path / "c", chunk_size=10, workers=2, progress=False)
    assert c.timings["workers"] == 2
    assert a.table.equals(b.table) and a.table.equals(c.table)
    assert np.std(a.table.column("start.camber").to_numpy()) > 1e-4


def test_conventions_are_checked(tmp_path, capsys):
    """--realign-toe without as built, and an unknown study-file convention: exit 2, one line."""
    assert main(["study", "macpherson", "--tolerance", "all=±0.5mm", "--convention",
                 "design-intent", "--realign-toe", "--out", str(tmp_path / "a")]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert "--realign-toe needs --convention as-built" in err and "\n" not in err
    f = tmp_path / "s.toml"
    f.write_text('model = "macpherson"\nconvention = "built"\n[tolerances]\nall = "±0.5mm"\n')
    assert main(["study", str(f), "--out", str(tmp_path / "b")]) == 2
    assert "unknown convention 'built'" in capsys.readouterr().err


def test_sensitivity_and_optimise_name_their_convention(tmp_path, capsys):
    """Sensitivity and optimise default to design intent and say so; as built is named.

    As built, sensitivity's camber derivative to strut_top.y at the design pose is the
    re-assembly's (0.114 deg/mm, the hand calculation's 0.121 less the neglected terms),
    design intent's 0; optimise writes the re-assembled corner.
    """
    base = ["sensitivity", "macpherson", "--at", "design", "--metrics", "camber",
            "--coordinates", "strut_top.y", "--json"]  # fmt: skip
    assert main(base) == 0
    intent = json.loads(capsys.readouterr().out)
    assert intent["variants"] == "design-intent"
    assert main([*base, "--convention", "as-built"]) == 0
    built = json.loads(capsys.readouterr().out)
    assert built["variants"] == "as-built" and built["variant_convention"].startswith("as built")
    assert intent["derivatives"]["camber"]["strut_top.y"] == 0.0
    assert 0.105 < built["display_per_mm"]["camber"]["strut_top.y"] < 0.121
    out = tmp_path / "o.toml"
    assert main(["optimise", "macpherson", "--vary", "tie_rod_inner.z=-2:2mm", "--target",
                 "toe=0", "--convention", "as-built", "--max-evaluations", "5", "--travel",
                 "-0.02", "0.02", "--rack", "-0.01", "0.01", "--steps", "5", "--output",
                 str(out), "--json"]) == 0  # fmt: skip
    res = json.loads(capsys.readouterr().out)
    assert res["convention"] == "as-built"
    written, _ = model_document(str(out))
    nominal = _doc("macpherson")["hardpoints"]["tie_rod_outer"]
    assert written["hardpoints"]["tie_rod_outer"] != nominal


# --- an independent solve -----------------------------------------------------------------


def _rot(axis, angle) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.asarray(axis, float) * angle).as_matrix()


def _independent(doc: dict, off: dict) -> tuple[float, float, dict]:
    """Camber, toe and knuckle points of the corner as built, in reduced coordinates.

    Written for the test from the hardpoints alone (no topology description, no pinsusp
    solver): each arm turns by an angle about its hinge, whose pivot the chassis offset
    moved; the knuckle is a free rigid body (rotation vector, translation).  Equations: the
    ball joints (the arm's offset copy, the knuckle's nominal one), the strut top on the
    knuckle's strut line (MPS), the tie rod's nominal length (inner end on the held rack),
    the contact point's nominal height.  scipy's least_squares from the nominal pose.
    """
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation

    hp = {k: np.array(v, float) for k, v in doc["hardpoints"].items()}
    moved = {k: hp[k] + off.get(k, 0.0) for k in hp}
    wheel = doc["wheel"]
    cam0 = math.radians(wheel.get("static_camber_deg", 0.0))
    toe0 = math.radians(wheel.get("static_toe_deg", 0.0))
    a0 = np.array([math.sin(toe0) * math.cos(cam0), math.cos(toe0) * math.cos(cam0),
                   -math.sin(cam0)])  # fmt: skip
    radius = float(wheel["radius"])

    def up(a):
        v = np.array([0.0, 0.0, 1.0]) - a[2] * a
        return v / np.linalg.norm(v)

    contact0 = np.array(wheel["contact_point"], float)
    centre0 = contact0 + radius * up(a0)
    arms = [("lower_arm_pivot", "lower_arm_hinge", "lower_ball_joint")]
    if "upper_ball_joint" in hp:
        arms.append(("upper_arm_pivot", "upper_arm_hinge", "upper_ball_joint"))
    rod = np.linalg.norm(hp["tie_rod_outer"] - hp["tie_rod_inner"])

    def knuckle(x):
        r = Rotation.from_rotvec(x[-6:-3]).as_matrix()
        return lambda p: r @ p + x[-3:], r

    def f(x):
        k, r = knuckle(x)
        out = []
        for i, (pivot, hinge, ball) in enumerate(arms):
            e = np.array(doc["axes"][hinge], float)
            e /= np.linalg.norm(e)
            arm_ball = moved[pivot] + _rot(e, x[i]) @ (moved[ball] - hp[pivot])
            out.extend(k(hp[ball]) - arm_ball)
        if "strut_top" in hp:
            u = r @ (hp["strut_top"] - hp["lower_ball_joint"])
            d = moved["strut_top"] - k(hp["lower_ball_joint"])
            out.extend(np.cross(d, u / np.linalg.norm(u))[:2])
        p4 = k(hp["tie_rod_outer"] + off.get("tie_rod_outer", 0.0))
        out.append(np.linalg.norm(p4 - moved["tie_rod_inner"]) - rod)
        a = r @ a0
        out.append((k(centre0) - radius * up(a))[2] - contact0[2])
        return np.array(out)

    x = least_squares(f, np.zeros(len(arms) + 6), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    assert np.max(np.abs(f(x))) < 1e-13
    k, r = knuckle(x)
    a = r @ a0
    pts = {"tie_rod_outer": k(hp["tie_rod_outer"] + off.get("tie_rod_outer", 0.0)),
           "lower_ball_joint": k(hp["lower_ball_joint"]), "wheel.centre": k(centre0)}  # fmt: skip
    return -math.asin(a[2]), math.atan2(a[0], a[1]), pts


@pytest.mark.parametrize(("model", "seed"), list(itertools.product(MODELS, (4, 5, 6))))
def test_as_built_equals_an_independent_reduced_coordinate_solve(model, seed):
    """±1 mm on every linkage coordinate: camber, toe and knuckle points agree, to 1e-11.

    The independent solve (above) shares nothing with pinsusp.corner.reassembly but the
    ownership it models (ball joints in their arms, tie_rod_outer in the knuckle, the rest
    in the chassis or rack); both converge to residuals below 1e-13 m on lever arms of
    0.1-0.4 m, so camber and toe agree to about 1e-13 rad and the points to 1e-13 m
    (measured: 1.3e-13 at most); 1e-11 leaves two orders for the conditioning.
    """
    doc = _doc(model)
    off = _random_offsets(doc, 1e-3, seed)
    camber, toe, pts = _independent(doc, off)
    ab = reassemble(doc, off)
    assert abs(ab.camber - camber) <= 1e-11 and abs(ab.toe - toe) <= 1e-11
    for k, v in pts.items():
        assert np.max(np.abs(ab.points[k] - v)) <= 1e-11, k
    assert abs(camber - math.radians(doc["wheel"].get("static_camber_deg", 0.0))) > 1e-4
