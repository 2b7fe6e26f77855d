"""The Pitman-idler axle's figures (``pinsusp axle ... --plots``), its roll and static tests.

Its steering coordinate s is the Pitman arm's angle (rad; columns ``s_rad``,
``<side>_steer_rate_rad_per_rad``): the panels name it and show it in degrees, the
rates in deg/deg, and the file names carry the metric's name without its unit
(``..._steer_steer_rate.png``, as the rack axle's); the rack axle keeps its names and
its mm.  The whole ``--plots`` run (about 40 PNGs and the sheet, ~13 s) is marked
slow; the default pass writes one panel's PNG.  Display values are the columns times
180/pi or 1e3, so they agree with the JSON's to a few ulps of a 1e3 value: 1e-9.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from pinsusp.cli import main
from pinsusp.viz import axle_columns as ac
from pinsusp.viz import axle_plots as ap
from pinsusp.viz.plots import plt

PITMAN = "models/double_wishbone_pitman_axle.toml"
RACK = "models/double_wishbone_axle.toml"
TOL = 1e-9  # display units: a few ulps of a value times 180/pi or 1e3


def run_json(capsys, *args: str) -> dict:
    """``pinsusp axle ARGS --json`` in this process: exit 0 and exactly one JSON object."""
    capsys.readouterr()
    code = main(["axle", *args, "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out)


#: A unit fragment left in a file name (``_rad_per.png``, ``_rad.png``, ``_m_per_m``).
UNIT_LEFT = re.compile(r"_rad(_per|\.)|_per\.|_m_per_")


@pytest.fixture(scope="module")
def pitman_json():
    """``pinsusp axle PITMAN --test steer --steps 7 --json``."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["axle", PITMAN, "--test", "steer", "--steps", "7", "--json"])
    assert code == 0
    return json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def pitman_steer(tmp_path_factory):
    """``pinsusp axle PITMAN --test steer --steps 7 --plots DIR --json``: (object, DIR)."""
    folder = tmp_path_factory.mktemp("pitman_plots")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["axle", PITMAN, "--test", "steer", "--steps", "7",
                     "--plots", str(folder), "--json"])  # fmt: skip
    assert code == 0
    return json.loads(buf.getvalue()), folder


def test_unit_suffixes_parse_both_steering_coordinates():
    """``_rad_per_rad``: deg/deg (scale 1); ``_rad_per_m`` still deg/mm; ``_m`` mm; ``_rad`` deg."""
    assert ac.display_unit("left_steer_rate_rad_per_rad") == ("steer_rate", 1.0, "deg/deg")
    q, scale, unit = ac.display_unit("right_steer_rate_rad_per_m")
    assert (q, unit) == ("steer_rate", "deg/mm") and abs(scale - 180e-3 / math.pi) <= 1e-15
    assert ac.display_unit("s_m") == ("s", 1e3, "mm")
    assert ac.display_unit("s_rad")[::2] == ("s", "deg")


def test_the_steer_rate_png_is_named_by_its_metric(pitman_json, tmp_path):
    """The steer-rate panel alone (``s_rad`` and both sides' rates) is ``..._steer_rate.png``."""
    keep = ("s_rad", "left_steer_rate_rad_per_rad", "right_steer_rate_rad_per_rad")
    pay = {**pitman_json, "columns": {k: pitman_json["columns"][k] for k in keep}}
    paths = ap.write_plots(pay, tmp_path)
    assert [p.name for p in paths] == ["double_wishbone_pitman_axle_steer_steer_rate.png"]


@pytest.mark.slow
def test_pitman_steer_files_carry_the_metric_names(pitman_steer):
    """Every PNG is ``<axle>_steer_<panel key>.png``; the steer rate's is ``..._steer_rate.png``.

    No file name keeps a unit fragment (``_rad_per``), and the list printed under
    ``written`` is the folder's content.
    """
    pay, folder = pitman_steer
    names = {p.name for p in folder.iterdir()}
    stem = "double_wishbone_pitman_axle_steer_"
    assert stem + "steer_rate.png" in names
    assert stem + "steering_ratio_per_side.png" in names
    assert not [n for n in names if UNIT_LEFT.search(n)], names
    keys = {p.key for p in ac.panels(pay)}
    assert {stem + k + ".png" for k in keys} <= names
    listed = {Path(p).name for v in pay["written"].values() for p in v}
    assert listed == names


def test_pitman_axis_labels_name_the_arm_angle_in_deg(pitman_json):
    """The drawn axes read back: x "Pitman arm angle s (deg, ...)" with s_rad in degrees.

    The steer rate is in deg/deg and equals the rad/rad column (scale 1); the per-side
    steering ratio d steer / ds likewise (its values are the steer rate's, to 1e-9).
    """
    pay = pitman_json
    cols = pay["columns"]
    by_key = {p.key: p for p in ac.panels(pay)}
    fig, ax = plt.subplots()
    try:
        for key in ("steer_rate", "steering_ratio_per_side", "camber"):
            ax.clear()
            ap.draw_panel(ax, by_key[key])
            assert ax.get_xlabel().startswith("Pitman arm angle s (deg"), ax.get_xlabel()
            x = ax.get_lines()[0].get_xdata()
            assert np.max(np.abs(x - np.degrees(np.array(cols["s_rad"])))) <= TOL
        ax.clear()
        ap.draw_panel(ax, by_key["steer_rate"])
        assert "(deg/deg)" in ax.get_ylabel(), ax.get_ylabel()
        y = ax.get_lines()[0].get_ydata()
        assert np.max(np.abs(y - np.array(cols["left_steer_rate_rad_per_rad"]))) <= TOL
        ratio = by_key["steering_ratio_per_side"]
        assert "deg/deg" in ratio.ylabel
        assert np.max(np.abs(ratio.curves[0][1] - y)) <= TOL
        assert 1.0 < float(y[len(y) // 2]) < 2.0  # rad/rad near 1.28 at the centre, not /57
    finally:
        plt.close(fig)


def test_rack_axle_keeps_its_names_and_mm(capsys):
    """The rack axle's steer panels: keys ``steer_rate`` etc., x "rack travel s (mm", deg/mm."""
    pay = run_json(capsys, RACK, "--test", "steer", "--steps", "5")
    by_key = {p.key: p for p in ac.panels(pay)}
    assert {"steer_rate", "steering_ratio_per_side", "hand_wheel_angle"} <= set(by_key)
    assert not [k for k in by_key if UNIT_LEFT.search(k + ".png")]
    p = by_key["steer_rate"]
    assert p.xlabel.startswith("rack travel s (mm") and p.ylabel == "dδ/ds (deg/mm)"
    assert by_key["steering_ratio_per_side"].ylabel.startswith("d steer / d rack (deg/mm")
    x = np.array(pay["columns"]["s_m"]) * 1e3
    assert np.max(np.abs(p.x - x)) <= TOL


@pytest.mark.parametrize("test", ["roll", "static"])
def test_pitman_roll_and_static_run_end_to_end(capsys, tmp_path, test):
    """Exit 0, one JSON object, no NaN; the steering coordinate named in rad, the page written."""
    html = tmp_path / f"{test}.html"
    capsys.readouterr()
    code = main(["axle", PITMAN, "--test", test, "--steps", "5", "--html", str(html), "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert "NaN" not in out.out and "Infinity" not in out.out
    pay = json.loads(out.out)
    assert pay["pitman_arm_angle_rad"] == 0.0 and "rack_travel_m" not in pay
    assert html.stat().st_size > 1000
