"""Shared fixtures: loaded suspensions (loading costs a few ms; share per session)."""

from __future__ import annotations

import pytest

import pinsusp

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
