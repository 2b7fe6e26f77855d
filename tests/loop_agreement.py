"""Two loops (C++ and Python) agree on what float thresholds decide: lift-offs, stops.

Lift-offs: a row is "off" when its tyre force is <= 0 (unilateral) or < 0 (bilateral): a float
threshold.  Two loops whose states agree to ``state_atol`` classify a row alike only when
the quantities that decide it are farther from zero than the loops' difference in them,
so an exact comparison of lift-off counts and times holds on every machine only where no
row is that close.  :func:`assert_same_lift_off` compares the rows' classifications
exactly where they are decided, and the metrics exactly when every row is decided (the
same function of the same booleans and of the same step-number times); otherwise within
what the undecided rows can change.

Stops (:func:`assert_same_stop`): a run stops at the first step whose residual, singular
value or energy balance crosses a bound; if the step before is within the loops' rounding
of the bound, one loop may stop a step later.  So the stops agree to one step, their
messages word for word with the numbers in them to the rounding of their printed digits.
"""

from __future__ import annotations

import re

import numpy as np

from pinsusp.ride.forces import ride_force_function
from pinsusp.ride.rig import new_data

__all__ = ["assert_same_lift_off", "assert_same_message", "assert_same_stop", "decided_rows"]

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_AT = re.compile(r"t = (\S+) s")
#: Numbers in a message are printed to 3 or more significant digits (``.3g``): two values
#: within rounding of each other print at most one unit of the third digit apart.
MESSAGE_RTOL = 1e-2

#: The lever from the joint coordinates and rates to the contact point's height and rate:
#: |dz_p8/dq| summed over the joints is below 2 m/rad on both suspensions (the wheel radius
#: and arm lengths are below 0.5 m); 10 keeps a margin.
LEVER = 10.0


def _off(res) -> np.ndarray:
    f = res.series["tyre_force"]
    return f <= 0.0 if res.settings["tyre"] == "unilateral" else f < 0.0


def decided_rows(res, state_atol: float) -> np.ndarray:
    """Rows whose off/on classification no state change below ``state_atol`` can flip.

    The classification is decided by the tyre deflection d (unilateral: off when d >= 0)
    and the unclipped force F = -kt d - ct d' (off when F <= 0, or F < 0 bilateral).  A
    state change of ``state_atol`` (m, rad, m/s) moves kt d and F by at most
    (kt + ct) x LEVER x state_atol, the margin a decided row's quantities exceed.
    """
    rig, tr = res.linear.rig, res.trajectory
    assert tr.rows_total == len(tr.states), "thinned rows: every row's state is needed"
    fm = rig.fm
    ct = fm.ct if res.settings["damper"] else 0.0
    margin = (fm.kt + ct) * LEVER * state_atol
    data, _ = new_data(rig)
    forces = ride_force_function(rig, data, damper=res.settings["damper"], tyre="bilateral")
    nq, nv = rig.susp.model.nq, rig.susp.model.nv
    zr, zrd = res.series["road"], res.series["road_rate"]
    kd, force = np.empty(len(zr)), np.empty(len(zr))
    for k, x in enumerate(tr.states):
        _, _, force[k] = forces(x[:nq], x[nq : nq + nv], zr[k], zrd[k])  # unclipped F
        kd[k] = fm.kt * (data.pin.oMf[fm.p8_frame].translation[2] - zr[k] - fm.p8_free_height)
    if res.settings["tyre"] != "unilateral":
        return np.abs(force) > margin
    return (kd > margin) | ((kd < -margin) & (np.abs(force) > margin))


def assert_same_lift_off(a, b, state_atol: float) -> int:
    """Assert that rides a and b (the same run, two loops) agree on their lift-offs.

    Rows decided in b (:func:`decided_rows`) are off in both or in neither; with every row
    decided the ``lift_off`` metrics are equal exactly; else the event count differs by at
    most the undecided rows, the duration by that many steps, and a first lift-off time
    differs only at an undecided row.

    Returns:
        The number of undecided rows (0 in the runs the tests choose: see their callers).
    """
    off_a, off_b = _off(a), _off(b)
    assert off_a.shape == off_b.shape
    decided = decided_rows(b, state_atol)
    diff = np.flatnonzero((off_a != off_b) & decided)
    assert diff.size == 0, f"decided rows classified differently: {diff[:10]}"
    lo_a, lo_b = a.metrics["lift_off"], b.metrics["lift_off"]
    n_close = int(np.count_nonzero(~decided))
    if n_close == 0:
        assert lo_a == lo_b  # the same function of the same booleans and step-number times
        return 0
    h = a.settings["dt"] * a.settings["every"]
    assert abs(lo_a["events"] - lo_b["events"]) <= n_close
    assert abs(lo_a["duration"] - lo_b["duration"]) <= n_close * h * (1 + 1e-9)
    if lo_a["first_time"] != lo_b["first_time"]:
        first = min(int(np.argmax(off_a)), int(np.argmax(off_b)))
        assert not decided[first], (lo_a["first_time"], lo_b["first_time"])
    return n_close


def assert_same_stop(err_a, err_b, dt: float) -> None:
    """Two loops' errors stopping the same run: the same class and words, times one step.

    The stop times (``t``, and the ``t = ... s`` of the message) agree to one step dt;
    every other number of the message to :data:`MESSAGE_RTOL` relative; the words exactly
    (the same format strings).
    """
    assert type(err_a) is type(err_b), (err_a, err_b)
    assert abs(err_a.t - err_b.t) <= dt * (1 + 1e-9), (err_a.t, err_b.t)
    assert_same_message(_AT.sub("t = _ s", str(err_a)), _AT.sub("t = _ s", str(err_b)))


def assert_same_message(text_a: str, text_b: str) -> None:
    """The same words exactly, the numbers in them to :data:`MESSAGE_RTOL` relative."""
    assert _NUMBER.split(text_a) == _NUMBER.split(text_b), (text_a, text_b)
    for x, y in zip(_NUMBER.findall(text_a), _NUMBER.findall(text_b), strict=True):
        assert abs(float(x) - float(y)) <= MESSAGE_RTOL * max(abs(float(x)), abs(float(y))), (
            text_a, text_b)  # fmt: skip
