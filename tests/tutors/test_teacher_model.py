"""Parts of the human-teacher model on their own: attention, delays, label queue, COACH tracker."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tutors.observation import other_referent
from tutors.teacher_model import DelayedLabels, ImprovementTracker, attention, draw_delay


def test_attention_decays_exponentially_to_its_floor():
    assert attention(0, 0.9, 100.0, 0.2) == pytest.approx(0.9)
    assert attention(100, 0.9, 100.0, 0.2) == pytest.approx(0.9 / math.e)
    assert attention(10_000, 0.9, 100.0, 0.2) == 0.2
    assert attention(10_000, 0.9, None, 0.2) == 0.9  # no fatigue


def test_uniform_delay_covers_its_window_evenly():
    seed = 3
    print("seed", seed)
    rng = np.random.default_rng(seed)
    d = np.array([draw_delay(rng, "uniform", 2, 5, 0.5) for _ in range(8000)])
    assert set(np.unique(d)) == {2, 3, 4, 5}
    counts = np.bincount(d)[2:] / len(d)
    assert np.abs(counts - 0.25).max() < 0.02  # sd 0.005


def test_geometric_delay_has_a_shifted_geometric_mean_and_is_truncated():
    seed = 4
    print("seed", seed)
    rng = np.random.default_rng(seed)
    d = np.array([draw_delay(rng, "geometric", 1, 50, 0.4) for _ in range(8000)])
    assert d.min() == 1
    assert d.mean() == pytest.approx(1 + 1 / 0.4 - 1, rel=0.05)  # sd of the mean ~ 0.02
    capped = np.array([draw_delay(rng, "geometric", 1, 3, 0.2) for _ in range(2000)])
    assert capped.max() == 3 and capped.min() == 1


def test_delayed_labels_are_said_in_order_one_per_step():
    q = DelayedLabels()
    q.push(+1, due=2)
    q.push(-1, due=2)  # same due step: said one step later
    q.push(+1, due=5)
    heard = [q.pop(t) for t in range(7)]
    assert heard == [0, 0, 1, -1, 0, 1, 0]
    assert len(q) == 0
    q.push(-1, due=1)
    q.clear()
    assert q.pop(10) == 0


def test_improvement_tracker_labels_change_not_level():
    tracker = ImprovementTracker(fast_rate=0.5, slow_rate=0.05, margin=0.1)
    first = [tracker.label(True) for _ in range(200)]
    assert first[0] == 1 and first[-1] == 0  # praised at first, then expected
    assert tracker.slow > 0.99
    assert tracker.label(False) == -1  # a slip against high expectations is blamed


def test_other_referent_is_uniform_over_the_others():
    rng = np.random.default_rng(0)
    draws = np.array([other_referent(2, 5, rng) for _ in range(5000)])
    assert 2 not in draws
    assert np.abs(np.bincount(draws, minlength=5)[[0, 1, 3, 4]] / 5000 - 0.25).max() < 0.03
    assert other_referent(0, 1, rng) == 0  # nothing else to refer to
