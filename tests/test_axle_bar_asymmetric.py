"""An anti-roll bar that differs left and right (``right_mount``, ``right_arm_end``, ...).

The right side's points default to the left's mirrored; ``right_<point>`` gives the right
one as its mirror image (a left-hand point, as a ``right`` corner file).  An asymmetric bar
twists in parallel travel and loads the two sides differently, only through its geometry:
one torsion T between the halves, each half in moment balance about the bar's axis.

The case: the shipped MPS axle's bar with massless drop links (their weight would add its
own moments), the right arm 0.30 m instead of 0.25 m (its arm end and link end 50 mm
further forward).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinsusp.axle import bar as arb
from pinsusp.axle import bar_motion, load_axle
from pinsusp.axle import kinematics as ak
from pinsusp.axle.static_load import run_static
from pinsusp.axle.statics import AxleStatics, equilibrium

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
TOL = 1e-13
LONG_RIGHT = {"right_arm_end": "[0.03, 0.20, 0.03]", "right_link_end": "[0.03, 0.235, 0.29]"}


def _text(bar: bool = True, **changes: str) -> str:
    """The MPS axle file (absolute corner path, massless drop links), keys added or set."""
    text = (MODELS / "macpherson_axle.toml").read_text()
    text = text.replace('corner = "macpherson.toml"', f'corner = "{MODELS / "macpherson.toml"}"')
    head, table = text.split("[anti_roll_bar]")
    if not bar:
        return head
    lines = table.splitlines()
    for key, value in {"drop_link_mass": "0.0", **changes}.items():
        hit = [i for i, ln in enumerate(lines) if ln.startswith(f"{key} =")]
        if hit:
            lines[hit[0]] = f"{key} = {value}"
        else:
            lines.append(f"{key} = {value}")
    return head + "[anti_roll_bar]" + "\n".join(lines) + "\n"


def _axle(tmp_path: Path, name: str, bar: bool = True, **changes: str):
    path = tmp_path / f"{name}.toml"
    path.write_text(_text(bar, **changes))
    return load_axle(path)


def test_explicit_mirrored_right_points_are_the_default(tmp_path):
    """``right_*`` equal to the left's points give the default bar: equal twists (1e-12 rad)."""
    plain = _axle(tmp_path, "plain")
    same = _axle(
        tmp_path,
        "same",
        right_mount="[-0.27, 0.05, 0.02]",
        right_arm_end="[-0.02, 0.20, 0.03]",
        right_link_end="[-0.02, 0.235, 0.29]",
    )
    ts = [(0.0, y, -y) for y in np.linspace(-0.05, 0.05, 5)]
    for a, b in zip(ak.sweep(plain, ak.create_data(plain), ts, tol=TOL),
                    ak.sweep(same, ak.create_data(same), ts, tol=TOL), strict=True):  # fmt: skip
        assert abs(arb.twist(plain, a.q) - arb.twist(same, b.q)) < 1e-12


def test_an_asymmetric_bar_twists_in_parallel_travel(tmp_path):
    """Unequal arms turn the halves by unequal angles in parallel travel (> 0.5 deg at 50 mm).

    The symmetric bar's parallel twist is 0 to 1e-10 rad (tests/test_axle_bar.py); the
    longer right arm turns less per mm of link travel: |dphi/dy_R| < |dphi/dy_L| by the arm
    ratio to within the links' geometry (between 0.7 and 0.95 of it; 0.25/0.30 = 0.83).
    """
    axle = _axle(tmp_path, "asym", **LONG_RIGHT)
    data = ak.create_data(axle)
    poses = ak.sweep(axle, data, [(0.0, 0.0, 0.0), (0.0, 0.05, 0.05)], tol=TOL)
    assert abs(arb.twist(axle, poses[0].q)) < 1e-12
    assert abs(arb.twist(axle, poses[1].q)) > np.radians(0.5)
    rl, rr = bar_motion.motion_ratio(axle, data, poses[0].q)["twist_rate"]
    assert 0.7 < abs(rr / rl) < 0.95


def test_each_half_is_in_moment_balance_about_the_bar_axis(tmp_path):
    """Statics on pads at (+20, -15) mm: u . (r_i x f_i) = -+T for each massless half.

    The half carries the torsion (-T on the left, +T on the right about u), the drop link's
    force f_i at its arm end (the cut's multiplier, world axes: the link is a two-force
    member) and the hinge's reaction (no moment about u).  Both sides' moments equal T in
    size to 1e-6 relative (solves to 1e-9 N on ~500 N m), while the link forces differ by
    the arms (> 10 %); and by virtual work each pad force differs from the bar-free axle's
    by T dphi/dy_i (1e-6 N), unequal on the two sides.
    """
    import pinocchio as pin

    axle = _axle(tmp_path, "asym", **LONG_RIGHT)
    plain = _axle(tmp_path, "plain", bar=False)
    ground = (0.02, -0.015)
    st, st0 = (equilibrium(AxleStatics(a, ground=ground, hold=(True, True))) for a in (axle, plain))
    q, mu = st.q, st.state.mu
    t = arb.torque(axle, q)
    b = axle.bar
    pd = axle.model.createData()
    pin.framesForwardKinematics(axle.model, pd, q)
    mount = [np.array(pd.oMi[axle.model.getJointId(f"{s}_anti_roll_bar_theta")].translation)
             for s in ("left", "right")]  # fmt: skip
    moments, forces = [], []
    for i in range(2):
        f = mu[3 * b.cut[i] : 3 * b.cut[i] + 3]
        r = pd.oMf[b.arm_end[i]].translation - mount[i]
        moments.append(float(b.axis @ np.cross(r, f)))
        forces.append(float(np.linalg.norm(f)))
    assert abs(t) > 50.0
    for m in moments:
        assert abs(abs(m) / abs(t) - 1.0) < 1e-6
    assert moments[0] * moments[1] < 0.0  # opposite torques on the two halves
    assert abs(forces[1] / forces[0] - 1.0) > 0.1
    rates = bar_motion.motion_ratio(axle, ak.create_data(axle), q)["twist_rate"]
    for i in range(2):
        assert abs(st.tyre_forces[i] - st0.tyre_forces[i] - t * rates[i]) < 1e-6
    assert abs(abs(rates[1] / rates[0]) - 1.0) > 0.05


def test_compliance_stays_reciprocal_with_an_asymmetric_bar(tmp_path):
    """The static compliance stays symmetric with an asymmetric bar (Maxwell-Betti).

    1e-9 of its largest entry (the KKT tangent; measured 1.6e-12), while the left and right
    diagonal entries differ (> 1e-4 relative, measured 1.8 %: the test sees the bar).
    """
    c = run_static(_axle(tmp_path, "asym", **LONG_RIGHT)).compliance
    big = np.max(np.abs(c))
    assert np.max(np.abs(c - c.T)) < 1e-9 * big
    assert abs(c[0, 0] / c[2, 2] - 1.0) > 1e-4


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"right_arm_end": "[-0.27, 0.20, 0.02]"}, "anti_roll_bar.right_arm_end"),
        ({"right_link_end": "[-0.02, 0.20, 0.03]"}, "anti_roll_bar.right_link_end"),
        ({"right_mount": "[-0.27, -0.80, 0.02]"}, "anti_roll_bar.right_mount"),
    ],
)
def test_bad_right_points_are_one_line_exit_2(tmp_path, cli, changes, key):
    """Bad right points: one line naming the file and the key, exit 2.

    A right arm end on the axis, a right drop link of zero length, a right mount across
    the centreline.
    """
    path = tmp_path / "bad.toml"
    path.write_text(_text(**changes))
    r = cli("axle", str(path), "--test", "parallel")
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert key in r.stderr and str(path) in r.stderr


def test_a_right_corner_file_takes_the_bar_points_given_with_it(tmp_path):
    """With ``right = FILE`` the bar's right points are the file's data, not the corner's.

    The right corner moved 10 mm forward (every point of models/macpherson.toml) and the
    bar's right points moved with it (``right_*`` = the left's + 10 mm in x): at the design
    pose the right drop link sits on the moved knuckle as on the mirrored one, so its
    drop-link ratio (the link end's velocity along the link per unit travel) equals the
    mirrored axle's (1e-9 m/m: two solves; measured equal to 16 digits); without ``right_*``
    the left's points mirrored put the link 10 mm behind on the moved knuckle, and the ratio
    differs (> 1e-5; measured 0.90650 against 0.90276).
    """
    from test_axle_model import _shifted

    (tmp_path / "right.toml").write_text(_shifted(MODELS / "macpherson.toml", 0.01))
    moved = {
        "right_mount": "[-0.26, 0.05, 0.02]",
        "right_arm_end": "[-0.01, 0.20, 0.03]",
        "right_link_end": "[-0.01, 0.235, 0.29]",
    }
    ratios = []
    for name, changes in (("plain", {}), ("moved", moved), ("blind", {})):
        text = _text(**changes)
        if name != "plain":
            text = text.replace("[steering]", 'right = "right.toml"\n\n[steering]')
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        axle = load_axle(path)
        data = ak.create_data(axle)
        q = ak.sweep(axle, data, [(0.0, 0.0, 0.0)], tol=TOL)[0].q
        ratios.append(bar_motion.motion_ratio(axle, data, q)["drop_link_ratio"][1])
    assert abs(ratios[1] - ratios[0]) < 1e-9
    assert abs(ratios[2] - ratios[0]) > 1e-5
