"""Feedback strategies, selectable by name (:func:`make_strategy`).

=================  ==================================================  =========================
name               what feedback does                                  source
=================  ==================================================  =========================
none               nothing (the baseline)
reward_shaping     ``r' = r + beta * h`` on the judged step             Knox & Stone 2012 (naive)
policy_shaping     Advise: ``pi ∝ pi_Q * P(a optimal | delta, C)``      Griffith et al. 2013
action_biasing     explore on ``Q + w H``, ``w`` annealed               Knox & Stone 2012
control_sharing    ``argmax H`` with probability ``p``, annealed        Knox & Stone 2012
tamer              act on the learned human-reward model ``H``          Knox & Stone 2009
=================  ==================================================  =========================
"""

from __future__ import annotations

from typing import Any

from agents.rl.feedback.advise import PolicyShaping, advise_probability
from agents.rl.feedback.base import Credited, Explore, FeedbackStrategy, NoFeedback
from agents.rl.feedback.shaping import RewardShaping
from agents.rl.feedback.tamer import ActionBiasing, ControlSharing, HumanRewardModel, Tamer

__all__ = [
    "STRATEGIES",
    "ActionBiasing",
    "ControlSharing",
    "Credited",
    "Explore",
    "FeedbackStrategy",
    "HumanRewardModel",
    "NoFeedback",
    "PolicyShaping",
    "RewardShaping",
    "Tamer",
    "advise_probability",
    "make_strategy",
]

STRATEGIES: dict[str, type[FeedbackStrategy]] = {
    cls.name: cls
    for cls in (NoFeedback, RewardShaping, PolicyShaping, ActionBiasing, ControlSharing, Tamer)
}


def make_strategy(name: str, **params: Any) -> FeedbackStrategy:
    """The strategy called ``name`` with its constructor parameters."""
    try:
        cls = STRATEGIES[name]
    except KeyError:
        raise ValueError(
            f"unknown feedback strategy {name!r}; expected one of {sorted(STRATEGIES)}"
        ) from None
    return cls(**params)
