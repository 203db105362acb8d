"""Recordings as other people hand them over: one truncated file among long ones, a
single array instead of a list, an empty demonstration at predict time."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from agents.imitation.segmentation import HMMSegmenter
from agents.imitation.synthetic import make_set


@pytest.fixture(scope="module")
def pick_place():
    return make_set("pick_place", 6, 0)


@pytest.mark.parametrize("time_base", [False, True])
def test_a_truncated_demonstration_is_left_out_not_a_cap_on_every_one(
    pick_place, caplog, time_base
):
    """A left-right model passes every training demonstration through every state: a
    3-sample recording among ~110-sample ones capped the model at what it could hold (or,
    with the time base, crashed in the resampling: 'fp and xp are not of the same length')."""
    pos = list(pick_place.position_dims)
    kw = dict(random_state=0, position_dims=pos, time_base=time_base)
    alone = HMMSegmenter(**kw).fit(pick_place.demos)
    with caplog.at_level(logging.WARNING, logger="agents.imitation.segmentation"):
        seg = HMMSegmenter(**kw).fit([*pick_place.demos, pick_place.demos[0][:3]])
    assert seg.left_out_ == [6] and alone.left_out_ == []
    assert any("left out of the fit" in r.message for r in caplog.records)
    assert seg.n_states_ == alone.n_states_ >= 4
    assert [seg.boundaries(d) for d in pick_place.demos] == [
        alone.boundaries(d) for d in pick_place.demos
    ]
    assert len(seg.predict(pick_place.demos[0][:3])) == 3  # still segmented


def test_one_array_or_a_list_of_rows_says_that_x_is_a_list_of_demonstrations(pick_place):
    demo = pick_place.demos[0]
    for wrong in (demo[:, 0], demo.tolist()):
        with pytest.raises(ValueError, match=r"every item of X is one demonstration"):
            HMMSegmenter(random_state=0).fit(wrong)


def test_an_empty_demonstration_at_predict_is_a_value_error(pick_place):
    seg = HMMSegmenter(n_states=4, random_state=0, position_dims=[0, 1, 2]).fit(pick_place.demos)
    with pytest.raises(ValueError, match=r"shape \(n_steps, 4\) with n_steps >= 1, got \(0, 4\)"):
        seg.predict(np.zeros((0, 4)))


@pytest.mark.parametrize(
    "demos, params, match",
    [
        ([np.zeros((50, 3))], {"position_dims": [0, 7]}, r"position_dims \[0, 7\]: .*0\.\.2"),
        ([np.zeros((50, 3))], {"position_dims": [1, 1]}, r"expected distinct column indices"),
        ([np.array([["a", "b"], ["c", "d"]])], {}, r"demonstration 0 is not numeric"),
        ([np.zeros((9, 2)), np.ones((9, 2)) * 1j], {}, r"demonstration 1 holds complex numbers"),
    ],
)
def test_bad_arrays_are_a_value_error_that_names_them(demos, params, match):
    # an out-of-range column was an IndexError from deep inside the features, text was numpy's
    # bare "could not convert string to float", complex values passed with a ComplexWarning
    with pytest.raises(ValueError, match=match):
        HMMSegmenter(**params).fit(demos)
