"""Bad input on the command line: exit 2 and one stderr line that names the value.

Each case here was a traceback or a line that named the wrong thing (issue 19,
section 4): the property is the exit code, exactly one line on stderr, nothing on
stdout, and the option (and where it helps, the value) named in that line.
"""

from __future__ import annotations

import pytest

from pinsusp.cli import main

FLAT = ["ride", "macpherson", "--road", "flat", "--duration", "0.01"]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        # a TypeError traceback from the native binding (the stride overflowed a C++ int)
        ([*FLAT, "--every", "99999999999999999999"], ["--every", "99999999999999999999", "1e+09"]),
        (["simulate", "macpherson", "--every", "99999999999999999999"], ["--every", "1e+09"]),
        (["simulate", "macpherson", "--duration", "0.01", "--every", "2000000000"], ["--every"]),
        # "bump length must be a number, got None"
        (["ride", "macpherson", "--road", "bump", "--height", "0.05", "--speed", "10"],
         ["--length is required for --road bump"]),
        (["ride", "macpherson", "--road", "bump", "--height", "0.05", "--length", "0.5"],
         ["--speed is required for --road bump"]),
        (["ride", "macpherson", "--road", "step"], ["--height is required for --road step"]),
        (["ride", "macpherson", "--road", "sine", "--amplitude", "0.01"],
         ["--frequency is required for --road sine"]),
        (["ride", "macpherson", "--road", "chirp", "--amplitude", "0.01", "--f0", "1", "--f1", "2"],
         ["--sweep-time is required for --road chirp"]),
        (["ride", "macpherson", "--road", "iso8608", "--class", "C"],
         ["--speed is required for --road iso8608"]),
        (["ride", "macpherson", "--road", "iso8608", "--speed", "10"], ["--class"]),
        (["ride", "macpherson", "--road", "sine", "--amplitude", "0.01", "--frequency", "-1"],
         ["--frequency", "-1"]),
        # "cannot read road profile '.'"
        (["ride", "macpherson", "--road", "csv", "--profile", ""], ["--profile", "empty", "''"]),
        (["ride", "macpherson", "--road", "csv", "--profile", " "], ["--profile", "empty"]),
        # "dt=2e-299 s is below duration x 1e-12 ..."
        ([*FLAT, "--tyre-damping", "1e300"], ["--tyre-damping", "1e300", "1e+06 N s/m"]),
        (["modes", "macpherson", "--tyre-damping", "1e300"], ["--tyre-damping", "1e+06"]),
        (["frf", "macpherson", "--tyre-damping", "2e6"], ["--tyre-damping", "2e6"]),
        # a scipy UserWarning on stderr (4 lines), and the run went on with rtol 2.2e-14
        (["simulate", "macpherson", "--duration", "0.01", "--integrator", "radau", "--rtol",
          "1e-300"], ["rtol=1e-300", "2.22e-14"]),
        # "dt=0.001 s is below duration x 1e-12 = 1e+288 s (no such run can be meant)"
        (["simulate", "macpherson", "--duration", "1e300"], ["duration=1e+300", "1e+09"]),
        (["view", "macpherson", "--html", "v.html", "--duration", "1e300", "--no-browser"],
         ["duration=1e+300", "1e+09"]),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_naming_it(capsys, tmp_path, monkeypatch, argv, needles):
    """Exit 2, one stderr line ``pinsusp: error: ...`` naming the option, nothing on stdout."""
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert code == 2, cap.err
    assert len(lines) == 1 and lines[0].startswith("pinsusp: error: "), cap.err
    assert cap.out == ""
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_largest_tyre_damping_is_accepted(capsys):
    """The bound itself (1e6 N s/m) is a value the rig runs with: only beyond it is refused."""
    assert main([*FLAT, "--tyre-damping", "1e6", "--json"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "macpherson", "--duration", "0.01", "--csv", "{fifo}"],
        ["ride", "macpherson", "--road", "flat", "--duration", "0.01", "--csv", "{fifo}"],
        ["kc", "macpherson", "--steps", "5", "--csv", "{fifo}"],
        ["export", "macpherson", "--out", "{fifo}"],
        ["view", "macpherson", "--html", "{fifo}", "--no-browser"],
        ["ride", "macpherson", "--road", "csv", "--profile", "{dir}"],
        ["simulate", "macpherson", "--duration", "0.01", "--csv", "{dir}"],
        ["kc", "macpherson", "--steps", "5", "--plots", "{file}"],
    ],
)
def test_special_files_are_refused_in_one_line(capsys, tmp_path, argv):
    """A FIFO or a folder as an output file, a file as an output folder: one line, exit 2.

    A non-regular file is never replaced (docs/cli.md); the line names the path.
    """
    import os

    fifo, folder, file = tmp_path / "fifo", tmp_path / "adir", tmp_path / "afile"
    os.mkfifo(fifo)
    folder.mkdir()
    file.write_text("x")
    argv = [a.format(fifo=fifo, dir=folder, file=file) for a in argv]
    code = main(argv)
    cap = capsys.readouterr()
    assert code == 2 and len(cap.err.splitlines()) == 1, cap.err
    named = next(a for a in argv if str(tmp_path) in a)
    assert os.path.basename(named) in cap.err
    assert fifo.exists() and not fifo.is_file() and folder.is_dir() and file.read_text() == "x"


def test_tyre_damping_bound_holds_for_a_file_and_the_library(capsys, tmp_path):
    """A hardpoint file's ``[rig] tyre_damping = 1e300`` is refused like the option (library check).

    The bound is :data:`pinsusp.limits.MAX_TYRE_DAMPING`, read by the parser and by
    :func:`pinsusp.ride.rig.build_rig`: one line naming the value and the limit, exit 2.
    """
    from pathlib import Path

    import pinsusp
    from pinsusp.errors import InputError
    from pinsusp.ride.rig import RigParameters, build_rig

    with pytest.raises(InputError, match=r"1e\+300 N s/m is above the limit of 1e\+06"):
        build_rig(pinsusp.load("macpherson"), RigParameters(tyre_damping=1e300))
    src = Path(__file__).resolve().parents[1] / "models" / "macpherson.toml"
    p = tmp_path / "mps.toml"
    p.write_text(src.read_text(encoding="utf-8") + "\n[rig]\ntyre_damping = 1e300\n")
    code = main(["ride", str(p), "--road", "flat", "--duration", "0.01"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1 and "1e+300" in err, err
