"""The double wishbone with a rocker: pushrod and pullrod (the rod on the upper arm).

``pushrod_rocker`` (models/pushrod_rocker.toml) and ``pullrod_rocker``
(models/pullrod_rocker.toml).

Independent check: a small point-constraint solve written here (numpy + scipy, the file's
raw numbers, no pinsusp): the lower and upper arms turn about their hinge lines (one
angle each), the rocker about the line through its two pivots (one angle), the upright
is a free body (six unknowns) joined to the arms by its ball joints (3 + 3 rows), the tie
rod and the push- or pullrod are distance rows (a link with a universal joint at one end
and a ball at the other keeps its length; its spin moves no point that matters), and the
contact point's height fixes the travel: 9 unknowns, 9 rows.  The coil-over's length is
|spring_lower (on the rocker) - spring_top| - dead_length.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import pinsusp
from pinsusp.analysis.equilibrium import static_equilibrium
from pinsusp.analysis.kc import run_kc
from pinsusp.corner.topologies import topology

MODELS = Path(__file__).resolve().parents[1] / "models"
FILE = MODELS / "pushrod_rocker.toml"
#: (file, the rod's name, the arm that carries its outer end) of each rocker corner.
ROCKERS = {
    "pushrod": (FILE, "pushrod", "lower"),
    "pullrod": (MODELS / "pullrod_rocker.toml", "pullrod", "upper"),
}
#: The poses checked (m of contact-point travel from the design pose).
POSES = (-0.03, -0.015, 0.0, 0.015, 0.03)


class _Reference:
    """The point-constraint solve of the file (see the module docstring)."""

    def __init__(self, path: Path, rod: str = "pushrod", arm: str = "lower") -> None:
        self.rod_name, self.arm = rod, arm
        doc = tomllib.loads(path.read_text("utf-8"))
        self.hp = {k: np.array(v, dtype=float) for k, v in doc["hardpoints"].items()}
        self.axes = {
            k: np.array(v, dtype=float) / np.linalg.norm(v) for k, v in doc["axes"].items()
        }
        w = doc["wheel"]
        self.radius = float(w["radius"])
        self.contact = np.array(w["contact_point"], dtype=float)
        self.centre = self.contact + np.array([0.0, 0.0, self.radius])  # camber = toe = 0
        self.dead = float(doc["spring"]["dead_length"])
        hp = self.hp
        self.rocker_axis = hp["rocker_pivot_rear"] - hp["rocker_pivot"]
        self.rocker_axis /= np.linalg.norm(self.rocker_axis)
        self.tie = np.linalg.norm(hp["tie_rod_outer"] - hp["tie_rod_inner"])
        self.rod = np.linalg.norm(hp[f"{rod}_outer"] - hp[f"{rod}_inner"])
        self.x = np.zeros(9)

    @staticmethod
    def _turn(p, pivot, axis, angle):
        return pivot + Rotation.from_rotvec(angle * axis).apply(p - pivot)

    def _poses(self, x):
        hp = self.hp
        lower = lambda p: self._turn(p, hp["lower_arm_pivot"], self.axes["lower_arm_hinge"], x[0])  # noqa: E731
        upper = lambda p: self._turn(p, hp["upper_arm_pivot"], self.axes["upper_arm_hinge"], x[1])  # noqa: E731
        rocker = lambda p: self._turn(p, hp["rocker_pivot"], self.rocker_axis, x[2])  # noqa: E731
        rot = Rotation.from_rotvec(x[3:6])
        base = hp["lower_ball_joint"]
        upright = lambda p: base + rot.apply(p - base) + x[6:9]  # noqa: E731
        return lower, upper, rocker, upright, rot

    def residual(self, x, y, s):
        hp = self.hp
        lower, upper, rocker, upright, _ = self._poses(x)
        arm, rod = (lower if self.arm == "lower" else upper), self.rod_name
        inner = hp["tie_rod_inner"] + s * self.axes["rack"]
        return np.concatenate([
            upright(hp["lower_ball_joint"]) - lower(hp["lower_ball_joint"]),
            upright(hp["upper_ball_joint"]) - upper(hp["upper_ball_joint"]),
            [np.linalg.norm(upright(hp["tie_rod_outer"]) - inner) - self.tie,
             np.linalg.norm(arm(hp[f"{rod}_outer"]) - rocker(hp[f"{rod}_inner"])) - self.rod,
             upright(self.contact)[2] - self.contact[2] - y],
        ])  # fmt: skip

    def solve(self, y: float, s: float = 0.0) -> dict:
        """Camber, toe, wheel centre, rocker angle and spring length at travel y, rack s."""
        sol = least_squares(self.residual, self.x, args=(y, s), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        assert np.max(np.abs(sol.fun)) < 1e-12
        self.x = sol.x
        _, _, rocker, upright, rot = self._poses(sol.x)
        a = rot.apply([0.0, 1.0, 0.0])  # the spin axis (camber = toe = 0 at the design pose)
        spring = np.linalg.norm(rocker(self.hp["spring_lower"]) - self.hp["spring_top"])
        return {
            "camber": math.asin(-a[2]),
            "toe": math.atan2(a[0], a[1]),
            "wheel_centre": upright(self.centre) - self.hp["lower_arm_pivot"],
            "rocker": float(sol.x[2]),
            "spring_length": spring - self.dead,
        }


@pytest.fixture(scope="module", params=sorted(ROCKERS))
def rocker_kind(request):
    """``"pushrod"`` or ``"pullrod"``: which rocker corner the module-scoped fixtures hold."""
    return request.param


@pytest.fixture(scope="module")
def susp(rocker_kind):
    """The example corner."""
    return pinsusp.load(str(ROCKERS[rocker_kind][0]))


@pytest.fixture(scope="module")
def reference(rocker_kind):
    """Its point solve."""
    return _Reference(*ROCKERS[rocker_kind])


@pytest.fixture(scope="module")
def sweep(susp):
    """The K&C travel sweep from the design pose over the checked poses."""
    return run_kc(susp, travel=(POSES[0], POSES[-1]), rack=(-0.02, 0.02), steps=len(POSES),
                  start="design")  # fmt: skip


def test_the_pullrod_is_the_pushrod_description_with_the_rod_on_the_upper_arm():
    """The pullrod description is the pushrod's with the rod ``pullrod`` on the upper arm (data)."""
    topo, push = topology("pullrod_rocker"), topology("pushrod_rocker")
    assert topo.owner("pullrod_outer") == "upper_arm" and push.owner("pushrod_outer") == "lower_arm"
    assert "pullrod" in topo.body_names and "pushrod" not in topo.body_names
    assert len(topo.joints) == len(push.joints) and len(topo.parts) == len(push.parts)


def test_mobility(susp):
    """Nv 14, four ball cuts (12 rows): mobility 2 (rack travel, wheel travel)."""
    assert susp.model.nv == 14 and susp.n_constraints == 12 and susp.driven == 2


def test_kinematics_equal_the_point_solve(susp, sweep, reference):
    """Camber, toe, wheel centre, rocker angle and spring length equal the point solve.

    Both are closure solves to ~1e-12 m residuals on O(1) lever arms, so the poses agree
    to ~1e-12 (the multi-link's measured 7e-13 rad); 1e-9 as issue 20 asks.
    """
    cols = sweep.travel.columns
    iq = susp.joint_q["rocker_theta"]
    for k, y in enumerate(cols["y"]):
        ref = reference.solve(float(y))
        assert abs(cols["camber"][k] - ref["camber"]) < 1e-9
        assert abs(cols["toe"][k] - ref["toe"]) < 1e-9
        w = np.array([cols[f"wheel_centre_{a}"][k] for a in "xyz"])
        assert np.max(np.abs(w - ref["wheel_centre"])) < 1e-9
        assert abs(cols["spring_length"][k] - ref["spring_length"]) < 1e-9
        assert abs(sweep.travel.q[k, iq] - ref["rocker"]) < 1e-9
    # the sweep moved the rocker (a check that can fail): > 10 deg over 60 mm
    assert abs(sweep.travel.q[-1, iq] - sweep.travel.q[0, iq]) > math.radians(10.0)
    # bump shortens the coil-over, pushed or pulled (the rocker turns the compressing way)
    assert cols["spring_length"][-1] < cols["spring_length"][0] - 0.02


def test_rack_pose_equals_the_point_solve(susp, reference):
    """At rack travel 20 mm (design travel) the steer equals the point solve's to 1e-9 rad."""
    res = run_kc(susp, travel=(-0.01, 0.01), rack=(0.0, 0.02), steps=3, start="design")
    ref = reference.solve(float(res.rack.columns["y"][-1]), 0.02)
    assert abs(res.rack.columns["toe"][-1] - ref["toe"]) < 1e-9
    assert abs(res.rack.columns["toe"][-1]) > math.radians(5.0)


def test_motion_ratios_through_the_rocker(sweep, reference):
    """The K&C motion ratio -dL/dy equals the central difference of the point solve's L(y).

    h = 0.1 mm: truncation L''' h^2 / 6 plus the solve's 1e-12 m / h ~ 1e-8 (measured
    4e-8 at the design pose, 1.5e-7 at +30 mm); 1e-6.  The two stages (wheel travel ->
    rocker angle -> spring length) multiply to it: (dphi/dy)(dL/dphi) = dL/dy, to 1e-6.
    """
    h = 1e-4
    for k in (0, 2, 4):
        y0 = float(sweep.travel.columns["y"][k])
        lo, hi = reference.solve(y0 - h), reference.solve(y0 + h)
        mr = -(hi["spring_length"] - lo["spring_length"]) / (2 * h)
        assert abs(sweep.travel.columns["motion_ratio"][k] - mr) < 1e-6
        dphi = (hi["rocker"] - lo["rocker"]) / (2 * h)
        dl_dphi = (hi["spring_length"] - lo["spring_length"]) / (hi["rocker"] - lo["rocker"])
        assert abs(-dphi * dl_dphi - mr) < 1e-6
        assert 0.3 < mr < 1.5  # a plausible installation ratio


def test_equilibrium_residual(susp):
    """The static equilibrium balances: |f(y)| below 1e-6 N, accelerations at v = 0 below 1e-6."""
    eq = static_equilibrium(susp)
    assert eq.residual_force < 1e-6 and eq.max_acceleration < 1e-6
    assert 500.0 < eq.tyre_force < 900.0 and eq.spring_force > 0.0  # a FS corner's load


def test_free_fall_energy_and_order(free_fall_order):
    """The undamped free fall (RK4, 0.5 s) conserves energy and converges at order 4.

    At h = 2, 1, 0.5 ms: the loops close to 1e-11 m (the projection leaves ~1e-12 m:
    measured 5.2e-13 at 2 ms); the 0.5 ms run's energy error stays below 1e-6 of the
    kinetic scale (measured 3.2e-7; 9.8e-6 at 1 ms: RK4's error falls 16x per halving);
    the final travel's differences shrink by 12..20 per halving (2^4 = 16; measured 14.8).
    """
    free_fall_order(FILE, ("0.002", "0.001", "0.0005"), residual=1e-11, energy=1e-6)


def test_free_fall_agrees_with_the_mujoco_export():
    """The MJCF export's free fall converges to pinsusp's as its connects stiffen.

    As tests/test_multi_link.py's: over 0.5 s (rack free), max |y_mj - y| and max |s_mj - s|
    fall by at least 2x per setting (measured y 0.063, 0.0080, 2.2e-5, 1.9e-6 m) and end
    below 1e-5 m; the connect violation falls alike (measured 0.020 m to 2.3e-7 m).
    """
    pytest.importorskip("mujoco")
    from pinsusp.export import crosscheck

    rows = crosscheck.free_fall_agreement(pinsusp.load(str(FILE)), duration=0.5, damper=False)
    for key in ("max_dy", "max_ds", "max_violation"):
        values = [r[key] for r in rows]
        assert all(b < a / 2 for a, b in itertools.pairwise(values)), (key, values)
    assert rows[-1]["max_dy"] < 1e-5 and rows[-1]["max_ds"] < 1e-5


def test_spring_and_damper_on_their_own_line(tmp_path):
    """The coil-over's spring and damper on their own line, chassis to rocker, are the same.

    ``[spring]`` with ``top = spring_top``, ``bottom = spring_lower`` and ``parts =
    ["chassis", "rocker"]`` (:mod:`pinsusp.corner.line_elements`) acts on the same length
    as the slide: the equilibrium (secant |f| <= 1e-6 N over ~1.4e5 N/m: 1e-11 m) to
    1e-9 m and the K&C motion ratio and wheel rate (same poses; rounding) to 1e-9 and
    1e-7 relative.
    """
    text = FILE.read_text("utf-8")
    marker = "dead_length = 0.12  # m: the coil-over's length that carries no spring\n"
    assert marker in text
    extra = ('top = [-0.03, -0.15, 0.214]\nbottom = [-0.03, 0.02, 0.32]\n'
             'parts = ["chassis", "rocker"]\n')  # fmt: skip
    line = tmp_path / "line.toml"
    line.write_text(text.replace(marker, marker + extra), "utf-8")
    a, b = pinsusp.load(str(FILE)), pinsusp.load(str(line))
    ea, eb = static_equilibrium(a), static_equilibrium(b)
    assert abs(ea.travel - eb.travel) < 1e-9 and abs(ea.spring_force - eb.spring_force) < 1e-3
    ra, rb = (run_kc(s, travel=(-0.02, 0.02), rack=(-0.01, 0.01), steps=5) for s in (a, b))
    ca, cb = ra.travel.columns, rb.travel.columns
    assert np.max(np.abs(ca["motion_ratio"] - cb["motion_ratio"])) < 1e-9
    assert np.max(np.abs(ca["wheel_rate"] - cb["wheel_rate"])) < 1e-7 * np.max(ca["wheel_rate"])
