"""K&C sweeps: every metric against an independent computation from the hardpoints.

The independent side uses only :func:`pinsusp.model.kinematics.hardpoints` (frame positions in
{0}) and :func:`pinsusp.model.kinematics.solve`: the knuckle pose by a least-squares fit of its
hardpoints, angles by plain trigonometry, derivatives by central differences, the roll
centre by intersecting two lines.  ISO coordinates are (x, y, z) = (Z0, X0, Y0).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.analysis import kc, kc_metrics
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.model import kinematics
from pinsusp.model.suspension import build

ROOT = Path(__file__).resolve().parents[1]
H = 1e-5  # central-difference step (m)
KNUCKLE_POINTS = {
    "macpherson": ("p1", "knuckle_top", "p3", "p4", "p6", "p8", "wheel_centre"),
    "double_wishbone": ("p1", "p2", "p3", "p4", "p6", "p8", "wheel_centre"),
}


def iso(v):
    """{0} -> ISO 8855 components."""
    v = np.asarray(v, dtype=float)
    return np.array([v[2], v[0], v[1]])


@pytest.fixture(scope="module", params=("macpherson", "double_wishbone"))
def res(request):
    """(suspension, workspace, K&C result with 9-point sweeps)."""
    susp = pinsusp.load(request.param)
    data = pinsusp.create_data(susp)
    result = kc.run_kc(susp, travel=(-0.06, 0.06), rack=(-0.04, 0.04), steps=9, data=data)
    return susp, data, result


def _pose(susp, hp):
    """Knuckle rotation R and the map x -> R x + t from the design pose (Kabsch fit, ISO)."""
    names = KNUCKLE_POINTS[susp.kind]
    a = np.array([iso(susp.geometry.hardpoints[n]) for n in names])
    b = np.array([iso(hp[n]) for n in names])
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    u, _, vt = np.linalg.svd((b - cb).T @ (a - ca))
    r = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    return r, cb - r @ ca


def _plain(susp, data, q, centreline_y=0.0):
    """Every geometric quantity at q from the hardpoints alone (ISO, SI)."""
    hp = kinematics.hardpoints(susp, data, q)
    r, t = _pose(susp, hp)
    a = r @ iso(susp.geometry.wheel_axis)
    wc = iso(hp["wheel_centre"])
    top = iso(hp["o2"] if susp.kind == "macpherson" else hp["p2"])
    p1 = iso(hp["p1"])
    k = (top - p1) / np.linalg.norm(top - p1)
    up = np.array([0.0, 0.0, 1.0]) - a[2] * a
    contact = wc - susp.geometry.wheel_radius * up / np.linalg.norm(up)
    heading = np.cross(a, [0.0, 0.0, 1.0])
    heading /= np.linalg.norm(heading)
    lateral = np.cross([0.0, 0.0, 1.0], heading)
    kg = p1 + k * (contact[2] - p1[2]) / k[2]  # the kingpin axis at the ground
    kw = p1 + k * (wc[2] - p1[2]) / k[2]  # ... at the wheel-centre height
    fe = susp.geometry.forces
    if susp.kind == "macpherson":
        spring = np.linalg.norm(hp["o2"] - hp["p1"]) - fe.l7
    else:
        spring = np.linalg.norm(hp["o3"] - hp["p7"]) - fe.l7
    return {
        "camber": np.arcsin(-a[2]),
        "toe": np.arctan2(a[0], a[1]),
        "caster": np.arctan2(-k[0], k[2]),
        "kingpin_inclination": np.arctan2(-k[1], k[2]),
        "scrub_radius": (contact - kg) @ lateral,
        "trail": (kg - contact) @ heading,
        "kingpin_offset": (wc - kw) @ lateral,
        "spring_length": spring,
        "wc": wc,
        "contact": contact,
        "contact_in_knuckle": r.T @ (contact - t),
        "y": hp["p8"][1] - susp.chart.p8_reference[1],
    }


def _points(result):
    """(sweep, index) pairs checked: ends and middle of both sweeps."""
    return [(sw, i) for sw in (result.travel, result.rack) for i in (0, 4, 8)]


def test_angles_and_lengths_from_plain_geometry(res):
    """Camber, toe, caster, KPI, scrub, trail, offset, spring length match plain geometry.

    Tolerances atol 1e-10 (rad, m) on values of order 0.01-1.
    """
    susp, data, result = res
    for sw, i in _points(result):
        ref = _plain(susp, data, sw.q[i])
        for name in (
            "camber",
            "toe",
            "caster",
            "kingpin_inclination",
            "scrub_radius",
            "trail",
            "kingpin_offset",
            "spring_length",
        ):
            np.testing.assert_allclose(
                sw.columns[name][i], ref[name], rtol=0, atol=1e-10, err_msg=f"{sw.name}[{i}] {name}"
            )
        np.testing.assert_allclose(sw.columns["steer"][i], -ref["toe"], rtol=0, atol=1e-10)
        np.testing.assert_allclose(sw.columns["y"][i], ref["y"], rtol=0, atol=1e-12)


def test_position_changes_from_hardpoints(res):
    """Wheel-centre travel, recession, lateral motion and track change (atol 1e-12 m)."""
    susp, data, result = res
    eq = result.equilibrium
    start = _plain(susp, data, eq.q)
    for sw, i in _points(result):
        p = _plain(susp, data, sw.q[i])
        c = sw.columns
        np.testing.assert_allclose(c["travel"][i], p["y"] - start["y"], rtol=0, atol=1e-12)
        dwc = p["wc"] - start["wc"]
        np.testing.assert_allclose(c["wheel_centre_travel"][i], dwc[2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["wheel_centre_recession"][i], -dwc[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["wheel_centre_lateral"][i], dwc[1], rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            c["half_track_change"][i], p["contact"][1] - start["contact"][1], rtol=0, atol=1e-12
        )


def _fd(susp, data, q, s, y, ds, dy):
    qp = kinematics.solve(susp, data, s + ds, y + dy, q)
    qm = kinematics.solve(susp, data, s - ds, y - dy, q)
    return _plain(susp, data, qp), _plain(susp, data, qm), qp, qm


def test_derivatives_by_central_differences(res):
    """Bump steer, camber gain, motion ratio, spring rate at the wheel, steering ratio vs FD.

    Step 1e-5 m; tolerance atol 1e-6 (rad/m, dimensionless) and rtol 1e-6 on ks MR^2.
    """
    susp, data, result = res
    ks = susp.geometry.forces.ks
    for sw, i in _points(result):
        q = sw.q[i]
        s, y = sw.columns["s"][i], sw.columns["y"][i]
        pp, pm, _, _ = _fd(susp, data, q, s, y, 0.0, H)
        c = sw.columns
        np.testing.assert_allclose(
            c["bump_steer"][i], (pp["toe"] - pm["toe"]) / (2 * H), rtol=0, atol=1e-6
        )
        np.testing.assert_allclose(
            c["camber_gain"][i], (pp["camber"] - pm["camber"]) / (2 * H), rtol=0, atol=1e-6
        )
        mr = -(pp["spring_length"] - pm["spring_length"]) / (2 * H)
        np.testing.assert_allclose(c["motion_ratio"][i], mr, rtol=0, atol=1e-6)
        np.testing.assert_allclose(c["spring_rate_at_wheel"][i], ks * mr**2, rtol=1e-6, atol=0)
        sp, sm, _, _ = _fd(susp, data, q, s, y, H, 0.0)
        np.testing.assert_allclose(
            c["steering_ratio"][i], -(sp["toe"] - sm["toe"]) / (2 * H), rtol=0, atol=1e-6
        )


def _pad_force(susp, data, q):
    """The vertical force at p8 that holds the wheel, tyre removed: -dV/dy on the manifold (N).

    Independent of :func:`kc.rig_wheel_rates`: the reduced force of the existing static
    equilibrium (:func:`pinsusp.analysis.equilibrium.reduced_forces`) minus the tyre's part.
    """
    from pinsusp.analysis.equilibrium import reduced_forces
    from pinsusp.model.forces import force_model

    fm = force_model(susp)
    _, f_y = reduced_forces(susp, data, q)
    _, y = kinematics.actuators(susp, data, q)
    tyre = fm.kt * (y - fm.tyre_offset)  # dV_tyre/dy
    return f_y - tyre


def test_rig_wheel_rate_is_the_derivative_of_the_pad_force(res):
    """The rig's wheel rate equals d(pad force)/dy by central differences (rtol 1e-5).

    The pad force is dV/dy of gravity + spring along the manifold at fixed rack (tyre
    removed), so its derivative includes the geometric stiffness of the preloaded spring and
    of gravity; h = 1e-5 m.
    """
    susp, data, result = res
    for sw, i in _points(result):
        q = sw.q[i]
        s, y = sw.columns["s"][i], sw.columns["y"][i]
        qp = kinematics.solve(susp, data, s, y + H, q)
        qm = kinematics.solve(susp, data, s, y - H, q)
        fd = (_pad_force(susp, data, qp) - _pad_force(susp, data, qm)) / (2 * H)
        np.testing.assert_allclose(sw.columns["wheel_rate"][i], fd, rtol=1e-5, atol=0)


def test_rig_wheel_rate_two_formulations_agree(res):
    """Sweep rate equals the world-frame formulation.

    The sweep's rate (multipliers from its own LU factors, cut rows in the cuts' frames)
    equals :func:`kc.rig_wheel_rates` (world-frame closure rows, its own factorisation) to
    1e-10 relative at every point of both sweeps.
    """
    susp, data, result = res
    for sw in (result.travel, result.rack):
        xs = np.array([kinematics.actuator_jacobian(susp, data, q)[:, 1] for q in sw.q])
        ref = kc.rig_wheel_rates(susp, sw.q, xs)
        np.testing.assert_allclose(sw.columns["wheel_rate"], ref, rtol=1e-10, atol=0)


def test_rig_wheel_rate_of_the_mps_exceeds_ks_mr2_by_about_a_quarter():
    """Rig wheel rate of the mps exceeds ks mr2 by about a quarter.

    At the MPS ride height the rig's rate is 1.2-1.35 x ks MR^2 (the preload's geometric
    stiffness: measured 1.266); the DWB's differs from ks MR^2 by less than 10 %.
    """
    for name, lo, hi in (("macpherson", 1.2, 1.35), ("double_wishbone", 0.9, 1.1)):
        r = kc.run_kc(pinsusp.load(name), steps=2)
        ratio = r.at_start["wheel_rate"] / r.at_start["spring_rate_at_wheel"]
        assert lo < ratio < hi, (name, ratio)


def test_roll_centre_by_intersecting_lines(res):
    """The roll-centre height matches the intersection of two front-view lines (atol 1e-6 m).

    Line 1 runs through the contact point C perpendicular to the velocity (central
    differences) of the knuckle point at C under wheel travel; line 2 is the centreline
    y = y_c.  The height of their intersection above C is the roll-centre height.
    """
    susp, data, result = res
    yc = result.centreline_y
    for sw, i in _points(result):
        q = sw.q[i]
        s, y = sw.columns["s"][i], sw.columns["y"][i]
        here = _plain(susp, data, q)
        _, _, qp, qm = _fd(susp, data, q, s, y, 0.0, H)
        moved = []
        for qq in (qp, qm):
            r, t = _pose(susp, kinematics.hardpoints(susp, data, qq))
            moved.append(r @ here["contact_in_knuckle"] + t)
        v = (moved[0] - moved[1]) / (2 * H)
        c = here["contact"]
        # C + u (-v_z, v_y) = (y_c, 0) + w (0, 1) in the (y, z) plane
        _, w = np.linalg.solve(np.array([[-v[2], 0.0], [v[1], -1.0]]), [yc - c[1], -c[2]])
        np.testing.assert_allclose(
            sw.columns["roll_centre_height"][i],
            w - c[2],
            rtol=0,
            atol=1e-6,
            err_msg=f"{sw.name}[{i}]",
        )


def _design_pose(susp):
    c = kc.kc_constants(susp)
    data = susp.model.createData()
    pin.forwardKinematics(susp.model, data, pin.neutral(susp.model))
    m = data.oMi[c.joint_id]
    wc = m.rotation @ c.wheel_centre + m.translation
    return c, m.rotation.copy(), m.translation.copy(), wc


def _rotated(susp, axis, angle):
    """Metrics of the design knuckle turned by ``angle`` about ``axis`` at the wheel centre."""
    c, r0, t0, wc = _design_pose(susp)
    rd = pin.AngleAxis(angle, np.asarray(axis, dtype=float)).matrix()
    rot = (rd @ r0)[None]
    trans = (wc + rd @ (t0 - wc))[None]
    return kc.corner_metrics(c, rot, trans, np.zeros((1, 6, 2)), np.zeros(1), np.zeros((1, 2)))


@pytest.mark.parametrize("name", ["macpherson", "double_wishbone"])
def test_sign_conventions_small_knuckle_rotations(name):
    """A small knuckle rotation about a known axis changes each angle with the stated sign.

    About +x (forward): the wheel top moves inboard (camber -eps) and so does the kingpin
    top (KPI +eps).  About +z: steer left (steer +eps, toe -eps).  About +y (left): the
    kingpin top moves forward (caster -eps).  eps = 1e-4 rad; atol 1e-8 rad.
    """
    susp = pinsusp.load(name)
    eps = 1e-4
    base = _rotated(susp, [1.0, 0.0, 0.0], 0.0)
    expect = {
        (1.0, 0.0, 0.0): {"camber": -eps, "kingpin_inclination": eps},
        (0.0, 0.0, 1.0): {"steer": eps, "toe": -eps},
        (0.0, 1.0, 0.0): {"caster": -eps},
    }
    for axis, changes in expect.items():
        m = _rotated(susp, axis, eps)
        for key, d in changes.items():
            np.testing.assert_allclose(
                m[key][0] - base[key][0], d, rtol=0, atol=1e-8, err_msg=f"{axis} {key}"
            )


def test_sign_conventions_derivatives_and_roll_centre():
    """Unit knuckle spins per unit travel give the stated signs; a swing axle's RC is its pivot.

    omega = +z per metre of travel: bump steer -1 rad/m (toe-out in bump); omega = +x: camber
    gain -1 rad/m; omega = +z per metre of rack: steering ratio +1 rad/m.  A knuckle swinging
    about a longitudinal axis through (y_c, h) has its roll centre at height h - C_z (1e-9 m).
    """
    susp = pinsusp.load("macpherson")
    c, r0, t0, _ = _design_pose(susp)
    tw = np.zeros((1, 6, 2))
    tw[0, 5, 1] = 1.0
    assert kc.corner_metrics(c, r0[None], t0[None], tw, np.zeros(1), np.zeros((1, 2)))[
        "bump_steer"
    ][0] == pytest.approx(-1.0, abs=1e-12)
    tw = np.zeros((1, 6, 2))
    tw[0, 3, 1] = 1.0
    m = kc.corner_metrics(c, r0[None], t0[None], tw, np.zeros(1), np.zeros((1, 2)))
    assert m["camber_gain"][0] == pytest.approx(-1.0, abs=1e-12)
    tw = np.zeros((1, 6, 2))
    tw[0, 5, 0] = 1.0
    m = kc.corner_metrics(c, r0[None], t0[None], tw, np.zeros(1), np.zeros((1, 2)))
    assert m["steering_ratio"][0] == pytest.approx(1.0, abs=1e-12)
    # swing axle: pivot on the centreline at height 0.2 m
    pivot = np.array([0.0, c.centreline_y, 0.2])
    omega = np.array([0.3, 0.0, 0.0])
    tw = np.zeros((1, 6, 2))
    tw[0, :3, 1] = np.cross(omega, t0 - pivot)
    tw[0, 3:, 1] = omega
    m = kc.corner_metrics(c, r0[None], t0[None], tw, np.zeros(1), np.zeros((1, 2)))
    np.testing.assert_allclose(m["roll_centre_height"][0], 0.2 - m["contact_z"][0], atol=1e-9)


def test_design_pose_of_the_report_models(res):
    """At the design pose the spin axis is lateral: camber = toe = 0 (atol 1e-12 rad)."""
    _, _, result = res
    assert abs(result.design["camber"]) < 1e-12 and abs(result.design["toe"]) < 1e-12


def test_static_camber_and_toe_from_the_file():
    """A file with static camber -1.5 deg and toe-in 0.25 deg reports them at the design pose."""
    with open(ROOT / "models" / "macpherson.toml", "rb") as fh:
        import tomllib

        doc = tomllib.load(fh)
    del doc["report_model"]
    doc["wheel"]["static_camber_deg"] = -1.5
    doc["wheel"]["static_toe_deg"] = 0.25
    geom, _ = geometry_from_document(doc)
    susp = build(geom, name="cambered")
    data = pinsusp.create_data(susp)
    m = kc.metrics_at(susp, data, pin.neutral(susp.model))
    np.testing.assert_allclose(m["camber"], np.radians(-1.5), rtol=0, atol=1e-12)
    np.testing.assert_allclose(m["toe"], np.radians(0.25), rtol=0, atol=1e-12)
    # the contact point is the file's, and lies below the wheel centre in the wheel plane
    np.testing.assert_allclose(m["contact_z"], iso(geom.hardpoints["p8"])[2], atol=1e-12)


def test_sweep_points_close_the_loops(res):
    """Every sweep point has |eta| < 1e-12 m and (s, y) at its target (atol 1e-12 m)."""
    susp, data, result = res
    y0 = result.start_y
    for sw in (result.travel, result.rack):
        for i, q in enumerate(sw.q):
            assert np.linalg.norm(kinematics.constraint_residual(susp, data, q)) < 1e-12
            s, y = kinematics.actuators(susp, data, q)
            if sw.name == "travel":
                np.testing.assert_allclose(
                    (s, y - y0), (0.0, np.linspace(-0.06, 0.06, 9)[i]), rtol=0, atol=1e-12
                )
            else:
                np.testing.assert_allclose(
                    (s, y), (np.linspace(-0.04, 0.04, 9)[i], y0), rtol=0, atol=1e-12
                )


def test_half_track_moves_the_centreline(res):
    """--half-track H puts the centreline at C_y(design) - H; the RC height follows the line."""
    susp, data, result = res
    other = kc.run_kc(
        susp, travel=(-0.06, 0.06), rack=(-0.04, 0.04), steps=9, data=data, half_track=0.75
    )
    np.testing.assert_allclose(other.centreline_y, result.design["contact_y"] - 0.75, atol=1e-12)
    c0, c1 = result.travel.columns, other.travel.columns
    # h = (C_y - y_c) v_y / v_z is affine in y_c: the ratio of the two heights' lever arms
    lever0 = c0["contact_y"] - result.centreline_y
    lever1 = c1["contact_y"] - other.centreline_y
    np.testing.assert_allclose(
        c1["roll_centre_height"] * lever0, c0["roll_centre_height"] * lever1, rtol=1e-10, atol=1e-12
    )


def test_shipped_file_gives_the_same_curves():
    """models/macpherson.toml gives the registry model's K&C curves.

    To rounding: atol 1e-10 in SI units, and rtol 1e-14 (about 50 ulp) for columns as
    large as the wheel rate (~1e5 N/m, where 1e-10 N/m is a few ulp).
    """
    a = kc.run_kc(pinsusp.load("macpherson"), steps=7)
    b = kc.run_kc(pinsusp.load(ROOT / "models" / "macpherson.toml"), steps=7)
    for sw_a, sw_b in ((a.travel, b.travel), (a.rack, b.rack)):
        for k, v in sw_a.columns.items():
            np.testing.assert_allclose(sw_b.columns[k], v, rtol=1e-14, atol=1e-10, err_msg=k)


def test_metrics_at_matches_the_sweep(res):
    """metrics_at(q) at a sweep point equals that point's columns (atol 1e-12)."""
    susp, data, result = res
    ref = {
        k: result.at_start[k]
        for k in ("y", "wheel_centre_x", "wheel_centre_y", "wheel_centre_z", "contact_y")
    }
    m = kc.metrics_at(susp, data, result.travel.q[2], reference=ref)
    for k, v in m.items():
        np.testing.assert_allclose(v, result.travel.columns[k][2], rtol=0, atol=1e-12, err_msg=k)


def test_cli_outputs(cli, tmp_path):
    """``pinsusp kc``: one JSON object, a CSV with both sweeps (SI), labelled PNG plots."""
    csv_path = tmp_path / "kc.csv"
    out = cli(
        "kc",
        "double_wishbone",
        "--steps",
        "5",
        "--json",
        "--csv",
        str(csv_path),
        "--plots",
        str(tmp_path / "plots"),
    )
    assert out.returncode == 0, out.stderr
    payload = json.loads(out.stdout)
    assert len(payload["travel_sweep"]["camber"]) == 5
    assert payload["units"]["camber"] == "rad" and payload["units"]["scrub_radius"] == "m"
    assert payload["start"]["pose"] == "equilibrium"
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["sweep", "s", "y"] and len(rows) == 11
    assert {r[0] for r in rows[1:]} == {"travel", "rack"}
    pngs = sorted(p for p in (tmp_path / "plots").glob("*.png") if "kc_sheet" not in p.name)
    assert len(pngs) == 2 * len(kc_metrics.PLOTTED_METRICS) == len(payload["plots"])
    for ext in ("png", "pdf"):  # the K&C sheet, one page per corner
        sheet = tmp_path / "plots" / f"{payload['model']}_kc_sheet.{ext}"
        assert sheet.stat().st_size > 10000 and str(sheet) in payload["sheet"]
    out = cli("kc", "macpherson", "--steps", "3", "--start", "design")
    assert out.returncode == 0 and "camber" in out.stdout and "deg" in out.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["--travel", "0.05", "-0.05"],
        ["--travel", "-0.6", "0.6"],
        ["--steps", "0"],
        ["--rack", "-0.3", "0.3"],
        ["--half-track", "-1"],
    ],
)
def test_cli_errors_are_one_line_exit_2(cli, args):
    """Bad ranges, unreachable sweeps, bad steps and half-track: exit 2 with one stderr line."""
    out = cli("kc", "macpherson", *args)
    assert out.returncode == 2, out.stdout
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
