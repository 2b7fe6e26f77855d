"""Ctrl-C at the edges of long work: the last chunk, after the run, the files, atomic writes.

The brief: long work stops on Ctrl-C (and SIGTERM) keeping what is done, and nothing is
half-written.  Each test puts the Ctrl-C at one exact point, by making the call there
raise the signal in this thread (``signal.raise_signal``: the handler in force runs
before the call returns), so no timing decides what happens:

- in the run's last chunk: the run stops as interrupted (all its rows kept, the message
  says its last step was done), not as a complete run that lost the Ctrl-C;
- after the run's own handler took its signals: delivered again to the handler outside
  (a KeyboardInterrupt), never lost;
- after a ride's run had ended: the message names the run's end, not t = 0, and says
  which files were written;
- at each step of :func:`pinsusp.io.atomic_write`: no temporary file is left, the
  target is the old file (or, once renamed, the whole new one), the umask is kept.
"""

from __future__ import annotations

import csv
import os
import signal
import tempfile

import pytest

from pinsusp import io as pio
from pinsusp.cli import main
from pinsusp.dynamics import integrators
from pinsusp.dynamics.simulate import simulate
from pinsusp.errors import InterruptedRunError
from pinsusp.ride import simulate as ride_sim

DURATION = 0.02  # s: 20 RK4 steps of 1 ms


def _ctrl_c() -> None:
    """A Ctrl-C, handled by the SIGINT handler in force before this returns."""
    signal.raise_signal(signal.SIGINT)


@pytest.fixture
def ctrl_c_in_the_last_chunk(monkeypatch):
    """Ctrl-C once the driver records the run's last row (its last chunk)."""
    orig = integrators.Recorder.add

    def add(self, times, states):
        ok = orig(self, times, states)
        if len(times) and float(times[-1]) == pytest.approx(DURATION, abs=1e-12):
            _ctrl_c()
        return ok

    monkeypatch.setattr(integrators.Recorder, "add", add)


@pytest.mark.usefixtures("ctrl_c_in_the_last_chunk")
@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_a_ctrl_c_in_the_last_chunk_still_stops_the_run(integrator):
    """The run is interrupted at its end: every row kept, the message says the last step was done.

    Property: the Ctrl-C is not lost (a lost one let the command go on to its plots and
    exit 0); t is the run's end (step-number time: within 1e-12 s of the duration).
    """
    res = simulate("macpherson", duration=DURATION, chunk_steps=10, integrator=integrator)
    err, tr = res.error, res.trajectory
    assert isinstance(err, InterruptedRunError), err
    assert "the run had done its last step: every row is kept" in str(err)
    assert err.t == pytest.approx(DURATION, abs=1e-12)
    assert err.rows == tr.rows_total == round(DURATION / 1e-3) + 1 and err.partial is tr
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


@pytest.mark.usefixtures("ctrl_c_in_the_last_chunk")
def test_simulate_cli_keeps_the_whole_csv_and_exits_1(tmp_path, capsys):
    """`simulate --csv`: exit 1, one line naming the run's end, the CSV holds every row."""
    out = tmp_path / "run.csv"
    code = main(["simulate", "macpherson", "--duration", str(DURATION), "--csv", str(out)])
    err = capsys.readouterr().err
    assert code == 1, err
    assert err == (
        f"pinsusp: error: interrupted at t = {DURATION:g} s (Ctrl-C); the run had done its "
        "last step: every row is kept\n"
    )
    rows = list(csv.reader(out.open()))
    assert len(rows) == 1 + round(DURATION / 1e-3) + 1 and float(rows[-1][0]) == DURATION
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]


@pytest.fixture
def ctrl_c_after_the_run_took_its_signals(monkeypatch):
    """Ctrl-C right after the driver marked its signals as taken (the trajectory is built)."""
    orig = integrators._Stop.take

    def take(self):
        n = orig(self)
        _ctrl_c()
        return n

    monkeypatch.setattr(integrators._Stop, "take", take)


@pytest.mark.usefixtures("ctrl_c_after_the_run_took_its_signals")
def test_a_ctrl_c_after_the_run_is_delivered_again():
    """The run's handler gives it back: a KeyboardInterrupt once the old handler is restored."""
    with pytest.raises(KeyboardInterrupt):
        simulate("macpherson", duration=DURATION)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


RIDE = ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--dt", "1e-3"]
AFTER_RUN = "pinsusp: error: interrupted at t = 0.01 s (Ctrl-C); the run had ended; "


@pytest.mark.parametrize("where", ["after the run", "before the series"])
def test_a_ctrl_c_after_a_rides_run_names_its_end(where, request, monkeypatch, capsys, tmp_path):
    """A Ctrl-C once the ride's run has ended: t = the run's end (not 0), nothing written.

    Two points: redelivered by the driver as it returns, and at the next call (the ride's
    series).  The --plots folder the command created is removed again.
    """
    if where == "after the run":
        request.getfixturevalue("ctrl_c_after_the_run_took_its_signals")
    else:

        def ctrl_c(*args, **kwargs):
            raise KeyboardInterrupt

        monkeypatch.setattr(ride_sim, "ride_series", ctrl_c)
    code = main([*RIDE, "--plots", str(tmp_path / "pl")])
    err = capsys.readouterr().err
    assert code == 1
    assert err == AFTER_RUN + "nothing written\n", err
    assert list(tmp_path.iterdir()) == []


def test_a_ctrl_c_while_a_ride_writes_says_what_is_written(monkeypatch, capsys, tmp_path):
    """A Ctrl-C in the plots, after the CSV: the line names the CSV and the plots in progress."""
    from pinsusp.viz import ride_plots

    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(ride_plots, "write_ride_plots", ctrl_c)
    out, plots = tmp_path / "r.csv", tmp_path / "pl"
    code = main([*RIDE, "--csv", str(out), "--plots", str(plots)])
    err = capsys.readouterr().err
    assert code == 1
    assert err == (
        f"{AFTER_RUN}wrote {out}; stopped while writing the plots in {plots} (no file is "
        "half-written)\n"
    ), err
    assert len(list(csv.reader(out.open()))) == 1 + 11
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]  # no empty folder left


# --------------------------------------------------------------------------- atomic_write
STEPS = ["mkstemp", "umask", "chmod", "fdopen", "write", "before replace", "after replace"]


@pytest.mark.parametrize("step", STEPS)
def test_atomic_write_leaves_no_temporary_file_on_ctrl_c(step, monkeypatch, tmp_path):
    """Ctrl-C at each step: KeyboardInterrupt, no .tmp left, the old file (or the whole new).

    Property: until the rename the target holds its old content; after it, the new one;
    the process umask and the SIGINT handler are as before.
    """
    target = tmp_path / "out.txt"
    target.write_text("old\n")
    umask = os.umask(0o022)
    os.umask(umask)

    def after(name, obj, attr):
        real = getattr(obj, attr)

        def call(*args, **kwargs):
            result = real(*args, **kwargs)
            if step == name:
                _ctrl_c()
            return result

        monkeypatch.setattr(obj, attr, call)

    after("mkstemp", tempfile, "mkstemp")
    after("umask", os, "umask")
    after("chmod", os, "chmod")
    after("fdopen", os, "fdopen")
    after("after replace", os, "replace")
    real_replace = os.replace

    def replace(*args):
        if step == "before replace":
            _ctrl_c()
        return real_replace(*args)

    if step == "before replace":
        monkeypatch.setattr(os, "replace", replace)

    def write(fh):
        fh.write("new\n")
        if step == "write":
            _ctrl_c()

    with pytest.raises(KeyboardInterrupt):
        pio.atomic_write(target, write)
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
    assert target.read_text() == ("new\n" if step == "after replace" else "old\n")
    assert os.umask(umask) == umask
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_signals_held_delivers_at_the_end_and_nests():
    """A Ctrl-C inside (nested) held blocks is one KeyboardInterrupt at the outer block's end."""
    reached = []
    with pytest.raises(KeyboardInterrupt), pio.signals_held():
        with pio.signals_held():
            _ctrl_c()
            reached.append("inner")
        reached.append("outer")
    assert reached == ["inner", "outer"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
