"""Policy shaping with Advise (Griffith et al. 2013).

Source: S. Griffith, K. Subramanian, J. Scholz, C. Isbell, A. Thomaz (2013),
"Policy Shaping: Integrating Human Feedback with Reinforcement Learning",
NeurIPS. For each ``(s, a)`` the feedback count ``delta = #pos - #neg`` and the
teacher's consistency ``C`` (probability a label is right) give::

    P(a optimal | feedback) = C**delta / (C**delta + (1 - C)**delta)       (eq. 2)
                            = sigmoid(delta * log(C / (1 - C)))

and the action distribution is the product with the RL policy,
``pi(a) ∝ pi_Q(a) * P(a optimal | feedback)`` (eq. 3; pi_Q is Boltzmann of Q
in the paper, here whatever exploration rule the learner uses).

``C`` is fixed, or estimated online as the mean of a Beta posterior on
"a label is right", with evidence from either

- ``"self_agreement"``: a new label on ``(s, a)`` agrees with the sign of
  the counts already there (needs no Q values; converges to ``C`` as the
  majority becomes reliable), or
- ``"greedy_agreement"``: a label agrees with the current greedy policy of
  Q (``+1`` on a greedy action or ``-1`` on a non-greedy one), counted only
  where the greedy action is unique.

The estimate is clipped to ``[0.5, 0.99]``: below 0.5 the labels would be
read inverted, and 1 would make a single label a certainty.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Literal

import numpy as np

from agents.rl.feedback.base import Credited, Explore, FeedbackStrategy
from agents.rl.tables import ActionValueTable
from agents.rl.td import TDControl

__all__ = ["PolicyShaping", "advise_probability"]

C_MIN, C_MAX = 0.5, 0.99


def advise_probability(delta: np.ndarray, consistency: float) -> np.ndarray:
    """``P(a optimal | delta)`` elementwise (Griffith et al. 2013, eq. 2)."""
    c = float(np.clip(consistency, 1e-12, 1.0 - 1e-12))
    z = np.asarray(delta, float) * np.log(c / (1.0 - c))
    return 0.5 * (1.0 + np.tanh(0.5 * z))  # the logistic function, overflow-free


class PolicyShaping(FeedbackStrategy):
    """Advise: multiply the Q policy by the feedback policy.

    Parameters
    ----------
    consistency : the teacher's C in (0.5, 1); ``None`` estimates it online.
    estimate : ``"self_agreement"`` or ``"greedy_agreement"`` (see module docstring).
    prior : ``(a, b)`` of the Beta prior on C (prior mean ``a / (a + b)``).
    """

    name = "policy_shaping"

    def __init__(
        self,
        consistency: float | None = None,
        estimate: Literal["self_agreement", "greedy_agreement"] = "self_agreement",
        prior: tuple[float, float] = (2.0, 1.0),
    ) -> None:
        self.consistency = consistency
        self.estimate = estimate
        self.prior = prior

    def setup(self, n_actions: int) -> None:
        super().setup(n_actions)
        if self.consistency is not None and not 0.0 < self.consistency < 1.0:
            raise ValueError(f"consistency must be in (0, 1), got {self.consistency}")
        if self.estimate not in ("self_agreement", "greedy_agreement"):
            raise ValueError(
                f"estimate must be 'self_agreement' or 'greedy_agreement', got {self.estimate!r}"
            )
        self.delta_ = ActionValueTable(n_actions, init=0.0)
        self.agree_, self.disagree_ = float(self.prior[0]), float(self.prior[1])

    @property
    def consistency_(self) -> float:
        """The C in use: the fixed value, or the clipped Beta posterior mean."""
        if self.consistency is not None:
            return float(self.consistency)
        return float(np.clip(self.agree_ / (self.agree_ + self.disagree_), C_MIN, C_MAX))

    def give(self, credited: Credited, h: float, td: TDControl) -> None:
        super().give(credited, h, td)
        sign = float(np.sign(h))
        for state, action, weight in credited:
            if self.estimate == "self_agreement":
                before = self.delta_.get(state, action)
                if before != 0.0:
                    self._count(np.sign(before) == sign, weight)
            else:
                q = td.q.row(state)
                greedy = np.flatnonzero(q >= q.max() - 1e-12)
                if greedy.size == 1:
                    self._count((action == greedy[0]) == (sign > 0), weight)
            self.delta_.add(state, action, sign * weight)

    def _count(self, agreed: bool, weight: float) -> None:
        if agreed:
            self.agree_ += weight
        else:
            self.disagree_ += weight

    def feedback_policy(self, state: Hashable) -> np.ndarray:
        """``(n_actions,)`` P(a optimal | feedback at ``state``), not normalised."""
        return advise_probability(self.delta_.row(state), self.consistency_)

    def action_probs(self, state: Hashable, q_values: np.ndarray, explore: Explore) -> np.ndarray:
        p = explore(q_values) * self.feedback_policy(state)
        total = p.sum()
        return p / total if total > 0 else explore(q_values)

    def stats(self) -> dict[str, float]:
        return {**super().stats(), "consistency": self.consistency_}
