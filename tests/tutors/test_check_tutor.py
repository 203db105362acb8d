"""hri.testing.check_tutor: built-ins pass on every scene; every message fails on a broken double."""

from __future__ import annotations

import random
from typing import Any, ClassVar

import numpy as np
import pytest
from pydantic import Field

import hri
from hri import registry
from hri.errors import PluginLoadError
from hri.testing import TutorCheckError, check_tutor, rollout
from hri.tutor_api import Tutor, TutorParams, no_cue

BUILTINS = registry.names("hri.tutors")


def _budget(scene_id: str) -> dict[str, int]:
    """Steps per check: physics scenes (tabletop) are ~100x slower per step than grid ones."""
    if scene_id.startswith("tabletop/"):
        return {"n_steps": 5, "n_episodes": 1}
    return {"n_steps": 40, "n_episodes": 2}


@pytest.mark.parametrize("scene_id", hri.scene_ids())
@pytest.mark.parametrize("name", BUILTINS)
def test_every_builtin_passes_on_every_scene(name, scene_id):
    check_tutor(registry.load("hri.tutors", name), scene_id, name=name, **_budget(scene_id))


def test_builtins_cover_the_brief():
    assert BUILTINS == ["demonstrator", "feedback", "gazer", "human", "pointer", "silent"]
    for name in BUILTINS:
        desc = registry.load("hri.tutors", name).description
        assert desc and "\n" not in desc and len(desc) <= 100, (name, desc)


class Base(Tutor):
    """A correct tutor that points at the target; the doubles below break one thing each."""

    channels: ClassVar[frozenset[str]] = frozenset({"point"})
    description: ClassVar[str] = "a test double"

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        return {**no_cue(), "point": int(observation["target"])}


def test_the_correct_double_passes():
    check_tutor(Base)


def test_check_error_is_an_assertion_and_a_plugin_load_error():
    assert issubclass(TutorCheckError, AssertionError)
    assert issubclass(TutorCheckError, PluginLoadError)


class BadChannels(Base):
    channels: ClassVar[frozenset[str]] = frozenset({"point", "speech"})


class NoDescription(Base):
    description: ClassVar[str] = ""


class TwoLineDescription(Base):
    description: ClassVar[str] = "line one\nline two"


class UndocumentedParams(TutorParams):
    rate: float = 0.5


class Undocumented(Base):
    Params = UndocumentedParams


class RequiredParams(TutorParams):
    rate: float = Field(description="a rate with no default")


class Required(Base):
    Params = RequiredParams


class FailingInit(Base):
    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        raise ValueError("needs a map file")


class BadBody(Base):
    def body_options(self) -> dict[str, float]:
        return {"point_noise": -1.0}


class ReturnsList(Base):
    def act(self, observation):
        return [0, 0, 1, 0]


class MissingKey(Base):
    def act(self, observation):
        return {"point": int(observation["target"]), "gaze": 0, "feedback": 1}


class FloatValue(Base):
    def act(self, observation):
        return {**no_cue(), "point": 1.0}


class OutOfSpace(Base):
    def act(self, observation):
        return {**no_cue(), "point": len(observation["referents"]) + 5}


class Undeclared(Base):
    def act(self, observation):
        return {**no_cue(), "point": int(observation["target"]), "feedback": 2}


class GlobalNumpy(Base):
    def act(self, observation):
        if np.random.random() < 0.5:  # the mistake under test
            return no_cue()
        return super().act(observation)


class GlobalRandomInReset(Base):
    def reset(self, generator):
        super().reset(generator)
        random.random()  # the mistake under test


class Unseeded(Base):
    def reset(self, generator):
        super().reset(np.random.default_rng())  # ignores the given generator: the mistake

    def act(self, observation):
        return {**no_cue(), "point": int(self.rng.integers(len(observation["referents"]) + 1))}


class HiddenState(Base):
    """Deterministic given its state, but the state leaks across instances (a class attribute)."""

    made = 0

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        HiddenState.made += 1

    def act(self, observation):
        return {**no_cue(), "point": HiddenState.made % 2}


@pytest.mark.parametrize(
    "cls,message",
    [
        (BadChannels, r"tutor 'BadChannels' failed check_tutor: .*unknown channels \['speech'\]"),
        (
            NoDescription,
            r"tutor 'NoDescription' failed check_tutor: description must be one non-empty line",
        ),
        (
            TwoLineDescription,
            r"description must be one non-empty line .* got 'line one\\nline two'",
        ),
        (Undocumented, r"Params.rate has no description"),
        (Required, r"Params.rate has no default"),
        (
            FailingInit,
            r"tutor 'FailingInit' failed check_tutor: cannot be created with params \{\}: needs a map",
        ),
        (BadBody, r"failed check_tutor: body_options\(\)\['point_noise'\] must be a number >= 0"),
        (
            ReturnsList,
            r"act\(\) must return a dict of channel -> int, got list \(episode 0, step 0\)",
        ),
        (
            MissingKey,
            r"act\(\) must return exactly the keys .* \(missing \['demo'\], unknown \[\]\)",
        ),
        (FloatValue, r"action\['point'\] must be an int, got float 1.0 \(episode 0, step 0\)"),
        (
            OutOfSpace,
            r"action\['point'\]=13 is outside the scene's tutor action space Discrete\(9\)",
        ),
        (
            Undeclared,
            r"uses channel 'feedback' \(action\['feedback'\]=2\) \(episode 0, step 0\) but declares channels=\['point'\]",
        ),
        (
            GlobalNumpy,
            r"tutor 'GlobalNumpy' failed check_tutor: act\(\) used the global random state",
        ),
        (GlobalRandomInReset, r"reset\(\) used the global random state"),
        (Unseeded, r"tutor 'Unseeded' failed check_tutor: is not deterministic: .* differ at step"),
        (
            HiddenState,
            r"is not deterministic: two fresh instances with the same seeds differ at step 0",
        ),
    ],
)
def test_every_checker_message_fails_on_a_broken_double(cls, message):
    with pytest.raises(TutorCheckError, match=message):
        check_tutor(cls)


def test_check_tutor_names_the_plugin_as_registered():
    with pytest.raises(TutorCheckError, match=r"tutor 'acme-pointer' failed check_tutor"):
        check_tutor(OutOfSpace, name="acme-pointer")


def test_check_tutor_uses_given_params_and_scene_options():
    from tutors.pointer import Pointer

    with pytest.raises(TutorCheckError, match=r"cannot be created with params \{'lag': -1\}"):
        check_tutor(Pointer, params={"lag": -1})
    check_tutor(Pointer, "grid/sort-v0", params={"lag": 0}, scene_options={"layout": "open"})


def test_rollout_is_reproducible_and_reports_executed_optimality():
    from tutors.silent import Silent

    seed = 11
    print("seed", seed)
    a = rollout(Silent(), hri.make("grid/fetch-v0"), [seed, seed + 1], max_steps=30)
    b = rollout(Silent(), hri.make("grid/fetch-v0"), [seed, seed + 1], max_steps=30)
    assert [s.robot_action for s in a] == [s.robot_action for s in b]
    assert len(a) == 60
    for s in a:
        optimal = bool(s.tutor_obs["optimal_actions"][s.robot_action])
        assert s.next_tutor_obs["last_action_optimal"] == (1 if optimal else 2)


@pytest.mark.skipif("tabletop/pick-place-v0" not in hri.scene_ids(), reason="no tabletop scene")
def test_check_tutor_drives_a_continuous_robot():
    """Velocity mode: the random robot samples the Box action space; tutors judge skills."""
    check_tutor(
        registry.load("hri.tutors", "human"),
        "tabletop/pick-place-v0",
        n_steps=3,
        n_episodes=1,
        scene_options={"action_mode": "velocity"},
        name="human",
    )
