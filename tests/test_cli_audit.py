"""The fresh-user audit of the command line: each case a defect it found, now refused clearly.

The property of each: exit 2, exactly one stderr line ``pinsusp: error: ...`` naming the
value (and, where it helps, what to do instead), nothing on stdout, nothing written.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pinsusp.cli import main

MODELS = Path(__file__).resolve().parents[1] / "models"


def _one_line_error(capsys, argv) -> str:
    code = main(argv)
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert code == 2, cap.err
    assert len(lines) == 1 and lines[0].startswith("pinsusp: error: "), cap.err
    assert cap.out == ""
    return lines[0]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        # was "corner: unknown key (valid here: axes, bodies, ...)": the file's kind not said
        (["info", "macpherson_axle.toml"], ["is an axle file", "pinsusp axle"]),
        (["kc", "macpherson_sta_vehicle.toml"], ["is a vehicle file", "pinsusp vehicle"]),
        (["ride", "macpherson_axle.toml", "--road", "flat"], ["is an axle file", "vehicle file"]),
        (["axle", "macpherson.toml"], ["is a corner file", "takes an axle file"]),
        (["vehicle", "macpherson_axle.toml"], ["is an axle file", "takes a vehicle file"]),
        (["study", "five_link_axle.toml", "--tolerance", "all=±0.5mm"], ["is an axle file"]),
    ],
)  # fmt: skip
def test_a_file_of_another_kind_is_named_as_such(capsys, argv, needles):
    """A corner, axle or vehicle file given to a command that takes another kind says so."""
    argv = [argv[0], str(MODELS / argv[1]), *argv[2:]]
    line = _one_line_error(capsys, argv)
    assert str(MODELS / argv[1].rsplit("/", 1)[-1]) in line
    for needle in needles:
        assert needle in line, (needle, line)


@pytest.mark.parametrize(
    ("duration", "needles", "absent"),
    [
        # was "dt=0.001 s is below duration x 1e-12": the bushed default step is 1/3 ms
        ("1e12", ["duration=1000000000000.0", "longest default step", "1e+09"], "dt=0.001 "),
        # was "dt=0.001 s is larger than duration=0.0001 s"
        ("0.0001", ["duration=0.0001", "0.000333", "default RK4 step of macpherson_bushed"],
         "dt=0.001 "),
    ],
)  # fmt: skip
def test_simulate_names_the_bushed_default_step(capsys, duration, needles, absent):
    """Without --dt a too long or too short duration names the step that would be used."""
    line = _one_line_error(
        capsys, ["simulate", str(MODELS / "macpherson_bushed.toml"), "--duration", duration]
    )
    for needle in needles:
        assert needle in line, (needle, line)
    assert absent not in line, line
