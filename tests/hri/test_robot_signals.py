"""Robot-to-tutor signals in the scene: the action, what tutors see, the effort columns."""

from __future__ import annotations

import pytest
from pettingzoo.test import parallel_api_test

import hri
from hri.scenes.actions import ActionError


def scene():
    env = hri.make("grid/fetch-v0", robot_signals=True)
    env.reset(seed=0)
    return env


def test_looks_and_asks_reach_every_tutor_and_count_as_robot_effort():
    env = scene()
    obs, *_, info = env.step({"robot": {"move": 1, "look": 3, "ask": 2}})
    assert (obs["tutor_0"]["robot_look"], obs["tutor_0"]["robot_ask"]) == (3, 2)
    obs, *_, info = env.step({"robot": {"move": 1}})  # the gaze stays, the question was asked
    assert (obs["tutor_0"]["robot_look"], obs["tutor_0"]["robot_ask"]) == (3, 0)
    obs, *_, info = env.step({"robot": 1})  # a plain move signals nothing new
    assert info["robot"]["effort"]["robot_looks"] == 1
    assert info["robot"]["effort"]["robot_asks"] == 1
    assert env.effort()["pointing"] == 0


@pytest.mark.parametrize(
    "action, match",
    [
        ({"look": 1}, "expected a dict with 'move'"),
        ({"move": 1, "shout": 1}, "expected a dict with 'move'"),
        ({"move": 1, "ask": 7}, r"ask=7: expected an int in \[0, 4\)"),
        ({"move": 1, "look": -1}, r"look=-1: expected an int"),
    ],
)
def test_a_wrong_robot_signal_is_an_action_error_naming_the_key(action, match):
    with pytest.raises(ActionError, match=match):
        scene().step({"robot": action})


def test_the_scene_with_robot_signals_passes_pettingzoo_api_test():
    parallel_api_test(hri.make("grid/fetch-v0", robot_signals=True), num_cycles=50)
