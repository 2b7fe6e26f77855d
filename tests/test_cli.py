"""The pinsusp command line: JSON schema, one-line errors and exit codes."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pinsusp.cli import COMMANDS, main
from pinsusp.cli import simulate as cli_simulate
from pinsusp.corner import report
from pinsusp.dynamics import configuration, integrators
from pinsusp.dynamics import simulate as dyn_simulate
from pinsusp.io import fixed

ROOT = Path(__file__).resolve().parents[1]


def run_cli(capsys, *argv):
    """Run ``pinsusp argv``; return (exit code, stdout, stderr)."""
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("model", ["macpherson", "double_wishbone"])
def test_kinematics_json(capsys, model):
    """`kinematics --json` prints one JSON object with the documented keys and the report's q."""
    code, out, err = run_cli(capsys, "kinematics", model, "--rack", "0.05", "--travel", "0.05",
                             "--json")  # fmt: skip
    assert code == 0 and err == ""
    obj = json.loads(out)
    for key in ("model", "rack", "travel", "report_q", "report_q_names", "hardpoints",
                "constraint_residual"):  # fmt: skip
        assert key in obj
    assert obj["report_q_names"] == list(report.coordinate_names(model))
    np.testing.assert_allclose(obj["report_q"], report.EXACT_Q[model], rtol=0, atol=1e-6)
    assert obj["constraint_residual"] < 1e-12
    assert set(obj["hardpoints"]) >= {"o1", "o2", "p1", "p4", "p5", "p8", "wheel_centre"}
    assert out.count("\n") == 1


@pytest.mark.parametrize("model", ["macpherson", "double_wishbone"])
def test_info_json_and_text(capsys, model):
    """`info` reports nq, nv, constraint rows and mobility 2 (JSON and text)."""
    code, out, _ = run_cli(capsys, "info", model, "--json")
    obj = json.loads(out)
    assert code == 0
    assert obj["mobility"] == 2 and obj["nv"] - obj["constraint_rows"] == 2
    assert obj["jacobian_rank"] == obj["constraint_rows"]
    code, out, _ = run_cli(capsys, "info", model)
    assert code == 0 and "mobility = 2" in out


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["kinematics", "nosuch", "--rack", "0", "--travel", "0"], "nosuch"),
        (["kinematics", "macpherson", "--rack", "1", "--travel", "0"], "(1, 0)"),
        (["kinematics", "macpherson", "--rack", "nan", "--travel", "0"], "nan"),
        (["kinematics", "macpherson", "--rack", "abc", "--travel", "0"], "abc"),
        (["simulate", "macpherson", "--dt=-1e-3"], "-0.001"),
        (["simulate", "macpherson", "--dt", "-1e-3"], "--dt"),
        (["simulate", "macpherson", "--dt", "nan"], "nan"),
        (["simulate", "macpherson", "--duration", "0"], "0"),
        (["simulate", "macpherson", "--duration", "inf"], "inf"),
        (["simulate", "macpherson", "--duration", "0.001", "--dt", "0.01"], "0.01"),
        (["simulate", "macpherson", "--integrator", "euler"], "euler"),
        (["simulate", "macpherson", "--stabilisation", "magic"], "magic"),
        (["simulate", "macpherson", "--every", "0"], "0"),
        (["simulate", "macpherson", "--csv", "/nonexistent_dir/x/y.csv"], "/nonexistent_dir"),
        (["kc", "macpherson", "--steps", "1000000000000"], "1000000000000"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, argv, needle):
    """Bad input: exit code 2, nothing on stdout, one stderr line naming the bad value."""
    code, out, err = run_cli(capsys, *argv, "--json")
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("pinsusp: error:")
    assert needle in err


@pytest.mark.parametrize(
    "argv,expected",
    [
        (["kinematics", "macpherson", "--rack", "x", "--travel", "0"],
         "pinsusp: error: kinematics: argument --rack: not a number: 'x'\n"),
        (["kinematics", "macpherson", "--travel", "0"],
         "pinsusp: error: kinematics: the following arguments are required: --rack\n"),
        (["nosuch"], "pinsusp: error: argument COMMAND: invalid choice: 'nosuch' (choose from "
         + ", ".join(repr(c) for c in COMMANDS) + ")\n"),
    ],
)  # fmt: skip
def test_parse_error_names_the_command_once(capsys, argv, expected):
    """A parse error is one line with one ``pinsusp: error:`` prefix and the bare command name."""
    code, out, err = run_cli(capsys, *argv)
    assert (code, out, err) == (2, "", expected)


@pytest.mark.parametrize(
    "argv",
    [
        ["kc", "macpherson", "--travel=-0.04", "0.02", "--rack=-0.01", "0.01"],
        ["kc", "macpherson", "--travel", "-0.04", "0.02", "--rack", "-0.01", "0.01"],
        ["kc", "macpherson", "--rack=-0.01", "0.01", "--travel=-0.04", "0.02"],
    ],
)
def test_negative_ranges_in_every_form(capsys, argv):
    """``--travel=-0.04 0.02`` and ``--travel -0.04 0.02`` both sweep from -0.04 to 0.02 m.

    Property: the sweeps start and end at the given (negative) bounds (design
    start, so travel and rack are the targets; atol 1e-9 m).
    """
    code, out, err = run_cli(capsys, *argv, "--steps", "3", "--start", "design", "--json")
    assert code == 0 and err == ""
    obj = json.loads(out)
    np.testing.assert_allclose(obj["travel_sweep"]["travel"], [-0.04, -0.01, 0.02], atol=1e-9)
    np.testing.assert_allclose(obj["rack_sweep"]["s"], [-0.01, 0.0, 0.01], atol=1e-12)


def test_negative_single_values(capsys):
    """``--rack=-0.02`` (the README's form) and ``--rack -0.02`` give the same pose."""
    outs = []
    for rack in (["--rack=-0.02"], ["--rack", "-0.02"]):
        code, out, _ = run_cli(
            capsys, "kinematics", "macpherson", *rack, "--travel=-0.01", "--json"
        )
        assert code == 0
        outs.append(json.loads(out))
    assert outs[0] == outs[1] and outs[0]["rack"] == -0.02 and outs[0]["travel"] == -0.01


def test_help_is_plain_text_and_lists_choices(capsys):
    """``--help`` is plain text and lists the choices the domain accepts.

    Property: the help of pinsusp and of every command has no docstring markup;
    simulate's lists the choices of --integrator, --stabilisation, --space and
    --formulation, which equal the domain's constants.
    """
    texts = {}
    for argv in (["--help"], *([c, "--help"] for c in COMMANDS)):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0
        texts[argv[0]] = capsys.readouterr().out
    for name, text in texts.items():
        for markup in ("``", ":func:", ":class:", ":mod:", ":data:"):
            assert markup not in text, (name, markup)
    for opt in ("{rk4,adaptive,radau}", "{projection,baumgarte,none}",
                "{configuration,actuator,partitioned}", "{pinocchio,lagrange}"):  # fmt: skip
        assert opt in texts["simulate"], opt
    assert cli_simulate.INTEGRATORS == integrators.INTEGRATORS
    assert cli_simulate.STABILISATIONS == configuration.STABILISATIONS
    assert cli_simulate.SPACES == dyn_simulate.SPACES
    assert cli_simulate.FORMULATIONS == dyn_simulate.FORMULATIONS


def test_info_header_says_the_source_only_when_it_differs(capsys):
    """``info macpherson`` heads with the name alone; a hardpoint file adds its path."""
    _, out, _ = run_cli(capsys, "info", "macpherson")
    assert out.splitlines()[0] == "macpherson"
    path = str(ROOT / "models" / "double_wishbone.toml")
    _, out, _ = run_cli(capsys, "info", path)
    assert out.splitlines()[0] == f"double_wishbone from {path}"


def test_console_script_runs():
    """The installed ``pinsusp`` entry point runs this checkout: help exits 0, a bad model 2.

    The one test that starts a process (every other CLI test calls main()).
    PYTHONPATH puts this checkout first, so an entry point installed from
    another checkout still runs this code.
    """
    exe = shutil.which("pinsusp")
    if exe is None:
        pytest.skip("no pinsusp entry point on PATH (pip install -e .)")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    ok = subprocess.run([exe, "--help"], capture_output=True, text=True, env=env, timeout=60)
    assert ok.returncode == 0 and ok.stdout.startswith("usage: pinsusp")
    bad = subprocess.run([exe, "info", "nosuch"], capture_output=True, text=True, env=env,
                         timeout=60)  # fmt: skip
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.count("\n") == 1 and bad.stderr.startswith("pinsusp: error: unknown model")


def test_text_tables_write_no_negative_zero(capsys):
    """A value that rounds to zero prints as 0 (the DWB design pose has y = -1e-17 m, p7 z < 0).

    Property: ``fixed`` keeps the sign of every value that does not round to
    zero, and the kinematics table of the design pose has no "-0.000".
    """
    assert fixed(-1e-17, " .6f") == " 0.000000" and fixed(-4e-7, ".6f") == "0.000000"
    assert fixed(-5e-6, " .4f") == " 0.0000" and fixed(-5e-4, ".3f") == "-0.001"
    for model in ("macpherson", "double_wishbone"):
        code, out, _ = run_cli(capsys, "kinematics", model, "--rack", "0", "--travel", "0")
        assert code == 0
        assert not [w for w in out.split() if w.startswith("-") and float(w) == 0.0]


_SWEEP_ERRORS = [
    (["--travel", "nan", "0.1"], "argument --travel: not a finite number: 'nan'"),
    (["--rack", "0.1", "inf"], "argument --rack: not a finite number: 'inf'"),
    (["--steps", "0"], "argument --steps: must be a positive integer: '0'"),
    (["--steps", "20000"], "argument --steps: at most 10000 points per sweep: '20000'"),
]


@pytest.mark.parametrize(
    "command,argv,message",
    [
        (command, argv, message)
        for command in ("kc", "optimise", "study", "sensitivity")
        for argv, message in _SWEEP_ERRORS
        if not (command == "sensitivity" and argv[0] == "--rack")  # it sweeps travel only
    ],
)
def test_sweep_options_parse_alike_in_every_command(cli, command, argv, message):
    """--travel, --rack and --steps are declared once (pinsusp.cli.common).

    Property: the same bad value gives the same one-line parser error naming it
    (exit 2, nothing on stdout) in kc, optimise, study and sensitivity.
    """
    out = cli(command, "macpherson", *argv)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr == f"pinsusp: error: {command}: {message}\n"
