"""Axles of bushed corners (docs/axle.md, "Bushed corners").

Each sweep point of a bushed axle is a static equilibrium with the bushings (wheel pads at
the targets, rack held); the statics carry the bushings as one more element.  Properties:

- the axle's left side, bar removed and rack held, *is* the bushed corner: every per-side
  column of parallel travel (camber, toe, bump steer, spring length, motion ratio, the rig's
  wheel rate with the bushings in series, ...) equals the corner's compliant K&C
  (``run_kc``, the corner file without its rack mounting so that its rack is held too);
- the right side is the left's mirror image (every column, steer opposite);
- stiff bushings: the deviation from the ideal-joint axle falls as 1/stiffness;
- the C++ predictor gives the Python loop's columns, and ``--json`` says the sweeps are
  static solves in Python (``conventions``).

Tolerances.  The corner's compliant sweep and the axle solve the same equilibrium to
|grad V + A^T mu| < 1e-9 N in two models; with bushing rates >= 3e5 N/m the configurations
then differ by < 1e-12 m: the pose columns agree to 1e-12 of max(1, |column|) (held: 1e-8).
The rate columns (:data:`RATES`) agree to 6.1e-7 relative (held: 2e-6), see RATES.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp import native
from pinsusp.analysis.kc import run_kc
from pinsusp.axle import load_axle, rig, side_kc
from pinsusp.axle.compliant import NOTE

MODELS = Path(__file__).resolve().parents[1] / "models"
TRAVEL, STEPS = (-0.04, 0.04), 3
PER_SIDE = (*side_kc.METRICS, "wheel_rate")


#: Columns from the tangents (per unit travel): the corner's compliant sweep takes them from
#: the KKT factors of the last Newton iterate (kept once the step is below its tolerance),
#: so they carry a relative error of that step times dK/dq / K: measured <= 6.1e-7.
RATES = ("bump_steer", "camber_gain", "motion_ratio", "spring_rate_at_wheel",
         "roll_centre_height", "steering_ratio", "wheel_rate")  # fmt: skip
RATE_RTOL = 2e-6


def _design_contact_y(axle) -> float:
    """The left contact point's world y at the neutral pose (the corner's half-track base)."""
    data = axle.model.createData()
    pin.framesForwardKinematics(axle.model, data, pin.neutral(axle.model))
    side = axle.sides[0]
    m = data.oMf[side.wheel_centre]
    a = m.rotation @ side.spin_axis
    up = np.array([0.0, 0.0, 1.0]) - a[2] * a
    return float((m.translation - side.radius * up / np.linalg.norm(up))[1])


def _tol(values, rel: float = 1e-8) -> float:
    return rel * max(1.0, float(np.max(np.abs(values))))


def _corner(tmp: Path, name: str, *, drop=("rack",), scale: float = 1.0, strip=False) -> Path:
    """A copy of models/<name>.toml: tables [bushings.<drop>] removed, the rest scaled.

    ``scale`` multiplies the five translational and conical rates of every bushing and
    zeroes the torsional one (whose stiff limit would lock the hinge); ``strip`` drops
    every bushing (the ideal-joint twin).
    """
    text = (MODELS / f"{name}.toml").read_text("utf-8").replace('report_model = "', '# "')
    blocks = re.split(r"\n(?=\[)", text)
    if strip:  # the bushings' own hardpoints (their centres) go with them
        names = re.findall(r"^\[bushings\.(\w+)\]", text, flags=re.M)
        blocks = [re.sub(rf"^(?:{'|'.join(names)}) = .*\n", "", b, flags=re.M)
                  if b.startswith("[hardpoints]") else b for b in blocks]  # fmt: skip
    out = []
    for b in blocks:
        head = b.split("]", 1)[0].lstrip("[")
        if head.startswith("bushings.") and (strip or head.removeprefix("bushings.") in drop):
            continue
        if head.startswith("bushings.") and scale != 1.0:

            def _scaled(m):
                v = [float(x) for x in m.group(1).split(",")]
                return "stiffness = " + repr([*(scale * x for x in v[:5]), 0.0])

            b = re.sub(r"stiffness = \[([^\]]*)\]", _scaled, b)
        out.append(b)
    path = tmp / f"{name}_{scale:g}_{strip}.toml"
    path.write_text("\n".join(out), "utf-8")
    return path


def _axle(tmp: Path, corner: Path, rack_line: str = "left_axis"):
    path = tmp / f"{corner.stem}_axle.toml"
    path.write_text(f'name = "{corner.stem}_axle"\ncorner = "{corner}"\ntrack = 1.5\n'
                    f'[steering]\nrack_ratio = 0.05\nrack_line = "{rack_line}"\n')  # fmt: skip
    return load_axle(path)


@pytest.mark.parametrize(
    "name", ["double_wishbone_bushed", "macpherson_bushed", "macpherson_bushed_rack"]
)
def test_left_side_is_the_bushed_corners_compliant_kc(tmp_path, name):
    """Parallel travel: the left side's columns = the corner's compliant run_kc (1e-8).

    ``macpherson_bushed_rack``: the tie-rod inner joints bushed, both on the shared rack
    (which carries the corners' two mass shares).
    """
    corner = _corner(tmp_path, name)
    axle = _axle(tmp_path, corner)
    assert axle.bushings is not None and len(axle.bushed) > 0
    cols = rig.columns(rig.run_test(axle, "parallel", travel=TRAVEL, steps=STEPS))
    kc = run_kc(axle.sides[0].corner, travel=TRAVEL, steps=STEPS, start="design",
                half_track=_design_contact_y(axle) - axle.centreline_y).travel.columns  # fmt: skip
    compared = 0
    for key in (*PER_SIDE, "camber", "toe"):
        col = side_kc.column_name("left", key)
        if key in kc and col in cols:
            rel = RATE_RTOL if key in RATES else 1e-8
            np.testing.assert_allclose(cols[col], kc[key], rtol=0, atol=_tol(kc[key], rel),
                                       err_msg=key)  # fmt: skip
            compared += 1
    assert compared >= 15
    # the bushings act: the design point's camber is off the ideal corner's 0 by > 0.1 deg
    assert abs(cols["left_camber_rad"][STEPS // 2]) > np.radians(0.1)


@pytest.mark.parametrize(
    "name", ["double_wishbone_bushed", "macpherson_bushed", "macpherson_bushed_rack"]
)
def test_right_side_mirrors_the_left(tmp_path, name):
    """A mirrored bushed axle (rack through the tie-rod inner points): right = left (1e-8)."""
    axle = _axle(tmp_path, MODELS / f"{name}.toml", rack_line="tie_rod_inner")
    cols = rig.columns(rig.run_test(axle, "parallel", travel=TRAVEL, steps=STEPS))
    for key in PER_SIDE:
        left, right = side_kc.column_name("left", key), side_kc.column_name("right", key)
        if left in cols:
            sign = -1.0 if key == "steer" else 1.0
            np.testing.assert_allclose(cols[right], sign * np.array(cols[left]), rtol=0,
                                       atol=_tol(cols[left]), err_msg=key)  # fmt: skip


def test_stiff_bushings_tend_to_the_ideal_axle_as_one_over_stiffness(tmp_path):
    """Bushing rates x 1e2 and x 1e3: |column - ideal| falls 10x per 10x of stiffness.

    Camber, toe and the wheel rate at the design point and +-40 mm (the DWB, torsional rates
    0); the deviation at x 1e3 is below 1e-3 of the column's scale, and the ratio of the two
    deviations is 10 within 20 % (first order in 1/k: the second order is 1e-2 of it).
    """
    ideal = rig.columns(rig.run_test(_axle(tmp_path, _corner(tmp_path, "double_wishbone_bushed",
                        strip=True)), "parallel", travel=TRAVEL, steps=STEPS))  # fmt: skip
    dev = []
    for scale in (1e2, 1e3):
        axle = _axle(tmp_path, _corner(tmp_path, "double_wishbone_bushed", scale=scale))
        cols = rig.columns(rig.run_test(axle, "parallel", travel=TRAVEL, steps=STEPS))
        dev.append(
            {
                k: np.abs(np.array(cols[k]) - ideal[k]).max()
                for k in ("left_camber_rad", "left_toe_rad", "left_wheel_rate_N_per_m")
            }
        )
    for k in dev[0]:
        scale = max(1.0, float(np.abs(ideal[k]).max())) if "rate" in k else 0.05
        assert dev[1][k] < 1e-3 * scale, k
        assert 8.0 < dev[0][k] / dev[1][k] < 12.0, (k, dev[0][k], dev[1][k])


def test_native_predictor_equals_python_and_json_says_so(tmp_path, monkeypatch, cli_json):
    """C++ rigid predictor + Python settle = Python loop (1e-8); --json names the static solve."""
    axle = _axle(tmp_path, MODELS / "macpherson_bushed.toml", rack_line="tie_rod_inner")
    if native.available():
        out = []
        for flag in ("1", "0"):
            monkeypatch.setenv("PINSUSP_NATIVE", flag)
            out.append(rig.columns(rig.run_test(axle, "opposite", travel=TRAVEL, steps=STEPS)))
        for c, slow in out[1].items():
            np.testing.assert_allclose(out[0][c], slow, rtol=0, atol=_tol(slow), err_msg=c)
        monkeypatch.delenv("PINSUSP_NATIVE")
    doc = cli_json("axle", axle.file.path, "--test", "static", "--fy", "1000", "1000")
    assert doc["conventions"]["bushed_corners"] == NOTE
    doc = cli_json("axle", axle.file.path, "--steps", "3")
    assert doc["conventions"].endswith(NOTE)
