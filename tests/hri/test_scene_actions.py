"""Checked actions (issue 14, item 3): a wrong action is one ActionError naming the agent,
the key, the value and the space -- in every scene, in the tutor session and in check_tutor."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from hri.errors import HRIError
from hri.scenes.actions import ActionError
from hri.testing import TutorCheckError, check_tutor
from hri.tutor_api import Tutor, no_cue

SCENES = ["grid/fetch-v0", "classic/cliff-walking-v0"]


def scene(scene_id: str):
    env = hri.make(scene_id, n_tutors=1)
    env.reset(seed=0)
    return env


def test_action_error_is_an_hri_error():
    assert issubclass(ActionError, HRIError) and issubclass(ActionError, ValueError)


@pytest.mark.parametrize("scene_id", SCENES)
@pytest.mark.parametrize(
    ("tutor_action", "message"),
    [
        ({"feedback": -1}, r"tutor_0\['feedback'\] = -1: out of range; expected .*Discrete\(3\)"),
        ({"feedback": -3}, r"tutor_0\['feedback'\] = -3: out of range"),
        ({"point": 99}, r"tutor_0\['point'\] = 99: out of range"),
        ({"gaze": 1.0}, r"tutor_0\['gaze'\] = 1.0: not an integer \(float\)"),
        ({"demo": True}, r"tutor_0\['demo'\] = True: not an integer \(bool\)"),
        ({"demo": None}, r"missing keys \['demo'\], unknown keys \[\]"),
        ({"nod": 1}, r"missing keys \[\], unknown keys \['nod'\]"),
    ],
)
def test_wrong_tutor_actions_raise_one_action_error(scene_id, tutor_action, message):
    env = scene(scene_id)
    action = {**no_cue(), **tutor_action}
    action = {k: v for k, v in action.items() if v is not None}
    with pytest.raises(ActionError, match=message) as info:
        env.step({"robot": 0, "tutor_0": action})
    assert info.value.agent == "tutor_0"


@pytest.mark.parametrize("scene_id", SCENES)
@pytest.mark.parametrize(
    ("robot", "message"),
    [
        (2.7, r"action of robot = 2.7: not an integer \(float\)"),
        ("3", r"action of robot = '3': not an integer \(str\)"),
        (True, r"action of robot = True: not an integer \(bool\)"),
        (-1, r"action of robot = -1: out of range; expected an element of Discrete"),
        (np.array([1, 2]), r"not an integer \(ndarray\)"),
    ],
)
def test_wrong_robot_actions_raise_one_action_error(scene_id, robot, message):
    env = scene(scene_id)
    with pytest.raises(ActionError, match=message):
        env.step({"robot": robot, "tutor_0": no_cue()})


@pytest.mark.parametrize("robot", [np.int64(1), np.array(1), 1])
def test_integer_robot_actions_of_any_integer_type_are_accepted(robot):
    env = scene("grid/fetch-v0")
    obs, *_ = env.step({"robot": robot, "tutor_0": no_cue()})
    assert obs["robot"]["last_action"] == 2


def test_unknown_agents_are_refused():
    env = scene("grid/fetch-v0")
    with pytest.raises(ActionError, match=r"actions for unknown agents \['tutor_7'\]"):
        env.step({"robot": 0, "tutor_7": no_cue()})


def test_a_missing_tutor_action_is_silence_and_a_missing_robot_action_is_action_0():
    env = scene("grid/fetch-v0")
    obs, *_ = env.step({})
    assert obs["robot"]["last_action"] == 1 and env.effort()["pointing"] == 0


def test_velocity_commands_are_checked_against_the_box():
    env = hri.make("tabletop/pick-place-v0", action_mode="velocity", n_tutors=1)
    try:
        env.reset(seed=0)
        for bad, message in [
            (np.zeros(3, np.float32), r"shape \(3,\), not \(4,\)"),
            (np.array([2.0, 0, 0, 0], np.float32), r"outside the bounds"),
            (np.array([np.nan, 0, 0, 0]), r"outside the bounds \(or not finite\)"),
            ("fast", r"not numeric|shape"),
        ]:
            with pytest.raises(ActionError, match=message):
                env.step({"robot": bad, "tutor_0": no_cue()})
        obs, *_ = env.step({"robot": np.array([0.5, 0, 0, -1.0], np.float32), "tutor_0": no_cue()})
        assert obs["robot"]["ee"].shape == (3,)
    finally:
        env.close()


class MinusOne(Tutor):
    """Negative feedback written as the value -1 instead of the index 0."""

    channels = frozenset({"feedback"})
    description = "feedback -1 as a value"

    def act(self, observation):
        return {**no_cue(), "feedback": -1}


class ZeroMeansNone(Tutor):
    """The feedback trap: 0 meant as "no feedback" is negative feedback."""

    channels = frozenset({"feedback"})
    description = "feedback 0 for none"

    def act(self, observation):
        return {"point": 0, "gaze": 0, "feedback": 0, "demo": 0}


def test_check_tutor_refuses_a_feedback_value_outside_the_space():
    with pytest.raises(TutorCheckError, match=r"action\['feedback'\]=-1 is outside the scene's"):
        check_tutor(MinusOne)


def test_check_tutor_catches_the_feedback_encoding_trap():
    with pytest.raises(TutorCheckError, match=r"feedback=0\) at the first step of every episode"):
        check_tutor(ZeroMeansNone)
