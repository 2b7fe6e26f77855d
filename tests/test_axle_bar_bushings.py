"""The anti-roll bar's mount bushings (pinsusp.axle.bar_mounts, docs/axle.md).

Each bar half translates at its mount against the bushing's radial and axial rates (a
chain of prismatic joints under the half's hinge, the corner bushing's linear force
element on it).  The kinematics hold the chains at 0; the statics, the roll test's
stiffnesses, the wheel rates and the static-load compliance let them move.

The reference is the shipped MPS axle's bar with massless drop links (their weight
would load the mounts at the design pose) and the same bar with mount rates.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp.axle import bar as arb
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle
from pinsusp.axle.roll import rigid_tyre_roll_stiffness, run_roll
from pinsusp.axle.static_load import run_static
from pinsusp.axle.statics import AxleStatics
from pinsusp.axle.wheel_rate import wheel_rates

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
TOL = 1e-13

#: The drop link vertical and the arm (0.25 m) horizontal and longitudinal at the design
#: pose (tests/test_axle_bar.py's hand-formula case).
VERTICAL = {"mount": "[-0.27, 0.05, 0.03]", "arm_end": "[-0.02, 0.235, 0.03]",
            "link_end": "[-0.02, 0.235, 0.29]", "drop_link_mass": "0.0"}  # fmt: skip


def _text(**changes: str) -> str:
    """The MPS axle file (absolute corner path) with ``[anti_roll_bar]`` keys set."""
    text = (MODELS / "macpherson_axle.toml").read_text()
    text = text.replace('corner = "macpherson.toml"', f'corner = "{MODELS / "macpherson.toml"}"')
    head, table = text.split("[anti_roll_bar]")
    lines = table.splitlines()
    for key, value in changes.items():
        hit = [i for i, ln in enumerate(lines) if ln.startswith(f"{key} =")]
        if hit:
            lines[hit[0]] = f"{key} = {value}"
        else:
            lines.append(f"{key} = {value}")
    return head + "[anti_roll_bar]" + "\n".join(lines) + "\n"


def _axle(tmp_path: Path, name: str, **changes: str):
    path = tmp_path / f"{name}.toml"
    path.write_text(_text(**changes))
    return load_axle(path)


def _design_stiffness(axle) -> dict:
    """The roll test's rigid-tyre group stiffnesses at the design pose (N m/rad)."""
    data = ak.create_data(axle)
    design = ak.sweep(axle, data, [(0.0, 0.0, 0.0)], tol=TOL)[0]
    arms = np.array([m["contact"][1] - axle.centreline_y for m in design.sides])
    return rigid_tyre_roll_stiffness(AxleStatics(axle), axle, data, design.q, 0.0, arms, 0.0)


def test_the_model_has_the_chains_and_the_kinematics_hold_them(tmp_path):
    """Radial and axial rates add 3 translations per side; the kinematics do not move them.

    nv grows by 6 (2 radial + 1 axial per side), the loop rows do not: the chains are the
    held rows of the closure system, so opposite travel keeps them at 0 (1e-15 m) and the
    bar's twist equals the rigid bar's (1e-10 rad: two solves' termination, as
    tests/test_axle_bar.py's EQUAL).  A radial rate alone adds 2 per side.
    """
    rigid = _axle(tmp_path, "rigid", drop_link_mass="0.0")
    bushed = _axle(tmp_path, "bushed", drop_link_mass="0.0", mount_radial_n_per_m="2e6",
                   mount_axial_n_per_m="5e5")  # fmt: skip
    radial = _axle(tmp_path, "radial", mount_radial_n_per_m="2e6")
    assert bushed.model.nv == rigid.model.nv + 6 and radial.model.nv == rigid.model.nv + 4
    assert bushed.n_constraints == rigid.n_constraints and len(bushed.held) == 6
    ts = [(0.0, y, -y) for y in np.linspace(-0.05, 0.05, 5)]
    pbs = ak.sweep(bushed, ak.create_data(bushed), ts, tol=TOL)
    prs = ak.sweep(rigid, ak.create_data(rigid), ts, tol=TOL)
    for pb, pr in zip(pbs, prs, strict=True):
        assert np.abs(pb.q[list(bushed.held)]).max() < 1e-15
        assert abs(arb.twist(bushed, pb.q) - arb.twist(rigid, pr.q)) < 1e-10
    assert abs(arb.twist(rigid, pr.q)) > 0.1


def test_series_hand_formula(tmp_path):
    """Bar and mounts in series: 1/K_bar = r^2 / (2 k t'^2) + 1 / (k_r t'^2), t' = v_z t / 2.

    The hand-formula case (drop link vertical, arm r = 0.25 m along x): each side's drop
    link imposes the vertical displacement w = v_z a phi on its arm end (a = t/2 the
    contact point's lever, v_z the link end's vertical velocity per unit wheel travel), which
    the arm's rotation r dtheta and the mount's radial (vertical) translation F / k_r share;
    the bar half's end rate is 2 k / r^2 (theta = +-phi_t / 2 per side), the mount's k_r, in
    series, and the two sides' energies sum:

        K_bar = 2 (v_z t / 2)^2 / (r^2 / (2 k) + 1 / k_r) = (v_z t)^2 / 2 / (r^2/(2k) + 1/k_r).

    Exact at the symmetric design pose (zero bar torque: no preload terms; the link force
    is vertical, so the axial rate and the second radial direction take nothing).  v_z is
    measured from the rigid bar's K = k (v_z t / r)^2 (itself tested against the single
    corner in tests/test_axle_bar.py).  rtol 1e-6: the roll module's central difference
    (h^2 ~ 1e-8).  The mount here halves nothing small: k_r = 2e5 N/m takes ~16 %.
    """
    rigid = _axle(tmp_path, "rigid", **VERTICAL)
    bushed = _axle(tmp_path, "bushed", **VERTICAL, mount_radial_n_per_m="2e5",
                   mount_axial_n_per_m="5e4")  # fmt: skip
    k_rigid = _design_stiffness(rigid)["bar"]
    k_bushed = _design_stiffness(bushed)["bar"]
    k, r, kr = rigid.bar.rate, 0.25, 2e5
    vzt2 = k_rigid * r**2 / k  # (v_z t)^2
    hand = vzt2 / 2.0 / (r**2 / (2.0 * k) + 1.0 / kr)
    assert k_bushed == pytest.approx(hand, rel=1e-6)
    assert k_bushed < 0.9 * k_rigid


def test_stiff_mounts_approach_the_rigid_bar(tmp_path):
    """As the mount rates grow the results tend to the rigid bar's, as 1 / k_mount.

    Roll stiffness of the bar group (rigid tyres), the total roll stiffness (tyres in
    series, heave solved), the wheel rates and the static-load compliance matrix of the
    shipped bar: the relative deviation from the rigid bar's at 1e9 N/m is below 1e-4
    (the series formula predicts 2 k / (r^2 k_m) = 3.7e-5 for the bar group; measured
    3.8e-5, 1.0e-5, 8.1e-6, 1.9e-6) and shrinks 5-20x per 10x of rate (a first-order
    limit: 10x; measured 10.0x from 1e7 to 1e9).
    """
    rigid = _axle(tmp_path, "rigid", drop_link_mass="0.0")
    kb0 = run_roll(rigid, (-1.0, 1.0), 3).points[1].stiffness
    poses = ak.sweep(rigid, ak.create_data(rigid), [(0.0, 0.02, -0.015)], tol=TOL)
    wr0 = wheel_rates(rigid, poses, 0.0)
    c0 = run_static(rigid).compliance
    dev = {}
    for rate in (1e8, 1e9):
        a = _axle(tmp_path, f"k{rate:g}", drop_link_mass="0.0",
                  mount_radial_n_per_m=f"{rate:g}", mount_axial_n_per_m=f"{rate:g}")  # fmt: skip
        kb = run_roll(a, (-1.0, 1.0), 3).points[1].stiffness
        pa = ak.sweep(a, ak.create_data(a), [(0.0, 0.02, -0.015)], tol=TOL)
        wr = wheel_rates(a, pa, 0.0)
        c = run_static(a).compliance
        dev[rate] = np.array(
            [
                abs(kb["bar"] / kb0["bar"] - 1.0),
                abs(kb["total"] / kb0["total"] - 1.0),
                max(abs(wr[i][0] / wr0[i][0] - 1.0) for i in range(2)),
                np.max(np.abs(c - c0)) / np.max(np.abs(c0)),
            ]
        )
    assert np.all(dev[1e9] < 1e-4), dev[1e9]
    ratio = dev[1e8][:3] / dev[1e9][:3]
    assert np.all((ratio > 5.0) & (ratio < 20.0)), ratio
    assert dev[1e8][0] > 1e-6  # the mounts do soften the bar (the check can fail)


def test_total_is_the_series_of_suspension_and_tyres_with_bushed_mounts(tmp_path):
    """At phi = 0 the solved roll's total is 1/(1/K_suspension + 1/K_tyres) (rtol 1e-6).

    The total (dM/dphi of the tyres-in-series statics, mounts free) and the groups (the
    held-pad statics, mounts free) are different solves: they agree only if both include
    the mounts.  The bar group is below the rigid bar's (mounts in series).
    """
    bushed = _axle(tmp_path, "bushed", drop_link_mass="0.0", mount_radial_n_per_m="5e5",
                   mount_axial_n_per_m="5e5")  # fmt: skip
    rigid = _axle(tmp_path, "rigid", drop_link_mass="0.0")
    k = run_roll(bushed, (-1.0, 1.0), 3).points[1].stiffness
    k0 = run_roll(rigid, (-1.0, 1.0), 3).points[1].stiffness
    assert k["total"] == pytest.approx(1.0 / (1.0 / k["suspension"] + 1.0 / k["tyres"]),
                                       rel=1e-6)  # fmt: skip
    assert k["bar"] < 0.97 * k0["bar"] and k["springs"] == pytest.approx(k0["springs"], rel=1e-9)


def test_compliance_matrix_stays_reciprocal(tmp_path):
    """With bushed mounts the static-load compliance is symmetric (Maxwell-Betti).

    Measured by finite loads (+-10 N, each its own solve, tol 1e-10 N) independently of the
    KKT tangent the test reports; both symmetric and equal to 1e-6 of the largest entry (as
    tests/test_axle_statics.py: the difference's dF^2 truncation).  The mounts must change
    the cross-side entry (the bar's coupling) by more than 0.1 %.
    """
    from pinsusp.axle.static_load import _DIRS, _dead, load_points
    from pinsusp.axle.statics import equilibrium

    axle = _axle(tmp_path, "bushed", mount_radial_n_per_m="3e5", mount_axial_n_per_m="1e5")
    run = run_static(axle)
    st0 = run.unloaded
    data = ak.create_data(axle)
    pts = load_points(axle, data, st0.q, "contact")

    def disp(q):
        pin.forwardKinematics(axle.model, data.pin, q)
        out = []
        for i, ax in _DIRS:
            oj = data.pin.oMi[pts[i][0]]
            out.append((oj.rotation @ pts[i][1] + oj.translation)[ax])
        return np.array(out)

    c = np.zeros((4, 4))
    for k, (i, ax) in enumerate(_DIRS):
        us = []
        for sign in (1.0, -1.0):
            fx, fy = [0.0, 0.0], [0.0, 0.0]
            (fx if ax == 0 else fy)[i] = sign * 10.0
            prob = AxleStatics(axle, loads=_dead(pts, fx, fy))
            st = equilibrium(prob, st0.state.q, st0.state.mu, factor=1.0, tol=1e-10)
            us.append(disp(st.q))
        c[:, k] = (us[0] - us[1]) / 20.0
    big = np.max(np.abs(c))
    assert np.max(np.abs(c - c.T)) < 1e-6 * big
    assert np.max(np.abs(c - run.compliance)) < 1e-6 * big
    c0 = run_static(_axle(tmp_path, "rigid")).compliance
    assert abs(c[0, 2] / c0[0, 2] - 1.0) > 1e-3


@pytest.mark.parametrize("key", ["mount_radial_n_per_m", "mount_axial_n_per_m"])
def test_bad_mount_rate_is_one_line_exit_2(tmp_path, cli, key):
    """A non-positive mount rate: one line naming the file and the key, exit 2."""
    path = tmp_path / "bad.toml"
    path.write_text(_text(**{key: "-1.0"}))
    r = cli("axle", str(path), "--test", "roll")
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert f"anti_roll_bar.{key}" in r.stderr and str(path) in r.stderr


def test_a_vehicle_takes_bushed_bar_mounts(tmp_path, cli):
    """A vehicle file whose axle has bar mount bushings runs ``pinsusp vehicle``: exit 0.

    (It was refused before the four-post model carried the chains; the four-post checks
    are tests/test_four_post_bar_mounts.py.)
    """
    vehicle = (MODELS / "macpherson_sta_vehicle.toml").read_text()
    for name in ("semi_trailing_arm_axle.toml", "semi_trailing_arm.toml", "macpherson.toml"):
        (tmp_path / name).write_text((MODELS / name).read_text())
    (tmp_path / "macpherson_axle.toml").write_text(
        _text(mount_radial_n_per_m="2e6").replace(
            f"{MODELS / 'macpherson.toml'}", "macpherson.toml"
        )
    )
    path = tmp_path / "car.toml"
    path.write_text(vehicle)
    r = cli("vehicle", str(path), "--motion", "roll")
    assert r.returncode == 0 and not r.stderr, r.stderr


def test_force_roll_centre_relation_holds_with_bushed_mounts(tmp_path):
    """In roll, z_f = z_K - (y_K - y_c) J / F with the mounts free (docs/axle.md).

    The pads hold the corners, so the lateral loads reach no mount chain: the multipliers'
    change solves A^T dmu = load gradient exactly though A is not square (least squares of
    a consistent system).  At phi = +-2 deg the relation holds to 1e-9 m (as
    tests/test_axle_roll.py's), the correction being > 1 mm.
    """
    from pinsusp.axle.force_rc import force_roll_centre

    axle = _axle(tmp_path, "bushed", mount_radial_n_per_m="3e5", mount_axial_n_per_m="1e5")
    run = run_roll(axle, (-2.0, 2.0), 3)
    data = ak.create_data(axle)
    for p in (run.points[0], run.points[-1]):
        rc = p.pose.roll_centre
        f = force_roll_centre(axle, data, p.state.q, 0.0, p.pose, p.state.tyre_forces)
        correction = rc.lateral * f.net_jacking / sum(f.lateral_forces)
        assert abs(f.z - (rc.z - correction)) < 1e-9
        assert abs(correction) > 1e-3
