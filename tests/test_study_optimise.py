"""pinsusp optimise: a perturbed file is driven back to the original's curve."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

import pinsusp
from pinsusp.analysis.kc import run_kc
from pinsusp.cli import main

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ["--travel", "-0.06", "0.06", "--rack", "-0.03", "0.03", "--steps", "25"]


def test_perturbed_file_recovers_its_toe_curve(tmp_path, capsys):
    """Move tie_rod_inner.z by +3 mm, ask for the original toe curve over -50..50 mm.

    The optimised file (read by `pinsusp kc`) reproduces the curve to 2e-4 deg (the
    perturbation moved it by ~0.1 deg), though two coordinates vary and the solution need
    not be unique.
    """
    original = ROOT / "models" / "macpherson.toml"
    ref = run_kc(pinsusp.load(original), travel=(-0.06, 0.06), rack=(-0.03, 0.03), steps=25)
    x = ref.travel.columns["travel"] * 1e3
    toe = np.degrees(ref.travel.columns["toe"])
    sel = np.abs(x) <= 50 + 1e-9
    target = tmp_path / "toe.csv"
    target.write_text(
        "travel_mm,toe_deg\n"
        + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x[sel], toe[sel], strict=True))
    )
    text = original.read_text(encoding="utf-8")
    text = re.sub(r"tie_rod_inner = \[[^\]]*\]", "tie_rod_inner = [-0.108, -0.078, 0.108]", text)
    text = text.replace('report_model = "macpherson"', "")
    perturbed = tmp_path / "perturbed.toml"
    perturbed.write_text(text, encoding="utf-8")
    out = tmp_path / "optimised.toml"
    rc = main(["optimise", str(perturbed), "--vary", "tie_rod_inner.z=-10:10mm", "--vary",
               "tie_rod_outer.z", "--target", f"toe={target}", "--output", str(out),
               "--plot", str(tmp_path / "ba.png"), "--json", *SWEEP])  # fmt: skip
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["cost_after"] < 1e-3 * res["cost_before"]
    assert (tmp_path / "ba.png").stat().st_size > 10_000
    # the written file is a valid hardpoint file that pinsusp kc reads
    assert main(["kc", str(out), "--json", "--steps", "25", "--travel", "-0.06", "0.06",
                 "--rack", "-0.03", "0.03"]) == 0  # fmt: skip
    kc = json.loads(capsys.readouterr().out)
    got = np.degrees(np.array(kc["travel_sweep"]["toe"]))[sel]
    before = run_kc(pinsusp.load(perturbed), travel=(-0.06, 0.06), rack=(-0.03, 0.03), steps=25)
    assert np.abs(np.degrees(before.travel.columns["toe"])[sel] - toe[sel]).max() > 0.05
    assert np.abs(got - toe[sel]).max() < 2e-4


def test_bad_target_and_bounds_exit_2(capsys):
    """Unknown metric, bounds without a unit: exit 2 with one line naming the value."""
    assert main(["optimise", "macpherson", "--vary", "tie_rod_inner.z",
                 "--target", "bumpsteer=0@-50:50"]) == 2  # fmt: skip
    assert "bumpsteer" in capsys.readouterr().err
    assert main(["optimise", "macpherson", "--vary", "tie_rod_inner.z=-20:20",
                 "--target", "bump_steer=0@-50:50"]) == 2  # fmt: skip
    assert "-20:20" in capsys.readouterr().err


def test_bushed_file_optimises_and_names_value_and_offset(tmp_path, capsys):
    """`pinsusp optimise models/macpherson_bushed.toml`: runs, lowers the cost, says what it did.

    The text reads ``NAME = VALUE mm (offset OFFSET mm from the file's NOMINAL mm)`` with
    VALUE = NOMINAL + OFFSET (to the 3 printed decimals), the JSON has file_values,
    offsets_from_file and optimised_values with the same sum (to 1e-15 m, one addition),
    and both name the variants' convention.
    """
    from pinsusp.model.variant import CONVENTION

    model = str(ROOT / "models" / "macpherson_bushed.toml")
    sweep = ["--travel", "-0.03", "0.03", "--rack", "-0.01", "0.01", "--steps", "5"]
    args = ["optimise", model, "--vary", "tie_rod_inner.z", "--target", "bump_steer=0",
            "--output", str(tmp_path / "o.toml"), "--max-evaluations", "12", *sweep]  # fmt: skip
    assert main(args) == 0
    text = capsys.readouterr().out
    m = re.search(r"tie_rod_inner\.z = (\S+) mm \(offset (\S+) mm from the file's (\S+) mm\)",
                  text)  # fmt: skip
    assert m, text
    value, offset, nominal = (float(g) for g in m.groups())
    assert nominal == 105.0 and abs(value - (nominal + offset)) <= 1.5e-3
    assert f"variants: {CONVENTION}" in text
    assert main([*args, "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["variant_convention"] == CONVENTION
    assert res["file_values"] == [0.105]
    total = res["file_values"][0] + res["offsets_from_file"][0]
    assert abs(res["optimised_values"][0] - total) <= 1e-15
    assert res["cost_after"] < res["cost_before"] and res["non_assembling_evaluations"] == 0


def test_non_finite_target_and_empty_plot_exit_2(capsys):
    """`--target bump_steer=nan` names the target value; `--plot ''` names the option."""
    for value in ("nan", "inf", "-inf"):
        assert main(["optimise", "macpherson", "--vary", "tie_rod_inner.z",
                     "--target", f"bump_steer={value}"]) == 2  # fmt: skip
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and f"target value '{value}'" in err
        assert "No such file" not in err
    assert main(["optimise", "macpherson", "--vary", "tie_rod_inner.z",
                 "--target", "bump_steer=0", "--plot", ""]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--plot" in err
