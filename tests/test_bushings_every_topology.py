"""Bushings at every mount a description names, on every bushable topology (issue 21 s. 2).

Each described topology with bushable mounts (:attr:`Topology.bushing_mounts`) has a
bushed example in ``models/`` (the first ``*.toml`` of its kind with ``[bushings]``);
every test here is parametrised over them.  Properties:

- the bushed tree's mobility is the ideal one plus the compliant joints each bushed
  joint gains (a hinge 5: three translations and two conical rotations; a ball or a
  universal joint 3: the translations; a universal's third rotation, nearly a two-ball
  link's own spin, stays locked), and the mass matrix on the loops' tangent space is
  positive definite (a regular mass matrix: nothing without inertia is free);
- Maxwell-Betti reciprocity: the compliance matrix is symmetric (and semi-definite);
- the stiff limit: with every constraining bushing rate ``scale`` x stiffer (the rates
  in parallel with an ideal rotation off) the compliant K&C curves tend to the ideal
  model's, at first order in 1/scale (the bushings' deflections are load / rate);
- a hand check: the semi-trailing arm's compliance matrix from its two hinge bushings'
  rates, their lever arms and the spring leg's line rate, assembled here for the rigid
  arm (no Pinocchio), with every internal force zero in the reference state;
- bad input: a bushing on a joint the chain model cannot free is one line naming it.
"""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.analysis import compliance as co
from pinsusp.analysis import kc
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.corner.topologies import TOPOLOGIES
from pinsusp.errors import ModelFileError
from pinsusp.model import kinematics
from pinsusp.model.suspension import build

ROOT = Path(__file__).resolve().parents[1]

#: Compliant joints a bushed joint gains, by its type (the physical count, see the docstring).
GAINED = {"hinge": 5, "ball": 3, "universal": 3, "slider": 0}


def _bushed_files() -> dict[str, Path]:
    out: dict[str, Path] = {}
    for path in sorted((ROOT / "models").glob("*.toml")):
        doc = tomllib.loads(path.read_text("utf-8"))
        if "bushings" in doc and isinstance(doc.get("kind"), str):
            out.setdefault(doc["kind"], path)
    return out


FILES = _bushed_files()
KINDS = tuple(k for k, t in TOPOLOGIES.items() if t.bushing_mounts)


def _file(kind: str) -> Path:
    assert kind in FILES, f"{kind} has bushable mounts but no bushed example in models/"
    return FILES[kind]


def _doc(kind: str) -> dict:
    return tomllib.loads(_file(kind).read_text("utf-8"))


def _build(doc: dict, name: str):
    geom, _ = geometry_from_document(doc, where=name, stem=name)
    return build(geom, name=name)


def _joint_of(kind: str, bushing: str):
    topo = TOPOLOGIES[kind]
    mount = dict(topo.bushing_mounts)[bushing]
    return next(j for j in topo.joints if j.mount == mount)


def _ideal_doc(kind: str) -> dict:
    """The bushed example without its bushings (and the hardpoints that place them)."""
    doc = _doc(kind)
    doc.pop("bushings")
    for key in TOPOLOGIES[kind].bushing_points:
        doc["hardpoints"].pop(key, None)
    return doc


def _stiff_doc(kind: str, scale: float) -> dict:
    """Every constraining rate ``scale`` x; the rubber in parallel with an ideal rotation off.

    Constraining: a hinge's translations and conical rates (its torsion is about the hinge),
    a ball's or a universal's translations (their rotations are the joint's own, free).
    """
    doc = _doc(kind)
    for name, b in doc["bushings"].items():
        kind_of = _joint_of(kind, name).type
        if kind_of == "slider":
            b["stiffness"] *= scale
            continue
        keep = 5 if kind_of == "hinge" else 3
        b["stiffness"] = [v * scale if i < keep else 0.0 for i, v in enumerate(b["stiffness"])]
        b.pop("damping", None)
    return doc


@pytest.fixture(scope="module", params=KINDS)
def bushed(request):
    """(kind, bushed suspension, its compliance rig)."""
    susp = pinsusp.load(str(_file(request.param)))
    return request.param, susp, co.rig(susp)


# ------------------------------------------------------------- mobility, regularity
def test_mobility_counts_the_compliant_joints_and_the_mass_matrix_is_regular(bushed):
    """Mobility = ideal + compliant joints (5 per hinge, 3 per ball/universal); M regular.

    Mobility is nv minus the rank of the loop Jacobian at the design pose (singular values
    above 1e-9 of the largest).  The mass matrix restricted to the tangent space of the
    loops and the held steering input (held unless a mounting bushing frees it), N^T M N,
    has its smallest eigenvalue above 1e-9 of its largest: no free direction without
    inertia (a universal's third rotation, nearly a link's spin, would be one if free).
    """
    kind, susp, _ = bushed
    ideal = _build(_ideal_doc(kind), f"{kind}_ideal")

    def mobility(s) -> tuple[int, np.ndarray, np.ndarray]:
        data = pinsusp.create_data(s)
        q = pin.neutral(s.model)
        jac = kinematics.closure_jacobian(s, data, q)
        sv = np.linalg.svd(jac, compute_uv=False)
        rank = int(np.sum(sv > 1e-9 * sv[0]))
        return s.model.nv - rank, jac, q

    m_ideal = mobility(ideal)[0]
    m_bushed, jac, q = mobility(susp)
    given = {_joint_of(kind, b.name).name for b in susp.geometry.bushings}
    gained = sum(GAINED[j.type] for j in TOPOLOGIES[kind].joints if j.name in given)
    assert m_bushed == m_ideal + gained, (m_bushed, m_ideal, gained)
    steer = TOPOLOGIES[kind].steering_joint
    if steer is not None and not susp.geometry.mount_bushings(steer.mount or "-"):
        held = np.zeros((1, susp.model.nv))  # the driven steering coordinate is held
        held[0, susp.rack_index] = 1.0
        jac = np.vstack([jac, held])
    null = np.linalg.svd(jac)[2][np.linalg.matrix_rank(jac) :].T
    mass = pin.crba(susp.model, susp.model.createData(), q)
    mass = 0.5 * (mass + mass.T)
    ev = np.linalg.eigvalsh(null.T @ mass @ null)
    assert ev[0] > 1e-9 * ev[-1], ev[:3]


# --------------------------------------------------------------------- reciprocity
def test_compliance_matrix_is_symmetric_and_positive_definite(bushed):
    """Maxwell-Betti: |C_ij - C_ji| <= 1e-8 sqrt(C_ii C_jj) + 1e-12 max|C| (never symmetrised).

    The absolute term is the rounding of the largest entry, which the near-null entries of
    a corner that bushes only a few mounts (the rocker corners': C nearly rank 1) carry.

    C is positive semi-definite (eigenvalues above -1e-9 of the largest): definite only
    where the bushings free every direction of the wheel (the rocker corners' arms stay
    ideal, so their C has a null space).

    The tolerance is the KKT solve's rounding on K's condition (about 1e6 between the
    bushings' 1e6 N/m and the spring's 1e4 N/m), with margin.
    """
    _, _, r = bushed
    c = co.compliance_matrix(r)
    d = np.sqrt(np.outer(np.diag(c), np.diag(c)))
    tol = 1e-8 * d + 1e-12 * np.max(np.abs(c))
    assert np.all(np.abs(c - c.T) <= tol), np.max(np.abs(c - c.T) / tol)
    ev = np.linalg.eigvalsh(0.5 * (c + c.T))
    assert ev[0] >= -1e-9 * ev[-1], ev


# ----------------------------------------------------------------------- stiff limit
def _kc_error(kind: str, ideal, scale: float) -> float:
    """Max |toe, camber (rad)| and |wheel-centre travel (m)| difference over the travel sweep."""
    stiff = _build(_stiff_doc(kind, scale), f"{kind}_x{scale:g}")
    b = kc.run_kc(stiff, travel=(-0.04, 0.04), steps=3)
    return max(float(np.max(np.abs(np.asarray(b.travel.columns[n]) - ideal.travel.columns[n])))
               for n in ("toe", "camber", "wheel_centre_travel"))  # fmt: skip


@pytest.mark.parametrize("kind", KINDS)
def test_stiff_bushings_tend_to_the_ideal_kc_at_first_order(kind):
    """Compliant K&C -> ideal K&C as the bushings stiffen, the error O(1/scale).

    Travel sweep (-40, 0, +40 mm, 3 points): toe, camber, wheel-centre travel of the
    bushed corner with its constraining rates 1e3 x and 1e4 x against the ideal model's.
    Known answer: the bushings' deflections are load / rate, so the error falls 10x per
    decade of scale: the ratio of the two errors must lie in [9.5, 10.5] (second-order
    terms, deflection / lever ~ 1e-5 at 1e3 x, and the solver's residual bound its spread;
    measured 9.990-10.007), and at 1e4 x it is below 1e-5 (measured 9.8e-9 to 3.3e-6).
    """
    ideal = kc.run_kc(_build(_ideal_doc(kind), f"{kind}_ideal"), travel=(-0.04, 0.04), steps=3)
    e3, e4 = _kc_error(kind, ideal, 1e3), _kc_error(kind, ideal, 1e4)
    assert e4 < 1e-5, (e3, e4)
    assert 9.5 <= e3 / e4 <= 10.5, (e3, e4)


# ------------------------------------------------------------------- hand check (STA)
def _sta_hand_doc() -> dict:
    """The bushed STA with the spring at its free length: no preload (and gravity off)."""
    doc = _doc("semi_trailing_arm")
    hp = {k: np.array(v) for k, v in doc["hardpoints"].items()}
    doc["spring"]["free_length"] = (float(np.linalg.norm(hp["spring_top"] - hp["spring_lower"]))
                                    - doc["spring"]["dead_length"])  # fmt: skip
    return doc


def _rigid_arm_compliance(doc: dict, centre: np.ndarray) -> np.ndarray:
    """The rigid arm's 6 x 6 compliance at ``centre`` (ISO): two bushings and the spring leg.

    Small displacement (u, theta) of the arm at the wheel centre.  Bushing b at p_b with
    axes A (rows radial 1 = unit(z x axial), radial 2 = axial x radial 1, axial = the hinge
    from inner to outer pivot) deflects by A (u + theta x (p_b - c)) and rotates by
    A theta: K_b = T_b^T diag(k_b) T_b.  The spring leg (rate k_s, a two-force member along
    n from its lower ball to its top) adds k_s g g^T with g = (n, (p_s - c) x n).
    """
    hp = {k: np.array(v, dtype=float) for k, v in doc["hardpoints"].items()}
    axial = hp["outer_pivot"] - hp["inner_pivot"]
    axial /= np.linalg.norm(axial)
    r1 = np.cross([0.0, 0.0, 1.0], axial)
    r1 /= np.linalg.norm(r1)
    a = np.array([r1, np.cross(axial, r1), axial])
    k = np.zeros((6, 6))
    for name in ("inner_pivot", "outer_pivot"):
        arm = hp[name] - centre
        skew = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]], [-arm[1], arm[0], 0]])
        t = np.block([[a, -a @ skew], [np.zeros((3, 3)), a]])
        k += t.T @ np.diag(doc["bushings"][name]["stiffness"]) @ t
    n = hp["spring_top"] - hp["spring_lower"]
    n /= np.linalg.norm(n)
    g = np.concatenate([n, np.cross(hp["spring_lower"] - centre, n)])
    k += doc["spring"]["stiffness"] * np.outer(g, g)
    return np.linalg.inv(k)


def test_sta_hand_check_hinge_bushings_and_lever_arms():
    """STA: the compliance matrix equals the rigid arm on its two hinge bushings (1e-6).

    Only the hinge bushings and the spring are compliant (the arm is the wheel carrier,
    rigid); gravity off, the spring at its free length and no tyre preload, so every
    internal force is zero in the reference state and the preload's geometric stiffness
    vanishes: C (world axes, at the wheel centre) must equal the inverse of the stiffness
    assembled by hand (:func:`_rigid_arm_compliance`) to 1e-9 of its largest entry (the
    KKT solve's rounding on a condition of about 1e6; measured 5.6e-14).  The lateral
    compliance at the contact patch (the fy sweep's analytic gradient, a separate path
    through the dead load at the contact point) equals the hand model's e_y^T G C G^T e_y
    with G the lever from the wheel centre to the contact point, to 1e-9 relative.
    """
    doc = _sta_hand_doc()
    geom, _ = geometry_from_document(doc, where="hand", stem="hand")
    geom = replace(geom, forces=replace(geom.forces, g=0.0, tyre_preload_mass=0.0))
    r = co.rig(build(geom, name="hand"))
    assert abs(r.pad_force) < 1e-9
    pin.forwardKinematics(r.problem.model, r.problem.pd, r.state.q)
    m = r.problem.pd.oMi[r.knuckle]
    origin = np.array(doc["hardpoints"]["inner_pivot"])  # the model's world origin (ISO axes)
    centre = m.rotation @ r.centre_local + m.translation + origin
    contact = m.rotation @ r.contact_local + m.translation + origin
    c = co.compliance_matrix(r)
    hand = _rigid_arm_compliance(doc, centre)
    assert np.max(np.abs(c - hand)) <= 1e-9 * np.max(np.abs(hand)), np.max(np.abs(c - hand))
    lever = contact - centre  # contact displacement = u + theta x lever
    g = np.hstack([np.eye(3), -np.array([[0, -lever[2], lever[1]], [lever[2], 0, -lever[0]],
                                         [-lever[1], lever[0], 0]])])  # fmt: skip
    wrench = np.concatenate([[0.0, 1.0, 0.0], np.cross(lever, [0.0, 1.0, 0.0])])
    lateral = float((g @ hand @ wrench)[1])
    sweep = co.run_load(r, "fy", [-1.0, 0.0, 1.0])
    assert sweep.gradients["contact_dy"] == pytest.approx(lateral, rel=1e-9)


# ------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kind", "edit", "key"),
    [
        ("five_link", lambda d: d["bushings"]["lower_front_inner"].update(
            stiffness=[1e6, 1e6, 1e6, 0.0, 0.0, 10.0]), "bushings.lower_front_inner.stiffness[5]"),
        ("five_link", lambda d: d["bushings"].update(lower_front_outer={"stiffness": [1.0] * 6}),
         "bushings.lower_front_outer"),
        ("multi_link", lambda d: d["bushings"]["tie_rod_inner"].update(
            stiffness=[1e6, 0.0, 1e6, 0.0, 0.0, 0.0]), "bushings.tie_rod_inner.stiffness[1]"),
        ("five_link", lambda d: d["bushings"].update(tie_rod_inner={"stiffness": [1e6] * 6}),
         "bushings.tie_rod_inner"),
        ("semi_trailing_arm", lambda d: d["bushings"].pop("outer_pivot"),
         "bushings.outer_pivot"),
        ("multi_link", lambda d: d["hardpoints"].update(upper_arm_front=[0.0, 0.6, 0.1]),
         "hardpoints.upper_arm_front"),
    ],
)  # fmt: skip
def test_bad_bushing_input_is_one_line_naming_the_key(kind, edit, key):
    """Bad bushing input is one line naming the key.

    A locked rotation given a rate, a ball joint (a link's outer end), a zero constraining
    rate, the inner tie-rod joint on a massless rack, a hinge bushing without its partner,
    one off the hinge axis.
    """
    doc = _doc(kind)
    edit(doc)
    with pytest.raises(ModelFileError) as exc:
        geometry_from_document(doc, where="f.toml")
    msg = str(exc.value)
    assert "\n" not in msg and key in msg, msg
