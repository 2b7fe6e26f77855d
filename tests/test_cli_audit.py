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


@pytest.mark.parametrize("text", ["", "track = 1.5\n"])
def test_an_empty_file_is_no_kind(capsys, tmp_path, text):
    """An empty or corner-less TOML file given to axle: "no 'corner' key: not an axle file".

    It said "centreline_y: give exactly one of centreline_y and track" (a key it had).
    """
    empty = tmp_path / "empty.toml"
    empty.write_text(text)
    line = _one_line_error(capsys, ["axle", str(empty)])
    assert "corner file" not in line and "empty.toml" in line, line
    assert "no 'corner' key" in line and "not an axle file" in line, line
    assert "centreline_y" not in line, line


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


RIDE = ["ride", "macpherson", "--duration", "0.3"]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        # each ran: a 1e300 m bump or amplitude, 1e300 m/s, 1e300 Hz diverged (exit 1, "the
        # state is not finite"); a bump shorter than a step ran as a flat road (exit 0)
        ([*RIDE, "--road", "bump", "--height", "1e300", "--length", "0.5", "--speed", "10"],
         ["--height", "1e+300", "at most 1 m"]),
        ([*RIDE, "--road", "sine", "--amplitude", "2", "--frequency", "1"], ["--amplitude", "2"]),
        ([*RIDE, "--road", "iso8608", "--class", "C", "--speed", "1e300"], ["--speed", "150 m/s"]),
        ([*RIDE, "--road", "bump", "--height", "0.05", "--length", "1e-300", "--speed", "10"],
         ["passage (--length / --speed)", "1e-301 s", "dt = 0.001 s"]),
        ([*RIDE, "--road", "sine", "--amplitude", "0.01", "--frequency", "600"],
         ["period (1 / --frequency)", "dt = 0.001 s"]),
        ([*RIDE, "--road", "step", "--height", "0.05", "--rise-time", "1e-4"], ["--rise-time"]),
        # the ride's default step named 1e-3 s as if given
        (["ride", "macpherson", "--road", "flat", "--duration", "1e12"],
         ["duration=1000000000000.0", "longest default step"]),
        (["ride", "macpherson", "--road", "flat", "--duration", "1e-4"],
         ["duration=0.0001", "the default step of macpherson on the rig"]),
    ],
)  # fmt: skip
def test_a_road_no_car_rides_or_no_step_follows_is_refused(capsys, tmp_path, monkeypatch, argv,
                                                           needles):  # fmt: skip
    """A road beyond pinsusp.limits' ROAD_MAX_HEIGHT/SPEED, or shorter than 2 steps: exit 2."""
    monkeypatch.chdir(tmp_path)
    line = _one_line_error(capsys, argv)
    for needle in needles:
        assert needle in line, (needle, line)
    assert list(tmp_path.iterdir()) == []


def test_the_road_bounds_themselves_ride(capsys):
    """A 1 m bump at 150 m/s (the bounds) and a sine at 1/(2 dt) are refused by nothing."""
    from pinsusp.limits import ROAD_MAX_HEIGHT, ROAD_MAX_SPEED
    from pinsusp.ride.road import check_road_resolved, make_road

    bump = make_road("bump", height=ROAD_MAX_HEIGHT, length=0.3, speed=ROAD_MAX_SPEED)
    check_road_resolved(bump, 1e-3)  # 2 ms passage: exactly 2 steps
    check_road_resolved(make_road("sine", amplitude=-ROAD_MAX_HEIGHT, frequency=500.0), 1e-3)
    assert main([*RIDE, "--road", "bump", "--height", "0.05", "--length", "0.5", "--speed",
                 "10", "--json"]) == 0  # fmt: skip
    capsys.readouterr()


def test_every_output_names_its_frame_and_tyre(capsys):
    """The free fall names its frame and tyre (text line 2, JSON ``conventions``), info its COM."""
    import json

    assert main(["simulate", "macpherson", "--duration", "0.01", "--damper", "--json"]) == 0
    conv = json.loads(capsys.readouterr().out)["conventions"]
    assert "{0}" in conv and "two-way" in conv and "kt 200000 N/m" in conv and "ct 80000" in conv
    assert main(["simulate", "macpherson", "--duration", "0.01"]) == 0
    assert capsys.readouterr().out.splitlines()[1].strip().startswith("frame: the report's {0}")
    assert main(["info", "macpherson"]) == 0
    assert "COM at the design pose in the report frame {0}" in capsys.readouterr().out


def test_a_half_track_no_vehicle_has_is_refused(capsys):
    """A --half-track of 1e300 m gave a roll-centre height of -1.9e299 m (exit 0): now exit 2."""
    line = _one_line_error(capsys, ["kc", "macpherson", "--steps", "3", "--half-track", "1e300"])
    assert "half-track" in line and "1e+300" in line and "at most 5 m" in line, line
    assert main(["kc", "macpherson", "--steps", "3", "--half-track", "5", "--json"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("step", ["1e-300", "1e-5", "10"])
def test_a_sensitivity_step_that_cannot_differentiate_is_refused(capsys, step):
    """--step 1e-300 (mm) gave every derivative 0.0 with exit 0 (x + h == x): now exit 2."""
    line = _one_line_error(capsys, ["sensitivity", "macpherson", "--steps", "3", "--step", step])
    assert "--step" in line and "0.0001 mm" in line and f"got {float(step):g} mm" in line, line


@pytest.mark.parametrize("command", ["ride", "modes"])
def test_a_sprung_mass_below_a_kilogram_is_refused(capsys, command):
    """--sprung-mass 1e-300 rode a 0.0 kg body with exit 0: now exit 2 naming the bound."""
    argv = [command, "macpherson", "--sprung-mass", "1e-300"]
    line = _one_line_error(capsys, argv + (["--road", "flat"] if command == "ride" else []))
    assert "--sprung-mass" in line and "1e-300" in line and "at least 1 kg" in line, line


VEHICLE = str(MODELS / "macpherson_sta_vehicle.toml")
FOUR_POST = ["ride", VEHICLE, "--rig", "four-post", "--duration", "0.1", "--speed", "10"]


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        # each ran as a flat road (exit 0): the four-post ride did not check the road's step
        ([*FOUR_POST, "--road", "bump", "--height", "0.05", "--length", "1e-3"],
         ["passage (--length / --speed)", "0.0001 s", "dt = 0.001 s"]),
        ([*FOUR_POST, "--road", "step", "--height", "0.05", "--rise-time", "1e-4", "--dt", "1e-3"],
         ["rise time (--rise-time)", "dt = 0.001 s"]),
    ],
)  # fmt: skip
def test_the_four_post_refuses_a_road_shorter_than_two_steps(capsys, tmp_path, monkeypatch, argv,
                                                             needles):  # fmt: skip
    """As the corner ride: a bump passage or step rise under ROAD_MIN_STEPS steps is exit 2."""
    monkeypatch.chdir(tmp_path)
    line = _one_line_error(capsys, argv)
    for needle in needles:
        assert needle in line, (needle, line)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        # exit 0: a 1e-300 s MuJoCo step, a 1e-300 N/m tyre, a 1e300 x playback
        (["export", "macpherson", "--timestep", "1e-300", "--out", "{tmp}/m.xml"],
         ["--timestep", "'1e-300'", "at least 1e-06 s"]),
        (["convert", str(Path(__file__).parent / "data" / "chrono" / "MacPhersonStrut.json"),
          "--tyre-rate", "1e-300", "--out", "{tmp}/c.toml"],
         ["--tyre-rate", "'1e-300'", "at least 10000 N/m"]),
        (["view", "macpherson", "--speed", "1e300", "--html", "{tmp}/v.html"],
         ["--speed", "'1e300'", "from 0.001 to 1000"]),
        (["view", "macpherson", "--speed", "1e-300", "--html", "{tmp}/v.html"],
         ["--speed", "'1e-300'", "from 0.001 to 1000"]),
        # exit 2, but "|g| = nan N" (the stop force k d^2 overflowed): now the value named
        ([*RIDE, "--road", "flat", "--bump-stop", "1e300"],
         ["--bump-stop", "1e+300", "at most 5 m"]),
        ([*RIDE, "--road", "flat", "--rebound-stop", "1e300"],
         ["--rebound-stop", "1e+300", "at most 5 m"]),
    ],
)  # fmt: skip
def test_an_absurd_step_rate_speed_or_stop_is_refused(capsys, tmp_path, monkeypatch, argv,
                                                      needles):  # fmt: skip
    """Beyond pinsusp.limits' MJCF_MIN_TIMESTEP, TYRE_RATE_MIN, VIEW_SPEED_RANGE, STOP_LENGTH_MAX.

    One line naming the option and the value, no NaN, nothing written.
    """
    monkeypatch.chdir(tmp_path)
    line = _one_line_error(capsys, [a.format(tmp=tmp_path) for a in argv])
    for needle in needles:
        assert needle in line, (needle, line)
    assert "nan" not in line.lower(), line
    assert list(tmp_path.iterdir()) == []


def test_the_bounds_themselves_are_taken(tmp_path):
    """The limits are inclusive: a 1e-6 s MuJoCo step and a 5 m stop are accepted."""
    from pinsusp.limits import MJCF_MIN_TIMESTEP, STOP_LENGTH_MAX
    from pinsusp.ride.forces import Stops

    out = tmp_path / "m.xml"
    assert main(["export", "macpherson", "--timestep", f"{MJCF_MIN_TIMESTEP!r}", "--out",
                 str(out), "--json"]) == 0 and out.is_file()  # fmt: skip
    assert Stops(bump_length=0.1, rebound_length=STOP_LENGTH_MAX).active
