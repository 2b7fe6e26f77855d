"""The native (C++) and Python loops write the same CSV, column by column.

The matrix: model x damper x space (configuration, actuator, partitioned) x
integrator (rk4, adaptive) x stabilisation (configuration space only).  Each
case runs 0.05 s at dt = 1e-3 s once with the native kernel and once with
``PINSUSP_NATIVE=0``, writes both trajectories with
:func:`pinsusp.dynamics.simulate.write_csv`, reads the files back and compares
every column.  The whole matrix is marked ``slow`` (CI runs it, also in its
``PINSUSP_NATIVE=0`` pass); the cases that caught the stale adaptive records of
issue 10 (actuator and partitioned adaptive) also run in the default suite.
"""

from __future__ import annotations

import csv
import itertools

import numpy as np
import pytest

from pinsusp import native
from pinsusp.dynamics.simulate import simulate, write_csv

DURATION, DT = 0.05, 1e-3
#: RK4: atol on states (m, rad, Rodrigues parameters, residuals), rtol on energies (J).
RK4_STATE_ATOL, RK4_ENERGY_RTOL = 1e-10, 1e-10
#: adaptive: the same accepted steps at the same times, every column to this relative error.
ADAPTIVE_RTOL = 1e-9
#: every row: the report coordinates' own s, y equal columns 2-3 (m).
OWN_SY_ATOL = 1e-11

ENERGY_COLUMNS = ("energy", "dissipated_work")
PERCENT_COLUMNS = ("energy_error_percent", "energy_balance_error_percent")
RESIDUAL_COLUMNS = ("constraint_residual", "velocity_residual")


def _cases():
    out = []
    for model, damper, space, integrator in itertools.product(
        ("macpherson", "double_wishbone"), (False, True),
        ("configuration", "actuator", "partitioned"), ("rk4", "adaptive"),
    ):  # fmt: skip
        stabs = ("projection", "baumgarte", "none") if space == "configuration" else ("projection",)
        for stab in stabs:
            fast = space != "configuration" and integrator == "adaptive" and not damper
            marks = () if fast else (pytest.mark.slow,)
            out.append(pytest.param(model, damper, space, integrator, stab, marks=marks,
                                    id=f"{model}-{'damper' if damper else 'spring'}-{space}-"
                                       f"{integrator}-{stab}"))  # fmt: skip
    return out


def _csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def _run(tmp_path, monkeypatch, flag, model, damper, space, integrator, stab):
    monkeypatch.setenv("PINSUSP_NATIVE", flag)
    res = simulate(model, damper=damper, duration=DURATION, dt=DT, space=space,
                   integrator=integrator, stabilisation=stab)  # fmt: skip
    header, values = _csv(write_csv(res, tmp_path / f"native{flag}.csv"))
    return res, header, values


@pytest.mark.parametrize(("model", "damper", "space", "integrator", "stab"), _cases())
def test_native_and_python_loops_write_the_same_csv(
    tmp_path, monkeypatch, model, damper, space, integrator, stab
):
    """Both loops record the same rows in every CSV column, and each row is self-consistent.

    Property (issue 10): whichever loop runs, the recorded state is the
    integrated one.  RK4: states (s, y, report coordinates, residuals) to atol
    1e-10, energies (H, W) to rtol 1e-10 (the percentage columns to 1e-8 %, the
    same error relative to H(0)).  Adaptive: the same accepted steps and
    output times, every column to rtol 1e-9 (residuals atol 1e-10).  In every
    row of both files the report coordinates' own s and y equal columns 2-3 to
    1e-11 m: a stale configuration would fail this even if both loops agreed.
    """
    if not native.available():
        pytest.skip("pinsusp.native._native not built")
    res_n, head_n, nat = _run(tmp_path, monkeypatch, "1", model, damper, space, integrator, stab)
    res_p, head_p, py = _run(tmp_path, monkeypatch, "0", model, damper, space, integrator, stab)
    assert head_n == head_p
    if integrator == "rk4":
        assert res_n.trajectory.meta["loop"] == "native"
    assert res_p.trajectory.meta["loop"] == "python"
    assert res_n.error is None and res_p.error is None
    steps_n, steps_p = res_n.trajectory.steps, res_p.trajectory.steps
    if integrator == "rk4":
        assert steps_n == steps_p  # a fixed-step count
    else:  # accept/reject decisions compare an error estimate with 1: a rounding difference
        # flips one only where it is within ~1e-12 of 1, a step each: 2 steps of slack
        assert abs(steps_n - steps_p) <= 2, (steps_n, steps_p)
    assert nat.shape == py.shape and nat.shape[0] == round(DURATION / DT) + 1
    np.testing.assert_array_equal(nat[:, 0], py[:, 0])  # exact: step_times of the same k
    h0 = abs(py[0, head_p.index("energy")])
    names = list(res_p.report_names)
    for j, col in enumerate(head_p[1:], start=1):
        a, b = nat[:, j], py[:, j]
        if col in RESIDUAL_COLUMNS:
            np.testing.assert_allclose(a, b, rtol=0, atol=RK4_STATE_ATOL, err_msg=col)
        elif integrator == "rk4" and col in ENERGY_COLUMNS:
            np.testing.assert_allclose(a, b, rtol=RK4_ENERGY_RTOL,
                                       atol=RK4_ENERGY_RTOL * h0, err_msg=col)  # fmt: skip
        elif integrator == "rk4" and col in PERCENT_COLUMNS:
            np.testing.assert_allclose(a, b, rtol=0, atol=100 * RK4_ENERGY_RTOL, err_msg=col)
        elif integrator == "rk4":
            np.testing.assert_allclose(a, b, rtol=0, atol=RK4_STATE_ATOL, err_msg=col)
        elif col in PERCENT_COLUMNS:
            np.testing.assert_allclose(a, b, rtol=0, atol=100 * ADAPTIVE_RTOL, err_msg=col)
        else:
            scale = max(1.0, float(np.max(np.abs(b[np.isfinite(b)]))))
            np.testing.assert_allclose(a, b, rtol=ADAPTIVE_RTOL, atol=ADAPTIVE_RTOL * scale,
                                       err_msg=col)  # fmt: skip
    i_s, i_y = 3 + names.index("s"), 3 + names.index("y")
    for values in (nat, py):
        np.testing.assert_allclose(values[:, i_s], values[:, 1], rtol=0, atol=OWN_SY_ATOL)
        np.testing.assert_allclose(values[:, i_y], values[:, 2], rtol=0, atol=OWN_SY_ATOL)
