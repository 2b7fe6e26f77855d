"""Long and silly runs: step limits, chunks, Ctrl-C, streamed CSV, bounded memory, error classes."""

from __future__ import annotations

import csv
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.cli import main
from pinsusp.dynamics import integrators
from pinsusp.dynamics.actuator import PinocchioActuator
from pinsusp.dynamics.configuration import PinocchioConfiguration
from pinsusp.dynamics.partition import PinocchioPartitioned
from pinsusp.dynamics.recorder import step_times
from pinsusp.dynamics.simulate import simulate, write_csv
from pinsusp.errors import (
    DivergenceError,
    InputError,
    SimulationError,
    SingularityError,
)
from pinsusp.formulation import FormulationBase

ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------ limits (exit 2, no work)
@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--duration", "1e9"], "more than the limit of 1e+09"),
        (["--duration", "2.2e6"], "2.2e+09 steps"),
        (["--duration", "1e300"], "1e+303 steps of the longest default step"),
        (["--dt", "1e-300"], "dt=1e-300 s is below duration x 1e-12"),
    ],
)
def test_step_limits_refused_before_any_work(capsys, argv, needle):
    """More than 1e9 steps, or dt below duration x 1e-12: exit 2, one line, nothing run.

    Property: the check precedes loading the model (an unknown model name is
    not even reached), so no work is done and the C++ call never sees the count.
    """
    code = main(["simulate", "no_such_model", *argv])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err, err


def test_limits_are_stated_in_help(capsys):
    """`simulate --help` states the step limits (pinsusp.limits', which the driver reads)."""
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "at most 1e+09 steps" in out and "duration x 1e-12" in out
    assert "exceeds --energy-bound (default 1) % of |H(0)|" in out


def test_view_duration_limit(tmp_path, capsys):
    """`view --duration 1e9` is refused with exit 2 (it simulates), not a traceback."""
    html = tmp_path / "v.html"
    assert main(["view", "macpherson", "--duration", "1e9", "--html", str(html)]) == 2
    assert not html.exists()
    assert "more than the limit" in capsys.readouterr().err


def test_empty_csv_path_is_an_error(capsys):
    """`--csv ""` is refused (exit 2, one line), not silently ignored."""
    assert main(["simulate", "macpherson", "--duration", "0.01", "--csv", ""]) == 2
    assert "output path is empty" in capsys.readouterr().err


# --------------------------------------------------------------------------- times
def test_times_are_exact_multiples_of_dt(tmp_path, capsys):
    """Times are written as k dt rounded to dt's decimals: 0.072, not 0.07200000000000001.

    Property: every written time string is the shortest decimal of k x 0.001,
    and the rounding moves no time by more than 2 ulp.
    """
    ks = np.arange(0, 2001)
    t = step_times(ks, 1e-3)
    assert repr(float(t[72])) == "0.072"
    assert np.all(np.abs(t - ks * 1e-3) <= 2 * np.spacing(ks * 1e-3 + 1e-300))
    path = tmp_path / "t.csv"
    assert main(["simulate", "macpherson", "--duration", "0.1", "--csv", str(path)]) == 0
    capsys.readouterr()
    times = [row[0] for row in list(csv.reader(path.open()))[1:]]
    assert times == [repr(round(k / 1000, 3)) for k in range(101)]


# --------------------------------------------------------------------------- chunks
@pytest.mark.parametrize("space", ["configuration", "actuator", "partitioned"])
@pytest.mark.parametrize("flag", ["1", "0"])
def test_chunked_run_is_bit_identical(monkeypatch, space, flag):
    """A run in chunks of 6 steps records exactly the states of one single call.

    Property: chunking (how the native loop is called from Python, and where
    the Python loop pauses for Ctrl-C, progress and streaming) changes no bit
    of any recorded state, check or report coordinate, on both loops.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", flag)
    mps = pinsusp.load("macpherson")
    runs = [simulate(mps, damper=True, duration=0.06, space=space, every=2, chunk_steps=c)
            for c in (6, 30)]  # fmt: skip
    a, b = (r.trajectory for r in runs)
    for name in ("t", "s", "y", "report_q", "checks", "states"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.steps == b.steps == 60


@pytest.mark.parametrize("flag", ["1", "0"])
def test_chunked_stop_names_the_global_time(monkeypatch, flag):
    """A stop inside a later chunk names the time of the run, not of the chunk.

    Property: the MPS actuator run stops at t = 0.152 s (dead centre) whatever
    the chunk size, with the same message and the same rows.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", flag)
    mps = pinsusp.load("macpherson")
    runs = [simulate(mps, space="actuator", duration=0.2, every=1, chunk_steps=c)
            for c in (7, 200)]  # fmt: skip
    assert isinstance(runs[0].error, SingularityError)
    assert str(runs[0].error) == str(runs[1].error) and "t = 0.152 s" in str(runs[0].error)
    assert runs[0].error.t == pytest.approx(0.152, abs=1e-12)
    np.testing.assert_array_equal(runs[0].trajectory.states, runs[1].trajectory.states)


# ------------------------------------------------------------------ streaming / thinning
def test_streamed_csv_equals_write_csv(tmp_path, capsys):
    """`simulate --csv` (streamed during the run) writes the bytes write_csv writes.

    Property: streaming changes nothing in the file: same header, rows, formatting.
    """
    path = tmp_path / "stream.csv"
    argv = ["simulate", "double_wishbone", "--damper", "--duration", "0.05", "--every", "5",
            "--loads", "--csv", str(path)]  # fmt: skip
    assert main(argv) == 0
    capsys.readouterr()
    res = simulate("double_wishbone", damper=True, duration=0.05, every=5, loads=True)
    ref = write_csv(res, tmp_path / "ref.csv")
    assert path.read_bytes() == Path(ref).read_bytes()


def test_kept_rows_are_thinned_and_the_summary_covers_all():
    """keep_rows bounds the rows in memory; the stream and the summary still see every row.

    Property: with keep_rows = 16 over 401 rows the result keeps <= 17 evenly
    spaced rows including t = 0 and the last; the streamed CSV has all 401
    rows, equal to an unthinned run's, and the summary's maxima and final
    state equal the unthinned run's.
    """
    buf = io.StringIO()
    thin = simulate("macpherson", damper=True, duration=0.4, keep_rows=16, csv_out=buf)
    full = simulate("macpherson", damper=True, duration=0.4)
    tt, tf = thin.trajectory, full.trajectory
    assert 2 <= len(tt.t) <= 17 and tt.rows_total == len(tf.t) == 401
    assert tt.t[0] == 0.0 and tt.t[-1] == tf.t[-1]
    steps = np.diff(tt.t[:-1])
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    rows = buf.getvalue().split("\r\n")
    assert len([r for r in rows if r]) == 1 + 401
    a, b = thin.summary(), full.summary()
    for key in ("max_constraint_residual", "max_velocity_residual", "max_energy_error_percent",
                "max_energy_balance_error_percent", "final_t", "final_s", "final_y",
                "recorded_rows"):  # fmt: skip
        assert a[key] == pytest.approx(b[key], rel=1e-12, abs=1e-300), key


# ------------------------------------------------------------------------------ Ctrl-C
@pytest.mark.usefixtures("ctrl_c_after_first_rows")
def test_sigint_stops_the_run_and_keeps_valid_rows():
    """SIGINT during a run ends it with "interrupted at t = ..." and the rows so far.

    Property: the signal is honoured at the next chunk boundary (the run does
    not reach its end), the error is a SimulationError (exit 1) naming the time
    of the last integrated step, and the streamed rows are valid up to it.
    """
    buf = io.StringIO()
    res = simulate("macpherson", duration=1.0, chunk_steps=10, csv_out=buf)
    err = res.error
    assert isinstance(err, SimulationError) and "interrupted at t = " in str(err)
    tr = res.trajectory
    assert 0 < tr.t[-1] < 1.0 and err.t == pytest.approx(tr.t[-1], abs=1e-12)
    lines = [r for r in buf.getvalue().split("\r\n") if r]
    assert len(lines) == 1 + len(tr.t)
    assert np.all(np.isfinite(np.array([r.split(",") for r in lines[1:]], dtype=float)))


@pytest.mark.slow
def test_ctrl_c_on_a_long_cli_run_stops_at_the_next_chunk(tmp_path):
    """`simulate --duration 1e5` stops at the next chunk after Ctrl-C, exit 1, CSV written.

    The signal is sent once the streamed CSV's temporary file holds rows, i.e. once the
    run is in its stepping loop (a fixed 4 s sleep sent it during the imports or the
    model build on a loaded machine: a traceback or "interrupted (Ctrl-C)" without t).
    How soon the next chunk comes is the chunk rule's, tested without a clock
    (:func:`test_chunks_last_at_most_chunk_wall_s_at_the_measured_speed`).  The CSV
    holds the rows up to the time the message names.
    """
    path = tmp_path / "long.csv"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinsusp.cli", "simulate", "macpherson", "--duration", "1e5",
         "--csv", str(path), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not any(p.stat().st_size > 4096 for p in tmp_path.glob(".long.csv.*.tmp")):
            assert proc.poll() is None and time.monotonic() < deadline, "never streamed"
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1 and "interrupted at t = " in err and err.count("\n") == 1
    rows = list(csv.reader(path.open()))
    t_last = float(rows[-1][0])
    assert f"t = {t_last:.6g} s" in err
    assert '"completed": false' in out


def test_chunks_last_at_most_chunk_wall_s_at_the_measured_speed():
    """The loop polls Ctrl-C between chunks sized to CHUNK_WALL_S (0.25 s) of measured wall.

    Property (the wall times are given, so no clock decides it): after each chunk, the
    next one at the speed just measured lasts at most CHUNK_WALL_S, grows at most 8x,
    and is a multiple of ``every``; it reaches the target within 1 % once grown, and
    shrinks at once when the steps get slower (a loaded machine).
    """
    every = 4
    chunks = integrators._Chunks(every, None)
    sizes = [chunks.next(10**12)]
    for per_step in [1e-5] * 8 + [1e-3] * 2:
        chunks.measured(sizes[-1], sizes[-1] * per_step)
        size = chunks.next(10**12)
        assert size % every == 0 and size <= 8 * sizes[-1]
        assert size * per_step <= integrators.CHUNK_WALL_S * (1 + 1e-12)
        sizes.append(size)
    assert sizes[8] * 1e-5 >= 0.99 * integrators.CHUNK_WALL_S  # grown to the target
    assert sizes[-1] * 1e-3 >= 0.99 * integrators.CHUNK_WALL_S  # and back down to it
    fixed = integrators._Chunks(every, 40)
    fixed.measured(40, 100.0)
    assert fixed.next(10**12) == 40  # --chunk-steps is kept as given


# --------------------------------------------------------------------- error classes
@pytest.mark.parametrize("cls", [PinocchioActuator, PinocchioPartitioned])
def test_non_finite_reduced_state_is_divergence(mps, cls):
    """A non-finite actuator or partitioned state is a DivergenceError (as in the C++ loop)."""
    form = cls(mps)
    x = form.initial_state()
    x[2] = np.nan
    with pytest.raises(DivergenceError, match="not finite"):
        form.end_step(0.01, x)


def test_singular_closure_matrix_is_singularity_error(mps):
    """A singular closure matrix raises SingularityError, never np.linalg.LinAlgError."""
    form = PinocchioActuator(mps)
    with pytest.raises(SingularityError):
        form.red.terms(form.q0, np.zeros((mps.model.nv, mps.model.nv)), np.zeros(2))


class _Failing(FormulationBase):
    """A formulation whose right-hand side fails after a few calls (a stand-in)."""

    def __init__(self, base, exc) -> None:
        self.base, self.exc, self.calls = base, exc, 0
        for name in ("kind", "space", "formulation", "report_names", "mass_matrix_dim",
                     "load_names", "initial_state", "end_step", "checks", "outputs"):  # fmt: skip
            setattr(self, name, getattr(base, name))

    def rhs(self, t, x):
        self.calls += 1
        if self.calls > 20:
            raise self.exc
        return self.base.rhs(t, x)


@pytest.mark.parametrize(
    ("exc", "cls"),
    [
        (np.linalg.LinAlgError("Singular matrix"), SingularityError),
        (InputError("unreachable (s, y)"), SimulationError),
    ],
)
def test_failures_during_integration_are_simulation_errors(mps, monkeypatch, exc, cls):
    """A failure inside the integration is a SimulationError (exit 1), never exit 2.

    Property: an InputError (e.g. a kinematics target the integration reached)
    or a LinAlgError raised by a right-hand side ends the run as a
    SimulationError naming the time; the rows before it are kept.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", "0")
    form = _Failing(PinocchioConfiguration(mps), exc)
    tr = integrators.run(form, duration=0.05, dt=1e-3, chunk_steps=2)
    assert isinstance(tr.error, cls) and not isinstance(tr.error, InputError)
    assert "t = " in str(tr.error) and len(tr.t) >= 2


def test_energy_bound_option_moves_the_divergence_criterion(capsys):
    """--energy-bound sets the energy-balance bound of the divergence criterion.

    A tiny bound stops a normal run at its first step (exit 1, naming the bound),
    inf lets it complete; 0, nan and negative bounds are refused (exit 2).
    """
    from pinsusp.cli import main

    assert main(["simulate", "macpherson", "--duration", "0.01", "--energy-bound", "1e-9"]) == 1
    err = capsys.readouterr().err
    assert "exceeds the 1e-09 % bound" in err and len(err.splitlines()) == 1
    assert main(["simulate", "macpherson", "--duration", "0.01", "--energy-bound", "inf",
                 "--json"]) == 0  # fmt: skip
    capsys.readouterr()
    for bad in ("0", "nan", "-1"):
        assert main(["simulate", "macpherson", "--energy-bound", bad]) == 2
        assert "--energy-bound" in capsys.readouterr().err
