"""The ride's C++ RK4 loop (pinsusp.native.ride_kernel) against its Python loop."""

from __future__ import annotations

import numpy as np
import pytest

import pinsusp
from pinsusp import native
from pinsusp.dynamics.integrators import run
from pinsusp.ride.forces import Stops
from pinsusp.ride.rig import RigParameters, build_rig
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import RideFormulation, ride

pytestmark = pytest.mark.skipif(not native.available(), reason="C++ extension not built")

MODELS = ("macpherson", "double_wishbone")
DT = 1e-3
DURATION = 0.2
STATE_ATOL = 1e-10
ENERGY_RTOL = 1e-10
SERIES = ("road", "road_rate", "tyre_force", "body_acceleration", "travel", "body_z")


def _bump():
    return make_road("bump", height=0.05, length=0.5, speed=10, t0=0.05)


def _ride(model, monkeypatch, native_on: bool):
    monkeypatch.setenv("PINSUSP_NATIVE", "1" if native_on else "0")
    return ride(build_rig(pinsusp.load(model)), _bump(), duration=DURATION, dt=DT)


@pytest.fixture(scope="module", params=MODELS)
def both(request):
    """The same bump ride through the C++ loop and the Python loop."""
    mp = pytest.MonkeyPatch()
    try:
        nat = _ride(request.param, mp, True)
        py = _ride(request.param, mp, False)
    finally:
        mp.undo()
    return nat, py


def test_ride_runs_natively_only_when_enabled(both):
    """The bilateral ride over a bump is stepped in C++, and PINSUSP_NATIVE=0 gives Python."""
    nat, py = both
    assert nat.settings["loop"] == "native"
    assert py.settings["loop"] == "python"


def test_native_ride_records_the_python_rows(both):
    """Every recorded state [q, v, W_damp, W_road, t] agrees to 1e-10 (the same RK4 steps).

    The bump (5 cm over 0.5 m at 10 m/s) drives the body and the wheel through the road
    table, so a misread road time, a missing road-work term or another tyre force would
    move the states by far more than 1e-10.
    """
    nat, py = both
    assert nat.trajectory.states.shape == py.trajectory.states.shape
    np.testing.assert_allclose(nat.t, py.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(nat.trajectory.states, py.trajectory.states, rtol=0,
                               atol=STATE_ATOL)  # fmt: skip
    assert np.ptp(py.series["travel"]) > 1e-3  # the bump moved the wheel: not a trivial run
    assert py.trajectory.states[-1, -2] != 0.0  # the road did work


def test_native_ride_energies_and_series_match(both):
    """Energy, dissipated and road work to rtol 1e-10; road, tyre force, body acceleration.

    The ride's own series are computed from the recorded states, so they agree when the
    states do: road and rate exactly (the same table), forces and accelerations to
    1e-10 of their scale.
    """
    nat, py = both
    for key in ("energy", "dissipated", "road_work"):  # W start at 0: atol = rtol x their peak
        peak = float(np.max(np.abs(py.series[key])))
        np.testing.assert_allclose(nat.series[key], py.series[key], rtol=ENERGY_RTOL,
                                   atol=ENERGY_RTOL * peak, err_msg=key)  # fmt: skip
    for key in SERIES:
        scale = max(1.0, float(np.max(np.abs(py.series[key]))))
        np.testing.assert_allclose(nat.series[key], py.series[key], rtol=0,
                                   atol=1e-10 * scale, err_msg=key)  # fmt: skip
    np.testing.assert_allclose(nat.trajectory.checks, py.trajectory.checks, rtol=1e-9,
                               atol=1e-10)  # fmt: skip


def test_native_ride_in_small_chunks_reads_the_road_at_global_times(monkeypatch):
    """Chunks of 7 steps give the rows of one Python run: each chunk starts at its clock.

    The bump starts at t = 0.05 s, so a chunk that read the road from its local time 0
    would see the bump early and leave the Python states.
    """
    rig = build_rig(pinsusp.load("macpherson"))
    road = _bump()
    from pinsusp.ride.linear import linearise
    from pinsusp.ride.simulate import initial_state

    q0, v0 = initial_state(rig, linearise(rig), road)
    out = {}
    for flag in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", flag)
        form = RideFormulation(rig, road, q0=q0, v0=v0, dt=DT, duration=0.1)
        assert (form.native_rk4 is not None) == (flag == "1")
        out[flag] = run(form, duration=0.1, dt=DT, chunk_steps=7).states
    np.testing.assert_allclose(out["1"], out["0"], rtol=0, atol=STATE_ATOL)


@pytest.mark.parametrize(
    "kwargs", [{"tyre": "unilateral"}, {"stops": Stops(bump_length=0.2, rebound_length=0.5)}]
)
def test_one_sided_forces_need_an_extension_that_knows_them(kwargs, monkeypatch):
    """The unilateral tyre and the stops run in C++, but never on an older extension.

    An extension without the ``joint_stop`` / ``unilateral_tyre`` element kinds would
    ignore them (a bilateral tyre, no stops): then the Python loop runs instead.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", "1")
    rig = build_rig(pinsusp.load("macpherson"))
    q0 = np.zeros(rig.susp.model.nq)
    form = RideFormulation(rig, _bump(), q0=q0, dt=DT, duration=0.1, **kwargs)
    assert form.native_rk4 is not None
    monkeypatch.setattr(native._native, "ELEMENT_KINDS", ("vertical_tyre",), raising=False)
    form = RideFormulation(rig, _bump(), q0=q0, dt=DT, duration=0.1, **kwargs)
    assert form.native_rk4 is None


@pytest.mark.parametrize("params", [RigParameters(rack="free"), RigParameters(fixed_body=True),
                                    RigParameters(tyre_damping=500.0)])  # fmt: skip
def test_native_ride_on_other_rigs_records_the_python_rows(params, monkeypatch):
    """Free rack (its joint kept), fixed body (no root joint), a realistic tyre damper.

    The same states (1e-10) and tyre force (1e-10 of its peak) from both loops over 0.1 s
    of the bump: the kernel is built from the rig's own joints, whatever they are.
    """
    out = {}
    start = "free-fall" if params.fixed_body else "equilibrium"
    for flag in ("1", "0"):
        monkeypatch.setenv("PINSUSP_NATIVE", flag)
        rig = build_rig(pinsusp.load("macpherson"), params)
        out[flag] = ride(rig, _bump(), duration=0.1, dt=DT, initial=start)
    nat, py = out["1"], out["0"]
    assert (nat.settings["loop"], py.settings["loop"]) == ("native", "python")
    np.testing.assert_allclose(nat.trajectory.states, py.trajectory.states, rtol=0,
                               atol=STATE_ATOL)  # fmt: skip
    peak = float(np.max(np.abs(py.series["tyre_force"])))
    np.testing.assert_allclose(nat.series["tyre_force"], py.series["tyre_force"], rtol=0,
                               atol=1e-10 * peak)  # fmt: skip
