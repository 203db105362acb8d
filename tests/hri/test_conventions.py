"""The examples of docs/conventions.md hold (index bases, referent order, frames, feedback)."""

from __future__ import annotations

import numpy as np

import hri
from hri.cues import FEEDBACK_VALUES, feedback_index
from hri.tutor_api import no_cue


def test_index_bases_and_referent_order_of_the_grid():
    env = hri.make("grid/fetch-v0", layout="open", target="blue cup")
    obs, _ = env.reset(seed=0)
    names = env.referent_names()
    assert names.index("blue cup") == 2
    assert names[3:6] == ["red bin", "green bin", "blue bin"] and names.index("home") == 6
    tutor = obs["tutor_0"]
    assert tutor["target"] == 3  # referent index + 1
    assert tutor["goal"][0].tolist() == [2, 6] and tutor["goal"][1].tolist() == [-1, -1]
    assert tutor["last_action"] == 0 and obs["robot"]["last_action"] == 0
    obs, *_ = env.step({"robot": 1, "tutor_0": no_cue()})  # north
    assert obs["robot"]["last_action"] == 2 and obs["robot"]["holding"] == 0


def test_grid_cells_and_cue_geometry_in_cell_centres():
    env = hri.make("grid/fetch-v0", layout="open", target="blue cup", point_noise=0.0)
    obs, _ = env.reset(seed=0)
    cup = obs["robot"]["objects"][2, :2]
    assert np.allclose(obs["tutor_0"]["referents"][2], cup + 0.5)
    obs, *_ = env.step({"robot": 0, "tutor_0": {**no_cue(), "point": 3}})
    _, ox, oy, dx, dy = obs["robot"]["point"][0]
    # the ray from the hand passes through the cup's cell centre
    t = np.dot(cup + 0.5 - (ox, oy), (dx, dy))
    assert np.allclose((ox, oy) + t * np.array([dx, dy]), cup + 0.5, atol=1e-5)


def test_feedback_is_an_index_whose_nothing_is_one():
    assert FEEDBACK_VALUES == (-1, 0, 1) and no_cue()["feedback"] == 1
    assert [feedback_index(v) for v in (-1, 0, 1)] == [0, 1, 2]
    assert all(v == 0 for k, v in no_cue().items() if k != "feedback")
