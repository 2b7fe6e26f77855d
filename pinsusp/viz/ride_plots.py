"""Figures of the ride analyses: time histories, road PSD, Bode plots."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pinsusp.io import save_figure
from pinsusp.ride.simulate import road_psd
from pinsusp.viz.plots import plt

__all__ = ["MAX_PLOT_ROWS", "plot_rows", "write_frf_plots", "write_ride_plots"]


def write_ride_plots(res, folder: str | os.PathLike) -> list[Path]:
    """Time histories (road, body, travel, tyre load, energy) and the road PSD.

    Returns:
        The PNG paths written.
    """
    out = Path(folder)
    out.mkdir(exist_ok=True)
    rig = res.linear.rig
    full_t, full_road = res.t, res.series["road"]
    t, s = plot_rows(res.t, res.series)
    m = res.metrics
    road = res.settings["road"]
    tag = f"{rig.base.name}_ride_{road['kind']}"
    title = (
        f"{rig.base.name}, {road['kind']} road, m_s = {rig.sprung_mass:.0f} kg, rack "
        f"{rig.params.rack}, tyre {res.settings['tyre']}, ct = {rig.fm.ct:g} N s/m"
    )
    paths = []
    # one zero for every displacement: the static equilibrium on the flat road (z_b = 0
    # there; the travel's static value y0 is subtracted, so that panels 1 and 3 agree)
    eq = res.linear.equilibrium.u
    y0 = float(eq[list(rig.coordinate_names).index("travel")])
    z0 = float(eq[0]) if rig.body_index is not None else 0.0
    fig, ax = plt.subplots(4, 1, figsize=(7.5, 8.4), sharex=True)
    ax[0].plot(t, 1e3 * s["road"], color="0.4", lw=1.0, label="road z_r")
    ax[0].plot(t, 1e3 * (s["body_z"] - z0), lw=1.2, label="body z_b")
    ax[0].plot(
        t,
        1e3 * (s["body_z"] - z0 + s["travel"] - y0),
        lw=1.0,
        label="wheel (contact point)",
    )
    ax[0].set_ylabel("height from static (mm)")
    ax[0].legend(fontsize=7, loc="upper right")
    ax[1].plot(t, s["body_acceleration"], lw=1.0)
    ax[1].set_ylabel("body acc. (m/s$^2$)")
    ax[1].set_title(
        f"RMS {m['rms_body_acceleration']:.3f} m/s$^2$, Wk-weighted "
        f"{m['rms_body_acceleration_wk']:.3f} m/s$^2$",
        fontsize=8,
    )
    ax[2].plot(t, 1e3 * (s["travel"] - y0), lw=1.0)
    ax[2].set_ylabel(f"susp. travel from static\n(mm, bump +; y0 = {1e3 * y0:.1f})")
    ax[2].set_title(f"peak-to-peak {1e3 * m['suspension_travel_peak_to_peak']:.1f} mm", fontsize=8)
    ax[3].plot(t, s["tyre_force"], lw=1.0)
    ax[3].axhline(m["static_tyre_load"], color="0.5", ls="--", lw=0.8, label="static load")
    ax[3].axhline(0.0, color="k", lw=0.6)
    ax[3].set_ylabel("tyre force (N)")
    ax[3].set_title(
        f"RMS dynamic load {m['rms_dynamic_tyre_load_over_static']:.3f} x static", fontsize=8
    )
    ax[3].legend(fontsize=7, loc="upper right")
    ax[3].set_xlabel("t (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    paths.append(save_figure(fig, out / f"{tag}_time.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    e = s["energy"] - s["energy"][0]
    ax.plot(t, e, label="H - H0")
    ax.plot(t, s["road_work"], label="W_road")
    ax.plot(t, s["dissipated"], label="W_damp")
    ax.plot(t, e - s["road_work"] + s["dissipated"], label="H - H0 - W_road + W_damp")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("energy (J)")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    rel = m["energy_balance"]["relative"]
    what = "no work in or out" if rel is None else f"relative error {rel:.2g}"
    ax.set_title(f"energy balance: {what}", fontsize=9)
    fig.tight_layout()
    paths.append(save_figure(fig, out / f"{tag}_energy.png"))
    plt.close(fig)

    road_obj = res_road(res)
    psd = None
    if road_obj is not None and road_obj.kind in ("iso8608", "csv"):
        psd = road_psd(road_obj, full_t, full_road)  # every row: the PSD needs them
    if psd is not None:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        show = psd["n"] <= 4.0
        ax.loglog(psd["n"][show], psd["measured"][show], lw=1.0, label="profile (Welch)")
        if psd["target"] is not None:
            ax.loglog(
                psd["n"], psd["target"], "k--", lw=1.0, label=f"ISO 8608 class {road['road_class']}"
            )
        if road["kind"] == "iso8608":
            for edge in road["band"]:
                ax.axvline(edge, color="0.6", ls=":", lw=0.8)
        ax.set_xlabel("spatial frequency n (cycles/m)")
        ax.set_ylabel("G_d(n) (m$^3$)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{rig.base.name}: road displacement PSD", fontsize=9)
        fig.tight_layout()
        paths.append(save_figure(fig, out / f"{tag}_road_psd.png"))
        plt.close(fig)
    return paths


#: Time-history rows plotted at most (about; the envelope of every series is kept).
MAX_PLOT_ROWS = 20_000


def plot_rows(t: np.ndarray, series: dict) -> tuple[np.ndarray, dict]:
    """(t, series) thinned for plotting to about :data:`MAX_PLOT_ROWS` rows.

    The rows are split into buckets and each bucket keeps, for every series, the
    rows of its minimum and maximum (and the first and last row overall), so that
    no peak of any series is lost; short runs are returned unchanged.
    """
    n = len(t)
    if n <= MAX_PLOT_ROWS:
        return t, series
    keys = [k for k, v in series.items() if np.ndim(v) == 1 and len(v) == n]
    size = max(1, -(-n // (MAX_PLOT_ROWS // (2 * max(1, len(keys))))))
    full = n - n % size
    idx = [np.array([0, n - 1])]
    starts = np.arange(0, full, size)
    for k in keys:
        blocks = np.asarray(series[k][:full]).reshape(-1, size)
        idx.append(starts + np.argmin(blocks, axis=1))
        idx.append(starts + np.argmax(blocks, axis=1))
    rows = np.unique(np.concatenate(idx))
    return t[rows], {k: (v[rows] if k in keys else v) for k, v in series.items()}


def res_road(res):
    """The run's :class:`~pinsusp.ride.road.Road` (kept in the trajectory's formulation)."""
    return getattr(res, "road", None)


def write_frf_plots(lin, resp: dict, md: dict, folder: str | os.PathLike) -> list[Path]:
    """Bode plots (log frequency, magnitude and phase) with the undamped modes marked.

    The classic 2-DOF quarter car from the corner's own rates is drawn dashed beside the
    linearised multibody corner.
    """
    from pinsusp.ride.linear import quarter_car, quarter_car_frf

    out = Path(folder)
    out.mkdir(exist_ok=True)
    f = resp["frequency_hz"]
    rig = lin.rig
    items = [
        ("body_displacement", "body displacement (m/m)"),
        ("body_acceleration", "body acceleration (m/s$^2$ per m)"),
        ("suspension_travel", "suspension travel (m/m)"),
        ("tyre_load", "dynamic tyre load (N/m)"),
    ]
    fig, axes = plt.subplots(2, 4, figsize=(13, 5.6), sharex=True)
    qc = quarter_car_frf(quarter_car(lin), f)
    for k, (key, label) in enumerate(items):
        h = resp[key]
        axes[0, k].loglog(f, np.abs(h), lw=1.2, label="multibody corner")
        axes[1, k].semilogx(f, np.degrees(np.unwrap(np.angle(h))), lw=1.2)
        if np.any(qc[key]):
            axes[0, k].loglog(f, np.abs(qc[key]), "--", lw=1.0, color="0.35",
                              label="2-DOF quarter car")  # fmt: skip
            axes[1, k].semilogx(f, np.degrees(np.unwrap(np.angle(qc[key]))), "--", lw=1.0,
                                color="0.35")  # fmt: skip
        axes[0, k].set_title(label, fontsize=9)
        for m in md["undamped"]:
            if m["stable"] and f[0] <= m["frequency_hz"] <= f[-1]:
                for a in axes[:, k]:
                    a.axvline(m["frequency_hz"], color="r", ls=":", lw=0.9)
                axes[0, k].annotate(
                    m["name"],
                    (m["frequency_hz"], 1.0),
                    xycoords=("data", "axes fraction"),
                    fontsize=7,
                    color="r",
                    rotation=90,
                    va="top",
                    ha="right",
                )
        axes[1, k].set_xlabel("f (Hz)")
        for a in axes[:, k]:
            a.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("magnitude")
    axes[0, 0].legend(fontsize=7, loc="lower left")
    axes[1, 0].set_ylabel("phase (deg)")
    fig.suptitle(
        f"{rig.base.name}: response per unit road displacement (m_s = {rig.sprung_mass:.0f} kg, "
        f"rack {rig.params.rack}, ct = {lin.ct:.0f} N s/m)",
        fontsize=10,
    )
    fig.tight_layout()
    path = save_figure(fig, out / f"{rig.base.name}_frf.png")
    plt.close(fig)
    return [path]
