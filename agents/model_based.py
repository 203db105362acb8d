"""A planning learner: value iteration on a scene's exact model.

For the textbook checks (the CS188 4x3 gridworld, Sutton & Barto's MDPs), a
learner that is *given* the model: the run loop hands it the scene's
``model_arrays()`` (transition tensor and expected rewards) and ``discount``
because the class sets ``requires_model = True``. It is the ground-truth
planner against which learned values are compared, not a social learner.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from pydantic import Field

from agents.rl.planning import value_iteration
from hri.learner_api import Learner, LearnerParams

__all__ = ["ValueIterationLearner"]


class ValueIterationParams(LearnerParams):
    gamma: float | None = Field(
        None, ge=0.0, le=1.0, description="discount (None: the scene's own)"
    )
    theta: float = Field(1e-10, gt=0.0, description="stop when no value changes by more than this")
    report_states: list[int] | None = Field(
        None, description="states whose V* stats() reports (None: all)"
    )


class ValueIterationLearner(Learner):
    """Value iteration (S&B 4.4) on the scene's exact model; acts greedily on Q*."""

    description: ClassVar[str] = (
        "value iteration on the scene's exact model (textbook checks; needs a model)"
    )
    Params: ClassVar[type] = ValueIterationParams
    params: ValueIterationParams
    requires_model: ClassVar[bool] = True

    def set_model(self, transitions: np.ndarray, rewards: np.ndarray, discount: float) -> None:
        """``transitions``: ``(S, A, S)``; ``rewards``: ``(S, A)`` expected reward."""
        p = self.params
        self.gamma_ = discount if p.gamma is None else p.gamma
        self.values_, self.policy_ = value_iteration(
            transitions, rewards, self.gamma_, theta=p.theta
        )

    def act(self, observation: dict[str, Any]) -> int:
        return int(self.policy_[int(observation["state"])])

    def stats(self) -> dict[str, float]:
        states = self.params.report_states or range(len(self.values_))
        return {f"V[{s}]": round(float(self.values_[s]), 6) for s in states}
