"""The ``maxent_irl`` learner: maximum-entropy IRL from the tutor's demonstrations on a
scene's exact model, then value iteration on the learned reward.

Protocol: the run loop hands the learner the scene's transitions (``requires_model``).
During demonstration episodes it records each demonstrated step as
``(state, executed action)``; after every episode that had some, it refits the
reward (:func:`agents.irl.maxent.maxent_irl`, warm-started from the last weights)
and plans on it by value iteration with the same discount, with a small extra cost
per step (``plan_step_cost``): the learned costs of the states a demonstration
walks through can be 0, and without it a plan could loop among them for free. It acts greedily on the
plan (ties broken by the run's generator), uniformly at random before any
demonstration.

The scene's true reward, which ``set_model`` also receives, is **never used to
learn**: it only feeds the evaluation columns of :meth:`MaxEntIRLLearner.stats`
(``reward_corr``, ``agreement``), which a real robot could not compute.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Literal

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.irl.maxent import absorbing_states, feature_tensor, maxent_irl, soft_passes
from agents.rl.learner import executed_action
from hri.learner_api import Learner, LearnerParams
from hri.scenes.classic.mdp import greedy_mask, value_iteration

__all__ = ["MaxEntIRLLearner", "MaxEntIRLParams"]


class MaxEntIRLParams(LearnerParams):
    features: Literal["state", "state_action"] = Field(
        "state", description="reward features: one-hot live state or state-action, plus a step"
    )
    lr: float = Field(1.0, gt=0.0, description="gradient-ascent step on the log-likelihood")
    max_iter: int = Field(1000, ge=1, le=100_000, description="gradient steps per fit")
    tol: float = Field(
        0.01, gt=0.0, description="stop when the relative feature-count mismatch is below this"
    )
    nonpositive: bool = Field(True, description="learn costs: weights kept <= 0")
    plan_step_cost: float = Field(
        0.01,
        ge=0.0,
        description="cost per step added when planning, so that among plans the learned "
        "reward rates alike the shortest wins (a zero-cost loop never does)",
    )
    gamma: float | None = Field(
        None,
        gt=0.0,
        le=1.0,
        description="discount of the soft passes and the plan (None: the scene's)",
    )


class MaxEntIRLLearner(Learner):
    """MaxEnt IRL (Ziebart et al. 2008) on the exact model; plans on the learned reward."""

    description: ClassVar[str] = (
        "maximum-entropy IRL (Ziebart 2008) from demonstrations on the exact model, then planning"
    )
    Params: ClassVar[type[LearnerParams]] = MaxEntIRLParams
    params: MaxEntIRLParams
    requires_model: ClassVar[bool] = True

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        keys = getattr(observation_space, "spaces", {})
        if not isinstance(keys.get("state"), spaces.Discrete):
            raise ValueError(
                "maxent_irl needs a robot observation with a Discrete 'state' "
                f"(a classic scene); got keys {sorted(keys)}"
            )
        self.n_actions = int(action_space.n)
        self.demos_: list[list[tuple[int, int]]] = []
        self.theta_: np.ndarray | None = None
        self.policy_mask_: np.ndarray | None = None
        self._fit = {"feature_error": math.nan, "irl_iterations": 0.0}

    def set_model(self, transitions: np.ndarray, rewards: np.ndarray, discount: float) -> None:
        """``transitions`` ``(S, A, S)`` are learned from; ``rewards`` only evaluate."""
        n_obs = self.observation_space["state"].n
        if transitions.shape[0] != n_obs:
            raise ValueError(
                f"the robot observes {n_obs} states but the model has {transitions.shape[0]} "
                "(an aliased scene: maxent_irl needs the true state, e.g. aliased = false)"
            )
        self.T_ = transitions
        self.true_rewards_ = rewards
        self.gamma_ = discount if self.params.gamma is None else self.params.gamma
        self.features_ = feature_tensor(transitions, self.params.features)
        self.live_ = ~absorbing_states(transitions)
        self._optimal = greedy_mask(value_iteration(transitions, rewards, self.gamma_)[1])

    # -- the protocol -------------------------------------------------------------
    def start_episode(self, observation: dict[str, Any]) -> None:
        self._state = int(observation["state"])
        self._steps: list[tuple[int, int]] = []
        self._proposed: int | None = None

    def act(self, observation: dict[str, Any]) -> int:
        s = int(observation["state"])
        if self.policy_mask_ is None:
            a = int(self.rng.integers(self.n_actions))
        else:
            best = np.flatnonzero(self.policy_mask_[s])
            a = int(best[0]) if best.size == 1 else int(self.rng.choice(best))
        self._proposed = a
        return a

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        if int(observation.get("demonstrated", 0)) == 1:
            self._steps.append((self._state, executed_action(observation, info, self._proposed)))
        self._state = int(observation["state"])

    def end_episode(self) -> None:
        if self._steps:
            self.demos_.append(self._steps)
            self.fit()

    def fit(self) -> MaxEntIRLLearner:
        """Refit the reward on every demonstration so far and plan on it; returns self."""
        p = self.params
        res = maxent_irl(
            self.T_, self.features_, self.demos_, gamma=self.gamma_, lr=p.lr,
            max_iter=p.max_iter, tol=p.tol, nonpositive=p.nonpositive, theta0=self.theta_,
        )  # fmt: skip
        self.theta_, self.reward_ = res.theta, res.reward
        plan = self.reward_ - p.plan_step_cost * self.live_[:, None]
        _, Q, _ = value_iteration(self.T_, plan, self.gamma_)
        self.values_ = Q.max(axis=1)
        self.policy_mask_ = greedy_mask(Q)
        self._fit = {"feature_error": res.feature_error, "irl_iterations": float(res.iterations)}
        return self

    def expected_feature_counts(self) -> tuple[np.ndarray, np.ndarray]:
        """``(mu_demos, mu_learned)``, ``(K,)`` each: the demonstrations' mean feature
        counts and those of the MaxEnt policy of the learned reward (same starts, horizon)."""
        if self.theta_ is None:
            raise RuntimeError("no demonstration yet: nothing fitted")
        mu_d = np.zeros(self.features_.shape[2])
        p0 = np.zeros(self.T_.shape[0])
        for d in self.demos_:
            p0[d[0][0]] += 1.0 / len(self.demos_)
            for s, a in d:
                mu_d += self.features_[s, a] / len(self.demos_)
        horizon = max(len(d) for d in self.demos_)
        mu, _ = soft_passes(self.T_, self.reward_, self.gamma_, p0, horizon, self.features_)
        return mu_d, mu

    def stats(self) -> dict[str, float]:
        """``demos`` recorded, the fit's ``feature_error`` and ``irl_iterations``, and two
        evaluation figures from the true reward (never learned from): ``reward_corr``,
        Pearson's r of learned and true reward over live (state, action) pairs (NaN if
        either is constant), and ``agreement``, the share of live states where the plan's
        greedy action is optimal for the true reward."""
        out = {"demos": float(len(self.demos_)), **self._fit}
        out["reward_corr"] = out["agreement"] = math.nan
        if self.policy_mask_ is not None:
            mask = np.repeat(self.live_[:, None], self.n_actions, axis=1)
            x, y = self.reward_[mask], self.true_rewards_[mask]
            if x.std() > 0 and y.std() > 0:
                out["reward_corr"] = float(np.corrcoef(x, y)[0, 1])
            live = np.flatnonzero(self.live_)
            first = self.policy_mask_.argmax(axis=1)  # one greedy action per state
            out["agreement"] = float(np.mean(self._optimal[live, first[live]]))
        return out
