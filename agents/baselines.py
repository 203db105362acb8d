"""Baseline learners that need no learning machinery."""

from __future__ import annotations

from typing import Any

from hri.learner_api import Learner

__all__ = ["RandomLearner"]


class RandomLearner(Learner):
    """Acts uniformly at random (from its generator); learns nothing. The floor of every plot."""

    description = "uniformly random actions; learns nothing (a floor for comparisons)"

    def act(self, observation: dict[str, Any]) -> int:
        return int(self.rng.integers(self.action_space.n))
