"""A steering rack with mass (``[bodies.rack]``), and the bushed inner tie-rod joint on it.

Without ``[bodies.rack]`` the rack is massless, as before; with it the rack is a point mass
at ``tie_rod_inner`` that translates along the rack axis.  Properties:

- exact: the mass matrix's rack entry grows by exactly the rack's mass (the rack only
  translates, along a unit axis), in the fixed corner and in the free-rack ride rig;
- statics do not see the mass where the rack is held (equilibrium, K&C, compliance): the
  held rack's weight goes into the chassis through its slider;
- the massless limit: the free fall with a rack of m -> 0 tends to the massless one at
  first order in m;
- energy balance of the free fall (undamped and damped) with a bushed tie rod on a 2 kg
  rack, and the C++ RK4 loop equal to the Python one;
- the tie-rod inner bushing's share of the toe compliance under a lateral force is
  inversely proportional to its rates, so the stiff limit is the rigid corner at first
  order in 1 / stiffness;
- the same on every other rack-steered description (double wishbone, five-link, pushrod and
  pullrod rocker: their ideal examples with a tie-rod inner bushing only);
- an axle of such corners: the one shared rack carries both corners' shares (total mass =
  the two corners', the mass matrix's rack entry grows by their sum), and an axle of bushed
  tie-rod corners builds (its sweeps: tests/test_axle_bushed.py);
- bad input: a bushing on a massless rack, a negative or NaN mass: one line naming it; a
  rack mass under an axle's Pitman-and-idler linkage (no rack): one line naming bodies.rack.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinsusp.analysis import compliance as co
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.dynamics.simulate import simulate
from pinsusp.errors import InputError, ModelFileError
from pinsusp.model.suspension import build
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride

MODELS = Path(__file__).resolve().parents[1] / "models"
IDEAL = tomllib.loads((MODELS / "macpherson.toml").read_text("utf-8"))
BUSHED = tomllib.loads((MODELS / "macpherson_bushed_rack.toml").read_text("utf-8"))
#: the (s0, y0) free-fall start of the report (m)
S0, Y0 = 0.05, 0.05


def _build(doc: dict, name: str = "rack_mass"):
    geom, _ = geometry_from_document(doc, where=name, stem=name)
    return build(geom, name=name)


def _ideal(mass: float | None):
    """models/macpherson.toml with a ``mass`` kg rack (None: no [bodies.rack], massless)."""
    doc = copy.deepcopy(IDEAL)
    doc.pop("report_model", None)
    if mass is not None:
        doc["bodies"]["rack"] = {"mass": mass}
    return _build(doc)


def _bushed(scale: float | None = 1.0, mass: float = 2.0):
    """The shipped bushed-rack MPS, its tie-rod inner rates x ``scale`` (None: no bushing)."""
    doc = copy.deepcopy(BUSHED)
    doc["bodies"]["rack"]["mass"] = mass
    if scale is None:
        del doc["bushings"]["tie_rod_inner"]
    else:
        b = doc["bushings"]["tie_rod_inner"]
        b["stiffness"] = [k * scale for k in b["stiffness"]]
    return _build(doc)


def _mass_matrix(susp) -> np.ndarray:
    return pin.crba(susp.model, susp.model.createData(), pin.neutral(susp.model))


# ------------------------------------------------------------------------- the mass
def test_the_rack_entry_of_the_mass_matrix_grows_by_exactly_the_rack_mass():
    """M[s, s](m) - M[s, s](massless) = m; the rest of M unchanged; default massless.

    The rack is a point mass translating along a unit axis, so its kinetic energy is
    1/2 m s'^2 and couples to nothing else.  Tolerance 1e-12 kg: M's entries are sums of a
    few products of O(10 kg m^2) terms, rounded at ~1e-15 each.  Without [bodies.rack] the
    rack joint carries no inertia at all (the model is today's).
    """
    base, heavy = _ideal(None), _ideal(2.5)
    i = base.rack_index
    assert base.model.inertias[base.model.getJointId("rack_s")].mass == 0.0
    diff = _mass_matrix(heavy) - _mass_matrix(base)
    assert abs(diff[i, i] - 2.5) < 1e-12
    diff[i, i] = 0.0
    assert np.max(np.abs(diff)) < 1e-12


def test_the_held_rack_mass_does_not_change_the_statics():
    """Equilibrium, travel K&C and the compliance matrix are those of the massless rack.

    The held rack's weight is reacted by its slider on the chassis.  Tolerances: the
    equilibrium's Newton stops at 1e-9 (pose 1e-9 m/rad, tyre force 1e-6 N), C to 1e-9 of
    its largest entry (the KKT solve's rounding on K's condition).
    """
    a, b = _ideal(None), _ideal(5.0)
    ea, eb = static_equilibrium(a, rack=0.0, tol=1e-9), static_equilibrium(b, rack=0.0, tol=1e-9)
    assert np.max(np.abs(ea.q - eb.q)) < 1e-9
    assert abs(ea.tyre_force - eb.tyre_force) < 1e-6
    ca, cb = co.compliance_matrix(co.rig(a)), co.compliance_matrix(co.rig(b))
    assert np.max(np.abs(ca - cb)) < 1e-9 * np.max(np.abs(ca))


def test_free_fall_tends_to_the_massless_rack_at_first_order():
    """Free fall (0.05 s, RK4 h = 1e-4 s) with a rack of m -> 0 kg: difference O(m).

    The difference to the massless run over the report coordinates is linear in m for
    small m: 1e-3 kg against 1e-4 kg gives a ratio in [9, 11] (second order in m / M_ss,
    M_ss ~ 1 kg), and at 1e-4 kg it is below 1e-5 m (or rad).
    """
    kw = dict(duration=0.05, dt=1e-4, s0=S0, y0=Y0)
    ref = simulate(_ideal(None), **kw).trajectory.report_q
    err = {m: float(np.max(np.abs(simulate(_ideal(m), **kw).trajectory.report_q - ref)))
           for m in (1e-3, 1e-4)}  # fmt: skip
    assert err[1e-4] < 1e-5, err
    assert 9.0 <= err[1e-3] / err[1e-4] <= 11.0, err


# ------------------------------------------------------------ bushed tie rod, dynamics
@pytest.mark.parametrize("damper", [False, True])
def test_bushed_rack_fall_keeps_its_energy_balance(damper):
    """Free fall of the bushed-rack MPS (0.05 s): |H + W_damp - H0| converges at 4th order.

    RK4 at h = 2.5e-4 s and 1.25e-4 s (below the stable 1.23 ms of its fastest mode, the
    rack on its tie-rod bushing): the balance error falls >= 12 x (RK4's 16 asymptotically)
    and is below 1e-4 of |H0| at the smaller step.  The rack moves (its coordinate is not
    held: |s - s0| > 1e-5 m at the end), so its inertia takes part.
    """
    susp = _bushed()
    err = {}
    for h in (2.5e-4, 1.25e-4):
        tr = simulate(susp, duration=0.05, dt=h, s0=S0, y0=Y0, damper=damper).trajectory
        assert tr.error is None
        bal = tr.checks[:, 2] + tr.checks[:, 3]
        err[h] = float(np.max(np.abs(bal - bal[0])))
        h0 = abs(float(tr.checks[0, 2]))
    assert abs(tr.s[-1] - S0) > 1e-5
    assert err[1.25e-4] < 1e-4 * h0, err
    assert err[2.5e-4] / err[1.25e-4] >= 12.0, err


def test_bushed_rack_fall_in_cpp_equals_python(monkeypatch):
    """The C++ RK4 loop and the Python one give the same run (0.02 s, h = 2.5e-4 s).

    Tolerance as tests/test_bushed_native.py's: right-hand sides differ by rounding
    (~1e-15 of the state's scale) per evaluation, accumulated over 80 steps and passed on
    through the closure Jacobian (conditioned ~1e2): 80 x 1e-15 x 1e2 ~ 1e-11; 1e-10 keeps
    a margin.  Skipped without the extension.
    """
    from pinsusp import native

    if not native.available():
        pytest.skip("the C++ extension is not built")
    susp = _bushed()
    kw = dict(duration=0.02, dt=2.5e-4, s0=S0, y0=Y0, damper=True)
    monkeypatch.setenv("PINSUSP_NATIVE", "1")
    fast = simulate(susp, **kw).trajectory
    monkeypatch.setenv("PINSUSP_NATIVE", "0")
    slow = simulate(susp, **kw).trajectory
    assert fast.states.shape == slow.states.shape
    assert np.max(np.abs(fast.states - slow.states)) < 1e-10


def test_bushed_rack_ride_in_cpp_equals_python(monkeypatch):
    """``ride --rack free``, bushed-rack MPS (20 mm step, 0.02 s, h = 2.5e-4 s): C++ == Python.

    The free rack's inertia and both its bushings are in the run.  Tolerance 1e-10 as the
    free fall's above (80 steps; measured 2.9e-13 over 200 steps, and 1.0e-13 with the rack
    held); both loops report the run's own energy balance below 1e-6 of its scale.
    Skipped without the extension.
    """
    from pinsusp import native

    if not native.available():
        pytest.skip("the C++ extension is not built")
    rig = build_rig(_bushed(), RigParameters(rack="free"))
    road = make_road("step", height=0.02)
    runs = {}
    for loop in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", loop)
        runs[loop] = ride(rig, road, duration=0.02, dt=2.5e-4)
        assert runs[loop].metrics["energy_balance"]["relative"] < 1e-6
    a, b = runs["1"].trajectory.states, runs["0"].trajectory.states
    assert a.shape == b.shape and np.max(np.abs(a - b)) < 1e-10


def test_free_rack_ride_carries_the_rack_inertia():
    """``ride --rack free``: the rig's mass matrix gains the rack's; the ride balances energy.

    Hand calculation: the rack rides on the body (heave z) and slides along its unit axis a,
    so its kinetic energy is 1/2 m |z' e_z + s' a|^2: M[s, s] grows by m and M[z, s] by
    m a_z; M[z, z] would grow by m but the default sprung mass falls by the same m (the rack
    is moving mass now: the total weight still equals the tyre force), so it is unchanged;
    nothing else changes (the full rig model's crba at its neutral pose, to 1e-12 kg).  A
    20 mm step over 0.2 s keeps the ride's energy balance below 1e-3 of its scale (the
    ride's own metric).
    """
    rigs = {m: build_rig(_ideal(m), RigParameters(rack="free")) for m in (None, 2.0)}
    mm = {m: _mass_matrix(r.susp) for m, r in rigs.items()}
    z, i = 0, rigs[2.0].susp.rack_index
    a_z = float(np.asarray(rigs[2.0].susp.geometry.rack_axis)[1])  # {0}: Y0 is up
    expect = np.zeros_like(mm[None])
    expect[i, i] = 2.0
    expect[z, i] = expect[i, z] = 2.0 * a_z
    assert np.max(np.abs(mm[2.0] - mm[None] - expect)) < 1e-12
    assert abs(rigs[None].sprung_mass - rigs[2.0].sprung_mass - 2.0) < 1e-9
    run = ride(rigs[2.0], make_road("step", height=0.02), duration=0.2)
    bal = run.metrics["energy_balance"]["relative"]
    assert bal is not None and bal < 1e-3, run.metrics["energy_balance"]


# ----------------------------------------------------------- bushed tie rod, compliance
def test_tie_rod_bushing_toe_compliance_is_inverse_in_its_rates():
    """Its share of d(rz)/dF_y at the wheel centre is ~ 1 / rate; stiff limit first order.

    C[rz, F_y] of the bushed corner minus that of the same corner without the tie-rod
    bushing (the inner joint ideal): halving the rates doubles it (ratio in [1.95, 2.05];
    measured 2.003, the rest second order in the deflections), and 100 x -> 1000 x stiffer
    divides the whole matrix's difference by 10 (ratio in [9.5, 10.5]), below 1e-3 of C
    at 1000 x.  The rack's mass changes none of it (statics).
    """
    c0 = co.compliance_matrix(co.rig(_bushed(None)))
    c = {k: co.compliance_matrix(co.rig(_bushed(k))) for k in (0.5, 1.0, 100.0, 1000.0)}
    share = {k: c[k][5, 1] - c0[5, 1] for k in c}
    assert abs(share[1.0]) > 1e-2 * abs(c0[5, 1])  # it matters at the shipped rates
    assert 1.95 <= share[0.5] / share[1.0] <= 2.05, share
    d100, d1000 = (float(np.max(np.abs(c[k] - c0))) for k in (100.0, 1000.0))
    assert 9.5 <= d100 / d1000 <= 10.5, (d100, d1000)
    assert d1000 < 1e-3 * np.max(np.abs(c0))


#: The other rack-steered descriptions (their ideal example files, models/<kind>.toml).
RACK_KINDS = ("double_wishbone", "five_link", "pushrod_rocker", "pullrod_rocker")
#: The tie-rod inner bushing given to them (N/m; the universal's rotations free).
TIE_ROD_RATES = (3.0e6, 3.0e6, 5.0e6, 0.0, 0.0, 0.0)


def _kind_doc(kind: str, scale: float | None = 1.0, mass: float | None = 2.0) -> dict:
    """models/<kind>.toml with a ``mass`` kg rack and a tie-rod inner bushing x ``scale``."""
    doc = tomllib.loads((MODELS / f"{kind}.toml").read_text("utf-8"))
    doc.pop("report_model", None)
    if mass is not None:
        doc["bodies"]["rack"] = {"mass": mass}
    if scale is not None:
        rates = [k * scale for k in TIE_ROD_RATES]
        doc.setdefault("bushings", {})["tie_rod_inner"] = {"stiffness": rates}
    return doc


@pytest.mark.parametrize("kind", RACK_KINDS)
def test_tie_rod_bushing_compliance_on_every_rack_kind(kind):
    """The tie-rod bushing's share of d(rz)/dF_y is ~ 1 / rate on each rack-steered kind.

    As the MacPherson test above, on the ideal example with only the tie-rod inner joint
    bushed: halving the rates doubles the share (ratio in [1.95, 2.05]; measured 1.997 to
    2.010), 100 x -> 1000 x divides the whole matrix's difference to the ideal corner by 10
    (in [9.5, 10.5]; measured 9.99992 to 10.00000), below 1e-3 of C at 1000 x.
    """
    c0 = co.compliance_matrix(co.rig(_build(_kind_doc(kind, None), kind)))
    c = {k: co.compliance_matrix(co.rig(_build(_kind_doc(kind, k), kind)))
         for k in (0.5, 1.0, 100.0, 1000.0)}  # fmt: skip
    share = {k: c[k][5, 1] - c0[5, 1] for k in c}
    assert abs(share[1.0]) > 5e-3 * abs(c0[5, 1]), share  # it acts (measured 1 % to 4 x)
    assert 1.95 <= share[0.5] / share[1.0] <= 2.05, share
    d100, d1000 = (float(np.max(np.abs(c[k] - c0))) for k in (100.0, 1000.0))
    assert 9.5 <= d100 / d1000 <= 10.5, (d100, d1000)
    assert d1000 < 1e-3 * np.max(np.abs(c0))


# ------------------------------------------------------------------------- the axle
def _axle_file(tmp: Path, left: dict, right: dict | None = None, extra: str = "") -> Path:
    """An axle of corner documents (``right``: its own file, else the left mirrored)."""
    lines = [f'name = "rack_axle"\ncorner = "{_write(tmp, "left", left)}"\ntrack = 1.5\n']
    if right is not None:
        lines.append(f'right = "{_write(tmp, "right", right)}"\n')
    path = tmp / "axle.toml"
    path.write_text("".join(lines) + extra, "utf-8")
    return path


def _write(tmp: Path, stem: str, doc: dict) -> Path:
    """The corner document as a JSON hardpoint file (read as its TOML twin)."""
    path = tmp / f"{stem}.json"
    path.write_text(json.dumps(doc), "utf-8")
    return path


def _with_rack(doc: dict, mass: float | None) -> dict:
    doc = copy.deepcopy(doc)
    doc.pop("report_model", None)
    if mass is not None:
        doc["bodies"]["rack"] = {"mass": mass}
    return doc


def test_the_axle_rack_carries_both_corners_shares(tmp_path):
    """Left 2 kg and right 3 kg shares: one rack of 5 kg, on the rack line.

    Total mass = the two corner models' (each with its share), to 1e-12 kg; the axle's
    M[s, s] grows by exactly 2 + 3 kg over the massless-rack axle (the rack only translates
    along a unit line; nothing else of M changes), to 1e-12 kg; the rack's centre of mass
    (the shares' mass-weighted centroid, each at its tie-rod inner point) lies on the rack
    line through the two inner points, 2/5 of the way from the left one.
    """
    from pinsusp.axle import load_axle

    heavy = load_axle(_axle_file(tmp_path, _with_rack(IDEAL, 2.0), _with_rack(IDEAL, 3.0)))
    corners = [s.corner for s in heavy.sides]
    total = sum(pin.computeTotalMass(c.model) for c in corners)
    assert abs(pin.computeTotalMass(heavy.model) - total) < 1e-12
    assert abs(total - 2 * pin.computeTotalMass(_ideal(None).model) - 5.0) < 1e-12
    light = load_axle(_axle_file(tmp_path, _with_rack(IDEAL, None)))
    diff = _mass_matrix(heavy) - _mass_matrix(light)
    i = heavy.rack_index
    assert abs(diff[i, i] - 5.0) < 1e-12
    diff[i, i] = 0.0
    assert np.max(np.abs(diff)) < 1e-12
    g = heavy.geometry
    a, b = (np.array(g.hardpoints[f"{s}_p5"]) for s in ("right", "left"))
    expect = b + 0.6 * (a - b)  # from the left point: m_R / (m_L + m_R) of the way
    assert np.max(np.abs(np.array(g.bodies["rack"].com) - expect)) < 1e-12
    assert "left_rack" not in g.bodies and "right_rack" not in g.bodies


def test_an_axle_of_bushed_tie_rod_corners_builds(tmp_path):
    """The shipped bushed-rack MPS mirrored: both tie-rod chains on the 4 kg shared rack.

    The builder's check (no free motion without inertia) passes because the rack carries
    both shares: M[s, s] is that of the corner's bushing-free axle plus 4 kg (1e-12).
    """
    from pinsusp.axle import load_axle

    axle = load_axle(_axle_file(tmp_path, copy.deepcopy(BUSHED)))
    names = set(axle.model.names)
    assert {"left_tie_rod_inner_bush_z", "right_tie_rod_inner_bush_z"} <= names
    assert axle.geometry.bodies["rack"].mass == 4.0


# ---------------------------------------------------------------------- bad input
def _refused(doc: dict) -> str:
    with pytest.raises(ModelFileError) as exc:
        geometry_from_document(doc, where="f.toml", stem="f")
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_a_bushing_on_a_massless_rack_is_one_line_naming_the_options():
    """No [bodies.rack] (or mass 0) with bushings.tie_rod_inner: refused, naming both."""
    doc = copy.deepcopy(BUSHED)
    del doc["bodies"]["rack"]
    msg = _refused(doc)
    assert "bushings.tie_rod_inner" in msg and "bodies.rack.mass" in msg, msg
    doc["bodies"]["rack"] = {"mass": 0.0}
    assert "bodies.rack.mass" in _refused(doc)
    del doc["bushings"]["rack"]  # the tie-rod bushing alone on the massless rack
    msg = _refused(doc)
    assert "bushings.tie_rod_inner" in msg and "bodies.rack.mass" in msg, msg


def test_a_massless_rack_between_bushings_is_refused_by_the_builder_too():
    """A geometry made in code (no file check) with the rack's body removed: one InputError.

    The builder's check (:mod:`pinsusp.model.massless`): the rack slides with the tie-rod
    bushing's axial translation opposite, moving nothing, so M is singular on the cuts' null
    space; the line names the rack coordinate.  The same geometry with its 2 kg builds.
    """
    geom, _ = geometry_from_document(copy.deepcopy(BUSHED), where="f.toml", stem="f")
    build(geom, name="ok")
    bodies = {k: v for k, v in geom.bodies.items() if k != "rack"}
    with pytest.raises(InputError) as exc:
        build(dataclasses.replace(geom, bodies=bodies), name="massless_rack")
    msg = str(exc.value)
    assert "\n" not in msg and "moves no inertia" in msg and "rack_s" in msg, msg


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_a_bad_rack_mass_is_one_line_naming_the_value(bad):
    """A negative or non-finite rack mass names ``bodies.rack.mass``."""
    doc = copy.deepcopy(BUSHED)
    doc["bodies"]["rack"]["mass"] = bad
    assert "bodies.rack.mass" in _refused(doc)


def test_cli_refuses_a_bushed_massless_rack_with_exit_2(cli, tmp_path):
    """``pinsusp info`` on such a file: exit 2, one stderr line naming the options."""
    text = (MODELS / "macpherson_bushed_rack.toml").read_text("utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("[bodies.rack]\nmass = 2.0", "[bodies.rack]\nmass = 0.0"))
    run = cli("info", bad)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "bushings.tie_rod_inner" in lines[0], run.stderr


@pytest.mark.parametrize("kind", RACK_KINDS)
def test_a_tie_rod_bushing_on_a_massless_rack_is_refused_on_every_rack_kind(kind):
    """Each rack-steered kind: the bushing without [bodies.rack] names both options."""
    msg = _refused(_kind_doc(kind, mass=None))
    assert "bushings.tie_rod_inner" in msg and "bodies.rack.mass" in msg, msg
    geometry_from_document(_kind_doc(kind), where="f.toml", stem="f")  # with the mass: read


def test_cli_refuses_a_rack_mass_under_the_pitman_idler_linkage(cli, tmp_path):
    """``pinsusp axle``: the linkage replaces the rack, so its mass: exit 2, one line."""
    extra = (
        '[steering]\nlinkage = "pitman_idler"\npitman_pivot = [-0.25, 0.0, 0.03]\n'
        "pitman_axis = [0.05, 0.0, 0.99875]\npitman_arm_end = [-0.4, 0.01, 0.02]\n"
    )
    path = _axle_file(tmp_path, _with_rack(IDEAL, 2.0), extra=extra)
    run = cli("axle", path, "--steps", "3")
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "bodies.rack" in lines[0] and "Pitman" in lines[0], run.stderr


def test_a_tie_rod_bushing_on_the_pitman_arm_is_one_line_naming_it():
    """The Pitman-steered DWB: its arm has no mass, so ``bushings.tie_rod_inner`` is refused.

    The description comes from the rack-steered DWB's, which lists the tie-rod inner mount;
    the Pitman arm takes the joint over without it, so the file check names the joint, the
    massless Pitman arm, and what is bushable instead (no builder-level singular-M message).
    """
    doc = tomllib.loads((MODELS / "double_wishbone_pitman.toml").read_text("utf-8"))
    doc.setdefault("bushings", {})["tie_rod_inner"] = {"stiffness": [3e6, 3e6, 5e6, 0, 0, 0]}
    msg = _refused(doc)
    assert "bushings.tie_rod_inner" in msg and "Pitman arm" in msg, msg
    assert "bushable here:" in msg and "tie_rod_inner" not in msg.split("bushable here:")[1]
