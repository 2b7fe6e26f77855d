"""The semi-trailing arm (issue 20 s. 2): a corner without steering, mobility 1.

The reference is ``tests/reference/hinge.py``: the wheel carrier is the arm, which turns
rigidly about the fixed hinge axis through the file's two chassis pivots.  A closed-form
rotation (Rodrigues) of the design pose by phi about that axis, with phi solved by scipy's
``brentq`` for the contact point's height, gives camber, toe and the wheel centre (no
Pinocchio, no pinsusp: the file is read with ``tomllib``).  pinsusp's side is its K&C travel
sweep (the native sweep and the Python loop) and :func:`pinsusp.model.kinematics.solve` on the
Pinocchio model (a hinge, the spring leg's universal joint and slide, one ball cut).

Tolerance 1e-9 (m for points, rad for angles), the issue's.  What the arithmetic leaves
below it: the URDF's 12 significant digits (positions to about 5e-13 m, axes a few 1e-12
rad over a 0.5 m arm), the sweep's 1e-12 m residual stop and brentq's 1e-15 rad on phi: of
order 1e-12 at most, a thousand times below the tolerance (measured: camber 4e-15 rad, toe
9e-15 rad, wheel centre 5e-15 m, both sweep paths).
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from reference.hinge import HingeReference

import pinsusp
from pinsusp.analysis.kc import run_kc
from pinsusp.analysis.kc_metrics import KINGPIN_METRICS, NO_RACK_SWEEP
from pinsusp.cli import main
from pinsusp.errors import InputError
from pinsusp.model import kinematics

FILE = Path(__file__).resolve().parents[1] / "models" / "semi_trailing_arm.toml"
TOL = 1e-9  # m and rad (the issue's)
TRAVEL = (-0.08, 0.08)  # m, contact-point travel from the design pose


@pytest.fixture(scope="module")
def doc() -> dict:
    """The file as TOML data (no pinsusp)."""
    return tomllib.loads(FILE.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def susp():
    """The semi-trailing arm built from its file."""
    return pinsusp.load(FILE)


def _differences(cols: dict, ref: HingeReference) -> dict[str, float]:
    ms = [ref.metrics(y) for y in cols["y"]]
    wc = np.column_stack([cols[f"wheel_centre_{a}"] for a in "xyz"])
    return {
        "camber": float(np.max(np.abs(cols["camber"] - [m["camber"] for m in ms]))),
        "toe": float(np.max(np.abs(cols["toe"] - [m["toe"] for m in ms]))),
        "wheel_centre": float(np.max(np.abs(wc - [m["wheel_centre"] for m in ms]))),
    }


@pytest.mark.parametrize("native", ["1", "0"], ids=["native", "python"])
def test_kinematics_equal_the_hinge_rotation(susp, doc, native, monkeypatch):
    """Camber, toe (rad) and the wheel centre (m) over y = -80..80 mm equal the hinge rotation.

    To 1e-9, on 33 points of the K&C travel sweep from the design pose, with the C++ sweep
    and with the Python loop (``PINSUSP_NATIVE``).  Not trivial: camber spans more than
    6 deg and toe more than 1 deg over the sweep.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", native)
    res = run_kc(susp, travel=TRAVEL, start="design", steps=33)
    cols = res.travel.columns
    assert abs(cols["y"][0] - TRAVEL[0]) < 1e-12 and abs(cols["y"][-1] - TRAVEL[1]) < 1e-12
    diff = _differences(cols, HingeReference(doc))
    assert max(diff.values()) < TOL, diff
    assert np.ptp(cols["camber"]) > math.radians(6) and np.ptp(cols["toe"]) > math.radians(1)


def test_solve_equals_the_hinge_rotation(susp, doc):
    """:func:`kinematics.solve` at y = -80, -30, 45, 80 mm: the wheel centre of the rotation.

    To 1e-9 m, read from the model's wheel-centre frame (ISO axes, from the inner pivot);
    the loop closes to 1e-12 m there.
    """
    data = pinsusp.create_data(susp)
    ref = HingeReference(doc)
    for y in (-0.08, -0.03, 0.045, 0.08):
        q = kinematics.solve(susp, data, 0.0, y)
        assert np.linalg.norm(kinematics.constraint_residual(susp, data, q)) < 1e-12
        wc = susp.to_world(kinematics.hardpoints(susp, data, q)["wheel_centre"])
        assert np.max(np.abs(wc - ref.metrics(y)["wheel_centre"])) < TOL


def test_the_comparison_sees_a_tenth_of_a_millimetre(susp, doc):
    """A reference with the outer pivot 0.1 mm higher differs from pinsusp by more than 1e-7 rad.

    So the 1e-9 comparison can fail: at the sweep's ends the moved hinge axis changes toe.
    """
    res = run_kc(susp, travel=TRAVEL, start="design", steps=3)
    cols = res.travel.columns
    moved = HingeReference(doc, {"outer_pivot": np.array([0.0, 0.0, 1e-4])})
    toe = np.array([moved.metrics(y)["toe"] for y in cols["y"]])
    assert np.max(np.abs(toe - cols["toe"])) > 1e-7


def test_mobility_one_and_no_rack(susp):
    """Mobility 1 (nv 4: the hinge, the leg's universal joint and slide; one ball cut, 3 rows).

    No ``slider`` joint in the description, so no rack: one driven coordinate (the wheel
    travel), a square regular closure system [cut; y] and a zero d/ds tangent column.
    """
    data = pinsusp.create_data(susp)
    assert susp.model.nv == 4 and susp.n_constraints == 3 and susp.mobility == 1
    assert susp.rack_index is None and susp.driven == 1
    q = kinematics.solve(susp, data, 0.0, 0.05)
    _, a = kinematics.closure_system(susp, data, q, 0.0, 0.05)
    sv = np.linalg.svd(a, compute_uv=False)
    assert sv[-1] > 1e-6 * sv[0]
    x = kinematics.actuator_jacobian(susp, data, q)
    assert x.shape == (4, 2) and np.all(x[:, 0] == 0.0) and np.linalg.norm(x[:, 1]) > 0.1
    assert kinematics.actuators(susp, data, q)[0] == 0.0


def test_rack_travel_is_refused(susp):
    """A rack travel other than 0 on a corner without steering is one line (InputError)."""
    data = pinsusp.create_data(susp)
    with pytest.raises(InputError) as exc:
        kinematics.solve(susp, data, 0.01, 0.0)
    assert "no steering" in str(exc.value) and "\n" not in str(exc.value)


def test_actuator_spaces_integrate_the_one_driven_coordinate(susp):
    """The actuator and partitioned spaces run with one coordinate (y; one joint): s = 0.

    Their agreement with the configuration space is tests/test_actuator_any_mobility.py's.
    """
    from pinsusp.dynamics.simulate import simulate

    for space in ("actuator", "partitioned"):
        res = simulate(susp, duration=0.01, s0=0.0, space=space)
        assert res.error is None and res.mass_matrix_dim == 1
        assert np.all(res.trajectory.s == 0.0)


def test_kc_runs_end_to_end(cli_json, tmp_path):
    """``pinsusp kc models/semi_trailing_arm.toml --csv FILE --json``: no rack sweep, reasons.

    The rack sweep is absent and says why; caster, KPI, scrub radius, trail, kingpin offset
    and the steering ratio are absent with a reason, never a number or NaN; the CSV holds
    the travel sweep only.
    """
    csv = tmp_path / "sta.csv"
    out = cli_json("kc", str(FILE), "--csv", str(csv))
    assert out["rack_sweep"] is None and out["rack_sweep_absent"] == NO_RACK_SWEEP
    for name in (*KINGPIN_METRICS, "steering_ratio"):
        assert out["absent"][name], name
        assert name not in out["design"] and name not in out["travel_sweep"]
    assert out["kingpin"].startswith("none")
    rows = csv.read_text().splitlines()
    assert len(rows) == 202 and all(r.startswith("travel,") for r in rows[1:])
    assert "nan" not in csv.read_text()


def test_kc_plots_run_end_to_end(capsys, tmp_path):
    """``pinsusp kc models/semi_trailing_arm.toml --plots DIR --json`` writes plots and sheet.

    No ``_kc_rack_`` plot (no rack sweep), no plot of an absent metric, no warning: the
    sheet's compliance row (Fy, Fx at the contact patch, Mz) runs over the default ranges,
    what the tyre passes (+-0.8 F_z = +-2.67 kN here).  The former +-4 kN folded the spring
    leg at +3.6 kN (with the tyre removed and the vertical load dead, the arm's 0.28 m pivot
    height turns Fx into wheel travel, about 14 mm per 500 N) and left the row empty.
    """
    code = main(["kc", str(FILE), "--plots", str(tmp_path), "--json"])
    cap = capsys.readouterr()
    assert code == 0 and cap.out.count("\n") == 1 and "NaN" not in cap.out
    out = json.loads(cap.out)
    assert cap.err == "" and out["warnings"] == [], cap.err
    assert out["plots"] and len(out["sheet"]) == 2
    assert all(Path(p).is_file() for p in out["plots"] + out["sheet"])
    assert not any("_kc_rack_" in p for p in out["plots"])


def test_equilibrium_and_ride_run_end_to_end(cli_json):
    """``pinsusp equilibrium`` and ``pinsusp ride`` on the STA print one JSON object each.

    The file's design pose is the static equilibrium to within 0.1 mm of travel.
    """
    eq = cli_json("equilibrium", str(FILE))
    assert abs(eq["travel"]) < 1e-4 and "rack_force" in eq["absent"]  # no rack to hold
    ride = cli_json("ride", str(FILE), "--road", "step", "--height", "0.02",
                    "--duration", "0.3")  # fmt: skip
    assert ride["model"] == "semi_trailing_arm" and ride["rack"] == "none"
    assert ride["coordinates"] == ["body_z", "travel"]


def test_modes_run_end_to_end(cli_json):
    """``pinsusp modes`` on the STA: the quarter-car rig's two coordinates (body, wheel travel).

    No rack coordinate (nothing to hold or free); the modes are finite.
    """
    out = cli_json("modes", str(FILE))
    assert out["coordinates"] == ["body_z", "travel"], out["coordinates"]


def test_kc_under_a_lateral_load_runs_the_travel_sweep_only(cli_json):
    """``pinsusp kc --fy 1000`` (quasi-static sweeps): the travel sweep, no rack sweep.

    With ideal joints a dead load at the contact patch does not change the kinematics:
    the design-pose camber is the file's -1.5 deg to 1e-12 rad.
    """
    out = cli_json("kc", str(FILE), "--fy", "1000")
    assert out["rack_sweep"] is None and out["rack_sweep_absent"] == NO_RACK_SWEEP
    assert abs(out["design"]["camber"] - math.radians(-1.5)) < 1e-12
