"""Every shipped axle file (models/*_axle.toml) loads and runs the rig's opposite test.

Issue 22's examples: an MPS front axle with a bar, a DWB front axle, and rear axles (the
semi-trailing arm and the five-link, a multi-link).  Each is a mirrored axle, so at the
design pose both sides' camber and toe are equal (1e-12 rad: the mirrored points' 12-digit
rounding, tests/test_axle_model.py), and in opposite travel the pose at (y, -y) is the
mirror of (-y, y): the left camber at one is the right camber at the other (1e-10 rad).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pinsusp.axle import load_axle
from pinsusp.axle.rig import run_test

MODELS = Path(__file__).resolve().parents[1] / "models"
SHIPPED = sorted(p.name for p in MODELS.glob("*_axle.toml"))


def test_the_examples_are_shipped():
    """A front axle with a bar, a DWB and a multi-link rear axle are among them."""
    assert {"macpherson_axle.toml", "double_wishbone_axle.toml", "five_link_axle.toml"} <= set(
        SHIPPED
    )


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_axle_opposite_travel_is_mirrored(name):
    """The file loads (mobility: driven + held chains) and opposite travel mirrors."""
    axle = load_axle(MODELS / name)
    assert axle.mobility == axle.driven + len(axle.held)
    poses = run_test(axle, "opposite", travel=(-0.03, 0.03), steps=3).poses
    mid, lo, hi = poses[1], poses[0], poses[2]
    for key in ("camber", "toe"):
        assert abs(mid.sides[0][key] - mid.sides[1][key]) < 1e-12
        assert abs(lo.sides[0][key] - hi.sides[1][key]) < 1e-10
    assert abs(lo.sides[0]["camber"] - hi.sides[0]["camber"]) > 1e-4  # the test can fail
