"""The roll centre's migration in the front view (y-z plane), from an axle test's columns.

Drawn from a test's columns (docs/axle.md): the contact points
``<side>_contact_y_m`` / ``_z_m`` and the kinematic roll centre ``roll_centre_y_m``
/ ``_z_m`` (needed), and where the test has them the instant centres
``<side>_instant_centre_y_m`` / ``_z_m``, the wheel centres and the force-based
roll centre ``force_roll_centre_y_m`` / ``_z_m`` (a grey path). The roll centre's
path over the whole test is a black line; at a few poses (first, middle, last) each
side's line from its contact point through its instant centre (solid) and on to the
roll centre (dashed: the construction's two lines meet there), the contact points
(circles) and the instant centres (crosses; one at infinity is not drawn, its line
still is, through the roll centre), and the wheel's plane from the contact point to
the wheel centre (a wide pale line). Axes: lateral position from the centreline (mm,
ISO + left, so the view is from ahead, looking rearward: the vehicle's left on the
right) and height above the design ground (mm, the contact points' mean height at
the reference pose, + up), equal scales; far instant centres are clipped.
"""

from __future__ import annotations

import numpy as np

from pinsusp.viz.axle_columns import (
    SIDES,
    abscissa,
    display_unit,
    reference_index,
    test_text,
    values,
)

__all__ = ["NEEDED", "OPTIONAL", "draw_front_view", "front_view_data", "has_front_view"]

#: The columns the front view needs.
NEEDED = tuple(
    [f"{s}_contact_{a}_m" for s in SIDES for a in "yz"] + ["roll_centre_y_m", "roll_centre_z_m"]
)
#: The columns it draws when the test has them.
OPTIONAL = tuple(
    [f"{s}_{p}_{a}_m" for s in SIDES for p in ("instant_centre", "wheel_centre") for a in "yz"]
    + ["force_roll_centre_y_m", "force_roll_centre_z_m"]
)

_SHORT = {"y_left_m": "y_L", "y_right_m": "y_R", "s_m": "s", "s_rad": "s", "roll_angle_rad": "φ"}


def has_front_view(payload: dict) -> bool:
    """Whether the test's columns hold what the front view needs (:data:`NEEDED`)."""
    cols = payload.get("columns", {})
    return all(k in cols for k in NEEDED) and "centreline_y_m" in payload


def front_view_data(payload: dict) -> dict[str, np.ndarray]:
    """The front view's points in its axes (mm): ``<column>`` -> values; also the ground z0.

    y from the centreline, z above the design ground (module docstring); NaN: at
    infinity.
    """
    cols = payload["columns"]
    c = float(payload["centreline_y_m"])
    x = values(cols[abscissa(payload)])
    ref = reference_index(x)
    z0 = 0.5 * sum(float(cols[f"{s}_contact_z_m"][ref]) for s in SIDES)
    out = {"ground_z_m": np.array([z0])}
    for name in (n for n in NEEDED + OPTIONAL if n in cols):
        v = values(cols[name])
        out[name] = 1e3 * (v - (c if name.endswith("_y_m") else z0))
    return out


def _poses(n: int, count: int = 3) -> list[int]:
    return [int(i) for i in np.unique(np.linspace(0, n - 1, min(count, n)).round())]


def _limits(d: dict) -> tuple[tuple[float, float], tuple[float, float]]:
    """Both contact points with room, and the roll centre's path (mm)."""
    cy = np.concatenate([d[f"{s}_contact_y_m"] for s in SIDES])
    rz = d["roll_centre_z_m"]
    rz = rz[np.isfinite(rz)] if np.any(np.isfinite(rz)) else np.zeros(1)
    half = float(np.nanmax(np.abs(cy)))
    low, high = min(-0.3 * half, float(rz.min())), max(0.6 * half, float(rz.max()))
    return (-1.25 * half, 1.25 * half), (low - 0.1 * half, high + 0.1 * half)


def draw_front_view(ax, payload: dict, *, poses: int = 3, title: bool = True) -> None:
    """Draw the roll-centre migration on ``ax`` (module docstring)."""
    d = front_view_data(payload)
    cols = payload["columns"]
    xname = abscissa(payload)
    _, xs, xu = display_unit(xname)
    x = values(cols[xname]) * xs
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.axvline(0.0, color="0.7", lw=0.6, ls=":")
    ax.plot(d["roll_centre_y_m"], d["roll_centre_z_m"], color="k", lw=1.6, marker=".", ms=3,
            label="kinematic roll centre", gid="roll_centre_path")  # fmt: skip
    if "force_roll_centre_y_m" in d:
        ax.plot(d["force_roll_centre_y_m"], d["force_roll_centre_z_m"], color="0.45", lw=1.2,
                marker="s", ms=2.5, label="force-based roll centre")  # fmt: skip
    rc = np.array([d["roll_centre_y_m"], d["roll_centre_z_m"]])
    for n, k in enumerate(_poses(len(x))):
        colour = f"C{n}"
        for side in SIDES:
            cp = np.array([d[f"{side}_contact_y_m"][k], d[f"{side}_contact_z_m"][k]])
            ic = np.array([d.get(f"{side}_instant_centre_{a}_m", [np.nan] * (k + 1))[k]
                           for a in "yz"])  # fmt: skip
            ax.plot(*cp, "o", color=colour, ms=4)
            if f"{side}_wheel_centre_y_m" in d:  # the wheel's plane: contact to wheel centre
                wc = [d[f"{side}_wheel_centre_{a}_m"][k] for a in "yz"]
                ax.plot([cp[0], wc[0]], [cp[1], wc[1]], color=colour, lw=2.5, alpha=0.35)
            if np.all(np.isfinite(ic)):
                ax.plot([cp[0], ic[0]], [cp[1], ic[1]], color=colour, lw=0.9)
                ax.plot(*ic, "x", color=colour, ms=5)
            if np.all(np.isfinite(rc[:, k])):
                ax.plot([cp[0], rc[0, k]], [cp[1], rc[1, k]], color=colour, lw=0.9, ls="--")
        ax.plot([], [], color=colour, label=f"{_SHORT.get(xname, xname)} = {x[k]:.4g} {xu}")
    (xlo, xhi), (ylo, yhi) = _limits(d)
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("y from the centreline (mm, ISO + left; seen from ahead)", fontsize=7)
    ax.set_ylabel("z above the design ground (mm, + up)", fontsize=7)
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=6, loc="upper right")
    if title:
        ax.set_title(
            f"{payload.get('axle', 'axle')}: roll-centre migration, front view, "
            f"{test_text(payload)}\n"
            "o contact point, x instant centre; lines: contact point to instant centre "
            "(solid) and to the roll centre (dashed)",
            fontsize=7,
        )
