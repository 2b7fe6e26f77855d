"""Variants built from a document by updating the parsed base model (pinsusp.model.variant)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pinsusp
from pinsusp.corner.hardpoint_reader import parse_document
from pinsusp.errors import ModelFileError
from pinsusp.model.variant import VariantBuilder, variant_from_document
from pinsusp.study.coords import apply_offsets, resolve

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-12


def _max_model_difference(a, b) -> float:
    """Largest difference of every number a Pinocchio model carries, and of FK/CRBA at a q."""
    ma, mb = a.model, b.model
    d = 0.0
    for j in range(ma.njoints):
        assert ma.joints[j].shortname() == mb.joints[j].shortname()
        d = max(
            d, np.abs(ma.jointPlacements[j].homogeneous - mb.jointPlacements[j].homogeneous).max()
        )
        d = max(d, np.abs(ma.inertias[j].matrix() - mb.inertias[j].matrix()).max())
    for f in range(len(ma.frames)):
        assert ma.frames[f].name == mb.frames[f].name
        assert ma.frames[f].parentJoint == mb.frames[f].parentJoint
        d = max(
            d, np.abs(ma.frames[f].placement.homogeneous - mb.frames[f].placement.homogeneous).max()
        )
        d = max(d, np.abs(ma.frames[f].inertia.matrix() - mb.frames[f].inertia.matrix()).max())
    for ca, cb in zip(a.constraint_models, b.constraint_models, strict=True):
        assert (ca.joint1_id, ca.joint2_id) == (cb.joint1_id, cb.joint2_id)
        d = max(d, np.abs(ca.joint1_placement.homogeneous - cb.joint1_placement.homogeneous).max())
        d = max(d, np.abs(ca.joint2_placement.homogeneous - cb.joint2_placement.homogeneous).max())
    q = np.random.default_rng(3).normal(size=ma.nq) * 0.2
    da, db = ma.createData(), mb.createData()
    pin.forwardKinematics(ma, da, q)
    pin.forwardKinematics(mb, db, q)
    for j in range(ma.njoints):
        d = max(d, np.abs(da.oMi[j].homogeneous - db.oMi[j].homogeneous).max())
    d = max(d, np.abs(pin.crba(ma, da, q) - pin.crba(mb, db, q)).max())
    d = max(d, np.abs(pin.computeGeneralizedGravity(ma, da, q)
                      - pin.computeGeneralizedGravity(mb, db, q)).max())  # fmt: skip
    return float(d)


def _write_variant(path: Path, doc: dict, tmp: Path) -> Path:
    """The variant written as a TOML file (the hardpoint lines replaced in the original text)."""
    from pinsusp.study.optimise import rewrite_document

    coords = [c for n in ("all",) for c in resolve(doc, n)]
    text = rewrite_document(path.read_text(encoding="utf-8"), doc, coords)
    out = tmp / path.name
    out.write_text(text, encoding="utf-8")
    return out


@pytest.mark.parametrize("name", ["macpherson", "double_wishbone"])
def test_variant_equals_load_of_the_same_document(name, tmp_path):
    """A perturbed document built in place equals pinsusp.load of it written as TOML (1e-12)."""
    path = ROOT / "models" / f"{name}.toml"
    base = pinsusp.load(path)
    builder = VariantBuilder(base)
    doc = parse_document(path)
    coords = resolve(doc, "all")
    offsets = np.random.default_rng(7).uniform(-3e-3, 3e-3, len(coords))
    vdoc = apply_offsets(doc, coords, offsets)
    variant = variant_from_document(builder, vdoc)
    ref = pinsusp.load(_write_variant(path, vdoc, tmp_path))
    assert _max_model_difference(variant, ref) < TOL
    # and the base is left as it was (a variant never writes into the base model)
    assert _max_model_difference(base, pinsusp.load(path)) == 0.0
    # the same document as the base: the base's numbers
    assert _max_model_difference(variant_from_document(builder, doc), base) < TOL


def test_variant_kc_equals_load_kc(tmp_path):
    """The K&C metrics of a variant equal those of the loaded file to 1e-9 (same model)."""
    from pinsusp.analysis.kc import run_kc

    path = ROOT / "models" / "macpherson.toml"
    builder = VariantBuilder(pinsusp.load(path))
    doc = parse_document(path)
    coords = resolve(doc, "tie_rod_inner.z") + resolve(doc, "strut_top.y")
    vdoc = apply_offsets(doc, coords, [2e-3, -1e-3])
    a = run_kc(variant_from_document(builder, vdoc), steps=11)
    b = run_kc(pinsusp.load(_write_variant(path, vdoc, tmp_path)), steps=11)
    for k in ("toe", "camber", "bump_steer", "roll_centre_height"):
        np.testing.assert_allclose(a.travel.columns[k], b.travel.columns[k], rtol=0, atol=1e-9)


def test_variant_of_another_kind_is_refused():
    """A double wishbone document cannot be built on a MacPherson base (clear error)."""
    builder = VariantBuilder(pinsusp.load(ROOT / "models" / "macpherson.toml"))
    with pytest.raises(ModelFileError, match="does not match the base"):
        variant_from_document(builder, parse_document(ROOT / "models" / "double_wishbone.toml"))
