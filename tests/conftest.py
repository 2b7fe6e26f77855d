"""Shared fixtures: loaded suspensions (loading costs a few ms; share per session), the CLI."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

import pinsusp
from pinsusp.cli import main

MODELS = ("macpherson", "double_wishbone")


@pytest.fixture(scope="session", params=MODELS)
def susp(request):
    """Each of the report's suspensions, loaded once."""
    return pinsusp.load(request.param)


@pytest.fixture()
def data(susp):
    """A fresh workspace for the suspension under test."""
    return pinsusp.create_data(susp)


@pytest.fixture(scope="session")
def mps():
    """The MacPherson strut."""
    return pinsusp.load("macpherson")


@pytest.fixture(scope="session")
def dwb():
    """The double wishbone."""
    return pinsusp.load("double_wishbone")


@dataclass(frozen=True)
class CliRun:
    """One in-process run of ``pinsusp``: exit code and the captured streams."""

    returncode: int
    stdout: str
    stderr: str


@pytest.fixture()
def cli(capsys):
    """Run ``pinsusp argv`` in this process (``pinsusp.cli.main``), streams captured by capsys.

    Returns a function ``cli(*argv) -> CliRun``; ``--help`` ends in SystemExit,
    whose code is the exit code.
    """

    def run(*argv) -> CliRun:
        capsys.readouterr()
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code
        out = capsys.readouterr()
        return CliRun(code, out.out, out.err)

    return run
