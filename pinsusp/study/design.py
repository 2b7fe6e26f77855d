"""Sampling designs: Monte Carlo, Latin hypercube, Saltelli (Sobol) and Morris.

Every input i has a tolerance t_i.  ``uniform``: offsets uniform on
[-t_i, t_i]; ``normal``: normal with mean 0 and sigma = t_i / 3 (so ±t_i is the
3-sigma range).  The whole design matrix is drawn in the driver from the seed
alone, so each sample's inputs are a function of (seed, sample index, N) and
never of how the study is split over workers:

- ``montecarlo``: sample i is drawn from its own generator
  ``numpy.random.SeedSequence(seed, spawn_key=(i,))``, so sample i is the same
  whatever N is;
- ``lhs``: :class:`scipy.stats.qmc.LatinHypercube` (seeded), mapped through the
  distribution's quantile function;
- ``sobol``: SALib's Saltelli sampler (:func:`SALib.sample.sobol.sample`, second
  order, seeded): N base samples give N (2 D + 2) runs;
- ``morris``: SALib's Morris trajectories (4 levels, seeded): N trajectories
  give N (D + 1) runs, always on the uniform range ±t_i (Morris levels include
  the range ends, which a normal distribution does not have).
"""

from __future__ import annotations

import numpy as np

from pinsusp.errors import InputError
from pinsusp.limits import MAX_STUDY_RUNS

__all__ = ["DESIGNS", "DISTRIBUTIONS", "MAX_SEED", "Design", "problem", "run_count", "sample"]

DESIGNS = ("montecarlo", "lhs", "sobol", "morris")
DISTRIBUTIONS = ("uniform", "normal")
#: The largest seed every design takes (SALib seeds numpy's legacy generator: 0 .. 2**32 - 1).
MAX_SEED = 2**32 - 1


class Design:
    """A design's choice (kept as plain strings; see :func:`sample`)."""

    def __init__(self, name: str, distribution: str) -> None:
        if name not in DESIGNS:
            raise InputError(f"unknown design {name!r}; valid: {', '.join(DESIGNS)}")
        if distribution not in DISTRIBUTIONS:
            raise InputError(
                f"unknown distribution {distribution!r}; valid: {', '.join(DISTRIBUTIONS)}"
            )
        self.name, self.distribution = name, distribution


def problem(names, tolerances, distribution: str = "uniform") -> dict:
    """The SALib problem dict of the inputs (bounds ±t, or mean 0 / sigma t/3 for normal)."""
    t = [float(v) for v in tolerances]
    if distribution == "normal":
        return {
            "num_vars": len(t),
            "names": list(names),
            "bounds": [[0.0, v / 3.0] for v in t],
            "dists": ["norm"] * len(t),
        }
    return {"num_vars": len(t), "names": list(names), "bounds": [[-v, v] for v in t]}


def run_count(design: str, n: int, d: int) -> int:
    """Runs of a design of N (base) samples on D inputs."""
    return {"sobol": n * (2 * d + 2), "morris": n * (d + 1)}.get(design, n)


def _ppf(u: np.ndarray, t: np.ndarray, distribution: str) -> np.ndarray:
    if distribution == "uniform":
        return (2.0 * u - 1.0) * t
    from scipy.stats import norm

    return norm.ppf(u) * (t / 3.0)


def sample(
    design: str, n: int, names, tolerances, *, distribution: str = "uniform", seed: int = 0
) -> np.ndarray:
    """The design matrix (runs x D offsets, m or SI).

    Raises:
        InputError: an unknown design or distribution, N < 1, more than
            :data:`pinsusp.limits.MAX_STUDY_RUNS` runs, no inputs or a seed outside
            0 .. :data:`MAX_SEED`.
    """
    Design(design, distribution)
    if (
        isinstance(seed, bool)
        or not isinstance(seed, (int, np.integer))
        or not (0 <= seed <= MAX_SEED)
    ):
        raise InputError(f"--seed must be an integer from 0 to {MAX_SEED}, got {seed!r}")
    t = np.asarray(tolerances, dtype=float)
    d = len(t)
    if d < 1:
        raise InputError("a study needs at least one varied coordinate (--tolerance)")
    if n < 1:
        raise InputError(f"--samples must be at least 1, got {n}")
    runs = run_count(design, n, d)
    if runs > MAX_STUDY_RUNS:
        raise InputError(
            f"--samples {n} makes {runs:.3g} runs of the {design} design, more than the limit "
            f"of {MAX_STUDY_RUNS:.0e}"
        )
    if design == "montecarlo":
        out = np.empty((n, d))
        for i in range(n):
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
            out[i] = rng.uniform(-t, t) if distribution == "uniform" else rng.normal(0.0, t / 3.0)
        return out
    if design == "lhs":
        from scipy.stats import qmc

        try:
            lhs = qmc.LatinHypercube(d=d, rng=np.random.default_rng(seed))
        except TypeError:  # scipy < 1.15 names it seed
            lhs = qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed))
        u = lhs.random(n)
        return _ppf(u, t, distribution)
    if design == "sobol":
        import warnings

        from SALib.sample import sobol

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # N not a power of 2: still a valid design
            return sobol.sample(
                problem(names, t, distribution), n, calc_second_order=True, seed=seed
            )
    from SALib.sample import morris

    if d < 2:
        raise InputError("a Morris design needs at least two varied coordinates")
    return morris.sample(problem(names, t, "uniform"), n, num_levels=4, seed=seed)
