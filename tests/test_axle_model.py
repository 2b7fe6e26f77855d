"""The axle model: both corners and one rack in one Pinocchio model (pinsusp.axle, docs/axle.md).

Tolerances: the axle and the single corner are solved by Newton to |r| < 1e-13 m
(``TOL``).  The left side's joint placements in the axle's URDF are the corner's
own numbers, so left-side differences are the two solves' termination errors
(measured <= 6e-14); the right side's are the mirrored points, each written with
12 significant digits (a rounding of up to 5e-13 m on a 0.5 m coordinate), measured
<= 3.2e-13 m on the wheel centre.  Hence 1e-12 (rad, m) for "equal".
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp.analysis.kc import metrics_at
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle
from pinsusp.errors import ModelFileError
from pinsusp.limits import MASSLESS_ARMATURE
from pinsusp.model import kinematics as kin
from pinsusp.model import suspension as su

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
AXLES = ("macpherson", "double_wishbone")
TOL = 1e-13  # Newton's residual tolerance for both solves (m)
EQUAL = 1e-12  # see the module docstring
TRAVEL = np.linspace(-0.05, 0.05, 11)


def _axle(kind: str, tmp_path: Path | None = None, rack_line: str | None = None):
    path = MODELS / f"{kind}_axle.toml"
    if rack_line is not None:
        text = path.read_text().replace('rack_line = "tie_rod_inner"', f'rack_line = "{rack_line}"')
        text = text.replace(f'corner = "{kind}.toml"', f'corner = "{MODELS / kind}.toml"')
        path = tmp_path / "axle.toml"
        path.write_text(text)
    return load_axle(path)


def _corner_with_rack(corner, direction_frame0):
    """The single corner with its rack axis replaced (the axle's rack line, {0})."""
    g = corner.geometry
    d = tuple(float(x) for x in direction_frame0)
    return su.build(replace(g, axes={**g.axes, "rack": d}, rack_axis=d), name="reference")


def _single(corner, s: float, y: float, centreline: float | None):
    """(camber, toe, wheel centre) of the single corner at (s, y); mirrored if ``centreline``."""
    data = su.create_data(corner)
    q = kin.solve(corner, data, s, y, tol=TOL)
    m = metrics_at(corner, data, q)
    pin.framesForwardKinematics(corner.model, data.pin, q)
    wc = data.pin.oMf[corner.model.getFrameId("wheel_centre")].translation.copy()
    if centreline is not None:
        wc[1] = 2.0 * centreline - wc[1]
    return m["camber"], m["toe"], wc


def _compare(axle, poses, references) -> float:
    """Largest difference of camber, toe, wheel centre between the axle's sides and references."""
    worst = 0.0
    for p, refs in zip(poses, references, strict=True):
        for side, (camber, toe, wc) in zip(p.sides, refs, strict=True):
            worst = max(
                worst,
                abs(side["camber"] - camber),
                abs(side["toe"] - toe),
                float(np.abs(side["wheel_centre"] - wc).max()),
            )
    return worst


@pytest.mark.parametrize("kind", AXLES)
def test_counts(kind):
    """One shared rack: nv = 2 nv(corner) - 1, loop rows = 2 x the corner's, mobility 3.

    And the model carries both corners' masses (the right wheel link included).  An
    anti-roll bar (the MPS axle's) adds 3 coordinates and 3 loop rows per side and its
    two drop links' masses (tests/test_axle_bar.py).
    """
    axle = _axle(kind)
    corner = axle.sides[0].corner
    extra = 0 if axle.bar is None else 6
    assert axle.model.nv == 2 * corner.model.nv - 1 + extra
    assert axle.n_constraints == 2 * corner.n_constraints + extra
    assert axle.mobility == 3 == axle.driven
    mass = sum(i.mass for i in axle.model.inertias)
    bar = 0.0 if axle.bar is None else 2 * axle.bar.drop_link_mass
    assert abs(mass - 2 * sum(i.mass for i in corner.model.inertias) - bar) < 1e-9


def test_no_rack_axle_has_mobility_two():
    """A corner without a rack makes an axle without steering: nv = 2 nv(corner), mobility 2."""
    axle = load_axle(MODELS / "semi_trailing_arm_axle.toml")
    corner = axle.sides[0].corner
    assert axle.rack_index is None
    assert axle.model.nv == 2 * corner.model.nv
    assert axle.mobility == 2 == axle.driven


def _references(axle, s, travel, sign):
    """Per point: the left = the corner at (s, y); the right = the mirror at (-s, sign y)."""
    rack0 = axle.iso_R_frame0.T @ axle.rack_direction
    left = axle.sides[0].corner
    ref = left if s == 0.0 else _corner_with_rack(left, rack0)
    return [
        (_single(ref, s, y, None), _single(ref, -s, sign * y, axle.centreline_y)) for y in travel
    ]


@pytest.mark.parametrize("kind", AXLES)
@pytest.mark.parametrize("s", [0.0, 0.01, -0.01])
@pytest.mark.parametrize("test,sign", [("parallel", 1.0), ("opposite", -1.0)])
def test_travel_equals_single_corners(kind, s, test, sign):
    """Parallel (y_R = y_L) and opposite (y_R = -y_L) travel over +-50 mm at rack travel s.

    The left side equals the single corner at (s, y) and the right side the mirror of
    the single corner at (-s, +-y) (rack travel s moves the rack to +y: inboard on the
    right), to 1e-12 (module docstring): camber equal, toe equal (toe-in positive on
    both sides), wheel centre y mirrored about the centreline.  At s != 0 the
    reference corner's rack axis is the axle's rack line (through the two tie-rod
    inner points: lateral, where the corner file's is tilted); at s = 0 the rack
    axis plays no part and the reference is the corner file itself.  The loops
    close to 1e-12 m at every point.
    """
    axle = _axle(kind)
    data = ak.create_data(axle)
    poses = ak.sweep(axle, data, [(s, y, sign * y) for y in TRAVEL], tol=TOL)
    assert _compare(axle, poses, _references(axle, s, TRAVEL, sign)) < EQUAL
    assert max(p.closure_residual for p in poses) < 1e-12


@pytest.mark.parametrize("s", [0.01, -0.01])
def test_left_axis_rack_line(tmp_path, s):
    """``rack_line = "left_axis"``: the rack slides along the left corner file's rack axis a.

    The left side then equals the unmodified corner at (s, y), and the right side the
    mirror of the corner whose rack axis is (-a_x, a_y, -a_z) (ISO) at -s, to 1e-12:
    the documented sign of s on the right.
    """
    axle = _axle("macpherson", tmp_path, "left_axis")
    data = ak.create_data(axle)
    travel = TRAVEL[::5]
    poses = ak.sweep(axle, data, [(s, y, y) for y in travel], tol=TOL)
    corner = axle.sides[0].corner
    a0 = np.array(corner.geometry.axes["rack"])  # {0}: (y, z, x) of ISO
    mirrored = _corner_with_rack(corner, (a0[0], -a0[1], -a0[2]))
    refs = [
        (_single(corner, s, y, None), _single(mirrored, -s, y, axle.centreline_y)) for y in travel
    ]
    assert _compare(axle, poses, refs) < EQUAL


@pytest.mark.parametrize("kind", AXLES)
def test_roll_centre_on_centreline_in_parallel_travel(kind):
    """A symmetric axle's roll centre lies on the centreline in parallel travel, to 1e-9 m.

    At every point of parallel travel (s = 0, +-50 mm); its height above the ground is finite.
    """
    axle = _axle(kind)
    poses = ak.sweep(axle, ak.create_data(axle), [(0.0, y, y) for y in TRAVEL], tol=TOL)
    for p in poses:
        assert abs(p.roll_centre.lateral) < 1e-9
        assert np.isfinite(p.roll_centre.height)


def _fd_instant_centre(corner, h: float):
    """The corner's front-view instant centre from two solved poses at y = -h, +h.

    The pole of the finite planar displacement of two knuckle points (the contact point
    p8 and the wheel centre, at one x) in the y-z plane: the meeting point of the
    perpendicular bisectors of their displacements; it tends to the instant centre at
    y = 0 as h^2 (a central difference).
    """
    data = su.create_data(corner)

    def points(y):
        q = kin.solve(corner, data, 0.0, y, tol=TOL)
        pin.framesForwardKinematics(corner.model, data.pin, q)
        return [
            data.pin.oMf[corner.model.getFrameId(n)].translation[1:].copy()
            for n in ("p8", "wheel_centre")
        ]

    (a1, b1), (a2, b2) = points(-h), points(h)
    mat = np.array([a2 - a1, b2 - b1])
    rhs = np.array([(a2 - a1) @ (a1 + a2) / 2, (b2 - b1) @ (b1 + b2) / 2])
    return np.linalg.solve(mat, rhs), points(0.0)[0]


@pytest.mark.parametrize("kind", AXLES)
def test_roll_centre_equals_two_dimensional_construction(kind):
    """At the design pose the roll centre equals the 2D construction from the single corner.

    The line from the contact point through the corner's front-view instant centre (by
    finite differences of two solved poses, h = 0.1 mm) meets the centreline at the
    axle's roll centre: the height to 1e-6 m (the central difference's h^2 error,
    measured 6.2e-8 m (MPS) and 4.7e-9 m (DWB), falls 100x per 10x smaller h).
    """
    axle = _axle(kind)
    (p,) = ak.sweep(axle, ak.create_data(axle), [(0.0, 0.0, 0.0)], tol=TOL)
    ic, c0 = _fd_instant_centre(axle.sides[0].corner, 1e-4)
    t = (axle.centreline_y - c0[0]) / (ic[0] - c0[0])
    height = t * (ic[1] - c0[1])
    assert abs(height - p.roll_centre.height) < 1e-6
    assert abs(p.roll_centre.lateral) < 1e-9


BAD = [
    ("corner = 'nowhere.toml'\ntrack = 1.5\n", "corner file 'nowhere.toml' not found"),
    (f"corner = '{MODELS}/macpherson.toml'\ncentreline_y = 0.5\n", "not inboard of the left"),
    (f"corner = '{MODELS}/macpherson.toml'\ntrack = 1.5\ncentreline_y = 0.1\n", "exactly one"),
    (f"corner = '{MODELS}/macpherson.toml'\ntrack = 1.5\nwheel_base = 2\n", "unknown key"),
    (f"corner = '{MODELS}/macpherson.toml'\ntrack = -1.5\n", "must be positive"),
    (
        f"corner = '{MODELS}/semi_trailing_arm.toml'\ntrack = 1.5\n[steering]\nrack_ratio = 0.05\n",
        "no rack",
    ),
]


@pytest.mark.parametrize("text,expected", BAD)
def test_bad_axle_file_is_one_line(tmp_path, text, expected):
    """A bad axle file is one ModelFileError line naming the file and the problem."""
    path = tmp_path / "bad_axle.toml"
    path.write_text(text)
    with pytest.raises(ModelFileError) as info:
        load_axle(path)
    msg = str(info.value)
    assert "\n" not in msg and expected in msg and str(path) in msg


@pytest.mark.parametrize("kind", AXLES)
def test_opposite_travel_roll_centre_is_mirrored(kind):
    """In opposite travel the poses at (y, -y) and (-y, y) are mirror images of each other.

    So the roll centre's height (above the line through the contact points) is equal
    and its lateral offset from the centreline opposite, to 1e-9 m.
    """
    axle = _axle(kind)
    poses = ak.sweep(axle, ak.create_data(axle), [(0.0, y, -y) for y in TRAVEL], tol=TOL)
    for p, m in zip(poses, poses[::-1], strict=True):
        assert abs(p.roll_centre.height - m.roll_centre.height) < 1e-9
        assert abs(p.roll_centre.lateral + m.roll_centre.lateral) < 1e-9


def _shifted(path: Path, dx: float) -> str:
    """A hardpoint file's text with every point (not direction, not inertia) moved dx along x."""
    out, section = [], ""
    for line in path.read_text().splitlines():
        if line.startswith("["):
            section = line.split("]")[0].strip("[")
        key = line.split("=")[0].strip()
        point = (
            section == "hardpoints"
            or (section == "wheel" and key in ("contact_point", "travel_reference"))
            or (section.startswith("bodies") and key == "com")
        )
        if point and "= [" in line:
            head, rest = line.split("= [", 1)
            x, tail = rest.split(",", 1)
            line = f"{head}= [{float(x) + dx!r},{tail}"
        out.append(line)
    return "\n".join(out) + "\n"


def test_right_file_in_the_same_frame(tmp_path):
    """``right = FILE``: the right corner as its own (left-hand) file, in the corner's ISO frame.

    The MPS file with every point moved 10 mm forward as the right corner: its camber and
    toe equal the mirrored axle's right side, its wheel centre is 10 mm further forward,
    to 1e-12 (rad, m), over parallel travel; the left side is unchanged.
    """
    (tmp_path / "right.toml").write_text(_shifted(MODELS / "macpherson.toml", 0.01))
    text = (MODELS / "macpherson_axle.toml").read_text()
    text = text.replace('corner = "macpherson.toml"', f'corner = "{MODELS}/macpherson.toml"')
    text = text.replace("[steering]", 'right = "right.toml"\n\n[steering]')
    (tmp_path / "axle.toml").write_text(text)
    shifted = load_axle(tmp_path / "axle.toml")
    base = _axle("macpherson")
    targets = [(0.0, y, y) for y in TRAVEL[::2]]
    moved = ak.sweep(shifted, ak.create_data(shifted), targets, tol=TOL)
    ref = ak.sweep(base, ak.create_data(base), targets, tol=TOL)
    assert shifted.centreline_y == base.centreline_y
    for p, r in zip(moved, ref, strict=True):
        for side, dx in ((0, 0.0), (1, 0.01)):
            a, b = p.sides[side], r.sides[side]
            assert abs(a["camber"] - b["camber"]) < EQUAL and abs(a["toe"] - b["toe"]) < EQUAL
            assert np.abs(a["wheel_centre"] - b["wheel_centre"] - [dx, 0, 0]).max() < EQUAL


def test_massless_tie_rods_get_the_armature_and_finite_dynamics(tmp_path):
    """An axle of a corner whose tie rod has no mass is well posed, as the corner is.

    Property: both tie rods' coordinates (and the shared rack's) carry
    ``limits.MASSLESS_ARMATURE`` (pinsusp.model.massless, as a corner's do), and
    Pinocchio's constraint dynamics at the design pose give finite accelerations
    (without the armature M is singular on those coordinates and they are NaN).
    """
    lines = (MODELS / "chrono_double_wishbone.toml").read_text().splitlines()
    at = lines.index("[bodies.tie_rod]")
    assert lines[at + 1] == "mass = 0.1" and lines[at + 3].startswith("inertia = ")
    lines[at + 1], lines[at + 3] = "mass = 0.0", "inertia = [0.0, 0.0, 0.0]"
    lines[at + 4] = "products = [0.0, 0.0, 0.0]"
    (tmp_path / "corner.toml").write_text("\n".join(lines) + "\n")
    (tmp_path / "axle.toml").write_text('corner = "corner.toml"\ntrack = 1.6\n')
    axle = load_axle(tmp_path / "axle.toml")
    model = axle.model
    for side in ("left", "right"):
        for joint in (f"{side}_tie_rod_beta", f"{side}_tie_rod_gamma"):
            assert model.armature[model.joints[model.getJointId(joint)].idx_v] == MASSLESS_ARMATURE
    data = model.createData()
    cms = axle.constraint_models
    cdatas = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cdatas.append(cm.createData())
    q, v = pin.neutral(model), np.zeros(model.nv)
    pin.initConstraintDynamics(model, data, cms, cdatas)
    a = pin.constraintDynamics(model, data, q, v, np.zeros(model.nv), cms, cdatas)
    assert np.all(np.isfinite(a))


@pytest.mark.parametrize("kind", AXLES)
@pytest.mark.parametrize("s", [0.0, 0.01])
@pytest.mark.parametrize("side", ["left", "right"])
def test_single_wheel_travel(kind, s, side):
    """Single wheel travel: the moving side is the single corner's sweep, the held side still.

    Without a bar the sides are independent given s: the moving side equals the
    single corner at (s, y) (left) or the mirror of the single corner at (-s, y)
    (right), and the held side keeps its pose at (s, y = 0) (camber, toe, wheel
    centre), both to 1e-12 (module docstring), over +-50 mm.
    """
    from pinsusp.axle.rig import run_test

    axle = _axle(kind)
    run = run_test(axle, "single", (-0.05, 0.05), 11, s, side)
    k = 0 if side == "left" else 1
    ys = [p.target[1 + k] for p in run.poses]
    assert np.allclose(ys, TRAVEL, atol=1e-15) and all(p.target[2 - k] == 0.0 for p in run.poses)
    refs = _references(axle, s, TRAVEL, 1.0)
    (held,) = ak.sweep(axle, ak.create_data(axle), [(s, 0.0, 0.0)], tol=TOL)
    for p, ref in zip(run.poses, refs, strict=True):
        moving, still = p.sides[k], p.sides[1 - k]
        camber, toe, wc = ref[k]
        assert abs(moving["camber"] - camber) < EQUAL and abs(moving["toe"] - toe) < EQUAL
        assert np.abs(moving["wheel_centre"] - wc).max() < EQUAL
        h = held.sides[1 - k]
        assert abs(still["camber"] - h["camber"]) < EQUAL and abs(still["toe"] - h["toe"]) < EQUAL
        assert np.abs(still["wheel_centre"] - h["wheel_centre"]).max() < EQUAL


def test_cli_single_right_json(capsys):
    """``pinsusp axle FILE --test single --side right --json``: the right wheel moves, left held."""
    import json

    code, stdout, stderr = _cli(
        capsys, str(MODELS / "macpherson_axle.toml"), "--test", "single", "--side", "right",
        "--steps", "3", "--json",
    )  # fmt: skip
    assert code == 0, stderr
    doc = json.loads(stdout)
    assert doc["swept_side"] == "right" and doc["held_side"] == "left"
    assert doc["columns"]["y_left_m"] == [0.0, 0.0, 0.0]
    assert doc["columns"]["y_right_m"] == [-0.05, 0.0, 0.05]


def _cli(capsys, *args: str):
    """(exit code, stdout, stderr) of ``pinsusp axle ARGS`` run in this process."""
    from pinsusp.cli import main

    capsys.readouterr()
    code = main(["axle", *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_json_and_csv(tmp_path, capsys):
    """``pinsusp axle FILE --test opposite --json --csv F``: one JSON object, the CSV written.

    The JSON's columns are the CSV's (same names, one row per point) and the roll
    centre of the symmetric design pose (the middle point) is on the centreline.
    """
    import csv
    import json

    out = tmp_path / "axle.csv"
    axle = str(MODELS / "macpherson_axle.toml")
    args = ("--test", "opposite", "--steps", "5", "--json", "--csv", str(out))
    code, stdout, stderr = _cli(capsys, axle, *args)
    assert code == 0, stderr
    doc = json.loads(stdout)
    cols = doc["columns"]
    assert doc["test"] == "opposite" and len(cols["y_left_m"]) == 5
    assert abs(cols["roll_centre_lateral_m"][2]) < 1e-9
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 5 and set(cols) <= set(rows[0])


def test_cli_bad_axle_file_exit_2(tmp_path, capsys):
    """A bad axle file: exit 2, one stderr line naming the file, nothing on stdout."""
    bad = tmp_path / "bad.toml"
    bad.write_text(f"corner = '{MODELS}/macpherson.toml'\ncentreline_y = 0.5\n")
    code, stdout, stderr = _cli(capsys, str(bad))
    assert code == 2 and stdout == ""
    assert len(stderr.strip().splitlines()) == 1 and str(bad) in stderr


def _measure() -> None:
    """Print the agreement numbers of docs/axle.md (``python tests/test_axle_model.py``)."""
    for kind in AXLES:
        axle = _axle(kind)
        data = ak.create_data(axle)
        worst, residual, lateral = 0.0, 0.0, 0.0
        for s in (0.0, 0.01, -0.01):
            for sign in (1.0, -1.0):
                poses = ak.sweep(axle, data, [(s, y, sign * y) for y in TRAVEL], tol=TOL)
                worst = max(worst, _compare(axle, poses, _references(axle, s, TRAVEL, sign)))
                residual = max(residual, *(p.closure_residual for p in poses))
                if sign > 0 and s == 0.0:
                    lateral = max(abs(p.roll_centre.lateral) for p in poses)
        (p,) = ak.sweep(axle, data, [(0.0, 0.0, 0.0)], tol=TOL)
        fd = []
        for h in (1e-3, 1e-4):
            ic, c0 = _fd_instant_centre(axle.sides[0].corner, h)
            height = (axle.centreline_y - c0[0]) / (ic[0] - c0[0]) * (ic[1] - c0[1])
            fd.append(abs(height - p.roll_centre.height))
        print(
            f"{kind}: single-corner agreement {worst:.2g} (rad, m); closure residual "
            f"{residual:.2g} m; parallel-travel roll centre off the centreline {lateral:.2g} m; "
            f"design roll-centre height {1e3 * p.roll_centre.height:.3f} mm, vs the "
            f"finite-difference construction {fd[0]:.2g} m (h = 1 mm), {fd[1]:.2g} m (h = 0.1 mm)"
        )


if __name__ == "__main__":
    _measure()
