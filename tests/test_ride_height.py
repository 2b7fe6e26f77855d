"""The ride height (issue 21, section 2): the spring free length solved from a ride height.

``--ride-height H`` (equilibrium, kc, compliance, ride, modes, frf) is the chassis origin o1's
height above the ground at the static equilibrium; the corner keeps the file's corner load (the
tyre force at the file's equilibrium) and the spring free length is solved so that the
equilibrium sits at H (:func:`pinsusp.analysis.corner_load.ride_height_suspension`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinsusp
from pinsusp.analysis.corner_load import (
    check_ride_height,
    corner_load_suspension,
    design_contact_height,
    file_equilibrium,
    file_ride_height,
    ride_height_suspension,
)
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.errors import InputError
from pinsusp.model.forces import force_model

MODELS_DIR = Path(__file__).resolve().parents[1] / "models"
CORNERS = (
    "double_wishbone",
    str(MODELS_DIR / "five_link.toml"),
    str(MODELS_DIR / "double_wishbone_bushed.toml"),
)

#: The equilibrium of the solved corner is checked to this (m).  Its statics stop at 1e-9 N
#: of reduced force and the secant at 1e-9 W of holding force (~6e-6 N); over the wheel's
#: vertical stiffness (tyre and spring in series with the bushings, > 1e4 N/m) that is
#: under 1e-9 m.
HEIGHT_TOL = 1e-9


@pytest.fixture(scope="module")
def corners():
    """Each corner loaded once."""
    return {name: pinsusp.load(name) for name in CORNERS}


def _ride_height(eq) -> float:
    """o1's height above the ground: the ground is the tyre deflection above p8."""
    return -(float(eq.contact_point[2]) + float(eq.tyre_deflection))


@pytest.mark.parametrize("name", CORNERS)
@pytest.mark.parametrize("dh", [-0.015, 0.0, 0.02])
def test_the_equilibrium_sits_at_the_requested_ride_height(corners, name, dh):
    """The solved corner's free equilibrium is at H and the wheel at the solved travel (1e-9 m).

    Property: static_equilibrium (rack 0, no pad) of the solved corner has o1 at H above the
    ground, its contact point at wheel travel ``info.travel`` and the tyre carrying the
    file's corner load W_f (to 1e-6 relative); the solved pose is not the design pose
    (dh != 0 moves the wheel by about -dh).
    """
    susp = corners[name]
    h = file_ride_height(susp) + dh
    solved, info = ride_height_suspension(susp, h)
    eq = static_equilibrium(solved, tol=1e-9)
    assert abs(_ride_height(eq) - h) < HEIGHT_TOL
    assert abs(eq.travel - info.travel) < HEIGHT_TOL
    w_file = file_equilibrium(susp).tyre_force
    assert eq.tyre_force == pytest.approx(w_file, rel=1e-6) and info.load == w_file
    assert info.ride_height == h and info.tyre_deflection == pytest.approx(
        w_file / force_model(susp).kt, rel=1e-12
    )


@pytest.mark.parametrize("name", CORNERS[:2])
def test_the_files_ride_height_gives_back_the_files_free_length(corners, name):
    """At the file's own ride height the solved free length is the file's (1e-8 m).

    The file's equilibrium (1e-8 N) and the secant (1e-9 W ~ 6e-6 N) each move the free
    length by their force error over ks times the motion ratio (> 1e4 N/m): < 1e-9 m.
    """
    susp = corners[name]
    _, info = ride_height_suspension(susp, file_ride_height(susp))
    assert abs(info.free_length - susp.geometry.forces.l0) < 1e-8


@pytest.mark.parametrize("name", CORNERS)
def test_the_implied_corner_load_given_back_returns_the_same_preload(corners, name):
    """--corner-load W_f (the load --ride-height implies) = --ride-height at W_f's design height.

    The corner-load solve holds the design pose with the tyre deflected W/kt: its ride height
    is H_d = -(design p8 height + W/kt).  --ride-height H_d implies W = W_f; given back to the
    corner-load solve it returns the same free length (1e-8 m: the two secants each stop at
    1e-9 W of holding force, over ks x motion ratio > 1e4 N/m) and preload (ks x 1e-8 m).
    """
    susp = corners[name]
    w_file = file_equilibrium(susp).tyre_force
    h_d = -(design_contact_height(susp) + w_file / susp.geometry.forces.kt)
    _, by_height = ride_height_suspension(susp, h_d)
    _, by_load = corner_load_suspension(susp, by_height.load)
    ks = susp.geometry.forces.ks
    assert abs(by_height.travel - by_load.travel) < HEIGHT_TOL
    assert abs(by_height.free_length - by_load.free_length) < 1e-8
    assert abs(by_height.spring_force - by_load.spring_force) < ks * 1e-8


def _names_the_ride_height(cli, argv) -> None:
    """``argv`` with --ride-height: one JSON object naming the ride height as the convention."""
    susp = pinsusp.load("double_wishbone")
    h = round(file_ride_height(susp) + 0.01, 6)
    run = cli(argv[0], "double_wishbone", *argv[1:], "--ride-height", h, "--json")
    assert run.returncode == 0, (argv, run.stderr)
    assert run.stdout.count("\n") == 1
    conv = json.loads(run.stdout)["spring_free_length"]
    assert conv["source"] == "ride_height" and conv["ride_height"] == h, argv
    assert conv["text"].startswith(f"spring free length solved from ride height {h:g} m")


@pytest.mark.parametrize(
    "argv", [("equilibrium",), ("compliance", "--points", "2", "--load", "fy")], ids=str
)
def test_each_command_takes_the_ride_height_and_names_it(cli, argv):
    """Equilibrium and compliance: one JSON object naming the ride height."""
    _names_the_ride_height(cli, argv)


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv", [("kc", "--steps", "3"), ("modes",), ("frf", "--points", "2")], ids=str
)
def test_the_other_commands_take_the_ride_height_and_name_it(cli, argv):
    """Kc, modes and frf (ride: below): one JSON object naming the ride height (~5 s)."""
    _names_the_ride_height(cli, argv)


def test_the_ride_default_sprung_mass_follows_from_the_ride_height(cli):
    """Ride with --ride-height: m_s g = W_f - moving weight (the default, as --corner-load)."""
    susp = pinsusp.load("double_wishbone")
    h = file_ride_height(susp) - 0.01
    w = file_equilibrium(susp).tyre_force
    run = cli("ride", "double_wishbone", "--road", "flat", "--duration", "0.002",
              "--ride-height", h, "--json")  # fmt: skip
    assert run.returncode == 0, run.stderr
    p = json.loads(run.stdout)
    assert p["spring_free_length"]["source"] == "ride_height"
    assert p["fixed_chassis_tyre_force"] == pytest.approx(w, rel=1e-6)
    assert p["sprung_mass"] == pytest.approx((w - p["moving_weight"]) / susp.geometry.forces.g,
                                             rel=1e-6)  # fmt: skip


@pytest.mark.parametrize(
    "argv",
    [
        ("--ride-height", "0.1", "--corner-load", "3000"),
        ("--ride-height=nan",),
        ("--ride-height=abc",),
        ("--ride-height=20",),
        ("--ride-height=0.05",),  # the MacPherson's would need a negative free length
    ],
)
def test_a_bad_ride_height_is_one_line_exit_2(cli, argv):
    """Both options, non-finite, non-numeric, out of range, out of reach: one line, exit 2."""
    run = cli("equilibrium", "macpherson", *argv)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and ("--ride-height" in lines[0] or "ride height" in lines[0])


def test_a_file_with_a_negative_tyre_force_refuses_the_ride_height(cli):
    """Chrono's strut in tension: no corner load to keep; the line says to give --corner-load.

    Chrono's file as MODEL (the shipped chrono_macpherson.toml carries a corner load).
    """
    chrono_file = MODELS_DIR.parent / "tests" / "data" / "chrono" / "MacPhersonStrut.json"
    run = cli("equilibrium", chrono_file, "--ride-height", "0.3")
    assert run.returncode == 2
    assert "--corner-load" in run.stderr and len(run.stderr.strip().splitlines()) == 1


def test_a_bad_ride_height_in_the_library_is_an_input_error():
    """check_ride_height refuses what the option refuses, naming the value."""
    for bad in (np.nan, np.inf, 11.0, True, "0.3"):
        with pytest.raises(InputError, match="ride height"):
            check_ride_height(bad)
    assert check_ride_height(np.float64(-0.2)) == -0.2
