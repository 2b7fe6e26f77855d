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
- bad input: a bushing on a massless rack, a negative or NaN mass: one line naming it.
"""

from __future__ import annotations

import copy
import dataclasses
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
