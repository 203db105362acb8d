"""Interval estimates over runs: IQM with stratified bootstrap CIs, bootstrap bands, effect sizes.

Follows rliable (Agarwal et al., 2021, "Deep RL at the edge of the statistical
precipice") but takes an explicit :class:`numpy.random.Generator` everywhere
(rliable's ``random_state`` is ignored internally), so the same data and the
same generator seed give the same intervals. Intervals are percentile
bootstrap intervals, as rliable's default.

Shapes: a *stratified* sample is a list of 1-D arrays, one per task (stratum),
``scores[t]: (n_runs_t,)``; the bootstrap resamples runs within each task
independently and recomputes the statistic on the union.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy import stats as sps

__all__ = [
    "bootstrap_band",
    "cliffs_delta",
    "holm",
    "iqm",
    "iqm_rows",
    "mann_whitney_p",
    "mean_rows",
    "poi_ci",
    "probability_of_improvement",
    "rng_for",
    "stratified_bootstrap_ci",
]


def rng_for(seed: int, *keys: str | int) -> np.random.Generator:
    """A generator for one interval, from the report seed and names of what it is for.

    Each interval gets its own stream, so adding a condition to a study does not
    change the intervals of the others.
    """
    words = [int(seed)]
    for key in keys:
        digest = hashlib.sha256(str(key).encode()).digest()
        words.append(int.from_bytes(digest[:4], "little"))
    return np.random.default_rng(np.random.SeedSequence(words))


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of ``scores`` (any shape, flattened).

    Trims ``floor(0.25 * n)`` values from each end, as ``scipy.stats.trim_mean``
    (and so rliable) does.
    """
    x = np.asarray(scores, dtype=float).ravel()
    if x.size == 0:
        return math.nan
    return float(sps.trim_mean(x, 0.25))


def iqm_rows(samples: np.ndarray) -> np.ndarray:
    """IQM of each row: ``(k, n) -> (k,)`` (a vectorised statistic for the bootstrap)."""
    return np.asarray(sps.trim_mean(np.asarray(samples, dtype=float), 0.25, axis=1), dtype=float)


def mean_rows(samples: np.ndarray) -> np.ndarray:
    """Mean of each row: ``(k, n) -> (k,)``."""
    return np.asarray(samples, dtype=float).mean(axis=1)


def stratified_bootstrap_ci(
    scores: Sequence[np.ndarray],
    statistic: Callable[[np.ndarray], np.ndarray],
    rng: np.random.Generator,
    *,
    n_boot: int = 2000,
    confidence: float = 0.95,
) -> tuple[float, float, float]:
    """Point estimate and percentile CI of ``statistic`` over a stratified sample.

    ``scores``: one array per task, ``(n_runs_t,)``. ``statistic`` is
    vectorised over rows, ``(k, n_runs_total) -> (k,)`` (e.g. :func:`iqm_rows`),
    and sees the concatenation of all tasks' runs, each task resampled with
    replacement within itself. Returns ``(point, low, high)``; NaNs when there
    is no run.
    """
    strata = [np.asarray(s, dtype=float).ravel() for s in scores]
    strata = [s for s in strata if s.size]
    if not strata:
        return math.nan, math.nan, math.nan
    point = float(statistic(np.concatenate(strata)[None, :])[0])
    draws = [s[rng.integers(0, s.size, size=(n_boot, s.size))] for s in strata]
    boot = statistic(np.concatenate(draws, axis=1))  # (n_boot,)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(boot, [alpha, 1.0 - alpha])
    return point, float(low), float(high)


def bootstrap_band(
    curves: np.ndarray,
    rng: np.random.Generator,
    *,
    n_boot: int = 2000,
    confidence: float = 0.95,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean curve and a pointwise percentile bootstrap band across runs.

    ``curves``: ``(n_runs, n_points)``. Returns ``mean, low, high``, each
    ``(n_points,)``; with one run the band collapses onto the curve.
    """
    c = np.asarray(curves, dtype=float)
    n_runs = c.shape[0]
    mean = c.mean(axis=0)
    idx = rng.integers(0, n_runs, size=(n_boot, n_runs))
    # the mean of each draw's runs, summed run after run: c[idx].mean(axis=1) to the last
    # bits or so (numpy's own order of additions depends on the shape), without its
    # (n_boot, n_runs, n_points) temporary: 2000 x 20 x 1000 floats are 320 MB, and building
    # them was most of a large study's report time
    boot = c[idx[:, 0]]  # a copy (fancy indexing)
    for j in range(1, n_runs):
        boot += c[idx[:, j]]
    boot /= n_runs  # (n_boot, n_points)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(boot, [alpha, 1.0 - alpha], axis=0)
    return mean, low, high


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + P(X = Y) / 2 over all pairs of runs: the chance that a run of x beats one of y.

    ``x: (n,)``, ``y: (m,)``; "beats" means a larger score (negate scores where
    smaller is better). 0.5 means no difference.
    """
    a = np.asarray(x, dtype=float)[:, None]
    b = np.asarray(y, dtype=float)[None, :]
    if a.size == 0 or b.size == 0:
        return math.nan
    return float((a > b).mean() + 0.5 * (a == b).mean())


def cliffs_delta(x: np.ndarray, y: np.ndarray) -> float:
    """Cliff's delta, P(X > Y) - P(X < Y), in [-1, 1]: ``2 * probability_of_improvement - 1``."""
    return 2.0 * probability_of_improvement(x, y) - 1.0


def poi_ci(
    x: np.ndarray,
    y: np.ndarray,
    rng: np.random.Generator,
    *,
    n_boot: int = 2000,
    confidence: float = 0.95,
) -> tuple[float, float, float]:
    """Probability of improvement of x over y with a bootstrap CI (x and y resampled separately)."""
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    if a.size == 0 or b.size == 0:
        return math.nan, math.nan, math.nan
    point = probability_of_improvement(a, b)
    ra = a[rng.integers(0, a.size, size=(n_boot, a.size))][:, :, None]  # (n_boot, n, 1)
    rb = b[rng.integers(0, b.size, size=(n_boot, b.size))][:, None, :]  # (n_boot, 1, m)
    boot = (ra > rb).mean(axis=(1, 2)) + 0.5 * (ra == rb).mean(axis=(1, 2))
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(boot, [alpha, 1.0 - alpha])
    return point, float(low), float(high)


def mann_whitney_p(x: np.ndarray, y: np.ndarray) -> float:
    """Two-sided Mann-Whitney U p-value (scipy); 1.0 when all values are equal, NaN if a side is empty."""
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    if a.size == 0 or b.size == 0:
        return math.nan
    if np.all(np.concatenate([a, b]) == a[0]):  # no ranks to compare; scipy would divide by 0
        return 1.0
    return float(sps.mannwhitneyu(a, b, alternative="two-sided").pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values (NaNs stay NaN and do not count as tests)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, np.nan)
    finite = np.flatnonzero(np.isfinite(p))
    m = finite.size
    order = finite[np.argsort(p[finite], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out.tolist()
