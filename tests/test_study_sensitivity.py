"""Local sensitivity (pinsusp sensitivity): central differences vs h/2 and analytics."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pinsusp.cli import main
from pinsusp.model.variant import CONVENTION
from pinsusp.study.coords import model_document
from pinsusp.study.evaluate import KCSettings
from pinsusp.study.sensitivity import local_sensitivity

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = KCSettings(travel=(-0.04, 0.04), rack=(-0.02, 0.02), steps=11)
METRICS = ["toe", "camber", "caster", "kingpin_inclination", "bump_steer", "camber_gain",
           "spring_length", "scrub_radius"]  # fmt: skip
COORDS = ["strut_top.y", "strut_top.z", "tie_rod_inner.z", "lower_ball_joint.y"]


@pytest.fixture(scope="module")
def doc():
    """The shipped MacPherson document."""
    return model_document("macpherson")


def test_derivatives_agree_with_half_the_step(doc):
    """D f/dc with h = 0.1 mm and h = 0.05 mm agree to 1e-4 relative (+1e-9 absolute).

    The central difference is converged (its O(h^2) error is below that).
    """
    a = local_sensitivity(*doc, COORDS, metrics=METRICS, step=1e-4, settings=SETTINGS)
    b = local_sensitivity(*doc, COORDS, metrics=METRICS, step=5e-5, settings=SETTINGS)
    scale = np.abs(b.derivatives).max(axis=1, keepdims=True)
    assert np.all(np.abs(a.derivatives - b.derivatives) <= 1e-4 * scale + 1e-9)
    for m in a.curves:
        np.testing.assert_allclose(a.curves[m], b.curves[m], rtol=0,
                                   atol=1e-4 * np.abs(b.curves[m]).max() + 1e-9)  # fmt: skip


def test_design_pose_derivatives_match_the_geometry(doc):
    """At the design pose two derivatives match the geometry to 1e-7 relative.

    L = |o2 - p1| - l7 and KPI = atan2(-(o2-p1)_y, (o2-p1)_z), so
    dL/d o2_z = (o2-p1)_z / |o2-p1| and dKPI/d o2_y = -dz / (dy^2 + dz^2).
    """
    d, where = doc
    res = local_sensitivity(
        d,
        where,
        ["strut_top.y", "strut_top.z"],
        at="design",
        metrics=["spring_length", "kingpin_inclination"],
        settings=SETTINGS,
    )
    o2 = np.array(d["hardpoints"]["strut_top"])
    p1 = np.array(d["hardpoints"]["lower_ball_joint"])
    e = o2 - p1
    d_len_dz = e[2] / np.linalg.norm(e)
    d_kpi_dy = -e[2] / (e[1] ** 2 + e[2] ** 2)
    got_len = res.derivatives[0, 1]
    got_kpi = res.derivatives[1, 0]
    assert got_len == pytest.approx(d_len_dz, rel=1e-7)
    assert got_kpi == pytest.approx(d_kpi_dy, rel=1e-7)
    # and the equilibrium convention differs (the ride height moves): not a restatement
    eq = local_sensitivity(d, where, ["strut_top.z"], metrics=["spring_length"],
                           settings=SETTINGS)  # fmt: skip
    assert not math.isclose(eq.derivatives[0, 0], d_len_dz, rel_tol=1e-3)


def test_cli_json_csv_plot(tmp_path, capsys):
    """`pinsusp sensitivity --json --csv --plots`: one JSON object, a CSV and a heat map.

    The JSON has the convention, the step and derivatives in display units per mm.
    """
    csv = tmp_path / "s.csv"
    rc = main(["sensitivity", "macpherson", "--json", "--metrics", "toe", "bump_steer",
               "--coordinates", "tie_rod_inner.z", "strut_top.x", "--steps", "11",
               "--csv", str(csv), "--plots", str(tmp_path)])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["at"] == "equilibrium" and "ride height solved again" in out["convention"]
    assert out["variant_convention"] == CONVENTION
    assert out["steps"] == [1e-4, 1e-4]
    per_mm = out["display_per_mm"]["toe"]["tie_rod_inner.z"]
    si = out["derivatives"]["toe"]["tie_rod_inner.z"]
    assert per_mm == pytest.approx(si * 180 / math.pi * 1e-3, rel=1e-12)
    assert len(csv.read_text().splitlines()) == 1 + 2 * 2
    assert Path(out["plots"][0]).stat().st_size > 10_000


def test_cli_unknown_coordinate_lists_valid_names(capsys):
    """An unknown hardpoint name exits 2 with one line listing the valid names."""
    rc = main(["sensitivity", "macpherson", "--coordinates", "tie_rod_middle.z"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.count("\n") == 0
    assert "tie_rod_middle.z" in err and "tie_rod_inner" in err and "strut_top" in err


def test_equals_differences_of_files_loaded_from_disk(doc, tmp_path):
    """The in-place variants agree with the independent path: perturbed TOML files on disk.

    d(toe, bump steer, ride height)/d tie_rod_inner.z at the equilibrium, from two files
    written with the coordinate moved by ±h and loaded by `pinsusp.load` (URDF text), equals
    the command's value to 1e-6 relative.
    """
    import pinsusp
    from pinsusp.analysis.kc import run_kc
    from pinsusp.study.coords import apply_offsets, resolve
    from pinsusp.study.optimise import rewrite_document

    d, where = doc
    c = resolve(d, "tie_rod_inner.z")
    h = 1e-4
    vals = []
    for sign in (1.0, -1.0):
        vdoc = apply_offsets(d, c, [sign * h])
        path = tmp_path / f"v{sign:+.0f}.toml"
        path.write_text(rewrite_document(Path(where).read_text(encoding="utf-8"), vdoc, c))
        vals.append(run_kc(pinsusp.load(path), travel=(-0.04, 0.04), rack=(-0.02, 0.02),
                           steps=11).at_start)  # fmt: skip
    names = ["toe", "bump_steer", "y"]
    res = local_sensitivity(d, where, ["tie_rod_inner.z"], metrics=names, settings=SETTINGS)
    for i, m in enumerate(names):
        expected = (vals[0][m] - vals[1][m]) / (2 * h)
        assert res.derivatives[i, 0] == pytest.approx(expected, rel=1e-6)


def test_design_intent_holds_camber_and_toe_at_the_design_pose(capsys):
    """Design intent: d camber / dc = d toe / dc = 0 at the design pose, and the text says so.

    Every variant's wheel axis is rebuilt from the file's static camber and toe, so both are
    the file's values whatever coordinate moves: the derivatives are zero to the rounding of
    the 12 significant digits a variant carries (1e-12 rad) over 2h = 2e-4 m, i.e. 5e-9 rad/m.
    """
    rc = main(["sensitivity", "macpherson", "--at", "design", "--metrics", "camber", "toe",
               "--steps", "5", "--travel", "-0.02", "0.02"])  # fmt: skip
    text = capsys.readouterr().out
    assert rc == 0 and f"variants: {CONVENTION}." in text
    d, where = model_document("macpherson")
    res = local_sensitivity(d, where, at="design", metrics=["camber", "toe"], settings=SETTINGS)
    assert len(res.coordinates) == 12
    assert np.abs(res.derivatives).max() <= 5e-9
    assert res.as_dict()["variant_convention"] == CONVENTION


@pytest.mark.parametrize("option", ["--csv", "--plots"])
def test_empty_output_path_is_refused(option, capsys):
    """`--csv ''` / `--plots ''`: exit 2, one line naming the option (nothing computed)."""
    assert main(["sensitivity", "macpherson", option, ""]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and option in err and "empty path" in err


def test_bushed_file_sensitivity_equals_differences_of_files(tmp_path):
    """A bushed file works: d(bump steer, y)/d tie_rod_inner.z equals that of files on disk.

    The bushed corner runs the quasi-static K&C of ``pinsusp kc`` per variant.  The command's
    derivative equals the central difference of `run_kc` on the two perturbed files written
    as TOML and read by ``pinsusp.load`` (the independent path: URDF text, the file's ideal
    assembly check) to 1e-6 relative: both models carry the same 12 digits (1e-12), the
    equilibria converge to 1e-6 N of forces ~1e3 N (1e-9 relative), over 2h = 2e-4 m.
    ``all`` leaves out the arm bushing points.
    """
    import pinsusp
    from pinsusp.analysis.kc import run_kc
    from pinsusp.study.coords import apply_offsets, resolve
    from pinsusp.study.optimise import rewrite_document

    d, where = model_document(str(ROOT / "models" / "macpherson_bushed.toml"))
    names = [c.name for c in resolve(d, "all")]
    assert len(names) == 12 and not any(n.startswith("lower_arm_") for n in names)
    fast = KCSettings(travel=(-0.02, 0.02), rack=(-0.01, 0.01), steps=5)
    res = local_sensitivity(d, where, ["tie_rod_inner.z"], metrics=["bump_steer", "y"],
                            settings=fast)  # fmt: skip
    c = resolve(d, "tie_rod_inner.z")
    vals = []
    for sign in (1.0, -1.0):
        vdoc = apply_offsets(d, c, [sign * 1e-4])
        path = tmp_path / f"v{sign:+.0f}.toml"
        path.write_text(rewrite_document(Path(where).read_text(encoding="utf-8"), vdoc, c))
        susp = pinsusp.load(path)
        assert susp.geometry.bushings
        vals.append(run_kc(susp, travel=fast.travel, rack=fast.rack, steps=5).at_start)
    for i, m in enumerate(["bump_steer", "y"]):
        expected = (vals[0][m] - vals[1][m]) / 2e-4
        assert res.derivatives[i, 0] == pytest.approx(expected, rel=1e-6)


def test_bushing_point_moves_only_along_its_hinge(capsys):
    """lower_arm_front.x (along the hinge, x) is a coordinate; .y and .z are refused (exit 2)."""
    from pinsusp.errors import InputError
    from pinsusp.study.coords import resolve

    d, _ = model_document(str(ROOT / "models" / "macpherson_bushed.toml"))
    assert resolve(d, "lower_arm_front.x")[0].nominal == 0.15
    with pytest.raises(InputError, match="hinge axis"):
        resolve(d, "lower_arm_rear.z")
    dwb, _ = model_document(str(ROOT / "models" / "double_wishbone_bushed.toml"))
    for axis in "xyz":  # the upper hinge is parallel to no ISO axis
        with pytest.raises(InputError, match="upper_arm_hinge"):
            resolve(dwb, f"upper_arm_front.{axis}")
    model = str(ROOT / "models" / "macpherson_bushed.toml")
    assert main(["sensitivity", model, "--coordinates", "lower_arm_front.y"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "lower_arm_front.y" in err
