"""The axle's roll test: roll stiffness, roll centres, jacking (pinsusp.axle.roll, docs/axle.md).

Bar-free symmetric axles (the MPS and DWB corners mirrored, track 1.5 m): the formulas
below are exact for them at the symmetric pose.  The stiffnesses are central differences
in phi with DELTA = 1e-4 rad of exactly solved states: at the symmetric pose the roll
moment is odd in phi, so the truncation is DELTA^2 M''' / 6 (measured 1.1e-7
relative on the MPS's spring stiffness, 6e-8 on its series check); the solves' residual
(1e-9 N) over DELTA adds 1e-5 N m/rad on 5e4 N m/rad.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from test_axle_statics import write_axle

from pinsusp.analysis.kc import run_kc
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle
from pinsusp.axle.roll import rigid_tyre_roll_stiffness, run_roll
from pinsusp.axle.statics import AxleStatics

ROOT = Path(__file__).resolve().parents[1]
KINDS = ("macpherson", "double_wishbone")


@pytest.fixture(scope="module", params=KINDS)
def axle(request, tmp_path_factory):
    """A bar-free symmetric axle."""
    return load_axle(write_axle(tmp_path_factory.mktemp("roll"), request.param))


@pytest.fixture(scope="module")
def run(axle):
    """The roll test over +-2 deg in 5 points (0 in the middle)."""
    return run_roll(axle, (-2.0, 2.0), 5)


def _arms(axle, data):
    design = ak.sweep(axle, data, [(0.0, 0.0, 0.0)])[0]
    return np.array([m["contact"][1] - axle.centreline_y for m in design.sides])


def test_spring_roll_stiffness_is_the_wheel_rate_at_the_track(axle):
    """Rigid tyres, design pose: K_springs + K_gravity = 1/2 t^2 K_w (N m/rad) per axle.

    K_w is the single corner's rig wheel rate at the design pose (``pinsusp kc --start
    design``: d F_z / dy with the tyre removed, the preloaded spring's and gravity's
    geometric stiffness included), t the design track.  The roll path moves the contact
    points by y = -+ (t/2) tan(phi), and the sides are independent (no bar), so
    d2V/dphi2 = 2 K_w (t/2)^2 exactly at phi = 0 (y'' = 0 there).  rtol 1e-6 (see the
    module docstring); a lever arm of t, or the spring's geometric stiffness left out
    (1e-3 of K_w or more), fails.
    """
    data = ak.create_data(axle)
    arms = _arms(axle, data)
    q = ak.solve(axle, data, (0.0, 0.0, 0.0), tol=1e-13)
    k = rigid_tyre_roll_stiffness(AxleStatics(axle), axle, data, q, 0.0, arms, 0.0)
    corner = axle.sides[0].corner
    kw = float(run_kc(corner, start="design", travel=(-0.01, 0.01), steps=3).travel.columns[
        "wheel_rate"][1])  # fmt: skip
    t = arms[0] - arms[1]
    assert abs(t - 1.5) < 1e-9
    hand = 0.5 * t**2 * kw
    assert k["springs"] + k["gravity"] == pytest.approx(hand, rel=1e-6)
    # the hand formula in the brief's units: N m/deg
    assert (k["springs"] + k["gravity"]) * math.pi / 180 == pytest.approx(
        0.5 * t**2 * kw * math.pi / 180, rel=1e-6
    )


def test_total_roll_stiffness_is_suspension_and_tyres_in_series(run):
    """At the symmetric pose the solved roll's dM/dphi is 1/(1/K_susp + 1/K_tyres).

    The anti-symmetric mode decouples from heave there, the tyres act vertically at the
    contact points the rigid-tyre path moves, so the series combination is exact (rtol
    1e-6); K_tyres = kt (a_L^2 + a_R^2) = 1/2 kt t^2 there (1e-9).
    """
    p = run.points[2]
    assert p.phi == 0.0
    k = p.stiffness
    assert k["total"] == pytest.approx(1.0 / (1.0 / k["suspension"] + 1.0 / k["tyres"]), rel=1e-6)
    kt = run.axle.sides[0].corner.geometry.forces.kt
    assert k["tyres"] == pytest.approx(0.5 * kt * (run.arms[0] - run.arms[1]) ** 2, rel=1e-9)
    # and the total stiffness is the moment's slope between the sweep's points too (h^2)
    m = [float(np.dot(q.state.tyre_forces, -run.arms)) for q in run.points[1:4]]
    slope = (m[2] - m[0]) / (run.points[3].phi - run.points[1].phi)
    assert slope == pytest.approx(k["total"], rel=1e-3)


def test_roll_is_mirror_symmetric(run):
    """A symmetric axle at -phi is the mirror of +phi: tyre forces, travel, camber swap sides."""
    lo, hi = run.points[0], run.points[-1]
    assert lo.state.tyre_forces[0] == pytest.approx(hi.state.tyre_forces[1], abs=1e-6)
    assert lo.pose.target[1] == pytest.approx(hi.pose.target[2], abs=1e-10)
    assert lo.camber_ground[0] == pytest.approx(hi.camber_ground[1], abs=1e-10)
    assert lo.stiffness["total"] == pytest.approx(hi.stiffness["total"], rel=1e-7)
    assert sum(lo.state.tyre_forces) == pytest.approx(run.total_force, abs=1e-6)


def test_cli_roll_json_and_csv(axle, cli_json, tmp_path):
    """``pinsusp axle --test roll --json``: one object, its columns per roll angle with units."""
    path = tmp_path / "roll.csv"
    out = cli_json("axle", str(axle.file.path), "--test", "roll", "--roll", "-1", "1", "--steps",
                   "3", "--csv", str(path), "--lateral-split", "equal")  # fmt: skip
    cols = out["columns"]
    assert out["test"] == "roll" and len(cols["roll_angle_rad"]) == 3
    for name in ("left_tyre_force_N", "right_roll_camber_deg_per_deg", "force_roll_centre_height_m",
                 "roll_stiffness_springs_Nm_per_deg", "roll_stiffness_total_Nm_per_deg",
                 "left_jacking_force_N", "track_change_m", "roll_centre_height_m"):  # fmt: skip
        assert name in cols, name
    assert "tyre_model" in out["conventions"]
    assert out["lateral_split"] == "equal"
    assert path.read_text().count("\n") == 4


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (("--roll", "3", "-3"), "roll range"),
        (("--lateral-split", "most"), "lateral split"),
        (("--lateral-split", "1.5"), "lateral split"),
        (("--travel", "-0.01", "0.01"), "--travel"),
        (("--lateral-force", "0"), "lateral force"),
    ],
)
def test_cli_roll_bad_input(axle, cli, argv, flag):
    """Bad roll input: one line on stderr naming it, exit 2."""
    r = cli("axle", str(axle.file.path), "--test", "roll", "--steps", "3", *argv)
    assert r.returncode == 2 and flag in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_cli_roll_options_of_other_tests(axle, cli):
    """A roll option with another test: one line, exit 2."""
    r = cli("axle", str(axle.file.path), "--test", "parallel", "--roll", "-1", "1")
    assert r.returncode == 2 and "--roll" in r.stderr


SPLITS = ("load", "equal", 0.2, 1.0)


@pytest.mark.parametrize("split", SPLITS)
def test_force_roll_centre_is_the_kinematic_one_at_the_symmetric_pose(run, split):
    """Symmetric axle, symmetric pose: both roll centres on the centreline, at one height.

    The force-based centre by virtual work (the statics with the contact points held and
    lateral forces at the contact points) equals the kinematic construction for any split
    of the lateral force (1e-9 m: the multipliers are solved to 1e-9 N on 1000 N).
    """
    from pinsusp.axle.force_rc import force_roll_centre

    p = run.points[2]
    data = ak.create_data(run.axle)
    f = force_roll_centre(run.axle, data, p.state.q, 0.0, p.pose, p.state.tyre_forces,
                          split=split)  # fmt: skip
    rc = p.pose.roll_centre
    assert abs(rc.lateral) < 1e-9 and f.lateral == 0.0
    assert abs(f.z - rc.z) < 1e-9 and abs(f.height - rc.height) < 1e-9
    if split in ("load", "equal"):
        assert abs(f.net_jacking) < 1e-6  # equal forces, mirrored lines: no net jacking


@pytest.mark.parametrize("split", SPLITS)
def test_force_and_kinematic_roll_centres_differ_by_the_net_jacking_force(run, split):
    """In roll: z_f = z_K - (y_K - y_c) J / F (docs/axle.md), J the net jacking force.

    Each side's ground-force increment lies on its kinematic line, so the resultant passes
    through the kinematic centre K; its moment vanishes about (y_c, z_f).  At phi = +-2 deg
    the MPS's K is 4.22 m off the centreline and J/F = 0.105 (load split): a 444 mm
    correction (DWB: 76 mm, 0.033, 2.5 mm), tested to 1e-9 m (measured 1e-12).  The
    jacking forces are linear in F (the pose is held).
    """
    from pinsusp.axle.force_rc import force_roll_centre

    data = ak.create_data(run.axle)
    for p in (run.points[0], run.points[-1]):
        rc = p.pose.roll_centre
        f = force_roll_centre(run.axle, data, p.state.q, 0.0, p.pose, p.state.tyre_forces,
                              split=split)  # fmt: skip
        assert abs(rc.lateral) > 1e-3
        expect = rc.z - rc.lateral * f.net_jacking / sum(f.lateral_forces)
        assert abs(f.z - expect) < 1e-9
        g = force_roll_centre(run.axle, data, p.state.q, 0.0, p.pose, p.state.tyre_forces,
                              split=split, lateral_force=-2500.0)  # fmt: skip
        assert g.jacking[0] == pytest.approx(-2.5 * f.jacking[0], rel=1e-9, abs=1e-9)
        assert abs(g.z - f.z) < 1e-9


@pytest.mark.parametrize("test", ["parallel", "opposite"])
def test_force_roll_centre_migration_in_wheel_travel(axle, test):
    """The wheel-travel tests' force-based roll centre (equal split) against the kinematic one.

    Parallel travel keeps the axle symmetric: the two centres coincide at every point
    (1e-9 m); opposite travel moves K off the centreline and z_f = z_K - (y_K - y_c) J / F
    holds (1e-9 m) with J != 0.
    """
    from pinsusp.axle import rig

    run = rig.run_test(axle, test, (-0.04, 0.04), 5)
    c = rig.columns(run)
    for k in range(5):
        zk, lat, j = (
            c["roll_centre_z_m"][k],
            c["roll_centre_lateral_m"][k],
            c["net_jacking_force_N"][k],
        )
        assert abs(c["force_roll_centre_z_m"][k] - (zk - lat * j / 1000.0)) < 1e-9
        if test == "parallel":
            assert abs(c["force_roll_centre_height_m"][k] - c["roll_centre_height_m"][k]) < 1e-9
    if test == "opposite":
        assert abs(c["net_jacking_force_N"][0]) > 1.0


def test_roll_text_table_shows_the_bar(axle, cli, cli_json):
    """The roll test's text table has the bar's torque, motion ratio, roll stiffness and share.

    Read back from the printed rows, they are the JSON's to the printed precision
    (0.005 N m, 5e-5 rad/m, 0.05 N m/deg, 0.005 %), and the share is 100 K_bar /
    K_suspension; a bar-free axle's table has no such columns.
    """
    path = ROOT / "models" / "macpherson_axle.toml"
    argv = ("axle", str(path), "--test", "roll", "--roll", "-2", "2", "--steps", "3")
    text = cli(*argv).stdout.splitlines()
    cols = cli_json(*argv)["columns"]
    head = text[1].split()
    assert "T_bar" in head and "K_bar" in head and "%" in head
    rows = [[float(x) for x in ln.split()] for ln in text[2:5]]
    for i, row in enumerate(rows):
        t, mr, kb, share = row[-4:]
        assert abs(t - cols["bar_torque_nm"][i]) <= 0.005 + 1e-9
        assert abs(mr - cols["bar_motion_ratio_rad_per_m"][i]) <= 5e-5 + 1e-12
        assert abs(kb - cols["roll_stiffness_bar_Nm_per_deg"][i]) <= 0.05 + 1e-9
        pct = (
            100
            * cols["roll_stiffness_bar_Nm_per_deg"][i]
            / cols["roll_stiffness_suspension_Nm_per_deg"][i]
        )
        assert abs(share - pct) <= 0.005 + 1e-9
        assert abs(cols["bar_roll_stiffness_share_percent"][i] - pct) < 1e-9
    assert abs(rows[0][-4]) > 100.0  # the bar carries torque at 2 deg
    bare = cli("axle", str(axle.file.path), "--test", "roll", "--steps", "3").stdout
    assert "T_bar" not in bare and "K_bar" not in bare
