"""The robot's view as a Gymnasium env, with tutors driven by their policies inside."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gymnasium.utils.env_checker import check_env

import hri

ROOT = Path(__file__).resolve().parents[2]


def test_check_env_with_tutors_inside():
    env = hri.as_gymnasium(
        "grid/fetch-v0", tutors=["pointer", ("feedback", {"likelihood": 0.5})], layout="open"
    )
    check_env(env, skip_render_check=True)


def test_from_a_scenario_file():
    env = hri.as_gymnasium(ROOT / "scenarios" / "default.toml")
    check_env(env, skip_render_check=True)
    assert env.scene.options.target == "blue cup"


def test_tutors_cue_the_robot_and_demonstrations_are_off_by_default():
    env = hri.as_gymnasium("grid/fetch-v0", tutors=["human"], point_noise=0.0)
    obs, info = env.reset(seed=0)
    pointed = fed_back = 0
    for _ in range(60):
        obs, r, term, trunc, info = env.step(int(env.action_space.sample()))
        pointed += int(obs["point"][0, 0] > 0)
        fed_back += int(obs["feedback"][0] != 0)
        assert obs["demonstrated"] == 0
        if term or trunc:
            obs, info = env.reset()
    assert pointed > 5 and fed_back > 5


def test_same_seed_same_episode():
    def roll(seed):
        env = hri.as_gymnasium("grid/fetch-v0", tutors=["human"])
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        out = [obs["feedback"].copy()]
        for _ in range(50):
            obs, *_ = env.step(int(env.action_space.sample()))
            out.append(np.concatenate([obs["feedback"], obs["point"].ravel()]))
        return np.concatenate(out)

    assert np.array_equal(roll(1), roll(1))
    assert not np.array_equal(roll(1), roll(2))
