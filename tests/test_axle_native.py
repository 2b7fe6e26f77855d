"""The axle's sweeps in the C++ kernel (``Kernel.chart_sweep``) against the Python loop.

:func:`pinsusp.axle.kinematics.sweep` runs the continuation in ``native/axle_sweep.cpp``
when the extension is built (:mod:`pinsusp.axle.native_sweep`), else (``PINSUSP_NATIVE=0``)
its own loop; both take the same steps, Newton iterations and fold checks, so they differ
by rounding only.  Tolerances, from the arithmetic:

- q: each path stops Newton at |r| < tol = 1e-12 (m), so the two solutions of one target
  differ by at most ||A^-1|| (|r_native| + |r_python|) < 2 tol ||A^-1|| to first order.
  The test computes ||A^-1|| = 1 / sigma_min(A) at every point (18.6 for the MacPherson
  axle with its bar, 17.4 for the double wishbone, 3.0 for the semi-trailing arm) and holds
  q to that bound (4e-11 rad or m; measured: 1.2e-15).
- every other output: 1e-9 of the largest magnitude of its column, or 1e-12 in SI units
  for a column that is zero to rounding.  Positions and angles move with q by the wheel
  carrier's Jacobian (|J| below 2 m/rad here: 1e-10 from the q bound); the instant and roll
  centres also read the tangents A^-1 e, whose rounding is cond(A) eps nv (cond(A) <= 38
  measured: 2e-13 relative) and which the q difference shifts by ||A^-1|| |dA/dq| |dq|
  (about 1e-9 relative at the q bound, 1e-13 at the measured q difference).  Measured
  worst: 5.5e-12 m on an MPS instant centre lying metres from its wheel (scale of that
  column > 1 m).
- the rig's force columns (jacking forces, N; the bar's torque, N m): 1e-9 of the larger of
  the column's magnitude and 1000 N (N m: 1000 N x 1 m), the lateral force they are
  computed for; a net jacking force that is zero by symmetry is the sum of two side forces
  of up to 300 N and carries their rounding (measured: 5.5e-9 N).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from loop_agreement import assert_same_message
from native_spy import native_then_python, require_native

from pinsusp import native
from pinsusp.axle import kinematics as ak
from pinsusp.axle import load_axle, native_sweep, rig, steer, steer_report
from pinsusp.errors import InputError, UnreachableError

MODELS = os.path.join(os.path.dirname(__file__), "..", "models")
AXLES = ("macpherson_axle", "double_wishbone_axle", "semi_trailing_arm_axle")
TOL = 1e-12  # the sweeps' Newton tolerance (m)
RTOL = 1e-9  # every output column, relative to its largest magnitude ...
FLOOR = 1e-12  # ... or absolute (SI) for a column that is zero to rounding
FORCE_SCALE = 1000.0  # N (N m per metre): the rig's lateral force, scale of its force columns


@pytest.fixture(autouse=True)
def _need_native():
    """The compiled extension (the tests switch PINSUSP_NATIVE themselves); CI=true: required."""
    require_native()


_LOADED: dict = {}


def _axle(name: str):
    if name not in _LOADED:
        _LOADED[name] = load_axle(os.path.join(MODELS, f"{name}.toml"))
    return _LOADED[name]


def _both(monkeypatch, f):
    """f() through the kernel, then through the Python loop (the kernel must have run)."""
    return native_then_python(monkeypatch, f, kernel="chart_sweep")[:2]


def _raised(monkeypatch, f):
    """The exceptions f() raises through the kernel and through the Python loop."""

    def run():
        try:
            f()
        except (InputError, UnreachableError) as exc:
            return exc
        raise AssertionError("no error")

    return _both(monkeypatch, run)


def _q_bound(axle, poses) -> float:
    """2 tol max ||A^-1|| over the poses (the first-order bound on a q difference)."""
    data = ak.create_data(axle)
    worst = 0.0
    for p in poses:
        _, a = ak.closure_system(axle, data, p.q, p.target)
        worst = max(worst, 1.0 / np.linalg.svd(a, compute_uv=False)[-1])
    assert worst < 100.0, f"||A^-1|| = {worst}: far from a fold, as these sweeps are"
    return 2.0 * TOL * worst


def _close(a, b, what: str, scale: float = 0.0) -> None:
    a = np.array([np.nan if v is None else v for v in np.ravel(a)], dtype=float)
    b = np.array([np.nan if v is None else v for v in np.ravel(b)], dtype=float)
    assert a.shape == b.shape, what
    assert np.array_equal(np.isnan(a), np.isnan(b)), f"{what}: at infinity differently"
    scale = max(scale, float(np.nanmax(np.abs(b))) if np.isfinite(b).any() else 0.0)
    np.testing.assert_allclose(a, b, rtol=0, atol=max(RTOL * scale, FLOOR), equal_nan=True,
                               err_msg=what)  # fmt: skip


def _same_poses(axle, a: list, b: list) -> None:
    """Every output of two pose lists: target, q, each side's metrics, roll centre, |eta|."""
    assert len(a) == len(b)
    assert [p.target for p in a] == [p.target for p in b]
    bound = _q_bound(axle, b)
    dq = max(float(np.abs(pa.q - pb.q).max()) for pa, pb in zip(a, b, strict=True))
    assert dq <= bound, f"q differs by {dq:.3g} > {bound:.3g}"
    for i in range(2):
        for key in b[0].sides[i]:
            va = [p.sides[i][key] for p in a]
            vb = [p.sides[i][key] for p in b]
            if any(v is None for v in vb) or any(v is None for v in va):
                assert [v is None for v in va] == [v is None for v in vb], key
                va = [v for v in va if v is not None]
                vb = [v for v in vb if v is not None]
            _close(va, vb, f"side {i} {key}")
    for field in ("y", "z", "height", "lateral"):
        _close([getattr(p.roll_centre, field) for p in a],
               [getattr(p.roll_centre, field) for p in b], f"roll centre {field}")  # fmt: skip
    assert [p.roll_centre.reason for p in a] == [p.roll_centre.reason for p in b]
    _close([p.closure_residual for p in a], [p.closure_residual for p in b], "closure residual")


@pytest.mark.parametrize("name", AXLES)
@pytest.mark.parametrize(("test", "side"), [("parallel", "left"), ("opposite", "left"),
                                             ("single", "left"), ("single", "right")])  # fmt: skip
def test_wheel_travel_tests_agree(monkeypatch, name, test, side):
    """Parallel, opposite and single wheel travel: every pose output and every rig column agree.

    The rig's columns (camber, toe, wheel centre, contact, instant and roll centres, the
    bar's columns where the axle has one) within the module's tolerances.
    """
    axle = _axle(name)
    a, b = _both(monkeypatch, lambda: rig.run_test(axle, test, steps=11, side=side))
    _same_poses(axle, a.poses, b.poses)
    ca, cb = rig.columns(a), rig.columns(b)
    assert list(ca) == list(cb)
    for key in cb:
        force = key.endswith(("_N", "_nm"))
        _close(ca[key], cb[key], key, FORCE_SCALE if force else 0.0)


@pytest.mark.parametrize("name", ["macpherson_axle", "double_wishbone_axle"])
def test_rack_travel_and_steer_test_agree(monkeypatch, name):
    """The steering test and opposite travel at s = 10 mm agree.

    The steering test is a one-point sweep to the centre, then the rack sweep from there (q0
    given): poses, steer angles, Ackermann and turning-circle columns.
    """
    axle = _axle(name)
    a, b = _both(monkeypatch, lambda: steer.run_steer(axle, steps=9))
    _same_poses(axle, a.poses, b.poses)
    _same_poses(axle, [a.centre], [b.centre])
    ca, cb = steer_report.columns(a), steer_report.columns(b)
    assert list(ca) == list(cb)
    for key in cb:
        if all(isinstance(v, str) or v is None for v in cb[key]):
            assert ca[key] == cb[key], key
        else:
            _close(ca[key], cb[key], key)
    a, b = _both(monkeypatch, lambda: rig.run_test(axle, "opposite", steps=5, s=0.01))
    _same_poses(axle, a.poses, b.poses)


@pytest.mark.parametrize(("name", "y"), [("double_wishbone_axle", 1.0), ("macpherson_axle", 0.2)])
def test_unreachable_target_same_error(monkeypatch, name, y):
    """A wheel travel the linkage cannot reach: the same class and message (numbers to 1e-2).

    The DWB axle folds near y = 0.622 m, the MPS axle near 0.147 m.
    """
    axle = _axle(name)
    targets = [(0.0, 0.0, 0.0), (0.0, 0.02, 0.02), (0.0, y, y)]
    ea, eb = _raised(monkeypatch, lambda: ak.sweep(axle, ak.create_data(axle), targets))
    assert type(ea) is type(eb) is UnreachableError
    assert f"unreachable (s, y_left, y_right) = (0, {y:g}, {y:g}) m" in str(eb)
    assert_same_message(str(ea), str(eb))
    assert (ea.s, ea.y) == (eb.s, eb.y)


def test_start_that_does_not_close_same_error(monkeypatch):
    """A start configuration that is not finite: the same class and message in both paths."""
    axle = _axle("macpherson_axle")
    q0 = np.full(axle.model.nq, math.nan)
    ea, eb = _raised(
        monkeypatch, lambda: ak.sweep(axle, ak.create_data(axle), [(0.0, 0.0, 0.0)], q0)
    )
    assert type(ea) is type(eb) is UnreachableError
    assert str(ea) == str(eb) == "the start configuration does not close the loops"


@pytest.mark.parametrize(
    ("name", "targets"),
    [
        ("macpherson_axle", [(0.0, 0.0, 0.0), (0.0, math.nan, 0.0), (0.0, 0.9, 0.9)]),
        ("macpherson_axle", [(0.0, 0.01, 0.0), (0.0, 0.0)]),
        ("semi_trailing_arm_axle", [(0.0, 0.01, 0.01), (0.01, 0.0, 0.0)]),
        ("semi_trailing_arm_axle", [(0.0, 0.0, 0.0), (0.0, 0.9, 0.9), (0.01, 0.0, 0.0)]),
    ],
)
def test_bad_target_same_error_in_the_same_order(monkeypatch, name, targets):
    """A bad target (not 3 finite numbers; s != 0 without a rack) raises as the Python loop does.

    The InputError of the first bad target once the targets before it are solved, or the
    UnreachableError of an earlier unreachable one.
    """
    axle = _axle(name)
    ea, eb = _raised(monkeypatch, lambda: ak.sweep(axle, ak.create_data(axle), targets))
    assert type(ea) is type(eb)
    assert_same_message(str(ea), str(eb))


def test_python_loop_when_native_is_off(monkeypatch):
    """PINSUSP_NATIVE=0: no kernel, :func:`native_sweep.sweep` declines (the Python loop runs)."""
    monkeypatch.setenv("PINSUSP_NATIVE", "0")
    axle = _axle("semi_trailing_arm_axle")
    assert native_sweep.kernel(axle) is None
    assert native_sweep.sweep(axle, [(0.0, 0.0, 0.0)], None, tol=TOL, check=ak.check_target) is None


def test_kernel_is_generic_over_drivers(monkeypatch):
    """The chart sweep with the driven rows and the frames reordered gives the same points.

    The rows (y_R, y_L, s) instead of (s, y_L, y_R) and the two frames swapped: the same q,
    the tangent columns and frame records permuted alike.

    A permutation of the rows of A changes its LU pivoting, so they agree to rounding, not
    bitwise: q and the frames to 1e-12 (m, rad), the tangents (up to 20 rad/m) to 1e-9.
    """
    monkeypatch.setenv("PINSUSP_NATIVE", "1")
    axle = _axle("double_wishbone_axle")
    kern = native_sweep.kernel(axle)
    model, nv = axle.model, axle.model.nv
    drivers = native_sweep.drivers(axle)
    frames = native_sweep.frames(axle)
    grid = np.array([[0.0, y, -y] for y in (0.0, 0.01, 0.03)])

    def run(order, frame_order):
        rows = (np.empty((3, model.nq)), np.empty((3, 3 * nv)), np.empty(3),
                np.empty((3, 32)), np.empty((3, 12 * nv)))  # fmt: skip
        status, _, _ = native.chart_sweep(
            kern, [drivers[i] for i in order], [frames[i] for i in frame_order],
            grid[:, order], np.zeros(model.nq), from_q0=False, tol=TOL, max_step=0.01,
            max_iter=8, rows=rows,
        )  # fmt: skip
        assert status == "done"
        return rows

    base, swapped = run([0, 1, 2], [0, 1]), run([2, 1, 0], [1, 0])
    np.testing.assert_allclose(swapped[0], base[0], rtol=0, atol=1e-12)
    x0, x1 = base[1].reshape(3, nv, 3), swapped[1].reshape(3, nv, 3)
    np.testing.assert_allclose(x1, x0[:, :, [2, 1, 0]], rtol=0, atol=1e-9)
    np.testing.assert_allclose(swapped[3][:, 16:], base[3][:, :16], rtol=0, atol=1e-12)


@pytest.mark.parametrize("test", ["opposite", "single"])
def test_bar_mount_chains_agree(monkeypatch, tmp_path, test):
    """With the bar's compliant mounts the kernel holds their chains as the Python loop does.

    The chains' coordinates are held rows (target 0) of the kernel's closure system
    (``(0, q index)`` drivers, :func:`pinsusp.axle.native_sweep.drivers`), so the square
    system and the outputs are those of the Python loop: the module's tolerances.
    """
    with open(os.path.join(MODELS, "macpherson_axle.toml")) as fh:
        text = fh.read()
    text = text.replace(
        'corner = "macpherson.toml"',
        f'corner = "{os.path.abspath(os.path.join(MODELS, "macpherson.toml"))}"',
    )
    text += "mount_radial_n_per_m = 2.0e6\nmount_axial_n_per_m = 5.0e5\n"
    path = tmp_path / "bushed.toml"
    path.write_text(text)
    axle = load_axle(path)
    assert len(axle.held) == 6 and native_sweep.drivers(axle)[-1] == (0, axle.held[-1])
    a, b = _both(monkeypatch, lambda: rig.run_test(axle, test, steps=7))
    _same_poses(axle, a.poses, b.poses)
    ca, cb = rig.columns(a), rig.columns(b)
    assert list(ca) == list(cb)
    for key in cb:
        _close(ca[key], cb[key], key, FORCE_SCALE if key.endswith(("_N", "_nm")) else 0.0)
