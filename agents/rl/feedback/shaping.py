"""Reward shaping with evaluative feedback: ``r' = r + beta * h``.

Source: the "naive" integration of human reward in Knox & Stone (2012),
"Reinforcement learning from simultaneous human and MDP reward", AAMAS
(TAMER+RL, its technique 1 with the raw signal in place of ``H``); also Isbell
et al. (2001), Cobot; Thomaz & Breazeal (2006), "Reinforcement learning with
human teachers".

Feedback arrives after the step it judges, so the shaping term is credited to
that past transition: TD updates are linear in ``r``, and
:meth:`TDControl.add_reward` adds ``alpha * beta * h * w`` to ``Q(s, a)`` for
each credited ``(s, a, w)``, which is what the transition's own update would
have done with the shaped reward.
"""

from __future__ import annotations

from agents.rl.feedback.base import Credited, FeedbackStrategy
from agents.rl.td import TDControl

__all__ = ["RewardShaping"]


class RewardShaping(FeedbackStrategy):
    """``r' = r + beta * h``, credited to the judged step(s).

    Parameters
    ----------
    beta : weight of one feedback unit, in reward units.
    """

    name = "reward_shaping"

    def __init__(self, beta: float = 1.0) -> None:
        self.beta = beta

    def give(self, credited: Credited, h: float, td: TDControl) -> None:
        super().give(credited, h, td)
        for state, action, weight in credited:
            td.add_reward(state, action, self.beta * h * weight)
