"""Road profiles under the tyre: height z_r(t) (m) and its rate z_r'(t) (m/s).

Every profile is a function of time (a post rig); profiles given along the
road (bump, ISO 8608, CSV in distance) are crossed at a constant speed V.

- ``step``: height h reached from 0 over a rise time with the quintic
  smoothstep (C2), starting at t0;
- ``bump``: 1 - cos bump of height h and length L crossed at speed V, starting at t0;
- ``sine``: A sin(2 pi f t);
- ``chirp``: A sin(phi(t)), linear sweep f0 -> f1 over T (phi' = 2 pi f(t)), then f1;
- ``iso8608``: class A-H (k = 0..7) by harmonic superposition:
  G_d(n) = G_d(n0) (n/n0)^-2, n0 = 0.1 cycles/m, G_d(n0) = 16 4^k 1e-6 m^3, over
  0.011-2.83 cycles/m; spatial frequencies n_i = i dn (dn = 1 / road length, so the
  profile does not repeat within the run; at most :data:`MAX_HARMONICS`, so that a
  road longer than about 2.9 km repeats), amplitudes sqrt(2 G_d(n_i) dn), phases
  uniform from ``numpy.random.default_rng(seed)``: the single-sided PSD of the
  profile is G_d, its variance sum G_d(n_i) dn;
- ``csv``: a file of (t, z) or (x, z) rows (x with a speed), linearly interpolated
  (z_r' is the slope of the segment), held at the end values outside.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pinsusp.errors import InputError
from pinsusp.io import read_input
from pinsusp.limits import ROAD_MAX_HEIGHT, ROAD_MAX_SPEED, ROAD_MIN_STEPS

__all__ = [
    "ISO_BAND",
    "ISO_CLASSES",
    "MAX_HARMONICS",
    "ROAD_KINDS",
    "Road",
    "check_road_resolved",
    "csv_rows",
    "harmonic_profile",
    "iso8608_psd",
    "iso_harmonics",
    "linear_table",
    "make_road",
    "need_seed",
]

ROAD_KINDS = ("flat", "step", "bump", "sine", "chirp", "iso8608", "csv")
ISO_CLASSES = "ABCDEFGH"
ISO_N0 = 0.1  # cycles/m
ISO_BAND = (0.011, 2.83)  # cycles/m
#: The most harmonics of an ISO 8608 road (dn >= band / this: a road longer than
#: 1 / dn, about 2.9 km, repeats).
MAX_HARMONICS = 8192
#: Rows of the ISO road's table of e^{i w j step} on a uniform grid (x harmonics: at most
#: 32 MB) and the entries (harmonics x block starts) of one batch of coefficients.
ROAD_ROWS = 256
ROAD_BATCH_ENTRIES = 2**20
#: The longest period (samples) of an ISO road on a uniform grid summed by FFT.
MAX_FFT = 2**24
#: Terms (samples x harmonics) above which an ISO road whose grid is not a whole period is
#: summed by the chirp z-transform (below, the blocks of a matrix product are as quick).
CHIRP_MIN_TERMS = 10**8


def iso8608_psd(
    road_class: str | None, n: np.ndarray, *, gd0: float | None = None, waviness: float = 2.0
) -> np.ndarray:
    """ISO 8608 single-sided displacement PSD G_d(n) = G_d(n0) (n / n0)^-w (m^3).

    Args:
        road_class: class letter A-H (G_d(n0) = 16 x 4^k x 1e-6 m^3, k = 0..7), or None
            with ``gd0``.
        n: spatial frequencies (cycles/m).
        gd0: G_d(n0) (m^3), instead of the class's.
        waviness: w (ISO 8608's classes: 2).
    """
    g0 = 16.0 * 4.0 ** _iso_index(road_class) * 1e-6 if gd0 is None else float(gd0)
    return g0 * (np.asarray(n, dtype=float) / ISO_N0) ** -float(waviness)


def _iso_index(road_class: str) -> int:
    c = str(road_class).upper()
    if len(c) != 1 or c not in ISO_CLASSES:
        raise InputError(f"unknown ISO 8608 road class {road_class!r}; valid: A-H")
    return ISO_CLASSES.index(c)


#: The command line's option of each road parameter (named in the messages).
_OPTION = {
    "step height": "--height",
    "bump height": "--height",
    "bump length": "--length",
    "speed": "--speed",
    "amplitude": "--amplitude",
    "frequency": "--frequency",
    "f0": "--f0",
    "f1": "--f1",
    "sweep time": "--sweep-time",
    "rise time": "--rise-time",
    "t0": "--t0",
    "duration": "--duration",
}


def _named(name: str) -> str:
    """``bump length (--length)``: a parameter and its command-line option."""
    return f"{name} ({_OPTION[name]})" if name in _OPTION else name


def _need_number(kind: str, name: str, val) -> float:
    if val is None:
        if name in _OPTION:
            raise InputError(f"{_OPTION[name]} is required for --road {kind} (the {name})")
        raise InputError(f"the {kind} road needs its {name}")
    if isinstance(val, bool) or not isinstance(val, (int, float, np.integer, np.floating)):
        raise InputError(f"{_named(name)} must be a number, got {val!r}")
    return float(val)


def _need_positive(kind: str, name: str, val) -> float:
    val = _need_number(kind, name, val)
    if not (math.isfinite(val) and val > 0):
        raise InputError(f"{_named(name)} must be a positive finite number, got {val!r}")
    return val


def _need_finite(kind: str, name: str, val) -> float:
    val = _need_number(kind, name, val)
    if not math.isfinite(val):
        raise InputError(f"{_named(name)} must be a finite number, got {val!r}")
    return val


def _need_height(kind: str, name: str, val) -> float:
    """A road height or amplitude (m), at most :data:`~pinsusp.limits.ROAD_MAX_HEIGHT` in size."""
    val = _need_finite(kind, name, val)
    if abs(val) > ROAD_MAX_HEIGHT:
        raise InputError(
            f"{_named(name)} must be at most {ROAD_MAX_HEIGHT:g} m in size (a kerb is 0.15 m), "
            f"got {val!r}"
        )
    return val


def _need_speed(kind: str, val) -> float:
    """A crossing speed (m/s), positive and at most :data:`~pinsusp.limits.ROAD_MAX_SPEED`."""
    val = _need_positive(kind, "speed", val)
    if val > ROAD_MAX_SPEED:
        raise InputError(
            f"speed (--speed) must be at most {ROAD_MAX_SPEED:g} m/s "
            f"({ROAD_MAX_SPEED * 3.6:.0f} km/h), got {val!r}"
        )
    return val


def check_road_resolved(road: Road, dt: float) -> None:
    """Refuse a road whose shortest feature spans fewer than ROAD_MIN_STEPS steps of ``dt``.

    The features: a bump's passage (length / speed), a step's rise time, a sine's period
    and a chirp's shortest period; an ISO 8608, csv or flat road has none (its table is
    sampled at the step).

    Raises:
        InputError: one line naming the feature, its duration and the step.
    """
    p = road.params
    feature = {
        "bump": lambda: ("passage (--length / --speed)", p["length"] / road.speed),
        "step": lambda: ("rise time (--rise-time)", p["rise_time"]),
        "sine": lambda: ("period (1 / --frequency)", 1.0 / p["frequency"]),
        "chirp": lambda: ("shortest period (1 / max(--f0, --f1))", 1.0 / max(p["f0"], p["f1"])),
    }.get(road.kind)
    if feature is None:
        return
    what, span = feature()
    if span < ROAD_MIN_STEPS * dt:
        raise InputError(
            f"the {road.kind} road's {what} is {span:.3g} s, shorter than {ROAD_MIN_STEPS} steps "
            f"of dt = {dt:.3g} s: the run could not follow it (give a smaller --dt or a slower "
            "road)"
        )


@dataclass
class Road:
    """A road profile z_r(t).

    Attributes:
        kind: one of :data:`ROAD_KINDS`.
        params: its parameters (SI units), as given.
        speed: crossing speed (m/s) for profiles along the road, else None.
    """

    kind: str
    params: dict
    speed: float | None = None
    _eval: object = field(default=None, repr=False)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(z_r, z_r') at time(s) t (s)."""
        t = np.asarray(t, dtype=float)
        z, zd = self._eval(t)
        return np.broadcast_to(z, t.shape).copy(), np.broadcast_to(zd, t.shape).copy()

    def describe(self) -> dict:
        """JSON-ready description."""
        out = {"kind": self.kind, **{k: v for k, v in self.params.items() if k != "table"}}
        if self.speed is not None:
            out["speed"] = self.speed
        return out


def _smoothstep(t, t0, rise):
    s = np.clip((t - t0) / rise, 0.0, 1.0)
    z = s**3 * (10 - 15 * s + 6 * s * s)
    zd = 30 * s * s * (1 - s) ** 2 / rise
    return z, zd


def make_road(
    kind: str,
    *,
    height=None,
    length=None,
    speed=None,
    amplitude=None,
    frequency=None,
    f0=None,
    f1=None,
    sweep_time=None,
    road_class=None,
    seed: int = 0,
    t0: float = 0.0,
    rise_time: float = 0.01,
    csv_path=None,
    duration: float | None = None,
    harmonics: int | None = None,
) -> Road:
    """A road profile from its kind and options (SI units).

    Args:
        kind: one of :data:`ROAD_KINDS`.
        height: step or bump height (m).
        length: bump length (m).
        speed: crossing speed (m/s; bump, iso8608, csv in distance).
        amplitude: sine or chirp amplitude (m).
        frequency: sine frequency (Hz).
        f0: chirp start frequency (Hz).
        f1: chirp end frequency (Hz).
        sweep_time: chirp sweep duration (s).
        road_class: ISO 8608 class letter A-H.
        seed: ISO 8608 phase seed.
        t0: start time of the step or bump (s).
        rise_time: step rise time (s).
        csv_path: the CSV profile.
        duration: run duration (s): the ISO road is generated for speed x duration.
        harmonics: ISO 8608 number of harmonics (default: band / dn with dn = 1/length).

    Raises:
        InputError: unknown kind or class, a missing or non-positive parameter,
            a malformed CSV profile.
    """
    if kind not in ROAD_KINDS:
        raise InputError(f"unknown road profile {kind!r}; valid: {', '.join(ROAD_KINDS)}")
    if kind == "flat":
        return Road("flat", {}, None, lambda t: (0.0, 0.0))
    if kind == "step":
        h = _need_height(kind, "step height", height)
        rise = _need_positive(kind, "rise time", rise_time)
        t0 = _need_finite(kind, "t0", t0)

        def step(t):
            z, zd = _smoothstep(t, t0, rise)
            return h * z, h * zd

        return Road("step", {"height": h, "rise_time": rise, "t0": t0}, None, step)
    if kind == "bump":
        h = _need_height(kind, "bump height", height)
        ln = _need_positive(kind, "bump length", length)
        v = _need_speed(kind, speed)
        t0 = _need_finite(kind, "t0", t0)
        w = 2 * np.pi * v / ln

        def bump(t):
            tau = t - t0
            on = (tau >= 0) & (tau <= ln / v)
            return np.where(on, 0.5 * h * (1 - np.cos(w * tau)), 0.0), np.where(
                on, 0.5 * h * w * np.sin(w * tau), 0.0
            )

        return Road("bump", {"height": h, "length": ln, "t0": t0}, v, bump)
    if kind == "sine":
        a = _need_height(kind, "amplitude", amplitude)
        f = _need_positive(kind, "frequency", frequency)
        w = 2 * np.pi * f
        return Road(
            "sine",
            {"amplitude": a, "frequency": f},
            None,
            lambda t: (a * np.sin(w * t), a * w * np.cos(w * t)),
        )
    if kind == "chirp":
        a = _need_height(kind, "amplitude", amplitude)
        fa = _need_positive(kind, "f0", f0)
        fb = _need_positive(kind, "f1", f1)
        T = _need_positive(kind, "sweep time", sweep_time)

        def chirp(t):
            tc = np.minimum(t, T)
            phase = 2 * np.pi * (fa * tc + 0.5 * (fb - fa) * tc * tc / T + fb * (t - tc))
            freq = np.where(t < T, fa + (fb - fa) * t / T, fb)
            return a * np.sin(phase), a * 2 * np.pi * freq * np.cos(phase)

        return Road("chirp", {"amplitude": a, "f0": fa, "f1": fb, "sweep_time": T}, None, chirp)
    if kind == "iso8608":
        return _iso_road(road_class, speed, seed, duration, harmonics)
    return _csv_road(csv_path, speed)


def _iso_road(road_class, speed, seed, duration, harmonics) -> Road:
    if road_class is None:
        raise InputError("the iso8608 road needs its class (--class A-H)")
    k = _iso_index(road_class)
    v = _need_speed("iso8608", speed)
    seed = need_seed(seed)
    n, dn, index = iso_harmonics(v, duration, harmonics)
    amp = np.sqrt(2.0 * iso8608_psd(ISO_CLASSES[k], n) * dn)
    phase = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, n.size)
    iso = harmonic_profile(amp * np.exp(1j * phase), n, dn, index, v)
    params = {
        "road_class": ISO_CLASSES[k],
        "seed": seed,
        "harmonics": int(n.size),
        "dn": float(dn),
        "band": list(ISO_BAND),
        "repeat_length": float(1.0 / dn),
    }
    return Road("iso8608", params, v, iso)


def need_seed(seed) -> int:
    """The road's phase seed, a non-negative integer.

    Raises:
        InputError: anything else.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed (--seed) must be a non-negative integer, got {seed!r}")
    return int(seed)


def iso_harmonics(
    speed: float, duration: float | None, harmonics: int | None
) -> tuple[np.ndarray, float, np.ndarray | None]:
    """The spatial frequencies n_i (cycles/m) of an ISO 8608 road of speed x duration.

    n_i = i dn over :data:`ISO_BAND` with dn = 1 / road length, but at most
    :data:`MAX_HARMONICS` harmonics (a longer road repeats every 1/dn m); or ``harmonics``
    evenly spaced frequencies across the band.

    Args:
        speed: crossing speed (m/s), positive.
        duration: run duration (s; default 10).
        harmonics: number of harmonics (default: band / dn).

    Returns:
        (n, dn, index): index_i = n_i / dn (whole numbers: the uniform grid's sums by FFT),
        None when ``harmonics`` is given.

    Raises:
        InputError: a non-positive duration, ``harmonics`` out of 2..MAX_HARMONICS.
    """
    span = speed * _need_positive("iso8608", "duration", duration if duration is not None else 10.0)
    lo, hi = ISO_BAND
    # dn = 1 / road length, but at most MAX_HARMONICS harmonics: a longer road repeats
    # every 1/dn metres (the PSD is unchanged; memory and time stay bounded)
    dn = max(min(1.0 / span, lo), (hi - lo) / MAX_HARMONICS)
    if harmonics is not None and not (
        isinstance(harmonics, (int, np.integer)) and 2 <= harmonics <= MAX_HARMONICS
    ):
        raise InputError(
            f"harmonics must be an integer from 2 to {MAX_HARMONICS}, got {harmonics!r}"
        )
    if harmonics is None:
        index = np.arange(math.ceil(lo / dn), math.floor(hi / dn) + 1)
        return index * dn, dn, index
    n = np.linspace(lo, hi, int(harmonics))
    return n, float(n[1] - n[0]), None


def harmonic_profile(
    coef: np.ndarray, n: np.ndarray, dn: float, index: np.ndarray | None, speed: float
):
    """The profile z(t) = Re sum coef_i e^{i w_i t}, w_i = 2 pi n_i V, and its rate.

    Args:
        coef: complex amplitudes (m) of the harmonics (amplitude e^{i phase}).
        n: their spatial frequencies (cycles/m), from :func:`iso_harmonics`.
        dn: its spacing (cycles/m).
        index: its whole-number indices (or None).
        speed: crossing speed V (m/s).

    Returns:
        A function t -> (z, z') (a :class:`Road`'s evaluator): on a uniform grid of more
        than 64 times by FFT, chirp z-transform or blocks of a product, else directly.
    """
    w = 2 * np.pi * n * speed  # rad/s
    v = speed
    amp, phase = np.abs(coef), np.angle(coef)

    def uniform(t0: float, step: float, n: int):
        """The sums on the grid t0 + k step (k < n), by FFT or by blocks of a product."""
        c = coef * np.exp(1j * w * t0)
        if index is not None:
            m = round(1.0 / (dn * v * step))  # samples per period 1 / (dn v) of the profile
            # a whole period at once: worth it when the grid spans a fair part of it
            if index[-1] < m <= min(MAX_FFT, 4 * n) and abs(m * dn * v * step - 1.0) < 1e-12:
                return _fft_sums(c, w, index, m, n)
            if n * index.size > CHIRP_MIN_TERMS:  # a repeating road: not a whole period
                return _chirp_sums(c, w, index, dn * v * step, n)
        return _block_sums(c, w, step, n)

    def iso(t):
        t = np.asarray(t, dtype=float)
        if t.ndim == 1 and t.size > 64:
            step = (t[-1] - t[0]) / (t.size - 1)
            grid = t[0] + step * np.arange(t.size)
            if step > 0 and np.max(np.abs(t - grid)) <= 1e-12 * max(1.0, float(np.max(np.abs(t)))):
                return uniform(float(t[0]), float(step), t.size)
        flat = t.reshape(-1)
        z = np.empty(flat.size)
        zd = np.empty(flat.size)
        blk = max(1, min(2048, 2**21 // max(1, w.size)))  # bounded memory
        for a in range(0, flat.size, blk):
            arg = np.outer(flat[a : a + blk], w) + phase
            z[a : a + blk] = np.cos(arg) @ amp
            zd[a : a + blk] = -np.sin(arg) @ (amp * w)
        return z.reshape(t.shape), zd.reshape(t.shape)

    return iso


def _fft_sums(c: np.ndarray, w: np.ndarray, index: np.ndarray, m: int, n: int):
    """Re sum c_i e^{i w_i k step} and its rate on k < n when w_i step = 2 pi index_i / m.

    Then the sums are m x the inverse DFT of c placed at ``index`` (period m samples):
    O(m log m) instead of n x harmonics.
    """
    spec = np.zeros((2, m), dtype=complex)
    spec[0, index] = c
    spec[1, index] = 1j * w * c
    sums = np.fft.ifft(spec, axis=1).real * m
    k = np.arange(n) % m
    return sums[0, k], sums[1, k]


def _chirp_sums(c: np.ndarray, w: np.ndarray, index: np.ndarray, alpha: float, n: int):
    """Re sum c_i e^{2 pi i alpha index_i k} and its rate on k < n (chirp z-transform).

    Bluestein's identity p k = (p^2 + k^2 - (k - p)^2) / 2 (index_i = index_0 + p) makes
    the sums one convolution of length n + harmonics - 1 by FFT: O(n log n) instead of
    n x harmonics.  The chirps' phases alpha x^2 / 2 reach ~1e6 cycles on a long road, so
    their fractional parts are formed in extended precision (``numpy.longdouble``, 64-bit
    mantissa on x86-64: phase errors ~1e-13 rad, below the direct sums' own rounding of
    w t at such times).
    """
    from scipy import fft

    size = index.size
    i0 = int(index[0])
    a = np.longdouble(alpha)

    def turns(x) -> np.ndarray:  # e^{2 pi i frac(x)} of extended-precision x
        return np.exp(2j * np.pi * np.asarray(x - np.floor(x), dtype=float))

    p = np.arange(size, dtype=np.longdouble)
    k = np.arange(n, dtype=np.longdouble)
    m = np.arange(-(size - 1), n, dtype=np.longdouble)
    length = fft.next_fast_len(n + size - 1)
    pre = turns(a * p * p / 2)
    coeff = np.zeros((2, length), dtype=complex)
    coeff[0, :size] = c * pre
    coeff[1, :size] = 1j * w * c * pre
    kernel = np.zeros(length, dtype=complex)
    kernel[: n + size - 1] = np.conj(turns(a * m * m / 2))
    conv = fft.ifft(fft.fft(coeff, axis=1) * fft.fft(kernel), axis=1)[:, size - 1 : size - 1 + n]
    out = conv * turns(a * k * k / 2 + a * i0 * k)
    return out[0].real, out[1].real


def _block_sums(c: np.ndarray, w: np.ndarray, step: float, n: int):
    """Re sum c_i e^{i w_i k step} and its rate on k < n, by blocks: k = a + j.

    e^{i w k step} = e^{i w a step} e^{i w j step}: one table of e^{i w j step}
    (:data:`ROAD_ROWS` x harmonics) and, for a batch of block starts a, the coefficients
    c e^{i w a step} (harmonics x batch): the real parts of one matrix product give a
    batch of blocks (a product of real matrices, not a matrix-vector product per block,
    which streamed the table through memory once per block).
    """
    rows = max(1, min(n, ROAD_ROWS))
    arg = np.outer(np.arange(rows) * step, w)
    pr, pi = np.cos(arg), np.sin(arg)  # rows x harmonics
    blocks = -(-n // rows)
    batch = max(1, ROAD_BATCH_ENTRIES // max(1, w.size))  # blocks per product
    z = np.empty(blocks * rows)
    zd = np.empty(blocks * rows)
    for b0 in range(0, blocks, batch):
        b1 = min(blocks, b0 + batch)
        cb = c[:, None] * np.exp(1j * np.outer(w, np.arange(b0, b1) * (rows * step)))
        both = np.concatenate((cb, (1j * w)[:, None] * cb), axis=1)  # harmonics x 2 batch
        r = pr @ both.real - pi @ both.imag
        nb = b1 - b0
        z[b0 * rows : b1 * rows] = r[:, :nb].T.reshape(-1)
        zd[b0 * rows : b1 * rows] = r[:, nb:].T.reshape(-1)
    return z[:n], zd[:n]


def _csv_road(path, speed) -> Road:
    if path is None:
        raise InputError("the csv road needs a file (--profile PATH)")
    if not str(path).strip():
        raise InputError(f"the csv road's profile path (--profile) is empty: {str(path)!r}")
    p = Path(path)
    rows = csv_rows(p)
    header = None
    if rows:
        try:
            float(rows[0][0])
        except ValueError:
            header = [c.strip().lower() for c in rows[0]]
            rows = rows[1:]
    try:
        data = np.array([[float(c) for c in r[:2]] for r in rows], dtype=float)
    except ValueError as exc:
        raise InputError(f"road profile {str(p)!r}: not a number ({exc})") from None
    if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] != 2:
        raise InputError(f"road profile {str(p)!r}: need at least two rows of two columns")
    if not np.all(np.isfinite(data)):
        bad = int(np.argwhere(~np.isfinite(data))[0, 0]) + 1
        raise InputError(f"road profile {str(p)!r}: row {bad} is not finite (NaN or inf)")
    x = data[:, 0]
    if not np.all(np.diff(x) > 0):
        bad = int(np.argmax(~(np.diff(x) > 0))) + 2
        raise InputError(
            f"road profile {str(p)!r}: the first column must increase strictly (row {bad})"
        )
    distance = header is not None and header[0] in ("x", "distance", "s")
    v = None
    if distance:
        v = _need_speed("csv", speed)
        tx = x / v
    else:
        tx = x
    return Road(
        "csv",
        {"path": str(p), "columns": "x,z" if distance else "t,z", "rows": len(x)},
        v,
        linear_table(tx, data[:, 1]),
    )


def csv_rows(p: Path) -> list[list[str]]:
    """The rows of a CSV road file, without empty rows and ``#`` comment rows.

    Raises:
        InputError: the file cannot be read, is not UTF-8 text or not CSV.
    """
    try:
        text = read_input(p).decode("utf-8")
    except OSError as exc:
        raise InputError(f"cannot read road profile {str(p)!r}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"road profile {str(p)!r}: not UTF-8 text") from None
    try:
        lines = io.StringIO(text, newline="")
        return [r for r in csv.reader(lines) if r and not r[0].lstrip().startswith("#")]
    except csv.Error as exc:
        raise InputError(f"road profile {str(p)!r}: not CSV ({exc})") from None


def linear_table(tx: np.ndarray, z: np.ndarray):
    """The evaluator t -> (z, z') of the linear interpolant of (tx, z), tx increasing.

    z' is the slope of the segment; outside the table z is held at the end values, z' = 0.
    """
    slope = np.diff(z) / np.diff(tx)

    def table(t):
        zz = np.interp(t, tx, z)
        k = np.clip(np.searchsorted(tx, t, side="right") - 1, 0, len(slope) - 1)
        inside = (t >= tx[0]) & (t < tx[-1])
        return zz, np.where(inside, slope[k], 0.0)

    return table
