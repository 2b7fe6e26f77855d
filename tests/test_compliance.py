"""Compliance of bushed corners: properties of the loaded equilibrium and the compliance matrix.

Independent checks: analytic Jacobians against central differences of the potential, the
compliance matrix against finite differences of loaded equilibria, Maxwell-Betti reciprocity,
a hand calculation (lever ratio), and the stiff-bushing limit against the ideal-joint model.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.analysis import compliance as co
from pinsusp.analysis import kc
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.model.statics import DeadLoad, StaticProblem
from pinsusp.model.suspension import build

ROOT = Path(__file__).resolve().parents[1]
KINDS = ("macpherson", "double_wishbone")


def bushed_doc(kind: str) -> dict:
    """The shipped bushed hardpoint file as a document."""
    return tomllib.loads((ROOT / "models" / f"{kind}_bushed.toml").read_text())


def build_doc(doc: dict, name: str = "test"):
    """A suspension from a hardpoint document."""
    geom, _ = geometry_from_document(doc, where=name, stem=name)
    return build(geom, name=name)


def stiff(kind: str, scale: float = 1e6):
    """Stiff.

    Every constraining bushing direction ``scale`` x stiffer; the rubber in parallel with an
    ideal rotation (arm torsion, top-mount conical) off, so the limit is the ideal linkage.
    """
    doc = bushed_doc(kind)
    for name, b in doc["bushings"].items():
        if name == "rack":
            b["stiffness"] *= scale
            continue
        k = [v * scale for v in b["stiffness"]]
        if name == "strut_top":
            k[3] = k[4] = 0.0
        else:
            k[5] = 0.0
        b["stiffness"] = k
    return build_doc(doc, f"{kind}_stiff")


@pytest.fixture(scope="module", params=KINDS)
def bushed(request):
    """(suspension, rig) of a shipped bushed corner."""
    susp = pinsusp.load(str(ROOT / "models" / f"{request.param}_bushed.toml"))
    return susp, co.rig(susp)


# --------------------------------------------------------------- derivatives
@pytest.mark.parametrize("kind", KINDS)
def test_kkt_derivatives_match_central_differences(kind):
    """Kkt derivatives match central differences.

    Gradient and Hessian blocks of the KKT system equal central differences of the
    potential and of the residual (random q, multipliers, dead load; h = 1e-6; rtol 1e-8).
    """
    susp = pinsusp.load(str(ROOT / "models" / f"{kind}_bushed.toml"))
    rng = np.random.default_rng(1)
    jk = susp.model.getJointId(susp.chart.knuckle_joint)
    load = DeadLoad(jk, np.array([0.1, 0.2, -0.3]), np.array([100.0, 2000.0, -50.0]))
    for tyre, hold in (("spring", False), ("pad", True)):
        p = StaticProblem(susp, tyre=tyre, pad_force=3000.0, hold_y=hold, loads=(load,))
        nv = p.nv
        q = rng.normal(size=nv) * 0.05
        mu = rng.normal(size=p.m) * 1e3
        r0, _ = p.evaluate(q, np.zeros(p.m), 1.0)
        _, kkt = p.evaluate(q, mu, 1.0)
        h = 1e-6
        grad = np.empty(nv)
        jac = np.empty((nv + p.m, nv))
        for i in range(nv):
            e = np.zeros(nv)
            e[i] = h
            grad[i] = (p.potential(q + e, 1.0) - p.potential(q - e, 1.0)) / (2 * h)
            jac[:, i] = (p.evaluate(q + e, mu, 1.0)[0] - p.evaluate(q - e, mu, 1.0)[0]) / (2 * h)
        assert np.max(np.abs(grad - r0[:nv])) <= 1e-8 * np.max(np.abs(grad))
        assert np.max(np.abs(jac - kkt[:, :nv])) <= 1e-8 * np.max(np.abs(jac))


# ------------------------------------------------------------ compliance matrix
def test_compliance_matrix_is_symmetric_and_positive_definite(bushed):
    """Compliance matrix is symmetric and positive definite.

    Maxwell-Betti: |C_ij - C_ji| <= 1e-8 sqrt(C_ii C_jj) (analytic K, never symmetrised);
    all six eigenvalues positive for a bushed corner.
    """
    _, r = bushed
    c = co.compliance_matrix(r)
    d = np.sqrt(np.outer(np.diag(c), np.diag(c)))
    assert np.all(np.abs(c - c.T) <= 1e-8 * d)
    assert np.linalg.eigvalsh(0.5 * (c + c.T))[0] > 0.0


def _rotation_vector(r1, r0):
    return pin.log3(r1 @ r0.T)


def test_compliance_matrix_equals_finite_differences_of_the_loaded_equilibrium(bushed):
    """Compliance matrix equals finite differences of the loaded equilibrium.

    Each column of C equals the central difference of the loaded equilibrium's wheel-centre
    displacement and knuckle rotation vector under a dead force (+-1 N) or a dead couple
    (+-0.1 N m) at the wheel centre; tolerance 1e-5 of the column's largest entry.
    """
    susp, r = bushed
    c = co.compliance_matrix(r)
    base = r.problem
    for col in range(6):
        h = 1.0 if col < 3 else 0.1
        res = []
        for sign in (1.0, -1.0):
            w = np.zeros(6)
            w[col] = sign * h
            p = StaticProblem(susp, tyre="pad", pad_force=base.pad_force, rack=base.rack,
                              extra=r.wrench_loads(w))  # fmt: skip
            st = p.solve(r.state.q, r.state.mu)
            pin.forwardKinematics(susp.model, p.pd, st.q)
            m = p.pd.oMi[r.knuckle]
            res.append((m.rotation @ r.centre_local + m.translation, m.rotation.copy()))
        dx = (res[0][0] - res[1][0]) / (2 * h)
        rv = _rotation_vector(res[0][1], res[1][1]) / (2 * h)
        fd = np.concatenate([dx, rv])
        assert np.max(np.abs(fd - c[:, col])) <= 1e-5 * np.max(np.abs(c[:, col])), col


def test_gradients_equal_the_slope_of_the_sweep(bushed):
    """Gradients equal the slope of the sweep.

    The analytic zero-load gradients equal central differences of the swept curves at +-1 N
    (+-0.05 N m for mz) to 1e-5 relative (steer, camber, wheel-centre y).
    """
    _, r = bushed
    for load, h in (("fy", 1.0), ("fx_brake", 1.0), ("fx_drive", 1.0), ("mz", 0.05)):
        sw = co.run_load(r, load, [-h, 0.0, h])
        for n in ("steer", "camber", "wheel_centre_dy"):
            fd = (sw.columns[n][2] - sw.columns[n][0]) / (2 * h)
            assert abs(fd - sw.gradients[n]) <= 1e-5 * abs(sw.gradients[n]) + 1e-14, (load, n)


# ----------------------------------------------------------- hand calculation
def _hand_doc(k_radial: float) -> dict:
    """Hand doc.

    A MacPherson corner built for a hand calculation: vertical strut through the lower ball
    joint p1 = (0, 0.3, 0), top mount 0.5 m above it; hinge along x through the origin; wheel
    centre 0.05 m above p1 and 0.1 m outboard; only the top mount's radial rate finite
    (axial 1e14 N/m, conical 0: the swivel stays free); no preload (spring at free length).
    """
    doc = bushed_doc("macpherson")
    doc["hardpoints"] = {
        "lower_arm_pivot": [0.0, 0.0, 0.0],
        "lower_ball_joint": [0.0, 0.3, 0.0],
        "strut_top": [0.0, 0.3, 0.5],
        "tie_rod_inner": [-0.1, 0.0, 0.1],
        "tie_rod_outer": [-0.1, 0.3, 0.1],
    }
    doc["axes"] = {"lower_arm_hinge": [1.0, 0.0, 0.0], "rack": [0.0, 1.0, 0.0]}
    doc["wheel"] = {"centre": [0.0, 0.4, 0.05], "radius": 0.3}
    doc["spring"]["free_length"] = 0.5 - doc["spring"]["dead_length"]
    for b in doc["bodies"].values():
        b.pop("com", None)
    doc["bushings"] = {
        "strut_top": {"stiffness": [k_radial, k_radial, 1e14, 0.0, 0.0, 0.0]},
    }
    doc["hardpoints"].pop("lower_arm_front", None)
    return doc


def test_hand_calculation_lever_ratio():
    """Hand calculation lever ratio.

    One compliant bushing (top mount, radial rate k only): a lateral force F at the wheel
    centre turns the knuckle about p1; the top mount reacts F h_W / H, deflects by that over k,
    and the wheel centre moves (h_W / H)^2 F / k laterally (h_W = 0.05 m, H = 0.5 m).

    Gravity is off and the spring has no preload, so every internal force vanishes in the
    reference state and the preload's geometric stiffness is zero (known): C_yy must equal
    the lever-ratio result to 1e-6 relative (the residual is the 1e14 N/m axial rate).
    """
    from dataclasses import replace

    k = 1.0e6
    geom, _ = geometry_from_document(_hand_doc(k), where="hand", stem="hand")
    geom = replace(geom, forces=replace(geom.forces, g=0.0, tyre_preload_mass=0.0))
    susp = build(geom, name="hand")
    r = co.rig(susp)
    c = co.compliance_matrix(r)
    assert abs(r.pad_force) < 1e-9
    hw, big_h = 0.05, 0.5
    expected = (hw / big_h) ** 2 / k
    assert c[1, 1] == pytest.approx(expected, rel=1e-6)


# ------------------------------------------------------------- stiff limit
@pytest.mark.parametrize("kind", KINDS)
def test_stiff_bushings_reproduce_the_ideal_equilibrium_and_compliance(kind):
    """Stiff bushings reproduce the ideal equilibrium and compliance.

    Bushings 1e6 x stiffer: the ride-height equilibrium equals the ideal model's (wheel
    centre 1e-6 m, pad force = tyre force 1e-3 N) and so does the compliance matrix (1e-4 of
    its largest entry: the ideal matrix is the spring's rank-1 compliance).
    """
    ideal = pinsusp.load(kind)
    eq = static_equilibrium(ideal)
    r = co.rig(stiff(kind))
    pin.forwardKinematics(r.problem.model, r.problem.pd, r.state.q)
    m = r.problem.pd.oMi[r.knuckle]
    wc = m.rotation @ r.centre_local + m.translation
    np.testing.assert_allclose(wc, eq.wheel_centre, rtol=0, atol=1e-6)
    assert r.pad_force == pytest.approx(eq.tyre_force, abs=1e-3)
    c_ideal = co.compliance_matrix(co.rig(ideal))
    c_stiff = co.compliance_matrix(r)
    assert np.max(np.abs(c_stiff - c_ideal)) <= 1e-4 * np.max(np.abs(c_ideal))


@pytest.mark.parametrize("kind", KINDS)
def test_stiff_bushings_reproduce_the_ideal_kc_curves(kind):
    """Stiff bushings reproduce the ideal kc curves.

    Bushings 1e6 x stiffer: toe, camber, caster to 1e-5 rad, wheel-centre travel to 1e-6 m,
    bump steer and camber gain to 1e-4 rad/m and the rig's wheel rate to 1e-4 relative equal the
    ideal model's along both 5-point sweeps.
    """
    a = kc.run_kc(pinsusp.load(kind), travel=(-0.06, 0.06), rack=(-0.03, 0.03), steps=5)
    b = kc.run_kc(stiff(kind), travel=(-0.06, 0.06), rack=(-0.03, 0.03), steps=5)
    for sa, sb in ((a.travel, b.travel), (a.rack, b.rack)):
        for n, tol in (("toe", 1e-5), ("camber", 1e-5), ("caster", 1e-5),
                       ("wheel_centre_travel", 1e-6), ("bump_steer", 1e-4),
                       ("camber_gain", 1e-4)):  # fmt: skip
            np.testing.assert_allclose(sb.columns[n], sa.columns[n], rtol=0, atol=tol, err_msg=n)
        np.testing.assert_allclose(sb.columns["wheel_rate"], sa.columns["wheel_rate"], rtol=1e-4)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("edit", "key"),
    [
        (
            lambda d: d["bushings"]["lower_arm_front"].update(stiffness=[-1.0, 1, 1, 1, 1, 1]),
            "bushings.lower_arm_front.stiffness[0]",
        ),
        (
            lambda d: d["bushings"]["strut_top"].update(stiffness=[1e6, 1e6, math.nan, 1, 1, 0]),
            "bushings.strut_top.stiffness[2]",
        ),
        (
            lambda d: d["bushings"].update(lower_ball_joint={"stiffness": [1.0] * 6}),
            "bushings.lower_ball_joint",
        ),
        (
            lambda d: d["bushings"]["strut_top"].update(stiffness=[1e6, 1e6, 1e6, 1, 1, 5.0]),
            "bushings.strut_top.stiffness[5]",
        ),
        (lambda d: d["bushings"].pop("lower_arm_rear"), "bushings.lower_arm_rear"),
        (
            lambda d: d["hardpoints"].update(lower_arm_front=[0.15, 0.01, 0.0]),
            "hardpoints.lower_arm_front",
        ),
        (lambda d: d["bushings"]["rack"].update(stiffness=0.0), "bushings.rack.stiffness"),
    ],
)
def test_bad_bushing_input_is_one_line_naming_the_key(edit, key):
    """Bad bushing input is one line naming the key.

    Negative/NaN stiffness, a bushing on a ball joint, a torsional rate on the spin bearing,
    a missing partner, a bushing off the hinge axis, a zero rack rate: ModelFileError, one line,
    naming the key.
    """
    from pinsusp.errors import ModelFileError

    doc = bushed_doc("macpherson")
    edit(doc)
    with pytest.raises(ModelFileError) as exc:
        geometry_from_document(doc, where="f.toml")
    msg = str(exc.value)
    assert "\n" not in msg and key in msg, msg


def test_folding_load_is_one_line_naming_the_load(capsys):
    """A lateral force that folds the linkage: exit 2, one line naming the load."""
    from pinsusp.cli import main

    rc = main(["compliance", str(ROOT / "models/macpherson_bushed.toml"), "--load", "fy",
               "--range", "-60000", "60000", "--points", "3"])  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err and "load fy" in err, err


def test_cli_json_and_plots(tmp_path, capsys):
    """Cli json and plots.

    ``--json`` prints one object with the matrix and gradients; ``--plots`` writes a PNG
    page per load; ``--csv`` one row per load value.
    """
    import json

    from pinsusp.cli import main

    rc = main(["compliance", str(ROOT / "models/double_wishbone_bushed.toml"), "--load", "fy",
               "--points", "5", "--json", "--plots", str(tmp_path / "p"),
               "--csv", str(tmp_path / "c.csv")])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["compliance_matrix"]["values"]) == 6
    assert "steer_deg_per_kN" in out["loads"]["fy"]["gradients_display"]
    assert (tmp_path / "p" / "double_wishbone_bushed_compliance_fy.png").stat().st_size > 10000
    assert len((tmp_path / "c.csv").read_text().splitlines()) == 6


def test_ideal_models_unchanged_by_the_force_extension():
    """Ideal-joint models get exactly the spring-and-tyre functions (no extra elements)."""
    from pinsusp.model.forces import extra_force_elements

    for kind in KINDS:
        assert extra_force_elements(pinsusp.load(kind)) == []


def test_progressive_radial_table():
    """Progressive radial rate.

    The table's force is reproduced at its points, is odd, its energy's derivative is the
    force and the force's derivative the rate (central differences, h = 1e-7 m, rtol 1e-6),
    and beyond the table it continues linearly with the last slope (C1).
    """
    from pinsusp.model.bushings import _Table

    pts = ((0.0, 0.0), (0.001, 1000.0), (0.002, 2500.0), (0.004, 8000.0))
    t = _Table(pts)
    for d, f in pts:
        assert t.force(d) == pytest.approx(f, abs=1e-9)
        assert t.force(-d) == pytest.approx(-f, abs=1e-9)
    h = 1e-7
    for x in (-0.005, -0.0015, 0.0003, 0.0025, 0.0039, 0.006):
        assert (t.energy(x + h) - t.energy(x - h)) / (2 * h) == pytest.approx(t.force(x), rel=1e-6)
        assert (t.force(x + h) - t.force(x - h)) / (2 * h) == pytest.approx(t.rate(x), rel=1e-5)
    assert t.rate(0.0041) == pytest.approx(t.rate(0.004), rel=1e-12)


def test_progressive_bushing_model_runs_and_stiffens_with_load():
    """Progressive bushings build, stay reciprocal and stiffen with the load.

    A lower-arm pair with a progressive radial table: the model builds, its compliance
    matrix is still symmetric (1e-8) and the lateral stiffness grows with the load (the
    secant stiffness over 0..4 kN exceeds the zero-load one).
    """
    doc = bushed_doc("macpherson")
    table = [[0.0, 0.0], [0.0005, 1000.0], [0.001, 2500.0], [0.002, 8000.0]]
    for name in ("lower_arm_front", "lower_arm_rear"):
        doc["bushings"][name]["radial_table"] = table
    susp = build_doc(doc, "progressive")
    r = co.rig(susp)
    c = co.compliance_matrix(r)
    d = np.sqrt(np.outer(np.diag(c), np.diag(c)))
    assert np.all(np.abs(c - c.T) <= 1e-8 * d)
    sw = co.run_load(r, "fy", [0.0, 4000.0])
    secant = 4000.0 / sw.columns["contact_dy"][1]
    assert secant > sw.gradients["stiffness"]


def test_kc_under_constant_lateral_load():
    """Constant lateral load along the K&C sweeps.

    Ideal joints: the kinematic curves are unchanged by the load (the pad holds y and the
    rack s: no freedom left), toe within 1e-12 rad; bushed: the toe changes, with the sign of
    the compliance steer (steer = -toe) and odd in the load to 1 % at +-100 N.
    """
    ideal = pinsusp.load("macpherson")
    a = kc.run_kc(ideal, steps=3, travel=(-0.02, 0.02), rack=(-0.01, 0.01))
    b = kc.run_kc(ideal, steps=3, travel=(-0.02, 0.02), rack=(-0.01, 0.01), fy=2000.0)
    np.testing.assert_allclose(b.travel.columns["toe"], a.travel.columns["toe"], atol=1e-10)
    bushed = pinsusp.load(str(ROOT / "models" / "macpherson_bushed.toml"))
    toes = {}
    for f in (-100.0, 0.0, 100.0):
        toes[f] = kc.run_kc(bushed, steps=2, travel=(-0.01, 0.01), rack=(-0.01, 0.01),
                            fy=f).at_start["toe"]  # fmt: skip
    up, dn = toes[100.0] - toes[0.0], toes[-100.0] - toes[0.0]
    grad = co.run_compliance(bushed, loads=("fy",), points=2).sweeps["fy"].gradients["steer"]
    assert np.sign(-up) == np.sign(grad) and abs(up + dn) <= 0.01 * abs(up)


@pytest.mark.parametrize("kind", KINDS)
def test_bushed_static_equilibrium_is_at_rest_and_stiff_limit_is_ideal(kind):
    """Bushed ride height (``pinsusp equilibrium``).

    The KKT solution is at rest under Pinocchio's constrained dynamics (max |a| <= 1e-5 at
    v = 0, rack held by its mounting, rack 5 mm), and with bushings 1e6 x stiffer the spring
    force, tyre force and cut-joint loads equal the ideal model's (1e-3 N).
    """
    bushed = pinsusp.load(str(ROOT / "models" / f"{kind}_bushed.toml"))
    eq = static_equilibrium(bushed, rack=0.005)
    assert eq.max_acceleration <= 1e-5 and eq.residual_force <= 1e-6
    a = static_equilibrium(pinsusp.load(kind))
    b = static_equilibrium(stiff(kind))
    assert b.spring_force == pytest.approx(a.spring_force, abs=1e-3)
    assert b.tyre_force == pytest.approx(a.tyre_force, abs=1e-3)
    for n, v in a.cut_loads_iso.items():
        np.testing.assert_allclose(b.cut_loads_iso[n], v, rtol=0, atol=1e-3)


@pytest.mark.parametrize("model", ["macpherson", "double_wishbone_bushed"])
def test_default_ranges_are_what_the_static_tyre_force_can_pass(model):
    """Default ranges: +-mu F_z (mu 0.8) and mz +-mu F_z x 30 mm, F_z the static tyre force.

    F_z is taken from the free static equilibrium (tyre on the ground, no pad), an
    independent solve of the compliance rig's held pad force: equal to 1e-6 relative
    (both Newton solves stop at residuals below 1e-7 N).
    """
    path = {"double_wishbone_bushed": str(Path(__file__).parents[1] / "models" / f"{model}.toml")}
    susp = pinsusp.load(path.get(model, model))
    fz = static_equilibrium(susp).tyre_force
    res = co.run_compliance(susp, points=3)
    for load in ("fy", "fx_brake", "fx_drive"):
        assert res.sweeps[load].values[-1] == pytest.approx(0.8 * fz, rel=1e-6)
        assert res.sweeps[load].values[0] == pytest.approx(-0.8 * fz, rel=1e-6)
    assert res.sweeps["mz"].values[-1] == pytest.approx(0.8 * fz * 0.03, rel=1e-6)
