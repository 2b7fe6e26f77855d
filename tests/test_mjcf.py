"""MuJoCo as a third engine: the MJCF export, its terms, and the free fall and rest it reaches.

MuJoCo (a test dependency) runs the exported file with its own joints (ball, hinge,
slide), its own soft equality constraints for the loops and its own integrators, so
agreement with pinsusp checks pinsusp against code no one here wrote.
"""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.cli import main
from pinsusp.errors import DivergenceError
from pinsusp.export import crosscheck
from pinsusp.export.mjcf import FREE_FALL_START, mjcf_xml, mujoco_state
from pinsusp.model import kinematics
from pinsusp.model.forces import force_function

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("macpherson", "double_wishbone")
#: the double wishbone with its damper on its own line (a tendon of its own in MJCF)
SEPARATE = str(ROOT / "models" / "double_wishbone_separate_damper.toml")
#: the double wishbone with its spring (and its damper) on a line of its own, none on the slide
SPRING_LINE = str(ROOT / "models" / "double_wishbone_spring_line.toml")


def _load(susp, **options):
    model = mujoco.MjModel.from_xml_string(mjcf_xml(susp, **options))
    return model, mujoco.MjData(model)


def _equality_pos(data) -> np.ndarray:
    return data.efc_pos[data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY]


def _velocity_map(mj_model, susp, q) -> np.ndarray:
    """T with qvel = T v (MuJoCo velocity of the Pinocchio velocity v at q), by columns."""
    nv = susp.model.nv
    return np.column_stack([mujoco_state(mj_model, susp, q, np.eye(nv)[i])[1] for i in range(nv)])


def _random_state(susp, seed: int):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-0.3, 0.3, susp.model.nq)
    v = rng.uniform(-2.0, 2.0, susp.model.nv)
    return q, v


@pytest.mark.parametrize("rack", ["free", "held"])
@pytest.mark.parametrize("model", MODELS)
def test_exported_file_loads_and_closes_at_design_pose(capsys, tmp_path, model, rack):
    """`pinsusp export` writes a file MuJoCo loads; at qpos0 every connect closes to < 1e-9 m.

    Also: one connect (3 equality rows) per cut, the joint counts of the tree (ball = 4 qpos,
    3 dofs), MuJoCo's total mass equals Pinocchio's to 1e-9 kg (point inertias add no mass).
    """
    out = tmp_path / f"{model}.xml"
    code = main(["export", model, "--format", "mjcf", "--out", str(out), "--rack", rack, "--json"])
    payload = json.loads(capsys.readouterr().out)
    assert code == 0 and out.is_file()
    mj = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    susp = pinsusp.load(model)
    pos = _equality_pos(data)
    assert len(pos) == susp.n_constraints == payload["equality_rows"]
    assert np.max(np.abs(pos)) < 1e-9
    assert (mj.nq, mj.nv) == (payload["nq"], payload["nv"])
    assert mj.nv == susp.model.nv - (rack == "held")
    assert abs(mj.body_mass.sum() - sum(i.mass for i in susp.model.inertias)) < 1e-9


@pytest.mark.parametrize("model", MODELS)
def test_mass_matrix_is_pinocchios(model):
    """T^T M_mujoco T = M_pinocchio to 1e-9 (relative) at a seeded non-design configuration.

    T maps Pinocchio's joint rates to MuJoCo's (identity for hinges and slides, the
    revolute chain's body-frame angular velocity for a ball): the same bodies, masses,
    COMs and inertias, and the same joint kinematics.  Point inertias (1e-12 kg m^2)
    are far below the tolerance.
    """
    susp = pinsusp.load(model)
    q, _ = _random_state(susp, seed=3)
    mj, data = _load(susp)
    data.qpos[:] = mujoco_state(mj, susp, q, np.zeros(susp.model.nv))[0]
    mujoco.mj_forward(mj, data)
    m_mj = np.zeros((mj.nv, mj.nv))
    mujoco.mj_fullM(mj, data, m_mj)
    t = _velocity_map(mj, susp, q)
    m_pin = pin.crba(susp.model, susp.model.createData(), q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    np.testing.assert_allclose(t.T @ m_mj @ t, m_pin, rtol=0, atol=1e-9 * np.abs(m_pin).max())


@pytest.mark.parametrize("model", (*MODELS, SEPARATE, SPRING_LINE))
def test_gravity_spring_tyre_and_dampers_are_pinocchios(model):
    """MuJoCo's gravity, tendon spring/damper and tyre actuator equal pinsusp's forces.

    At a seeded state off the design pose (loops open: the force elements do not
    need them): at rest, T^T (passive + actuator - bias) = tau_forces - g(q); moving,
    T^T (passive + actuator) = tau_forces(q, v) with the dampers on.  Tolerance 1e-9
    relative to the largest force.
    """
    susp = pinsusp.load(model)
    q, v = _random_state(susp, seed=5)
    forces = force_function(susp, pinsusp.create_data(susp), damper=True)
    mj, data = _load(susp)
    t = _velocity_map(mj, susp, q)
    gravity = pin.computeGeneralizedGravity(susp.model, susp.model.createData(), q)
    for vel in (np.zeros(susp.model.nv), v):
        data.qpos[:], data.qvel[:] = mujoco_state(mj, susp, q, vel)
        mujoco.mj_forward(mj, data)
        tau = forces(q, vel)[0]
        applied = data.qfrc_passive + data.qfrc_actuator
        if not vel.any():
            got, want = t.T @ (applied - data.qfrc_bias), tau - gravity
        else:
            got, want = t.T @ applied, tau
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())


@pytest.mark.parametrize("model", MODELS)
def test_keyframe_is_the_free_fall_start(model):
    """Keyframe `free_fall` is the report's start: s = y = 0.05 m, loops closed to 1e-9 m."""
    susp = pinsusp.load(model)
    mj, data = _load(susp)
    mujoco.mj_resetDataKeyframe(mj, data, mj.key("free_fall").id)
    mujoco.mj_forward(mj, data)
    s = data.qpos[mj.joint("rack_s").qposadr[0]]
    y = data.site_xpos[mj.site("p8").id][2] - susp.chart.p8_reference[1]
    np.testing.assert_allclose((s, y), FREE_FALL_START, rtol=0, atol=1e-9)
    assert np.max(np.abs(_equality_pos(data))) < 1e-9
    q = kinematics.solve(susp, pinsusp.create_data(susp), *FREE_FALL_START)
    np.testing.assert_allclose(data.qpos, mujoco_state(mj, susp, q, 0 * q)[0], atol=1e-12)


#: Bound on max |s| and |y| differences over the 0.5 s free fall at the stiffest setting (m);
#: measured (RK4, see docs/mjcf.md): MPS 1.5e-7 / 2.4e-7, DWB 1.6e-7 / 1.0e-6 spring only.
FREE_FALL_BOUND = 1e-5


@pytest.mark.parametrize(
    "damper", [False, pytest.param(True, marks=pytest.mark.slow)], ids=["spring", "damped"]
)
@pytest.mark.parametrize("model", MODELS)
def test_free_fall_agrees_as_constraints_stiffen(model, damper):
    """The MuJoCo free fall converges to pinsusp's as connects stiffen and steps shrink.

    Over 0.5 s from s = y = 0.05 m at rest, max |s_mj - s| and max |y_mj - y| fall by at
    least 3x from each setting to the next (MuJoCo's default softness at 1 ms, then
    time constant 4, 2, 0.5 ms with impedance 0.99-0.9999 at 0.5, 0.25, 0.0625 ms),
    and end below FREE_FALL_BOUND; the connect violation shrinks alike.
    """
    rows = crosscheck.free_fall_agreement(pinsusp.load(model), duration=0.5, damper=damper)
    err = [max(r["max_ds"], r["max_dy"]) for r in rows]
    viol = [r["max_violation"] for r in rows]
    assert all(b < a / 3 for a, b in itertools.pairwise(err)), err
    assert all(b < a / 3 for a, b in itertools.pairwise(viol)), viol
    assert err[-1] < FREE_FALL_BOUND, err


def test_mujoco_divergence_is_an_error(monkeypatch, tmp_path):
    """A step too large for explicit RK4 with the MPS tyre damper raises DivergenceError.

    MuJoCo resets a diverged state and carries on; the cross-check must not compare that
    (no silent garbage).  RK4 at 1.5 ms with dampers diverges near t = 0.1 s (measured).
    (MuJoCo logs the warning to MUJOCO_LOG.TXT in the working folder: a temporary one here.)
    """
    monkeypatch.chdir(tmp_path)
    st = crosscheck.Setting("too-large", (3e-3, 1.0), (0.9999, 0.9999, 0.001), 1.5e-3)
    with pytest.raises(DivergenceError, match="diverged in the step from t = "):
        crosscheck.free_fall_agreement(
            pinsusp.load("macpherson"), duration=0.5, damper=True, settings=(st,)
        )


@pytest.mark.slow
def test_damped_free_fall_with_a_damper_line_agrees():
    """The damped 0.5 s free fall with the damper on its own line: MuJoCo within the bound.

    At the stiffest setting (its tendon between the damper's two sites): max |s_mj - s| and
    max |y_mj - y| below FREE_FALL_BOUND (measured 3.3e-8 / 2.5e-8 m, as the base file's
    3.3e-8 / 6.1e-8 m with its damper on the leg).
    """
    rows = crosscheck.free_fall_agreement(
        pinsusp.load(SEPARATE), duration=0.5, damper=True, settings=crosscheck.SETTINGS[-1:]
    )
    assert max(rows[0]["max_ds"], rows[0]["max_dy"]) < FREE_FALL_BOUND, rows


@pytest.mark.parametrize("model", MODELS)
def test_two_second_free_fall_agrees(model):
    """The report's full 2 s spring-only free fall: MuJoCo at the stiffest setting within 1e-4 m.

    Measured: MPS 5.5e-5 m (s; the run passes the steering dead centre, where pinsusp's own
    RK4 at 2.5e-4 s and 5e-4 s already differ by 2e-5 m), DWB 2.4e-6 m.
    """
    rows = crosscheck.free_fall_agreement(
        pinsusp.load(model), duration=2.0, settings=crosscheck.SETTINGS[-1:]
    )
    assert max(rows[0]["max_ds"], rows[0]["max_dy"]) < 1e-4, rows


@pytest.mark.parametrize("model", MODELS)
def test_mujoco_rests_at_the_static_equilibrium(model):
    """With dampers and the rack held, MuJoCo comes to rest at `static_equilibrium` to 0.1 mm.

    5 s from the design pose (implicitfast, 1 ms): the wheel travel and every hardpoint
    agree to 1e-4 m (measured 2e-7 m), and the corner is at rest (|qvel| < 1e-5).
    """
    res = crosscheck.mujoco_equilibrium(pinsusp.load(model))
    assert abs(res["travel_error"]) < 1e-4, res
    assert res["max_hardpoint_error"] < 1e-4, res
    assert res["max_speed"] < 1e-5, res


@pytest.mark.parametrize("model", MODELS)
def test_committed_urdf_loads_in_mujoco_and_pinocchio_ignores_the_extension(model):
    """MuJoCo loads models/urdf/*.urdf; Pinocchio's model is the same without the extension.

    The <mujoco> block raises massless links to 1e-9 kg in MuJoCo only: MuJoCo's total
    mass is Pinocchio's plus at most 1e-9 kg per URDF link, and the Pinocchio model parsed
    with the block removed equals the one parsed with it (same inertias, placements).
    """
    path = ROOT / "models" / "urdf" / f"{model}.urdf"
    text = path.read_text(encoding="utf-8")
    assert "<mujoco>" in text
    mj = mujoco.MjModel.from_xml_path(str(path))
    ref = pin.buildModelFromUrdf(str(path))
    stripped = pin.buildModelFromXML(re.sub(r"\s*<mujoco>.*?</mujoco>", "", text, flags=re.S))
    assert ref == stripped and ref.nq == mj.nq
    total = sum(i.mass for i in ref.inertias)
    assert 0 <= mj.body_mass.sum() - total <= 1e-9 * text.count("<link ") + 1e-12


def test_export_accepts_a_hardpoint_file(capsys, tmp_path):
    """A hardpoint file exports like a name: MuJoCo loads it, and its loops close at qpos0."""
    out = tmp_path / "dwb.xml"
    assert main(["export", str(ROOT / "models" / "double_wishbone.toml"), "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    mj = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    assert np.max(np.abs(_equality_pos(data))) < 1e-9


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--solref", "0.0001", "1"], "below 2 x timestep"),
        (["--solref", "0.01", "-1"], "solref must be"),
        (["--solimp", "0.9", "0.95"], "solimp needs 3 or 5"),
        (["--solimp", "0.9", "1.5", "0.001"], "0 < dmin, dmax < 1"),
        (["--solref", "nan", "1"], "not a finite number"),
        (["--timestep", "0"], "positive"),
        (["--rack", "loose"], "invalid choice"),
        (["--format", "sdf"], "invalid choice"),
    ],
)
def test_export_bad_input_is_one_line_exit_2_and_writes_nothing(capsys, tmp_path, args, needle):
    """Bad options exit 2 with one `pinsusp: error:` line naming the problem; no file appears."""
    out = tmp_path / "x.xml"
    code = main(["export", "macpherson", "--out", str(out), *args])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("pinsusp: error:") and err.count("\n") == 1
    assert needle in err and not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_export_unwritable_target_is_exit_2(capsys, tmp_path):
    """A missing folder or a folder as --out is an input error (exit 2), nothing written."""
    for out in (tmp_path / "missing" / "x.xml", tmp_path):
        code = main(["export", "macpherson", "--out", str(out)])
        err = capsys.readouterr().err
        assert code == 2 and err.startswith("pinsusp: error:") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
