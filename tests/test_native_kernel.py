"""The C++ kernel's model/workspace split, chunked stepping and data-described force elements.

Each test builds its kernels through :func:`pinsusp.native.kernel` (so the model is the one the
formulations run) and, for extra force elements, passes them to the extension's ``Kernel``.
"""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest

import pinsusp
from pinsusp import native
from pinsusp.dynamics.configuration import PinocchioConfiguration
from pinsusp.dynamics.integrators import run
from pinsusp.model import kinematics


@pytest.fixture(autouse=True)
def _need_native(monkeypatch):
    """The compiled extension, enabled whatever PINSUSP_NATIVE says outside.

    These tests exercise the kernel itself, so they run it even in CI's
    PINSUSP_NATIVE=0 pass.  Skip without the extension; with CI=true its absence
    is a failure.
    """
    if not native.available():
        msg = f"pinsusp.native._native not built ({native.unavailable_reason()})"
        if os.environ.get("CI") == "true":
            pytest.fail(msg + " and CI=true")
        pytest.skip(msg)
    monkeypatch.delenv("PINSUSP_NATIVE", raising=False)
    assert native.enabled()


def _kernel(susp, monkeypatch, elements=None, damper=True):
    """native.kernel(susp) with the given force elements (None: the model's own)."""
    real = native._native.Kernel
    monkeypatch.setattr(native._native, "Kernel",
                        lambda *a, **kw: real(*a, **kw, elements=elements))  # fmt: skip
    kern = native.kernel(susp, damper=damper)
    monkeypatch.setattr(native._native, "Kernel", real)
    return kern


def _state(susp, data, rng):
    """A seeded configuration-space state [q, v, W] on the manifold."""
    q = kinematics.solve(susp, data, rng.uniform(-0.03, 0.03), rng.uniform(-0.04, 0.04))
    v = kinematics.actuator_jacobian(susp, data, q) @ rng.normal(scale=0.5, size=2)
    return q, v


def _frame(joint, rng):
    """A frame on `joint` at a seeded offset (rotation about a seeded axis)."""
    import pinocchio as pin

    rot = pin.exp3(rng.normal(scale=0.5, size=3))
    return (joint, rot, rng.normal(scale=0.1, size=3))


def _x0(susp, data):
    q = kinematics.solve(susp, data, 0.0, 0.0)
    return np.concatenate([q, np.zeros(len(q)), [0.0]])


def test_two_threads_on_one_kernel_equal_one_at_a_time(susp, data):
    """Two runs of one Kernel on two threads record exactly what each records alone.

    Property: the model is shared read-only and each run has its own workspace,
    so concurrent runs (the GIL is released) cannot disturb each other.
    """
    kern = native.kernel(susp, damper=True)
    x0 = _x0(susp, data)
    args = [(x0, 200, 1e-3, 10, "projection", 1e-12, 1e-12),
            (x0, 150, 2e-4, 10, "none", 1e-12, 1e-12)]  # fmt: skip
    alone = [kern.run_configuration(*a) for a in args]
    together = [None, None]

    def work(i):
        together[i] = kern.run_configuration(*args[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together, strict=True):
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]


def test_chunks_continue_the_run_exactly(susp, data):
    """60 steps equal 25 + 35 steps from the 25th state with first_step = 25 (bit for bit).

    Property: a chunk depends only on its start state and step index, so Python
    may step in chunks (progress, Ctrl-C, streaming) without changing the result.
    """
    kern = native.kernel(susp, damper=True)
    x0 = _x0(susp, data)
    whole = kern.run_configuration(x0, 60, 1e-3, 1, "projection", 1e-12, 1e-12)
    first = kern.run_configuration(x0, 25, 1e-3, 25, "projection", 1e-12, 1e-12)
    rest = kern.run_configuration(first[0][-1], 35, 1e-3, 1, "projection", 1e-12, 1e-12,
                                  first_step=25)  # fmt: skip
    np.testing.assert_array_equal(whole[0][25:], rest[0])
    assert rest[2] == 35 and whole[2] == 60


def test_explicit_default_elements_are_the_default(susp, data, monkeypatch):
    """The model's spring and tyre written as element dicts give identical accelerations.

    Property: the legacy force description is exactly these two data-described
    elements (bit for bit), so new models can list elements instead.
    """
    from pinsusp.model.forces import force_model

    fm = force_model(susp)
    p8 = susp.model.frames[susp.frames["p8"]]
    elements = [
        {"kind": "joint_spring_damper", "index": fm.slide_index, "k": fm.ks, "c": fm.cs,
         "rest": fm.spring_rest_q},
        {"kind": "vertical_tyre", "frame": (int(p8.parentJoint), np.array(p8.placement.rotation),
                                            np.array(p8.placement.translation)),
         "k": fm.kt, "c": fm.ct, "free_height": fm.tyre_offset + fm.p8y_reference},
    ]  # fmt: skip
    ref = native.kernel(susp, damper=True)
    got = _kernel(susp, monkeypatch, elements)
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, v = _state(susp, data, rng)
        a_ref, a_got = ref.acceleration(q, v), got.acceleration(q, v)
        np.testing.assert_array_equal(a_ref[0], a_got[0])
        assert a_ref[1] == a_got[1]


def _elements(susp, rng):
    """A frame spring-damper with preload, a bushing and a tyre on a tabulated road."""
    m = susp.model
    last, first = m.njoints - 1, 1
    dt = 5e-4
    ts = np.arange(0, 41) * dt
    road = 0.01 * np.sin(40.0 * ts)
    return [
        {"kind": "frame_spring_damper", "frame_a": _frame(first, rng), "frame_b": _frame(last, rng),
         "k": 3.0e4, "c": 900.0, "rest": 0.05, "preload": 120.0},
        {"kind": "bushing", "frame_a": _frame(0, rng), "frame_b": _frame(last, rng),
         "stiffness": np.array([1e5, 2e5, 5e4, 800.0, 800.0, 800.0]),
         "damping": np.array([300.0, 200.0, 100.0, 5.0, 4.0, 3.0])},
        {"kind": "vertical_tyre", "frame": _frame(last, rng), "k": 2e5, "c": 500.0,
         "free_height": -0.3, "road_dt": dt, "road_z": road,
         "road_zdot": 0.4 * np.cos(40.0 * ts)},
    ]  # fmt: skip


def test_elastic_forces_are_minus_the_potential_gradient(susp, data, monkeypatch):
    """The forces (dampers off) are -dV/dq by central differences (rtol 1e-6), each element kind.

    Property: the frame spring with preload, the bushing (anisotropic translation,
    isotropic rotation: conservative) and the tyre on a road at a sample time
    are conservative forces whose potential the kernel also reports.
    """
    rng = np.random.default_rng(21)
    elements = _elements(susp, rng)
    kern = _kernel(susp, monkeypatch, elements)
    t = 7 * 5e-4
    for _ in range(2):
        q, v = _state(susp, data, rng)
        tau, power = kern.forces(q, v, t=t, dampers=False)
        assert power == 0.0
        h = 1e-6
        grad = np.array([(kern.potential(q + h * e, t) - kern.potential(q - h * e, t)) / (2 * h)
                         for e in np.eye(len(q))])  # fmt: skip
        np.testing.assert_allclose(tau, -grad, rtol=1e-6, atol=1e-6 * np.max(np.abs(tau)))


def test_damper_power_is_the_work_rate_of_the_damping_forces(susp, data, monkeypatch):
    """P = -(tau_with_dampers - tau_without) . v > 0 (rtol 1e-12) on a road at rest.

    Property: the reported dissipation is the power of exactly the damping part of
    the generalized force, for every element kind (the tyre damps z' - r', so r' = 0
    here, also between samples, where the road is the Hermite interpolant of (r, r'):
    with a moving road the ground also does work).
    """
    elements = _elements(susp, np.random.default_rng(8))
    elements[2]["road_zdot"] = np.zeros_like(elements[2]["road_zdot"])
    elements[2]["road_z"] = np.full_like(elements[2]["road_z"], 0.01)  # at rest between samples
    kern = _kernel(susp, monkeypatch, elements)
    rng = np.random.default_rng(9)
    for t in (0.0, 3 * 5e-4, 1.3e-3):
        q, v = _state(susp, data, rng)
        tau_d, power = kern.forces(q, v, t=t, dampers=True)
        tau_k, _ = kern.forces(q, v, t=t, dampers=False)
        np.testing.assert_allclose(power, -(tau_d - tau_k) @ v, rtol=1e-12)
        assert power > 0.0


def test_road_offset_equals_raised_free_height(susp, data, monkeypatch):
    """A tyre on a constant road r0 gives the forces of a flat-road tyre with rest + r0 (1e-12).

    Property: the road enters the tyre only as the moving ground height, and a
    sample-time lookup returns the tabulated value.
    """
    rng = np.random.default_rng(2)
    frame = _frame(susp.model.njoints - 1, rng)
    base = {"kind": "vertical_tyre", "frame": frame, "k": 2e5, "c": 500.0, "free_height": -0.3}
    road = dict(base, road_dt=1e-3, road_z=np.full(11, 0.02), road_zdot=np.zeros(11))
    raised = dict(base, free_height=-0.28)
    k_road = _kernel(susp, monkeypatch, [road])
    k_raised = _kernel(susp, monkeypatch, [raised])
    q, v = _state(susp, data, rng)
    for t in (0.0, 4e-3, 4.5e-3, 1.0):
        np.testing.assert_allclose(k_road.forces(q, v, t=t)[0], k_raised.forces(q, v)[0],
                                   rtol=1e-12, atol=1e-9)  # fmt: skip


def test_road_makes_the_run_time_dependent(mps, monkeypatch):
    """A bump in the road table moves the wheel; a flat table reproduces the flat run exactly.

    Property: the configuration-space RK4 passes each stage's time to the force
    elements (table sampled at h/2), and a zero road changes nothing.
    """
    from pinsusp.model.forces import force_model

    fm = force_model(mps)
    p8 = mps.model.frames[mps.frames["p8"]]
    frame = (int(p8.parentJoint), np.array(p8.placement.rotation),
             np.array(p8.placement.translation))  # fmt: skip
    n, h = 100, 1e-3
    ts = np.arange(2 * n + 1) * (h / 2)

    def elements(road):
        return [
            {"kind": "joint_spring_damper", "index": fm.slide_index, "k": fm.ks, "c": fm.cs,
             "rest": fm.spring_rest_q},
            {"kind": "vertical_tyre", "frame": frame, "k": fm.kt, "c": fm.ct,
             "free_height": fm.tyre_offset + fm.p8y_reference, "road_dt": h / 2,
             "road_z": road, "road_zdot": np.gradient(road, h / 2)},
        ]  # fmt: skip

    form = PinocchioConfiguration(mps, damper=True)
    x0 = run(form, duration=h, dt=h).states[0]
    ref = native.kernel(mps, damper=True).run_configuration(x0, n, h, 10, "projection",
                                                             1e-12, 1e-12)  # fmt: skip
    flat = _kernel(mps, monkeypatch, elements(np.zeros_like(ts)))
    bump = _kernel(mps, monkeypatch, elements(0.02 * np.clip(ts / 0.05, 0, 1)))
    got_flat = flat.run_configuration(x0, n, h, 10, "projection", 1e-12, 1e-12)
    got_bump = bump.run_configuration(x0, n, h, 10, "projection", 1e-12, 1e-12)
    np.testing.assert_array_equal(got_flat[0], ref[0])
    assert got_bump[3] == native._native.OK
    assert np.max(np.abs(got_bump[0] - ref[0])) > 1e-4


@pytest.mark.parametrize("space", ["actuator", "partitioned"])
def test_layout_names_the_fields_of_the_python_state(mps, space):
    """kern.layout(space) slices a Python-built state into its named fields.

    Property: the state layout is defined once (kernel.hpp) and agrees with the
    states the Python formulations build: the anchor q satisfies the chart at the
    head's (s, y), theta/thetad repeat the head, J_qtheta is the actuator
    Jacobian at q (row-major, atol 1e-9), and the partitioned pair is two joint indices.
    """
    from pinsusp.dynamics.actuator import PinocchioActuator
    from pinsusp.dynamics.partition import PinocchioPartitioned

    make = PinocchioActuator if space == "actuator" else PinocchioPartitioned
    x = run(make(mps), duration=2e-3, dt=1e-3).states[-1]
    kern = native.kernel(mps, damper=False)
    lay = kern.layout(space)
    assert max(b for _, b in lay.values()) == len(x) == kern.actuator_size(space == "partitioned")

    def field(name):
        a, b = lay[name]
        return x[a:b]

    q = field("q")
    np.testing.assert_array_equal(field("theta"), field("head")[:2])
    np.testing.assert_array_equal(field("thetad"), field("head")[2:4])
    jac = kinematics.actuator_jacobian(mps, pinsusp.create_data(mps), q)
    if space == "actuator":
        np.testing.assert_allclose(field("J_qtheta").reshape(len(q), 2), jac, atol=1e-9)
    else:
        i, j = (int(k) for k in field("pair")[:2])
        assert 0 <= i < j < len(q)
        np.testing.assert_array_equal(field("head")[:2], q[[i, j]])


@pytest.mark.parametrize(("switch_ratio", "n_steps"), [(0.0, 120), (0.9, 200)])
def test_actuator_chunks_continue_the_run_exactly(mps, switch_ratio, n_steps):
    """Actuator-space runs in two chunks equal one run (bit for bit), partitioned or not.

    Property: the recorded state carries the whole anchor (layout of kernel.hpp), so
    a run restarted from it with first_step continues exactly, including a change
    of coordinate pair in the partitioned space (switch ratio 0.9, over 0.12 s).
    """
    from pinsusp.dynamics.actuator import PinocchioActuator
    from pinsusp.dynamics.partition import PinocchioPartitioned

    form = PinocchioPartitioned(mps, switch_ratio=0.9) if switch_ratio else PinocchioActuator(mps)
    x0 = run(form, duration=1e-3, dt=1e-3).states[0]
    kern = native.kernel(mps, damper=False)
    args = (1e-3, 1, form.tol, form.min_singular_value, switch_ratio)
    whole = kern.run_actuator(x0, n_steps, *args)
    first = kern.run_actuator(x0, 50, *args)
    rest = kern.run_actuator(first[0][-1], n_steps - 50, *args, first_step=50)
    assert whole[3] == first[3] == rest[3] == native._native.OK
    np.testing.assert_array_equal(whole[0][50:], rest[0])
    if switch_ratio:
        assert len({tuple(x[-3:-1]) for x in rest[0]}) == 2


def test_configuration_space_takes_any_mobility(mps):
    """With one cut removed (mobility 5) RK4 conserves energy to its order; no actuator space.

    Property: the kernel is not tied to the 2-DOF linkage: its configuration-space
    run of the 5-DOF system (no dampers, no stabilisation) has an energy error over
    0.2 s that falls by more than 2^3.5 when h halves (2e-3 -> 1e-3 -> 5e-4 s), while
    the actuator-space run, which needs nv = nc + 2, refuses with a ValueError.
    """
    import dataclasses

    loose = dataclasses.replace(mps, constraint_list=list(mps.constraint_list)[:-1])
    kern = native.kernel(loose, damper=False)
    assert not kern.two_dof
    n = kern.nv
    q0 = kinematics.solve(mps, pinsusp.create_data(mps), 0.01, 0.02)
    x0 = np.concatenate([q0, np.zeros(n), [0.0]])

    def energy_error(h):
        steps = round(0.2 / h)
        states, _, done, code, _, _ = kern.run_configuration(x0, steps, h, steps, "none",
                                                             1e-12, 1e-12)  # fmt: skip
        assert code == native._native.OK and done == steps
        xs = np.vstack([x0, states[-1]])
        energy = kern.records(xs[:, :n], xs[:, n : 2 * n], 1)[:, 2]
        return abs(energy[1] - energy[0])

    errors = [energy_error(h) for h in (2e-3, 1e-3, 5e-4)]
    assert errors[0] / errors[1] > 2**3.5 and errors[1] / errors[2] > 2**3.5, errors
    with pytest.raises(ValueError, match="2-DOF"):
        kern.run_actuator(np.zeros(kern.actuator_size()), 1, 1e-3, 1, 1e-12, 5e-3)
