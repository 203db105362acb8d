"""Tabular temporal-difference control and prediction.

Control (Sutton & Barto 2018, ch. 6): one update rule, three targets::

    Q(s, a) += alpha * (target - Q(s, a))
    q_learning      target = r + gamma * max_a' Q(s', a')                 (eq. 6.8)
    sarsa           target = r + gamma * Q(s', a')        a' executed next (eq. 6.7)
    expected_sarsa  target = r + gamma * sum_a' pi(a'|s') Q(s', a')        (eq. 6.9)

with ``gamma * (...) = 0`` when ``s'`` is terminal. Prediction: TD(0),
``V(s) += alpha * (r + gamma V(s') - V(s))`` (eq. 6.2), and constant-alpha
Monte Carlo, ``V(S_t) += alpha * (G_t - V(S_t))`` after the episode (eq. 6.1);
together they reproduce the random walk of Example 6.2.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Literal

import numpy as np

from agents.rl.exact import np_max
from agents.rl.tables import ActionValueTable, StateValueTable

__all__ = ["METHODS", "ConstantAlphaMC", "TD0Prediction", "TDControl"]

Method = Literal["q_learning", "sarsa", "expected_sarsa"]
METHODS: tuple[str, ...] = ("q_learning", "sarsa", "expected_sarsa")


class TDControl:
    """Q-learning, Sarsa or expected Sarsa on an :class:`ActionValueTable`.

    Parameters
    ----------
    n_actions : number of discrete actions.
    method : ``"q_learning"``, ``"sarsa"`` or ``"expected_sarsa"``.
    alpha : step size in (0, 1].
    gamma : discount in [0, 1].
    q_init : initial value of every ``Q(s, a)``.
    """

    def __init__(
        self,
        n_actions: int,
        method: Method = "q_learning",
        alpha: float = 0.1,
        gamma: float = 0.99,
        q_init: float = 0.0,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {gamma}")
        self.method = method
        self.alpha = float(alpha)
        self.gamma = float(gamma)
        self.q = ActionValueTable(n_actions, init=q_init)

    def target(
        self,
        reward: float,
        next_state: Hashable,
        terminal: bool,
        next_action: int | None = None,
        next_probs: np.ndarray | None = None,
    ) -> float:
        """The TD target of one transition (see the module docstring).

        ``next_action`` is required by Sarsa and ``next_probs`` ``(n_actions,)``
        (the policy at ``next_state``) by expected Sarsa, unless ``terminal``.
        Sarsa given ``next_probs`` but no ``next_action`` bootstraps on the
        expectation (a truncated episode has no next action).
        """
        if terminal:
            return float(reward)
        vals = self.q.values(next_state)
        if self.method == "q_learning":
            boot = np_max(vals)
        elif self.method == "sarsa" and next_action is not None:
            boot = vals[next_action]
        elif self.method == "sarsa" and next_probs is None:
            raise ValueError("sarsa needs the next executed action (next_action)")
        else:  # expected Sarsa, or Sarsa without a next action (an episode cut short)
            if next_probs is None:
                raise ValueError("expected_sarsa needs the policy at the next state (next_probs)")
            boot = float(np.dot(next_probs, np.array(vals)))
        return float(reward) + self.gamma * float(boot)

    def update(
        self,
        state: Hashable,
        action: int,
        reward: float,
        next_state: Hashable,
        terminal: bool,
        next_action: int | None = None,
        next_probs: np.ndarray | None = None,
    ) -> float:
        """Apply one TD update; return the TD error ``target - Q(s, a)``."""
        delta = self.target(reward, next_state, terminal, next_action, next_probs) - self.q.get(
            state, action
        )
        self.q.add(state, action, self.alpha * delta)
        return delta

    def add_reward(self, state: Hashable, action: int, extra_reward: float) -> None:
        """Credit ``extra_reward`` to a past transition from ``(state, action)``.

        The TD update is linear in the reward, so adding ``alpha * extra`` to
        ``Q(s, a)`` is what that transition's update would have done had its
        reward been ``r + extra``. Used by delayed reward shaping.
        """
        self.q.add(state, action, self.alpha * float(extra_reward))


class TD0Prediction:
    """TD(0) evaluation of the policy that generates the transitions (S&B eq. 6.2)."""

    def __init__(self, alpha: float = 0.1, gamma: float = 1.0, v_init: float = 0.0) -> None:
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        self.alpha = float(alpha)
        self.gamma = float(gamma)
        self.v = StateValueTable(init=v_init)

    def start_episode(self) -> None:
        pass

    def update(self, state: Hashable, reward: float, next_state: Hashable, terminal: bool) -> float:
        """One TD(0) step; returns the TD error. A terminal ``next_state`` has value 0."""
        boot = 0.0 if terminal else self.gamma * self.v[next_state]
        delta = float(reward) + boot - self.v[state]
        self.v[state] = self.v[state] + self.alpha * delta
        return delta

    def end_episode(self) -> None:
        pass


class ConstantAlphaMC:
    """Every-visit constant-alpha Monte Carlo (S&B eq. 6.1): updates when the episode ends."""

    def __init__(self, alpha: float = 0.1, gamma: float = 1.0, v_init: float = 0.0) -> None:
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        self.alpha = float(alpha)
        self.gamma = float(gamma)
        self.v = StateValueTable(init=v_init)
        self._episode: list[tuple[Hashable, float]] = []

    def start_episode(self) -> None:
        self._episode = []

    def update(self, state: Hashable, reward: float, next_state: Hashable, terminal: bool) -> float:
        """Record one step; the values change only in :meth:`end_episode`. Returns 0."""
        self._episode.append((state, float(reward)))
        return 0.0

    def end_episode(self) -> None:
        """Back up the return ``G_t`` of every visited state, latest first."""
        g = 0.0
        for state, reward in reversed(self._episode):
            g = reward + self.gamma * g
            self.v[state] = self.v[state] + self.alpha * (g - self.v[state])
        self._episode = []
