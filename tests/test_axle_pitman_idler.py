"""The axle's Pitman-arm-and-idler steering linkage (docs/axle.md, "Pitman arm and idler").

models/double_wishbone_pitman_axle.toml: the DWB Pitman corner mirrored, the Pitman arm
driven (left), the idler arm its mirror image, the centre link (universal at the Pitman
arm's end, ball cut at the idler's) carrying both tie rods.  Properties: the closures hold
over the steering range; the mobility is 3 (steering + two wheel travels) and the mass
matrix is positive definite; an independent point-constraint solve (scipy only, from the
TOML files) gives the same road-wheel steer angles; the mirror image of a pose is the pose
at the Pitman angle minus the idler's angle; an idler arm that cannot reach is one stderr
line, exit 2.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle
from pinsusp.axle.steer import run_steer
from pinsusp.errors import ModelFileError
from pinsusp.model.kinematics import closure_error

MODELS = Path(__file__).resolve().parent.parent / "models"
AXLE = MODELS / "double_wishbone_pitman_axle.toml"
THETAS = np.linspace(-0.35, 0.35, 15)  # rad: the linkage's default steering range


@pytest.fixture(scope="module")
def axle():
    """The shipped Pitman-and-idler axle."""
    return load_axle(AXLE)


@pytest.fixture(scope="module")
def steer_poses(axle):
    """Its sweep over :data:`THETAS` at the design heights."""
    data = ak.create_data(axle)
    return ak.sweep(axle, data, [(float(t), 0.0, 0.0) for t in THETAS], tol=1e-13)


def _coordinate(axle, name: str) -> int:
    return axle.model.joints[axle.model.getJointId(name)].idx_q


def test_closures_hold_over_the_steering_range(axle, steer_poses):
    """The loop closures hold to 1e-10 m over the steering range and with travel.

    Every Pitman angle of -0.35..0.35 rad (design heights), and +-50 mm of parallel travel
    with the arm held at 0.3 rad (Newton's tol is 1e-13 m).
    """
    data = ak.create_data(axle)
    more = ak.sweep(axle, data, [(0.3, y, y) for y in (-0.05, 0.0, 0.05)], tol=1e-13)
    for p in [*steer_poses, *more]:
        e, _ = closure_error(axle, data, p.q)
        assert np.linalg.norm(e) <= 1e-10
    assert abs(steer_poses[-1].q[axle.rack_index] - 0.35) < 1e-12


def test_mobility_is_three_and_mass_matrix_regular(axle, steer_poses):
    """The mobility is 3 (one steering DOF + two wheel travels); M is positive definite.

    nv - rank(constraint Jacobian) = 3 at the design pose and at both ends of the steering
    range (rank: singular values above 1e-8 of the largest; the smallest kept one is above
    1e-4 of it: no near-singular direction); Cholesky of M succeeds.
    """
    data = ak.create_data(axle)
    for q in (pin.neutral(axle.model), steer_poses[0].q, steer_poses[-1].q):
        _, jac = closure_error(axle, data, q)
        sv = np.linalg.svd(jac, compute_uv=False)
        rank = int(np.sum(sv > 1e-8 * sv[0]))
        assert axle.model.nv - rank == 3
        assert sv[rank - 1] > 1e-4 * sv[0]  # a clear gap: no near-singular direction
        m = pin.crba(axle.model, axle.model.createData(), q)
        m = np.triu(m) + np.triu(m, 1).T
        assert np.linalg.eigvalsh(m)[0] > 0.0
        np.linalg.cholesky(m)
    assert axle.steering_unit == "rad" and axle.driven == 3
    assert all(f < axle.model.nframes for f in axle.frames.values())  # every point drawn


# --- the independent point-constraint solve (no Pinocchio: the TOML files and scipy) ------


def _rot(axis, angle, v):
    return Rotation.from_rotvec(np.asarray(axis) * angle).apply(v)


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _points():
    """ISO points of both sides (the right mirrored in y = c) and of the linkage."""
    ax = tomllib.loads(AXLE.read_text())
    corner = tomllib.loads((MODELS / ax["corner"]).read_text())
    hp = {k: np.array(v, dtype=float) for k, v in corner["hardpoints"].items()}
    hp["p8"] = np.array(corner["wheel"]["contact_point"], dtype=float)
    axes = {k: _unit(v) for k, v in corner["axes"].items()}
    c = hp["p8"][1] - 0.5 * ax["track"]  # the centreline: half a track inboard of p8
    m = np.array([1.0, -1.0, 1.0])

    def mirror_p(p):
        return np.array([p[0], 2.0 * c - p[1], p[2]])

    st = ax["steering"]
    link = {
        "pivot": np.array(st["pitman_pivot"]), "u": _unit(st["pitman_axis"]),
        "end": np.array(st["pitman_arm_end"]),
        "ipivot": mirror_p(np.array(st.get("idler_pivot", st["pitman_pivot"]))),
        "iu": _unit(st.get("idler_axis", st["pitman_axis"])) * m,
        "iend": mirror_p(np.array(st.get("idler_arm_end", st["pitman_arm_end"]))),
    }  # fmt: skip
    left = {"hp": hp, "axes": axes, "spin": np.array([0.0, 1.0, 0.0])}
    right = {
        "hp": {k: mirror_p(v) for k, v in hp.items()},
        "axes": {k: v * m for k, v in axes.items()},
        "spin": np.array([0.0, -1.0, 0.0]),
    }
    return link, (left, right)


def _side_residual(side, x, tie_inner):
    """A DWB corner at its design height: arm circles, rigid knuckle, tie-rod length."""
    hp, axes = side["hp"], side["axes"]
    th, ps, rv = x[0], x[1], x[2:5]
    p1 = hp["lower_arm_pivot"] + _rot(
        axes["lower_arm_hinge"], th, hp["lower_ball_joint"] - hp["lower_arm_pivot"]
    )
    p2 = hp["upper_arm_pivot"] + _rot(axes["upper_arm_hinge"], ps,
                                      hp["upper_ball_joint"] - hp["upper_arm_pivot"])  # fmt: skip
    r = Rotation.from_rotvec(rv)
    p2k = p1 + r.apply(hp["upper_ball_joint"] - hp["lower_ball_joint"])
    p4 = p1 + r.apply(hp["tie_rod_outer"] - hp["lower_ball_joint"])
    p8 = p1 + r.apply(hp["p8"] - hp["lower_ball_joint"])
    tie = np.linalg.norm(hp["tie_rod_outer"] - hp["tie_rod_inner"])
    res = [*(p2k - p2), np.linalg.norm(p4 - tie_inner) - tie, p8[2] - hp["p8"][2]]
    return np.array(res), r.apply(side["spin"])


def _residual(x, theta, link, sides):
    """Centre link (rotation about the Pitman end) + idler circle + spin condition, sides."""
    p = link["pivot"] + _rot(link["u"], theta, link["end"] - link["pivot"])
    phi, rc = x[0], Rotation.from_rotvec(x[1:4])
    d0 = link["iend"] - link["end"]
    w2 = np.cross(_unit(d0), link["u"])  # the universal's second axis, in the centre link
    idler = link["ipivot"] + _rot(link["iu"], phi, link["iend"] - link["ipivot"])
    res = [*(p + rc.apply(d0) - idler), rc.apply(w2) @ link["u"]]
    spins = []
    for k, side in enumerate(sides):
        inner = p + rc.apply(side["hp"]["tie_rod_inner"] - link["end"])
        r, spin = _side_residual(side, x[4 + 5 * k : 9 + 5 * k], inner)
        res += list(r)
        spins.append(spin)
    return np.array(res), spins


def _steer(spins):
    (al, ar) = spins
    return np.array([-np.arctan2(al[0], al[1]), np.arctan2(ar[0], -ar[1])])


def test_independent_point_solve_gives_the_same_steer_angles(axle, steer_poses):
    """The sweep's road-wheel steer angles equal an independent point solve to 1e-9 rad.

    The point solve: distances, hinge circles and the universal's spin condition (scipy,
    from the TOML files, no Pinocchio), at every Pitman angle; both solves converge to
    ~1e-13 and the angles are well conditioned (d steer / d theta ~ 1.3).
    """
    link, sides = _points()
    x = np.zeros(14)
    got = []
    for theta in THETAS:
        sol = least_squares(lambda v, t=theta: _residual(v, t, link, sides)[0], x,
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)  # fmt: skip
        assert np.max(np.abs(sol.fun)) < 1e-12
        x = sol.x
        got.append(_steer(_residual(x, theta, link, sides)[1]))
    ref = np.array([[m["steer"] for m in p.sides] for p in steer_poses])
    assert np.max(np.abs(np.array(got) - ref)) < 1e-9
    assert np.max(np.abs(ref)) > 0.4  # the sweep steers (about 26 deg at the ends)


def test_mirror_pose_at_minus_idler_angle(axle):
    """Symmetric linkage: the mirror of the pose at theta is the pose at -phi(theta).

    phi is the idler angle (a mirrored hinge turns the other way), so delta_L(theta) =
    -delta_R(-phi) and delta_R(theta) = -delta_L(-phi), and the idler is then at -theta;
    to 1e-10 rad (both solves to 1e-13 m).  (At -theta instead the error is ~8e-3 rad: the
    arms are not parallel.)
    """
    data = ak.create_data(axle)
    idler = _coordinate(axle, "idler_theta")
    for theta in (0.1, 0.3):
        (p,) = ak.sweep(axle, data, [(theta, 0.0, 0.0)], tol=1e-13)
        phi = float(p.q[idler])
        (m,) = ak.sweep(axle, data, [(-phi, 0.0, 0.0)], tol=1e-13)
        dl, dr = (s["steer"] for s in p.sides)
        ml, mr = (s["steer"] for s in m.sides)
        assert abs(dl + mr) < 1e-10 and abs(dr + ml) < 1e-10
        assert abs(m.q[idler] + theta) < 1e-10
        assert abs(dl - dr) > 1e-4  # not trivially equal: toe-out on turns


def test_steer_test_reports_ackermann_and_ratio_per_side(axle, capsys):
    """``--test steer --json``: s in rad, per-side ratios, Ackermann, toe-out on turns.

    Per-side steer rates (rad/rad) equal a central difference of the steer angles to 1e-6
    (h = 1e-4 rad: error ~h^2 x 1e1 = 1e-7); the hand-wheel ratio is box_ratio / mean rate.
    """
    from pinsusp.cli import main

    capsys.readouterr()
    assert main(["axle", str(AXLE), "--test", "steer", "--json", "--steps", "5"]) == 0
    out = json.loads(capsys.readouterr().out)
    cols = out["columns"]
    assert cols["s_rad"][0] == -0.35 and out["steering_unit"] == "rad"
    rate = out["left_steer_rate_at_centre_rad_per_rad"]
    run = run_steer(axle, (-1e-4, 1e-4), 2, tol=1e-13)
    fd = (run.delta[1] - run.delta[0]) / 2e-4
    assert (
        abs(fd[0] - rate) < 1e-6
        and abs(fd[1] - out["right_steer_rate_at_centre_rad_per_rad"]) < 1e-6
    )
    assert (
        abs(out["steering_ratio_at_centre"] - 20.0 / out["mean_steer_rate_at_centre_rad_per_rad"])
        < 1e-12
    )
    assert cols["ackermann_percent"][-1] is not None and cols["toe_out_on_turns_rad"][-1] > 0.0
    # the corner's K&C steering ratio per side is per rad of s here, named so (not _per_m),
    # and is the same d steer / ds as the steer test's rate (two computations: 1e-9)
    assert not any(k.endswith("steering_ratio_rad_per_m") for k in cols)
    for side in ("left", "right"):
        a, b = (np.array(cols[f"{side}_{k}_rad_per_rad"]) for k in ("steering_ratio", "steer_rate"))
        assert np.max(np.abs(a - b)) < 1e-9


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_travel_with_the_linkage_held_equals_the_corner(axle, sign):
    """Parallel / opposite travel at Pitman angle 0 is each corner's at its own arm angle 0.

    The held linkage fixes both tie rods' inner points at the corner's, so over +-50 mm the
    left side's camber and toe equal the single Pitman corner's at (0, y) and the right
    side's its mirror at (0, sign y), to 1e-11 rad (both solved to 1e-13 m).
    """
    from pinsusp.analysis.kc import metrics_at
    from pinsusp.model import kinematics as kin
    from pinsusp.model import suspension as su

    corner = axle.sides[0].corner
    cdata = su.create_data(corner)
    travel = (-0.05, -0.02, 0.03, 0.05)
    poses = ak.sweep(axle, ak.create_data(axle), [(0.0, y, sign * y) for y in travel], tol=1e-13)
    worst = 0.0
    for p, y in zip(poses, travel, strict=True):
        for m, yy in zip(p.sides, (y, sign * y), strict=True):
            ref = metrics_at(corner, cdata, kin.solve(corner, cdata, 0.0, yy, tol=1e-13))
            worst = max(worst, abs(m["camber"] - ref["camber"]), abs(m["toe"] - ref["toe"]))
    assert worst < 1e-11
    assert max(abs(m["toe"]) for p in poses for m in p.sides) > 1e-3  # bump steer is there


def _bad_axle(tmp_path: Path, idler_pivot: str) -> Path:
    text = AXLE.read_text().replace(
        'corner = "double_wishbone_pitman.toml"',
        f'corner = "{MODELS / "double_wishbone_pitman.toml"}"',
    )
    text = text.replace("box_ratio = 20.0", f"box_ratio = 20.0\nidler_pivot = {idler_pivot}")
    p = tmp_path / "bad_axle.toml"
    p.write_text(text)
    return p


def test_idler_that_cannot_reach_is_exit_2(tmp_path, capsys):
    """An idler arm that cannot reach the centre link: one stderr line, exit 2.

    A 5 mm idler arm (its pivot next to its end) cannot follow the Pitman arm's ~50 mm of
    end travel: the line names steering.idler_arm_end; an idler pivot on its arm end (no
    arm) likewise.
    """
    from pinsusp.cli import main

    short = _bad_axle(tmp_path, "[-0.395, 0.01, 0.02]")
    with pytest.raises(ModelFileError, match="cannot reach"):
        load_axle(short)
    capsys.readouterr()
    assert main(["axle", str(short), "--test", "steer"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "steering.idler_arm_end" in err[0] and "cannot reach" in err[0]
    with pytest.raises(ModelFileError, match="no arm"):
        load_axle(_bad_axle(tmp_path, "[-0.4, 0.01, 0.02]"))
    plain = tmp_path / "plain_axle.toml"  # Pitman corners without the linkage: refused
    plain.write_text(f'corner = "{MODELS / "double_wishbone_pitman.toml"}"\ntrack = 1.5\n')
    with pytest.raises(ModelFileError, match="pitman_idler"):
        load_axle(plain)


@pytest.mark.parametrize("native_on", ["1", "0"])
def test_an_unreachable_pitman_angle_names_its_unit(axle, monkeypatch, native_on):
    """A Pitman angle past the fold: UnreachableError naming s in rad, y in m, on both loops."""
    from pinsusp.errors import UnreachableError

    monkeypatch.setenv("PINSUSP_NATIVE", native_on)
    with pytest.raises(UnreachableError) as info:
        ak.sweep(axle, ak.create_data(axle), [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0)])
    msg = str(info.value)
    assert "= (3 rad, 0 m, 0 m)" in msg and " rad, " in msg.split("folds near")[1], msg
