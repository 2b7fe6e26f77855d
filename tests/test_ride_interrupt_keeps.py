"""An interrupted ride keeps what is done: the rows up to the interruption are written.

The brief: long work stops on Ctrl-C (and SIGTERM) keeping what is done.  ``pinsusp ride``
(the corner's post rig) and ``pinsusp ride VEHICLE --rig four-post`` write the rows
recorded up to the interruption to the outputs asked for (atomically), print the JSON
object with ``completed: false`` and ``t_reached``, one stderr line "interrupted at t =
...; the rows up to it are written to ...", and exit 1.

No timing decides where the run stops: the signal is raised in this thread
(``signal.raise_signal``: the handler in force runs before the call returns) right after
the driver has recorded its first chunk, so the run stops before its second chunk at
the time of the rows recorded when the signal was raised (``Stopper.rows``).
"""

from __future__ import annotations

import csv
import json
import os
import signal
import stat
from pathlib import Path

import numpy as np
import pytest

from pinsusp import native
from pinsusp.cli import main
from pinsusp.dynamics import integrators
from pinsusp.errors import InterruptedRunError
from pinsusp.ride.road import make_road
from pinsusp.ride.simulate import RideResult, ride

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "macpherson_sta_vehicle.toml"
LOOPS = ["native", "python"]

#: The kept rows are the same arithmetic as the uninterrupted run's first rows (the same
#: steps from the same state; the chunks are bit-identical to one call): equal to 1e-12,
#: relative to the column's scale (forces of ~5e3 N, energies of ~1e4 J).
TOL = 1e-12


class Stopper:
    """Raise ``sig`` once the driver has recorded more than its initial row (its first chunk)."""

    def __init__(self, monkeypatch, sig: int = signal.SIGINT) -> None:
        self.rows: int | None = None  # rows recorded when the signal was raised
        orig = integrators.Recorder.add

        def add(rec, times, states):
            ok = orig(rec, times, states)
            if self.rows is None and rec.rows_total > 1:
                self.rows = rec.rows_total
                signal.raise_signal(sig)
            return ok

        monkeypatch.setattr(integrators.Recorder, "add", add)


def _loop(monkeypatch, loop: str) -> None:
    if loop == "native" and not native.available():
        pytest.skip("the C++ extension is not built")
    monkeypatch.setenv("PINSUSP_NATIVE", "1" if loop == "native" else "0")


def _close(a, b) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    assert a.shape == b.shape and np.max(np.abs(a - b), initial=0.0) <= TOL * scale


def _kept_csv_time(out: Path, full_csv: Path, n: int, *, shorter: bool = False) -> float:
    """The kept CSV's last time (s), after checking it is the complete CSV's first n rows.

    Same header, exactly n rows (fewer than the complete run's when ``shorter``), each
    column equal to the complete run's to :data:`TOL` of its scale.
    """
    rows, full = list(csv.reader(out.open())), list(csv.reader(full_csv.open()))
    assert rows[0] == full[0] and len(rows) == 1 + n
    if shorter:
        assert len(rows) < len(full)
    kept = np.array(rows[1:], dtype=float)
    ref = np.array(full[1 : len(rows)], dtype=float)
    for j in range(kept.shape[1]):
        _close(kept[:, j], ref[:, j])
    return float(kept[-1, 0])


# ---------------------------------------------------------------------------- corner
def _corner():
    from pinsusp.ride.rig import RigParameters, build_rig
    from pinsusp.ride.rigfile import load_corner

    susp, _ = load_corner("macpherson")
    road = make_road("bump", height=0.03, length=0.5, speed=10.0, t0=0.005)
    return build_rig(susp, RigParameters()), road


@pytest.mark.parametrize("loop", LOOPS)
def test_corner_ride_keeps_the_rows_up_to_the_interruption(loop, monkeypatch):
    """InterruptedRunError whose partial RideResult is the uninterrupted run's first rows.

    Property: t and every series of the kept rows equal the complete run's first rows to
    1e-12 (the record pass ran on the kept rows only: as many rows as were recorded),
    t_reached is the last kept row's, the metrics say they are over the kept rows.
    """
    _loop(monkeypatch, loop)
    rig, road = _corner()
    full = ride(rig, road, duration=0.04, dt=1e-3)
    stop = Stopper(monkeypatch)
    with pytest.raises(InterruptedRunError) as exc:
        ride(rig, road, duration=0.04, dt=1e-3)
    part = exc.value.partial
    assert isinstance(part, RideResult) and part.settings["loop"] == loop
    m = stop.rows
    assert 1 < m < len(full.t) and len(part.t) == m
    assert exc.value.t == pytest.approx(part.t[-1], abs=1e-12)
    _close(part.t, full.t[:m])
    for name, col in full.series.items():
        _close(part.series[name], col[:m])
    assert "rows kept" in part.metrics["over"] and "over" not in full.metrics


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_corner_ride_cli_writes_the_kept_rows(sig, monkeypatch, capsys, tmp_path):
    """Exit 1, one JSON object (completed false, t_reached), one line, a whole CSV and plots.

    Property: the CSV parses, holds the kept rows (equal to the complete run's first rows
    to 1e-12), no temporary file is left, and the line names t and the files written.
    """
    argv = ["ride", "macpherson", "--road", "bump", "--height", "0.03", "--length", "0.5",
            "--speed", "10", "--t0", "0.005", "--duration", "0.04", "--dt", "1e-3",
            "--json"]  # fmt: skip
    full_csv, out, plots = tmp_path / "full.csv", tmp_path / "r.csv", tmp_path / "pl"
    assert main([*argv, "--csv", str(full_csv)]) == 0
    capsys.readouterr()
    stop = Stopper(monkeypatch, sig)
    assert main([*argv, "--csv", str(out), "--plots", str(plots)]) == 1
    cap = capsys.readouterr()
    payload = json.loads(cap.out)
    assert payload["completed"] is False and "rows kept" in payload["metrics"]["over"]
    t = _kept_csv_time(out, full_csv, stop.rows)
    assert payload["t_reached"] == pytest.approx(t, abs=1e-12)
    written = payload["files"]
    assert str(out) in written and any(f.endswith(".png") for f in written)
    assert cap.err == (
        f"pinsusp: error: interrupted at t = {t:.6g} s (Ctrl-C); the rows up to it are "
        f"written to {', '.join(written)}\n"
    )
    assert not list(tmp_path.rglob(".*.tmp"))


def test_a_non_regular_csv_is_refused_before_the_run(capsys, tmp_path):
    """A FIFO as --csv: one line naming it, exit 2, before any work; the FIFO is left as it was."""
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    code = main(["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--csv", str(fifo)])
    err = capsys.readouterr().err
    assert code == 2 and "not a regular file" in err and len(err.splitlines()) == 1
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


# ---------------------------------------------------------------------------- four-post
FOUR_POST = ["ride", str(VEHICLE), "--road", "bump", "--height", "0.03", "--length", "0.5",
             "--speed", "10", "--t0", "0.005", "--duration", "0.04", "--dt", "2e-3",
             "--json"]  # fmt: skip


@pytest.mark.parametrize(
    ("loop", "space"),
    [("native", "configuration"), ("python", "configuration"), ("python", "partitioned")],
)
def test_four_post_ride_cli_writes_the_kept_rows(loop, space, monkeypatch, capsys, tmp_path):
    """The four-post ride's kept rows: exit 1, completed false, a whole CSV of the first rows.

    Property: the CSV's rows (the record pass over the kept states only: as many rows)
    equal the complete run's first rows to 1e-12 column by column; the JSON's loop is
    the one asked for, its metrics say they are over the kept rows.  In the partitioned
    space (a Python loop) the kept reduced states are mapped to the configuration states
    first, as a complete run's are.
    """
    _loop(monkeypatch, loop)
    argv = FOUR_POST if space == "configuration" else [*FOUR_POST, "--space", space]
    full_csv, out = tmp_path / "full.csv", tmp_path / "fp.csv"
    assert main([*argv, "--csv", str(full_csv)]) == 0
    capsys.readouterr()
    stop = Stopper(monkeypatch)
    assert main([*argv, "--csv", str(out)]) == 1
    cap = capsys.readouterr()
    payload = json.loads(cap.out)
    assert payload["completed"] is False and payload["settings"]["loop"] == loop
    assert "rows kept" in payload["metrics"]["over"]
    t = _kept_csv_time(out, full_csv, stop.rows, shorter=True)
    assert payload["t_reached"] == pytest.approx(t, abs=1e-12)
    assert cap.err == (
        f"pinsusp: error: interrupted at t = {t:.6g} s (Ctrl-C); the rows up to it are "
        f"written to {out}\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fp.csv", "full.csv"]


def test_the_text_of_a_ride_with_no_right_hand_side_counted():
    """An interruption before the first counted right-hand side: the text says so.

    Property: the kept rows' metrics have no cost ratio (``speed.ratio`` None: nothing to
    divide by); the text output names that instead of failing to format it (the CLI's
    SIGTERM test met a traceback there when the signal came inside the first chunk).
    """
    import copy
    import dataclasses

    from pinsusp.ride.text import ride_text

    rig, road = _corner()
    res = ride(rig, road, duration=0.004, dt=1e-3)
    metrics = copy.deepcopy(res.metrics)
    metrics["speed"]["ratio"] = None
    text = ride_text(dataclasses.replace(res, metrics=metrics))
    assert "no right-hand side counted" in text and "x bare constraintDynamics" not in text
    assert "x bare constraintDynamics" in ride_text(res)
