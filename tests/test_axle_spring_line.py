"""An axle of corners whose coil spring is on its own line (``[spring] top/bottom/parts``).

The corner ``models/double_wishbone_spring_line.toml`` carries its spring from a chassis
point to a lower-arm point, not on the spring leg; each side of the axle carries it between
the frames ``<side>_spring_end_top/_bottom`` (the file's points, mirrored on the right).
Properties with a known answer: the axle's left side, bar removed and rack held, *is* the
corner, so its statics (tyre and spring forces, ride height) and its K&C columns in parallel
travel (spring length, motion ratio, the rig's wheel rate, ...) equal the corner's; the
mirrored right side equals the left; the springs' roll stiffness is the corner's wheel rate
at the track; the C++ sweep gives the Python loop's columns.

Tolerances: as tests/test_axle_statics.py (solves to |grad V + A^T mu| < 1e-9 N: forces
1e-6 N, coordinates 1e-9) and tests/test_axle_outputs.py (1e-9 of max(1, |column|) in SI:
the same linkage solved to 1e-12 m in two Pinocchio models).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp import native
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.analysis.kc import run_kc
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle, rig, side_kc
from pinsusp.axle.roll import rigid_tyre_roll_stiffness
from pinsusp.axle.statics import AxleStatics, equilibrium

MODELS = Path(__file__).resolve().parents[1] / "models"
CORNER = MODELS / "double_wishbone_spring_line.toml"
SHIPPED = MODELS / "double_wishbone_spring_line_axle.toml"
TRAVEL, STEPS = (-0.05, 0.05), 7
PER_SIDE = (*side_kc.METRICS, "wheel_rate")


def _tol(values) -> float:
    return 1e-9 * max(1.0, float(np.max(np.abs(values))))


@pytest.fixture(scope="module")
def axle(tmp_path_factory):
    """The shipped axle without its bar, the rack on the corner's own axis."""
    path = tmp_path_factory.mktemp("spring_line") / "axle.toml"
    path.write_text(f'name = "line_axle"\ncorner = "{CORNER}"\ntrack = 1.5\n'
                    '[steering]\nrack_ratio = 0.05\nrack_line = "left_axis"\n')  # fmt: skip
    return load_axle(path)


def test_the_springs_act_between_the_files_points(axle):
    """Each side's spring frames sit at the file's top/bottom (right: mirrored), 1e-12 m.

    The line is 0.06-0.09 m from the spring leg's o3-p7 (more than 1 cm: the check can
    fail), and the statics' spring length at the design pose is |top - bottom| - l7.
    """
    data = axle.model.createData()
    pin.framesForwardKinematics(axle.model, data, pin.neutral(axle.model))
    line = axle.sides[0].corner.geometry.extras["spring_line"]
    want = [axle.to_world(p) for p in line.points]
    for side in axle.sides:
        for f, w in zip(side.spring, want, strict=True):
            got = data.oMf[f].translation
            mirrored = np.array([w[0], 2 * axle.centreline_y - w[1], w[2]])
            assert np.abs(got - (w if side.name == "left" else mirrored)).max() < 1e-12
        leg = [data.oMf[axle.frames[f"{side.name}_{p}"]].translation for p in ("o3", "p7")]
        ends = [data.oMf[f].translation for f in side.spring]
        assert min(np.linalg.norm(a - b) for a, b in zip(leg, ends, strict=True)) > 0.01
    st = equilibrium(AxleStatics(axle, hold=(True, True)), tol=1e-9)
    l7 = axle.sides[0].corner.geometry.forces.l7
    assert abs(st.spring_lengths[0] - (line.design_length - l7)) < 1e-9


def test_each_side_is_the_corners_equilibrium(axle):
    """Equal grounds: tyre and spring forces (1e-6 N), the ride height and q equal the corner's."""
    st = equilibrium(AxleStatics(axle), tol=1e-9)
    corner = axle.sides[0].corner
    ref = static_equilibrium(corner, tol=1e-9)
    for i in range(2):
        assert abs(st.tyre_forces[i] - ref.tyre_force) < 1e-6
        assert abs(st.spring_forces[i] - ref.spring_force) < 1e-6
        assert abs(st.spring_lengths[i] - ref.spring_length) < 1e-9
    for name, k in corner.joint_q.items():
        j = axle.joint_q.get(f"left_{name}", axle.joint_q.get(name))
        assert abs(st.q[j] - ref.q[k]) < 1e-9, name
    data = axle.model.createData()
    pin.framesForwardKinematics(axle.model, data, st.q)
    wc = [data.oMf[s.wheel_centre].translation for s in axle.sides]
    mirror = np.array([ref.wheel_centre[0], 2 * axle.centreline_y - ref.wheel_centre[1],
                       ref.wheel_centre[2]])  # fmt: skip
    assert np.abs(wc[0] - ref.wheel_centre).max() < 1e-9
    assert np.abs(wc[1] - mirror).max() < 1e-9


def test_parallel_travel_is_the_corner_kc(axle):
    """Left side in parallel travel = the corner's run_kc sweep, every column it has."""
    cols = rig.columns(rig.run_test(axle, "parallel", travel=TRAVEL, steps=STEPS))
    ref = side_kc.side_constants(axle)[0].reference
    kc = run_kc(axle.sides[0].corner, travel=TRAVEL, steps=STEPS, start="design",
                half_track=ref["contact_y"] - axle.centreline_y).travel.columns  # fmt: skip
    for name in ("spring_length", "motion_ratio", "spring_rate_at_wheel", "wheel_rate"):
        assert name in kc
    for name in (*PER_SIDE, "camber", "toe"):
        col = side_kc.column_name("left", name)
        assert (col in cols) == (name in kc), name
        if name in kc:
            np.testing.assert_allclose(cols[col], kc[name], rtol=0, atol=_tol(kc[name]),
                                       err_msg=name)  # fmt: skip


def test_shipped_axle_sides_mirror_in_parallel_travel():
    """The shipped axle (bar, rack through the tie-rod inner points): right = left per column.

    The steer angle, ISO + left on both sides, is opposite; 1e-9 of max(1, |column|).
    (The bar-free fixture's rack runs on the left corner's tilted axis, not mirrored: its
    steering ratios differ left and right by design.)
    """
    cols = rig.columns(rig.run_test(load_axle(SHIPPED), "parallel", travel=TRAVEL, steps=STEPS))
    assert "right_spring_length_m" in cols
    for k in PER_SIDE:
        left, right = side_kc.column_name("left", k), side_kc.column_name("right", k)
        if left in cols:
            sign = -1.0 if k == "steer" else 1.0
            np.testing.assert_allclose(cols[right], sign * np.array(cols[left]), rtol=0,
                                       atol=_tol(cols[left]), err_msg=k)  # fmt: skip


def test_spring_roll_stiffness_is_the_wheel_rate_at_the_track(axle):
    """Rigid tyres, design pose: K_springs + K_gravity = 1/2 t^2 K_w (rtol 1e-6, test_axle_roll)."""
    data = ak.create_data(axle)
    design = ak.sweep(axle, data, [(0.0, 0.0, 0.0)])[0]
    arms = np.array([m["contact"][1] - axle.centreline_y for m in design.sides])
    q = ak.solve(axle, data, (0.0, 0.0, 0.0), tol=1e-13)
    k = rigid_tyre_roll_stiffness(AxleStatics(axle), axle, data, q, 0.0, arms, 0.0)
    kw = float(run_kc(axle.sides[0].corner, start="design", travel=(-0.01, 0.01),
                      steps=3).travel.columns["wheel_rate"][1])  # fmt: skip
    t = arms[0] - arms[1]
    assert k["springs"] + k["gravity"] == pytest.approx(0.5 * t**2 * kw, rel=1e-6)
    assert math.isfinite(kw) and kw > 1e4


def test_native_sweep_equals_python(monkeypatch):
    """The C++ sweep's per-side columns (bar and all) = the Python loop's, 1e-9 of the largest."""
    if not native.available():
        if os.environ.get("CI") == "true":
            pytest.fail("pinsusp.native._native not built and CI=true")
        pytest.skip("pinsusp.native._native not built")
    axle = load_axle(SHIPPED)
    out = []
    for flag in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", flag)
        out.append(rig.columns(rig.run_test(axle, "opposite", travel=TRAVEL, steps=5)))
    assert "left_spring_length_m" in out[1]
    for c, slow in out[1].items():
        np.testing.assert_allclose(out[0][c], slow, rtol=0, atol=_tol(slow), err_msg=c)


def test_shipped_axle_roll_with_the_bar(tmp_path, cli_json):
    """The shipped axle's roll test: springs and gravity as without the bar, plus a bar group.

    At phi = 0 the springs' and gravity's groups are those of the same axle without its bar
    (the symmetric ride pose leaves the bar untwisted and the rigid-tyre roll path does not
    depend on it; rtol 1e-6, the roll module's central difference).
    """
    text = SHIPPED.read_text("utf-8")
    plain = tmp_path / "plain.toml"
    plain.write_text(text.split("\n# the anti-roll bar")[0].replace(
        'corner = "double_wishbone_spring_line.toml"', f'corner = "{CORNER}"'))  # fmt: skip
    groups = []
    for path in (SHIPPED, plain):
        cols = cli_json("axle", str(path), "--test", "roll", "--steps", "3")["columns"]
        mid = len(cols["roll_stiffness_springs_Nm_per_deg"]) // 2
        groups.append({g: cols.get(f"roll_stiffness_{g}_Nm_per_deg", [0.0] * 3)[mid]
                       for g in ("springs", "gravity", "bar")})  # fmt: skip
    bar, free = groups
    assert bar["springs"] + bar["gravity"] == pytest.approx(
        free["springs"] + free["gravity"], rel=1e-6)  # fmt: skip
    assert bar["bar"] > 10.0 and free["bar"] == 0.0
