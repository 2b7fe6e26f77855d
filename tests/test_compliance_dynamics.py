"""Bushed corners in the time domain: energy, convergence order, RK4 stability limit.

Free fall from the design pose (chassis fixed, rack held by its mounting), spring, tyre and
bushings, dampers off, configuration-space formulation with projection; the C++ RK4 loop
runs it (the bushings are the kernel's ``joint_mount`` elements; ``PINSUSP_NATIVE=0``: the
Python loop, tests/test_bushed_native.py compares the two).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp import native
from pinsusp.analysis.modes import linear_modes
from pinsusp.dynamics.configuration import PinocchioConfiguration
from pinsusp.dynamics.integrators import run
from pinsusp.model.forces import force_function, force_model, potential_energy

ROOT = Path(__file__).resolve().parents[1]
FILES = ("macpherson_bushed.toml", "double_wishbone_bushed.toml")


@pytest.fixture(scope="module", params=FILES)
def susp(request):
    """A shipped bushed corner."""
    return pinsusp.load(str(ROOT / "models" / request.param))


def _fall(susp, h, duration=0.05):
    tr = run(PinocchioConfiguration(susp, q0=pin.neutral(susp.model)), duration=duration, dt=h)
    assert tr.error is None
    return tr


def test_bushing_forces_are_minus_the_potential_gradient(susp):
    """Bushing forces are minus the potential gradient.

    The applied joint forces (spring, tyre, bushings; no dampers) equal -dV/dq of the
    potential minus gravity's, by central differences (h = 1e-7, rtol 1e-6).
    """
    data = pinsusp.create_data(susp)
    fm = force_model(susp)
    f = force_function(susp, data, damper=False)
    rng = np.random.default_rng(3)
    q = rng.normal(size=susp.model.nv) * 0.02
    tau, _ = f(q, np.zeros(susp.model.nv))
    grav = pin.computeGeneralizedGravity(susp.model, data.pin, q).copy()
    h = 1e-7
    fd = np.empty(susp.model.nv)
    for i in range(susp.model.nv):
        e = np.zeros(susp.model.nv)
        e[i] = h
        fd[i] = potential_energy(susp, fm, data, q + e) - potential_energy(susp, fm, data, q - e)
        fd[i] /= 2 * h
    np.testing.assert_allclose(tau, -(fd - grav), rtol=1e-6, atol=1e-6 * np.max(np.abs(tau)))


def test_native_kernel_takes_bushed_models(susp, monkeypatch):
    """The C++ kernel takes a bushed corner (native loop); PINSUSP_NATIVE=0 keeps Python."""
    if not native.available():
        pytest.skip("C++ extension not built")
    monkeypatch.setenv("PINSUSP_NATIVE", "1")
    assert native.kernel(susp, damper=False) is not None
    assert _fall(susp, 1e-4, 0.001).meta["loop"] == "native"
    monkeypatch.setenv("PINSUSP_NATIVE", "0")
    assert native.kernel(susp, damper=False) is None
    assert _fall(susp, 1e-4, 0.001).meta["loop"] == "python"


def test_energy_and_state_converge_at_fourth_order(susp, fourth_order):
    """Energy and state converge at fourth order.

    Spring only (bushing damping off): the max energy error over 0.05 s and the final
    state's error (against h = 2.5e-5) fall >= 12x when h halves from 1e-4 to 5e-5, steps
    well below 1/omega_max (0.67 ms MPS, 0.35 ms DWB); RK4's asymptotic ratio is 16 (the energy
    error of an oscillation converges one order faster, ~32 measured).
    """
    assert 0.3 / linear_modes(susp)["omega_max"] > 1e-4
    trs = {h: _fall(susp, h) for h in (1e-4, 5e-5, 2.5e-5)}
    de = fourth_order(trs)
    assert de[5e-5] <= 1e-6 * abs(trs[5e-5].checks[0, 2]) + 1e-4


def test_rk4_step_limit_from_the_fastest_mode(susp):
    """Rk4 step limit from the fastest mode.

    The largest stable RK4 step 2 sqrt(2) / omega_max is sharp: 200 steps of 0.8 x it run,
    1.2 x it diverges (the fastest bushing mode blows up).  This is stability, not
    accuracy: the energy-balance bound of the divergence criterion is lifted
    (``energy_bound=inf``; at 0.8 x the limit the energy error reaches about 1 %), so
    only a non-finite state or an exploding loop residual ends a run.
    """
    hmax = linear_modes(susp)["h_max_rk4"]
    ok = run(PinocchioConfiguration(susp, q0=pin.neutral(susp.model)), duration=200 * 0.8 * hmax,
             dt=0.8 * hmax, energy_bound=math.inf)  # fmt: skip
    assert ok.error is None
    bad = run(PinocchioConfiguration(susp, q0=pin.neutral(susp.model)), duration=200 * 1.2 * hmax,
              dt=1.2 * hmax, energy_bound=math.inf)  # fmt: skip
    assert bad.error is not None
