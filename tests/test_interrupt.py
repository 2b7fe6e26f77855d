"""Ctrl-C and SIGTERM: one mechanism, one line, exit 1, what is kept as the docs say.

docs/cli.md: a long run stops at its next chunk with ``pinsusp: error: interrupted at
t = ... s (Ctrl-C); ...``, exit code 1, no traceback; ``simulate --csv`` keeps the rows up
to that time, a ride writes the rows up to it to its outputs (before its run: nothing,
and it leaves no ``--plots`` folder it created).
"""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pinsusp.cli import main
from pinsusp.dynamics.simulate import simulate
from pinsusp.errors import InterruptedRunError, SimulationError, interruption_at

ROOT = Path(__file__).resolve().parents[1]
SIGNALS = [signal.SIGINT, signal.SIGTERM]
LINE = re.compile(r"^pinsusp: error: interrupted at t = ([0-9.e+-]+) s \(Ctrl-C\); (.+)$")


def _start(argv: list[str], cwd: Path) -> subprocess.Popen:
    """``python -m pinsusp.cli ARGV`` with default signal dispositions (not inherited ignores)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen(
        [sys.executable, "-m", "pinsusp.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=cwd,
        restore_signals=True,
    )


def _wait_for(pred, timeout: float) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig", SIGNALS, ids=["SIGINT", "SIGTERM"])
def test_simulate_stops_on_the_signal_and_keeps_its_rows(tmp_path, sig):
    """SIGINT or SIGTERM in the stepping loop: one line naming t, exit 1, the CSV up to t.

    The signal is sent once the streamed CSV's temporary file holds rows (the run is in
    its stepping loop); the CSV then holds every row up to the time the line names
    (written atomically: no temporary file is left).
    """
    out = tmp_path / "x.csv"
    proc = _start(["simulate", "macpherson", "--duration", "1e5", "--csv", str(out)], tmp_path)
    try:

        def streaming() -> bool:
            return any(p.stat().st_size > 4096 for p in tmp_path.glob(".x.csv.*.tmp"))

        assert _wait_for(streaming, 120.0), "the run never started streaming"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    lines = err.splitlines()
    assert proc.returncode == 1, err
    assert len(lines) == 1 and "Traceback" not in err, err
    m = LINE.match(lines[0])
    assert m and m.group(2) == "the rows up to it are kept", err
    rows = list(csv.reader(out.open()))
    assert float(m.group(1)) > 0 and f"t = {float(rows[-1][0]):.6g} s" in lines[0]
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("sig", SIGNALS, ids=["SIGINT", "SIGTERM"])
def test_ride_stops_on_the_signal_and_keeps_what_is_done(tmp_path, sig):
    """SIGINT or SIGTERM during a long ride: one line "interrupted at t = ...", exit 1.

    The signal comes once the command has created its ``--plots`` folder; where the
    process then is is the scheduler's, so each outcome is checked by its own contract
    (no outcome fails the test by timing): still preparing (t = 0), nothing written and
    the folders it created removed; stepping, the rows up to t written (a whole CSV whose
    last row is at t, the plots) and no temporary file left.  The exact kept rows are
    tests/test_ride_interrupt_keeps.py's (the signal at a known step).
    """
    argv = ["ride", "macpherson", "--road", "iso8608", "--class", "C", "--speed", "20",
            "--duration", "200", "--csv", "x.csv", "--plots", "new/pl"]  # fmt: skip
    proc = _start(argv, tmp_path)
    try:
        assert _wait_for(lambda: (tmp_path / "new" / "pl").is_dir(), 120.0)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    lines = err.splitlines()
    assert proc.returncode == 1, err
    assert len(lines) == 1 and "Traceback" not in err, err
    m = LINE.match(lines[0])
    assert m, err
    if m.group(2) == "nothing written":
        assert float(m.group(1)) == 0.0
        assert sorted(p.name for p in tmp_path.iterdir()) == [], list(tmp_path.iterdir())
        return
    assert m.group(2).startswith("the rows up to it are written to x.csv, new/pl/"), err
    rows = list(csv.reader((tmp_path / "x.csv").open()))
    assert f"t = {float(rows[-1][0]):.6g} s" in lines[0]
    assert list((tmp_path / "new" / "pl").glob("*.png"))
    assert not list(tmp_path.rglob(".*.tmp"))


@pytest.mark.usefixtures("ctrl_c_after_first_rows")
def test_interruption_is_a_class_with_the_rows_kept():
    """The driver's interruption is an InterruptedRunError carrying t, the rows and the trajectory.

    Property: code tests ``isinstance`` (the class, a SimulationError: exit 1), and the
    error's ``rows`` and ``partial`` are the trajectory's (every row up to ``t``).
    """
    res = simulate("macpherson", duration=1.0, chunk_steps=10)
    err, tr = res.error, res.trajectory
    assert isinstance(err, InterruptedRunError) and isinstance(err, SimulationError)
    assert err.partial is tr and err.rows == tr.rows_total == len(tr.t)
    assert 0 < err.t < 1.0 and err.t == pytest.approx(tr.t[-1], abs=1e-12)


def test_interruption_at_turns_ctrl_c_into_the_class():
    """A KeyboardInterrupt around a run (its preparation) becomes an interruption at t."""
    with pytest.raises(InterruptedRunError) as exc, interruption_at(0.0):
        raise KeyboardInterrupt
    assert exc.value.t == 0.0 and str(exc.value).startswith("interrupted at t = 0 s (Ctrl-C)")


def test_sigterm_handler_is_installed_only_during_main(capsys):
    """main() hands SIGTERM to the SIGINT handler while it runs and restores it after."""
    before = signal.getsignal(signal.SIGTERM)
    assert main(["info", "macpherson", "--json"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before
    capsys.readouterr()


def test_failed_command_removes_the_plots_folder_it_created(tmp_path, capsys):
    """A failed command removes the output folders it created (empty); existing ones stay."""
    made = tmp_path / "a" / "b"
    argv = ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--sprung-mass",
            "1e300", "--plots", str(made)]  # fmt: skip
    assert main(argv) == 2
    assert not (tmp_path / "a").exists()
    kept = tmp_path / "kept"
    kept.mkdir()
    assert main(["kc", "macpherson", "--travel", "-0.5", "0.5", "--plots", str(kept)]) == 2
    assert kept.is_dir()
    assert main(["kc", "macpherson", "--travel", "-0.5", "0.5", "--plots", str(made)]) == 2
    assert not (tmp_path / "a").exists()
    capsys.readouterr()
