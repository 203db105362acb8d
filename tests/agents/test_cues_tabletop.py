"""Cue interpretation on the tabletop: 3-D rays -> posterior -> the skill aimed at the referent."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from agents.rl.cues import ReferentPosterior, skill_distribution, tabletop_referents

NONE = {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}


def test_zero_noise_pointing_picks_the_reach_skill_of_the_pointed_object():
    env = hri.make("tabletop/pick-place-v0", point_noise=0.0, gaze_noise=0.0)
    obs, _ = env.reset(seed=3)
    n_obj = obs["robot"]["objects"].shape[0]
    for k in range(n_obj):
        post = ReferentPosterior(n_obj + obs["robot"]["bins"].shape[0], 0.01, 0.01, dim=3)
        obs, *_ = env.step({"robot": 0, "tutor_0": {**NONE, "point": k + 1, "gaze": k + 1}})
        positions, known = tabletop_referents(obs["robot"])
        p = post.update(positions, obs["robot"]["point"], obs["robot"]["gaze"], known)
        assert int(np.argmax(p)) == k
        bias = skill_distribution(obs["robot"], p, env.action_space("robot").n)
        assert int(np.argmax(bias)) == 1 + k  # reach:k
        assert bias[1 + k] > 0.9
    env.close()


def test_holding_shifts_the_bias_to_the_carry_skills():
    obs = {"objects": np.zeros((3, 3)), "bins": np.zeros((2, 3)), "holding": 1}
    post = np.array([0.1, 0.1, 0.1, 0.1, 0.6])
    bias = skill_distribution(obs, post, 8)  # wait, reach x3, grasp, over x2, release
    assert bias == pytest.approx([0, 0, 0, 0, 0, 0.1 / 0.7, 0.6 / 0.7, 0])
