"""hri.testing.check_learner: shipped learners pass; every message fails on a broken double."""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from pydantic import BaseModel, Field

from hri import registry
from hri.learner_api import Learner, LearnerParams
from hri.testing import LearnerCheckError, check_learner


class Good(Learner):
    """Acts from its generator; learns a count; saves and loads it."""

    description: ClassVar[str] = "a well-behaved double"

    def act(self, observation):
        return int(self.rng.integers(self.action_space.n))

    def observe(self, observation, reward, terminated, truncated, info):
        self.seen = getattr(self, "seen", 0) + 1

    def stats(self):
        return {"seen": float(getattr(self, "seen", 0))}

    def save(self, path):
        Path(path).write_text(str(getattr(self, "seen", 0)))

    def load(self, path):
        self.seen = int(Path(path).read_text())
        return self


def test_a_good_double_and_its_instance_pass():
    check_learner(Good)
    check_learner(Good())


@pytest.mark.parametrize("learner", ["random", "tabular", "combined_cells", "combined"])
def test_shipped_learners_pass(learner):
    check_learner(registry.load("hri.learners", learner), n_steps=25)


def test_a_planner_passes_on_a_scene_with_a_model():
    planner = registry.load("hri.learners", "value_iteration")
    check_learner(planner, "classic/gridworld-4x3-v0", n_steps=25)


class NotALearner:
    description = "x"


class NoAct(Learner):
    description: ClassVar[str] = "never acts"


class TwoLines(Good):
    description: ClassVar[str] = "one\ntwo"


class LooseParams(BaseModel):
    rate: float = Field(0.1, description="a rate")


class Loose(Good):
    Params: ClassVar[type] = LooseParams


class UndocumentedParams(LearnerParams):
    rate: float = 0.1


class Undocumented(Good):
    Params: ClassVar[type] = UndocumentedParams


class NoModel(Good):
    requires_model: ClassVar[bool] = True


class OnlySaves(Learner):
    description: ClassVar[str] = "saves but cannot load"

    def act(self, observation):
        return 0

    def save(self, path):
        Path(path).write_text("x")


class OutOfSpace(Good):
    def act(self, observation):
        return 99


class FloatAction(Good):
    def act(self, observation):
        return 2.7


class BadStats(Good):
    def stats(self):
        return {"ok": 1.0, "bad": "high"}


class BadSegmentation(Good):
    def demo_segmentation(self):
        return [[0, 0, 1]]


class GlobalRandom(Good):
    def act(self, observation):
        return random.randrange(self.action_space.n)


class Unseeded(Good):
    made = 0

    def setup(self, observation_space, action_space, generator):
        super().setup(observation_space, action_space, generator)
        Unseeded.made += 1
        self.rng = np.random.default_rng(Unseeded.made)


class LoadsNothing(Good):
    def load(self, path: Any):
        return None


class Planner(Learner):
    description: ClassVar[str] = "needs a model"
    requires_model: ClassVar[bool] = True

    def set_model(self, transitions, rewards, discount):
        self.policy_ = np.zeros(transitions.shape[0], int)

    def act(self, observation):
        return 0


@pytest.mark.parametrize(
    ("double", "scene", "message"),
    [
        (NotALearner, None, r"'NotALearner' failed check_learner: must be a subclass of hri"),
        (NoAct, None, r"does not implement act\(observation\)"),
        (TwoLines, None, r"description must be one non-empty line"),
        (Loose, None, r"Params must be a pydantic model|Params must forbid unknown keys"),
        (Undocumented, None, r"Params.rate has no description"),
        (NoModel, None, r"sets requires_model = True but does not implement set_model\(\)"),
        (OnlySaves, None, r"implements only one of save\(\) and load\(\)"),
        (OutOfSpace, None, r"act\(\) returned an action outside the robot's space: .*= 99"),
        (FloatAction, None, r"outside the robot's space: .*2\.7: not an integer"),
        (BadStats, None, r"stats\(\)\['bad'\] = 'high' is not a number \(after episode 0\)"),
        (BadSegmentation, None, r"demo_segmentation\(\) must return a list of 1-D arrays"),
        (GlobalRandom, None, r"act\(\) used the global random state"),
        (Unseeded, None, r"is not deterministic: two fresh learners with the same seed differ"),
        (LoadsNothing, None, r"load\(\) must return the learner \(self\), got None"),
        (Planner, "grid/fetch-v0", r"requires a model but 'grid/fetch-v0' has none"),
    ],
)
def test_every_message_fails_on_a_broken_double(double, scene, message):
    with pytest.raises(LearnerCheckError, match=message):
        check_learner(double, scene or "grid/fetch-v0", n_steps=15)


def test_bad_params_name_the_learner():
    with pytest.raises(LearnerCheckError, match=r"cannot be created with params \{'nope': 1\}"):
        check_learner(Good, params={"nope": 1})
