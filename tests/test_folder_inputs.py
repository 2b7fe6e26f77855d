"""A folder given as the file a command reads: one line naming it, exit 2, for every command."""

from __future__ import annotations

import os

import pytest

from pinsusp.cli import build_parser, main
from pinsusp.errors import ModelFileError
from pinsusp.io import input_file_problem
from pinsusp.vehicle.file import read_vehicle_file

#: Every command that reads a file (its positional ``model``), with the options it requires.
COMMANDS = {
    "info": [],
    "kinematics": ["--rack", "0", "--travel", "0"],
    "simulate": [],
    "equilibrium": [],
    "kc": [],
    "axle": [],
    "vehicle": [],
    "compliance": [],
    "view": [],
    "ride": ["--road", "step"],
    "modes": [],
    "frf": [],
    "sensitivity": [],
    "optimise": ["--vary", "p1.x", "--target", "camber_gain=0"],
    "study": [],
    "export": ["--out", "{tmp}/out.xml"],
    "convert": ["--out", "{tmp}/out.toml"],
    "workbench": [],
}


def _commands_reading_a_file() -> set[str]:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return {
        name
        for name, sp in sub.choices.items()
        if any(a.dest == "model" and not a.option_strings for a in sp._actions)
    }


def test_the_table_lists_every_command_that_reads_a_file():
    """COMMANDS covers every subcommand with a MODEL/FILE positional (a new one must be added)."""
    assert _commands_reading_a_file() == set(COMMANDS)


@pytest.mark.parametrize("command", sorted(COMMANDS))
@pytest.mark.parametrize("name", ["plain", "looks_like.toml"])
def test_a_folder_as_the_file_is_one_line_naming_it(command, name, tmp_path, capsys):
    """``pinsusp CMD DIR``: exit 2, one stderr line '<DIR>: is a folder, not a file', no stdout."""
    folder = tmp_path / name
    folder.mkdir()
    extra = [a.format(tmp=tmp_path) for a in COMMANDS[command]]
    code = main([command, str(folder), *extra, "--json"])
    out, err = capsys.readouterr()
    assert code == 2, err
    assert err == f"pinsusp: error: {folder}: is a folder, not a file\n"
    assert out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # nothing written


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_a_device_as_the_file_is_one_line_naming_it(command, tmp_path, capsys):
    """``pinsusp CMD /dev/null``: exit 2, '/dev/null: is not a regular file', no stdout.

    It was "unknown model '/dev/null'" (kc), or a reader's message on an empty file.
    """
    extra = [a.format(tmp=tmp_path) for a in COMMANDS[command]]
    code = main([command, os.devnull, *extra, "--json"])
    out, err = capsys.readouterr()
    assert code == 2, err
    assert err == (
        f"pinsusp: error: {os.devnull}: is not a regular file (device, FIFO or socket), "
        "not a file\n"
    )
    assert out == ""
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_the_vehicle_reader_names_a_folder_a_folder(tmp_path):
    """read_vehicle_file(DIR) says 'is a folder' (it said 'vehicle file not found')."""
    with pytest.raises(ModelFileError, match=r"is a folder, not a vehicle file$"):
        read_vehicle_file(tmp_path)
    with pytest.raises(ModelFileError, match=r"missing\.toml: vehicle file not found$"):
        read_vehicle_file(tmp_path / "missing.toml")


def test_input_file_problem_words(tmp_path):
    """A regular file: None; a folder, a FIFO, a missing path: one line naming the path."""
    f = tmp_path / "a.toml"
    f.write_text("")
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert input_file_problem(f, "axle file") is None
    assert input_file_problem(tmp_path, "axle file") == f"{tmp_path}: is a folder, not an axle file"
    assert input_file_problem(fifo, "file") == (
        f"{fifo}: is not a regular file (device, FIFO or socket), not a file"
    )
    assert (
        input_file_problem(tmp_path / "x", "vehicle file")
        == f"{tmp_path / 'x'}: vehicle file not found"
    )
