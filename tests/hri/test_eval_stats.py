"""Interval estimates: IQM, stratified bootstrap (reproducible, really stratified, covering),
probability of improvement, Holm, episodes to criterion."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from hri.eval.metrics import episodes_to_criterion
from hri.eval.stats import (
    bootstrap_band,
    cliffs_delta,
    holm,
    iqm,
    iqm_rows,
    mann_whitney_p,
    mean_rows,
    poi_ci,
    probability_of_improvement,
    rng_for,
    stratified_bootstrap_ci,
)
from hri.runner import episodes_to_criterion as runner_etc


def test_iqm_trims_a_quarter_from_each_end():
    assert iqm(np.arange(1, 9)) == 4.5  # mean of 3, 4, 5, 6
    assert iqm(np.array([0.0, 1, 1, 1, 100])) == 1.0
    assert iqm_rows(np.array([[1, 2, 3, 4, 5, 6, 7, 8], [0, 0, 0, 0, 1, 1, 1, 1]])).tolist() == [
        4.5,
        0.5,
    ]


def test_same_seed_same_interval_other_seed_other_interval():
    data = [np.random.default_rng(3).normal(size=30)]
    a = stratified_bootstrap_ci(data, iqm_rows, rng_for(0, "cell", "etc"))
    b = stratified_bootstrap_ci(data, iqm_rows, rng_for(0, "cell", "etc"))
    c = stratified_bootstrap_ci(data, iqm_rows, rng_for(1, "cell", "etc"))
    d = stratified_bootstrap_ci(data, iqm_rows, rng_for(0, "other cell", "etc"))
    assert a == b
    assert a[0] == c[0] == d[0]  # the point estimate does not depend on the generator
    assert a[1:] != c[1:] and a[1:] != d[1:]
    assert a[1] < a[0] < a[2]


def test_resampling_is_within_each_stratum():
    # Each task keeps its own runs: a stratified resample of two constant tasks always has
    # the same mean; an unstratified one would mix them and vary.
    strata = [np.zeros(4), np.full(4, 10.0)]
    assert stratified_bootstrap_ci(strata, mean_rows, rng_for(0, "x")) == (5.0, 5.0, 5.0)


def test_bootstrap_interval_covers_the_mean_about_95_percent_of_the_time():
    rng = np.random.default_rng(12345)
    hits = 0
    n_rep = 200
    for i in range(n_rep):
        sample = rng.normal(loc=2.0, size=40)
        _, lo, hi = stratified_bootstrap_ci([sample], mean_rows, rng_for(7, i), n_boot=1000)
        hits += lo <= 2.0 <= hi
    assert 0.88 <= hits / n_rep <= 0.99, hits


def test_bootstrap_band_shapes_and_order():
    curves = np.random.default_rng(0).random((6, 15))
    mean, lo, hi = bootstrap_band(curves, rng_for(0, "band"), n_boot=500)
    assert mean.shape == lo.shape == hi.shape == (15,)
    assert np.all(lo <= mean + 1e-12) and np.all(mean <= hi + 1e-12)
    same = bootstrap_band(curves, rng_for(0, "band"), n_boot=500)
    assert all(np.array_equal(x, y) for x, y in zip((mean, lo, hi), same, strict=True))


def test_probability_of_improvement_and_cliffs_delta():
    x, y = np.array([1.0, 2.0]), np.array([0.0, 2.0])
    assert probability_of_improvement(x, y) == 0.625  # (1 + 0 + 1 + 0.5) / 4
    assert cliffs_delta(x, y) == pytest.approx(0.25)
    assert probability_of_improvement(y, x) == 0.375
    better = np.arange(10.0) + 100
    point, lo, hi = poi_ci(better, np.arange(10.0), rng_for(0, "poi"), n_boot=500)
    assert (point, lo, hi) == (1.0, 1.0, 1.0)
    assert poi_ci(x, y, rng_for(0, "p")) == poi_ci(x, y, rng_for(0, "p"))


def test_mann_whitney_matches_scipy_and_handles_all_ties():
    a, b = np.array([1.0, 3, 5, 7, 9]), np.array([2.0, 4, 4, 10, 12, 14])
    assert mann_whitney_p(a, b) == sps.mannwhitneyu(a, b, alternative="two-sided").pvalue
    assert mann_whitney_p(np.ones(5), np.ones(4)) == 1.0
    assert np.isnan(mann_whitney_p(np.array([]), a))


def test_holm():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    out = holm([0.5, float("nan"), 0.01])
    assert out[0] == pytest.approx(0.5) and np.isnan(out[1]) and out[2] == pytest.approx(0.02)


def test_episodes_to_criterion():
    s = np.array([0] * 10 + [1] * 20)
    # episodes 10..29 (1-based) hold 19 successes in 20: reached at episode 29
    assert episodes_to_criterion(s, 20, 0.95) == 29
    assert episodes_to_criterion(s, 20, 1.0) == 30
    assert episodes_to_criterion(np.zeros(30), 20, 0.95) == 31  # never: budget + 1
    assert episodes_to_criterion(np.ones(10), 20, 0.95) == 11  # shorter than the window
    assert runner_etc(s) == 29  # the same definition as the run loop's summary


@pytest.mark.parametrize("shape", [(1, 7), (2, 3), (5, 40), (20, 300), (33, 2)])
def test_bootstrap_band_is_the_resampled_mean_of_the_same_draws(shape):
    """The band sums resampled runs one at a time instead of building (n_boot, runs, points):
    the quantiles of ``curves[idx].mean(axis=1)`` for the same draws, to rounding."""
    data = np.random.default_rng(sum(shape))
    curves = data.normal(size=shape) * 10.0 ** data.integers(-3, 4, size=shape)
    mean, lo, hi = bootstrap_band(curves, np.random.default_rng(7), n_boot=300)
    idx = np.random.default_rng(7).integers(0, shape[0], size=(300, shape[0]))
    want = np.quantile(curves[idx].mean(axis=1), [0.025, 0.975], axis=0)
    tol = 1e-13 * np.abs(curves).max()
    assert np.allclose(lo, want[0], rtol=0, atol=tol) and np.allclose(hi, want[1], rtol=0, atol=tol)
    assert np.array_equal(mean, curves.mean(axis=0))
    assert not np.allclose(lo, want[1], rtol=0, atol=tol) or shape[0] == 1  # a real band
