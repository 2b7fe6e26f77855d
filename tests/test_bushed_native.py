"""Bushed corners in the C++ RK4 loop: the kernel's ``joint_mount`` element and runs.

A bushed mount's force is a function of its chain's joint coordinates
(:class:`pinsusp.model.bushings.MountElement`); the kernel's ``joint_mount`` element
(``pinsusp/native/joint_mount.hpp``) does the same arithmetic from the element's own
description (:meth:`~pinsusp.model.bushings.MountElement.native`), the radial tables as the
very PCHIP polynomials scipy evaluates, and the rack mounting is a ``joint_spring_damper``
at its command.  The free fall and the ride of a bushed corner then run in the C++ RK4
loop; ``PINSUSP_NATIVE=0`` keeps the Python loop, their tested reference.

The documented step for bushed corners is h = 2.5e-4 s (docs/performance.md, "Bushed
corners in C++"): below RK4's stability limit 2 sqrt(2) / omega_max of every shipped bushed
corner (1.90 ms MPS, 0.977 ms DWB) and converged at fourth order (tested here).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from native_spy import require_native

import pinsusp
from pinsusp import native
from pinsusp.analysis.modes import linear_modes
from pinsusp.corner.hardpoint_file import geometry_from_document
from pinsusp.dynamics.simulate import simulate
from pinsusp.model.bushings import bushing_forces
from pinsusp.model.forces import force_function, force_model, potential_energy
from pinsusp.model.held import commanded
from pinsusp.model.suspension import build, create_data
from pinsusp.ride.rig import build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import ride

ROOT = Path(__file__).resolve().parents[1]
#: every shipped bushed corner (a new one joins the force test by itself)
SHIPPED = sorted(p.name for pattern in ("*_bushed.toml", "*_bushed_rack.toml")
                 for p in (ROOT / "models").glob(pattern))  # fmt: skip
RUNS = ("macpherson_bushed.toml", "double_wishbone_bushed.toml")
#: the documented RK4 step of bushed corners (s)
DT = 2.5e-4
#: C++ vs Python forces: each entry of tau is a sum of at most a few dozen products per
#: element (6 x 6 maps and rates, the PCHIP's four terms); the two sides round them in
#: different orders (numpy/BLAS against Eigen), about 1e-16 of the terms' magnitude each, so
#: they agree to ~1e-14 of the vector's scale; 1e-12 leaves a margin of 100.
FORCE_RTOL = 1e-12
#: C++ vs Python runs of the same RK4 steps: the right-hand sides differ by the rounding
#: above (~1e-15 of the state's scale: q ~ 0.1 m, v ~ 1 m/s) per evaluation; over the 200
#: steps of a run that rounding accumulates (and the projection's Newton steps pass it on
#: through the closure Jacobian, conditioned to ~1e2 on these linkages) to at most
#: 200 x 1e-15 x 1e2 = 2e-11 (measured: 4e-13 m/s); 1e-10 keeps a margin of 5.
STATE_ATOL = 1e-10


@pytest.fixture(autouse=True)
def _native(monkeypatch):
    """The compiled extension (skip without it; CI=true: fail), enabled for the test."""
    require_native()
    monkeypatch.setenv("PINSUSP_NATIVE", "1")


def _progressive():
    """The bushed MPS with a progressive radial table on both lower-arm bushings (2 mm long)."""
    doc = tomllib.loads((ROOT / "models" / "macpherson_bushed.toml").read_text())
    table = [[0.0, 0.0], [0.0005, 1000.0], [0.001, 2500.0], [0.002, 8000.0]]
    for name in ("lower_arm_front", "lower_arm_rear"):
        doc["bushings"][name]["radial_table"] = table
    geom, _ = geometry_from_document(doc, where="progressive", stem="progressive")
    return build(geom, name="progressive")


@pytest.mark.parametrize("model", [*SHIPPED, "progressive"])
def test_kernel_forces_are_the_python_bushing_forces(model):
    """The kernel's forces, power and potential equal Python's at 40 random states.

    Property: the kernel built from the elements' own descriptions is the same force
    system as :func:`pinsusp.model.forces.force_function` (spring, tyre, bushings, rack
    mounting at its command).  tau to ``FORCE_RTOL`` of its largest entry, the damping's
    power and the elements' potential (``potential_energy`` less gravity) to ``FORCE_RTOL``
    of their magnitude, with and without damping.  The states deflect the bushings by
    several mm, so the progressive tables are read inside (PCHIP) and beyond (linear
    extension) their 2 mm: both branches are hit (checked).  The test can fail: with the
    rack mounting commanded 1 mm elsewhere the kernel's tau differs by > 1e6 x the bound.
    """
    base = _progressive() if model == "progressive" else pinsusp.load(str(ROOT / "models" / model))
    susp = commanded(base, 0.013)
    data = create_data(susp)
    fm = force_model(susp)
    rng = np.random.default_rng(11)
    states = [(rng.normal(0.0, 3e-3, susp.model.nq), rng.normal(0.0, 1.0, susp.model.nv))
              for _ in range(40)]  # fmt: skip
    for damper in (False, True):
        kern = native.kernel(susp, damper=damper)
        assert kern is not None
        forces = force_function(susp, data, damper=damper)
        for q, v in states:
            tau_p, p_p = forces(q, v)
            tau_n, p_n = kern.forces(q, v, 0.0, damper)
            scale = float(np.max(np.abs(tau_p)))
            assert np.max(np.abs(tau_n - tau_p)) <= FORCE_RTOL * scale
            assert abs(p_n - p_p) <= FORCE_RTOL * max(abs(p_p), 1.0)
            v_p = potential_energy(susp, fm, data, q) - pin.computePotentialEnergy(
                susp.model, data.pin, q
            )
            assert abs(kern.potential(q) - v_p) <= FORCE_RTOL * abs(v_p)
    bush = bushing_forces(susp)
    if model == "progressive":  # both branches of the tables are exercised
        d = np.array([abs((t @ q[m.index])[i]) for q, _ in states for m in bush.mounts
                      for t, tab in zip(m.maps, m.tables, strict=True) if tab is not None
                      for i in (0, 1)])  # fmt: skip
        dmax = next(t for m in bush.mounts for t in m.tables if t is not None).dmax
        assert np.any(d < dmax) and np.any(d > dmax)
    if bush.rack is not None:  # the command is carried: another one is another force
        other = native.kernel(commanded(base, 0.014), damper=False)
        q, v = states[0]
        tau_p, _ = force_function(susp, data, damper=False)(q, v)
        assert np.max(np.abs(other.forces(q, v, 0.0, False)[0] - tau_p)) > 1e6 * (
            FORCE_RTOL * np.max(np.abs(tau_p))
        )


def _both(monkeypatch, f):
    """f() through the C++ loop, then through the Python loop."""
    monkeypatch.setenv("PINSUSP_NATIVE", "1")
    a = f()
    monkeypatch.setenv("PINSUSP_NATIVE", "0")
    b = f()
    return a, b


@pytest.mark.parametrize("model", RUNS)
def test_native_free_fall_is_the_python_run(model, monkeypatch):
    """The damped free fall's C++ RK4 run records the Python run's rows.

    Same RK4 step (``DT``, 200 steps, dampers and bushing damping on): every recorded state
    [q, v, W] to ``STATE_ATOL``, the times exactly (the same step numbers), s, y, report and
    bushing coordinates to ``STATE_ATOL``, the checks |eta|, |J v| to ``STATE_ATOL`` and
    H, W, T to 1e-10 of |H(0)| (the energy of states that agree to ``STATE_ATOL``, times
    stiffnesses ~1e6 over a 1.5 kJ energy).
    """
    susp = pinsusp.load(str(ROOT / "models" / model))
    nat, py = _both(monkeypatch, lambda: simulate(susp, duration=0.05, dt=DT, damper=True))
    a, b = nat.trajectory, py.trajectory
    assert a.meta["loop"] == "native" and b.meta["loop"] == "python"
    assert a.error is None and b.error is None
    np.testing.assert_array_equal(a.t, b.t)
    for key in ("states", "s", "y", "report_q"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), rtol=0, atol=STATE_ATOL,
                                   err_msg=key)  # fmt: skip
    np.testing.assert_allclose(a.checks[:, :2], b.checks[:, :2], rtol=0, atol=STATE_ATOL)
    h0 = abs(b.checks[0, 2])
    np.testing.assert_allclose(a.checks[:, 2:], b.checks[:, 2:], rtol=0, atol=1e-10 * h0)
    assert np.ptp(b.y) > 1e-3  # the wheel fell: not a trivial run


def test_native_bushed_ride_is_the_python_ride(monkeypatch):
    """A bushed MPS ride over a 20 mm step: the C++ loop records the Python loop's rows.

    ``ride``'s defaults (the one-sided tyre, the rig's rack held at its position) at ``DT``:
    states to ``STATE_ATOL``; energy, dissipated and road work to 1e-10 of their peaks; the
    bushing coordinates (in ``u``) moved by the step (> 1e-6 m: not a trivial run).
    """
    rig = build_rig(pinsusp.load(str(ROOT / "models" / "macpherson_bushed.toml")))
    road = make_road("step", height=0.02, t0=0.01)
    nat, py = _both(monkeypatch, lambda: ride(rig, road, duration=0.05, dt=DT))
    assert nat.settings["loop"] == "native" and py.settings["loop"] == "python"
    np.testing.assert_allclose(nat.trajectory.states, py.trajectory.states, rtol=0,
                               atol=STATE_ATOL)  # fmt: skip
    for key in ("energy", "dissipated", "road_work"):
        peak = float(np.max(np.abs(py.series[key])))
        np.testing.assert_allclose(nat.series[key], py.series[key], rtol=0, atol=1e-10 * peak,
                                   err_msg=key)  # fmt: skip
    u = py.trajectory.states[:, rig.bushing_index]
    assert np.max(np.ptp(u, axis=0)) > 1e-6


@pytest.mark.parametrize("model", RUNS)
def test_documented_step_is_stable_and_converged(model):
    """The step ``DT`` is stable and converged on the damped bushed free fall (C++ loop).

    Stable: DT is below 0.3 x RK4's limit 2 sqrt(2) / omega_max of the corner's fastest mode
    (:func:`pinsusp.analysis.modes.linear_modes`).  Converged: over 0.1 s every recorded q
    (every 1 ms) agrees with DOP853 at rtol 1e-11, atol 1e-13 (its own error far below) to
    5e-6 (m, rad; measured 1.5e-7 MPS, 1.3e-6 DWB), and halving the step divides that
    error by more than 10 (fourth order: 16; measured 21, 18).
    """
    susp = pinsusp.load(str(ROOT / "models" / model))
    h_max = linear_modes(susp)["h_max_rk4"]
    assert h_max * 0.3 >= DT, h_max
    nq = susp.model.nq
    ref = simulate(susp, duration=0.1, dt=1e-3, damper=True, integrator="adaptive", rtol=1e-11,
                   atol=1e-13).trajectory  # fmt: skip
    err = {}
    for h in (DT, DT / 2):
        tr = simulate(susp, duration=0.1, dt=h, damper=True, every=round(1e-3 / h)).trajectory
        assert tr.meta["loop"] == "native" and tr.error is None
        np.testing.assert_allclose(tr.t, ref.t, rtol=0, atol=1e-12)
        err[h] = float(np.max(np.abs(tr.states[:, :nq] - ref.states[:, :nq])))
    assert err[DT] <= 5e-6, err
    assert err[DT] / err[DT / 2] > 10.0, err


@pytest.mark.parametrize("model", RUNS)
def test_bushed_free_fall_keeps_its_energy_balance(model):
    """H(t) + W(t) = H(0) along the damped bushed free fall in the C++ loop.

    H = T + V (gravity, spring, tyre, bushings, rack mounting), W the work of every damper
    and the bushings' damping (the run's integrated power).  Over 0.1 s at ``DT`` the
    balance error stays below 2e-5 of |H(0)| (RK4's error: measured 5.5e-6 MPS, whose
    8e4 N s/m tyre damper makes a fast real pole, 1.3e-8 DWB), while W grows to more than
    20 % of |H(0)| (the balance is not trivially met).
    """
    susp = pinsusp.load(str(ROOT / "models" / model))
    tr = simulate(susp, duration=0.1, dt=DT, damper=True, every=4).trajectory
    assert tr.meta["loop"] == "native" and tr.error is None
    h, w = tr.checks[:, 2], tr.checks[:, 3]
    h0 = abs(h[0])
    assert np.max(np.abs(h + w - h[0])) <= 2e-5 * h0
    assert w[-1] > 0.2 * h0
