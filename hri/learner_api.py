"""The learner plugin protocol: how a robot learner meets the run loop.

The run loop calls, per run::

    learner.setup(observation_space, action_space, generator)
    for each episode:
        learner.start_episode(obs)
        while not done:
            a = learner.act(obs)                  # may be overridden by a demonstration
            obs, r, term, trunc, info = scene.step(...)
            learner.observe(obs, r, term, trunc, info)
        learner.end_episode()

The learner sees only the robot's observation: its own state, the objects it
can see, the perceived rays, feedback values, and whether the step was
demonstrated (``obs["demonstrated"] == 1``; the executed action is
``obs["last_action"] - 1``). ``info`` carries the executed action too, never
the task or the phase (those are for scoring only and are removed by the run
loop).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import BaseModel, ConfigDict

__all__ = ["Learner", "LearnerParams", "demo_features"]


def demo_features(observation: dict[str, Any]) -> np.ndarray | None:
    """What a demonstration records of the robot each step: ``(dim + 1,)`` float,
    its ``position`` then its holding state (1.0 while holding anything, else 0.0).

    None for an observation without a ``position`` (e.g. the tabletop's). The run
    loop records these to score segmentations; learners record the same.
    """
    if "position" not in observation:
        return None
    pos = np.asarray(observation["position"], dtype=float).ravel()
    holding = float(int(np.asarray(observation.get("holding", 0)).ravel()[0]) > 0)
    return np.append(pos, holding)


class LearnerParams(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Learner:
    """Base class of robot learners (see the module docstring for the protocol)."""

    description: ClassVar[str] = ""
    Params: ClassVar[type[LearnerParams]] = LearnerParams

    def __init__(self, **params: Any) -> None:
        self.params = self.Params(**params)

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        self.observation_space = observation_space
        self.action_space = action_space
        self.rng = generator

    def start_episode(self, observation: dict[str, Any]) -> None:
        pass

    def act(self, observation: dict[str, Any]) -> int:
        raise NotImplementedError

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        pass

    def end_episode(self) -> None:
        pass

    def stats(self) -> dict[str, float]:
        """Per-episode figures for the results table (e.g. segmentation F1)."""
        return {}
