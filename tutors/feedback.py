"""``feedback``: evaluative feedback on the robot's last action (+1 optimal, -1 not).

The simulated oracle teacher of Griffith et al. (2013, "Policy Shaping:
Integrating Human Feedback with Reinforcement Learning", NeurIPS): a label on
each action with probability ``likelihood`` (L), right with probability
``consistency`` (C). With the defaults (C = L = 1) the feedback equals the
optimality of the action: ``observation["last_action_optimal"]``. For delays,
biases and fatigue use the ``human`` tutor.
"""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import Field

from hri.tutor_api import Tutor, TutorParams, no_cue
from tutors.observation import evaluation, feedback_action
from tutors.teacher_model import label

__all__ = ["FeedbackParams", "FeedbackTutor"]


class FeedbackParams(TutorParams):
    consistency: float = Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="C: probability a given label is right (Griffith et al. 2013)",
    )
    likelihood: float = Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="L: probability of labelling an action at all (Griffith et al. 2013)",
    )
    judge_demonstrations: bool = Field(
        False, description="also label actions a tutor demonstrated (default: only the robot's own)"
    )


class FeedbackTutor(Tutor):
    """+1/-1 on each robot action by its optimality, with consistency C and likelihood L."""

    channels: ClassVar[frozenset[str]] = frozenset({"feedback"})
    description: ClassVar[str] = (
        "+1/-1 on the robot's last action by its optimality (options: C, L)"
    )
    Params = FeedbackParams
    params: FeedbackParams

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        action = no_cue()
        value = evaluation(observation)
        if value == 0 or (observation["demonstrated"] and not self.params.judge_demonstrations):
            return action
        value = label(value, self.params.consistency, self.params.likelihood, self.rng)
        if value:
            action["feedback"] = feedback_action(value)
        return action
