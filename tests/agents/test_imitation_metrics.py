"""Segmentation metrics: boundaries, greedy one-to-one F1 within a tolerance, ARI."""

from __future__ import annotations

import numpy as np
import pytest

from agents.imitation.metrics import (
    adjusted_rand,
    boundary_f1,
    match_boundaries,
    phase_boundaries,
    segmentation_report,
)


def test_phase_boundaries_exclude_zero():
    assert phase_boundaries([0, 0, 1, 1, 1, 2]) == [2, 5]
    assert phase_boundaries([3, 3, 3]) == []
    assert phase_boundaries(np.array([0, 1, 0])) == [1, 2]
    with pytest.raises(ValueError, match="1-D"):
        phase_boundaries(np.zeros((2, 2)))


def test_matching_is_one_to_one_and_closest_first():
    # two predictions near one true boundary: only one can match
    assert match_boundaries([9, 10], [10], tol=2) == [(10, 10)]
    # 11 is 1 from 10 and 2 from 13; 12 is 1 from 13: greedy by distance gives both matches
    assert sorted(match_boundaries([11, 12], [10, 13], tol=2)) == [(11, 10), (12, 13)]
    assert match_boundaries([5], [8], tol=2) == []


def test_boundary_f1_counts():
    s = boundary_f1([9, 10, 30], [10, 20], tol=2)
    assert (s.true_positives, s.n_predicted, s.n_true) == (1, 3, 2)
    assert s.precision == pytest.approx(1 / 3)
    assert s.recall == pytest.approx(1 / 2)
    assert s.f1 == pytest.approx(2 * (1 / 3) * (1 / 2) / (1 / 3 + 1 / 2))


def test_tolerance_is_inclusive():
    assert boundary_f1([12], [10], tol=2).f1 == 1.0
    assert boundary_f1([13], [10], tol=2).f1 == 0.0
    assert boundary_f1([10], [10], tol=0).f1 == 1.0


def test_pooled_over_demonstrations():
    s = boundary_f1([[5], [3, 8]], [[5], [8]], tol=1)
    assert (s.true_positives, s.n_predicted, s.n_true) == (2, 3, 2)


def test_empty_cases():
    assert boundary_f1([], [], tol=2).f1 == 1.0
    assert boundary_f1([3], [], tol=2).f1 == 0.0
    assert boundary_f1([], [3], tol=2).f1 == 0.0


def test_adjusted_rand_is_label_permutation_invariant():
    true = [np.array([0, 0, 1, 1, 2, 2])]
    assert adjusted_rand([np.array([5, 5, 3, 3, 9, 9])], true) == pytest.approx(1.0)
    assert adjusted_rand([np.array([0, 1, 0, 1, 0, 1])], true) < 0.1


def test_report_combines_scores_and_checks_lengths():
    r = segmentation_report([np.array([0, 0, 1, 1])], [np.array([0, 0, 0, 1])], tol=1)
    assert r["f1"] == 1.0 and r["tol"] == 1 and r["ari"] < 1.0
    with pytest.raises(ValueError, match="sequence 0"):
        segmentation_report([np.array([0, 1])], [np.array([0, 1, 1])])
