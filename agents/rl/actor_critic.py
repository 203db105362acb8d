"""Advantage actor-critic on the flattened robot observation (torch, CPU), with
PPO's clipped surrogate as an option.

Sources: V. Mnih et al. (2016), "Asynchronous methods for deep reinforcement
learning" (A2C is its synchronous, single-worker form); J. Schulman et al.
(2016), "High-dimensional continuous control using generalized advantage
estimation" (GAE); J. Schulman et al. (2017), "Proximal policy optimization
algorithms" (the clipped objective).

Every ``n_steps`` environment steps (a rollout may span episodes) the learner
computes advantages by GAE(``gamma``, ``gae_lambda``) from a learned state value
``v(s, w)``: ``delta_t = r_t + gamma * v(s_{t+1}) - v(s_t)``, with ``v(s_{t+1}) = 0``
when the episode *terminated* (a truncated episode still bootstraps), and
accumulation cut at every episode's end. Then

- ``clip = None`` (A2C): one gradient step on ``-mean(A_t ln pi(a_t|s_t)) -
  entropy_coef * H`` for the policy and ``0.5 * mean((R_t - v(s_t))^2)`` for the value;
- ``clip = eps`` (PPO): ``epochs`` passes over the rollout in shuffled minibatches of
  ``minibatch_size`` on ``-mean(min(rho A, clip(rho, 1 - eps, 1 + eps) A))`` with
  ``rho = pi(a|s) / pi_old(a|s)`` (``pi_old``: the policy that acted).

Observation flattening, ``exclude``, initialisation, sampling from the run's
generator and ``torch_threads`` are those of :mod:`agents.rl.pg`.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.rl.pg import PolicyGradientLearner, PolicyGradientParams, network
from hri.lazy import lazy_module
from hri.learner_api import LearnerParams

torch = lazy_module("torch")  # imported at first use (listing never imports torch)

__all__ = ["ActorCriticLearner", "ActorCriticParams", "PPOLearner", "PPOParams", "gae"]


def gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    terminated: np.ndarray,
    ends: np.ndarray,
    gamma: float,
    lam: float,
) -> np.ndarray:
    """Generalised advantage estimates, shape ``(N,)``, of one rollout of ``N`` steps.

    ``values``/``next_values``: ``v(s_t)`` / ``v(s_{t+1})``; ``terminated``: the step
    ended its episode in a terminal state (no bootstrap); ``ends``: the step ended its
    episode for any reason (terminated or truncated: accumulation stops there).
    """
    n = len(rewards)
    adv = np.zeros(n)
    acc = 0.0
    for t in range(n - 1, -1, -1):
        boot = 0.0 if terminated[t] else gamma * next_values[t]
        delta = rewards[t] + boot - values[t]
        acc = delta + (0.0 if ends[t] else gamma * lam * acc)
        adv[t] = acc
    return adv


class ActorCriticParams(PolicyGradientParams):
    lr: float = Field(3e-4, gt=0.0, description="policy step size")
    entropy_coef: float = Field(0.01, ge=0.0, description="weight of the policy-entropy bonus")
    grad_clip: float | None = Field(0.5, gt=0.0, description="max gradient norm per step")
    value_lr: float = Field(1e-3, gt=0.0, description="value (critic) step size")
    value_hidden: list[Annotated[int, Field(ge=1, le=4096)]] = Field(
        [64], max_length=8, description="hidden layer widths of the critic (1..4096 each)"
    )
    n_steps: int = Field(64, ge=1, le=100_000, description="environment steps per update")
    gae_lambda: float = Field(
        0.95, ge=0.0, le=1.0, description="GAE lambda (1: n-step returns, 0: one-step TD)"
    )
    normalise_advantages: bool = Field(
        True, description="scale each rollout's advantages to mean 0, standard deviation 1"
    )
    clip: float | None = Field(
        None, gt=0.0, lt=1.0, description="PPO clip range epsilon (None: plain A2C)"
    )
    epochs: int = Field(4, ge=1, le=100, description="PPO: passes over each rollout")
    minibatch_size: int = Field(32, ge=1, le=65_536, description="PPO: minibatch size")


class ActorCriticLearner(PolicyGradientLearner):
    """A2C with GAE, or PPO's clipped surrogate (``clip``), on the flattened observation."""

    description: ClassVar[str] = (
        "advantage actor-critic (A2C, GAE; PPO clipping as an option) on the flattened obs, torch"
    )
    Params: ClassVar[type[LearnerParams]] = ActorCriticParams
    params: ActorCriticParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        p = self.params
        self.value_net = network(
            self.flatten.n_features, 1, list(p.value_hidden), self.torch_generator_
        )
        self.value_optimizer = self._optimizer(self.value_net.parameters(), p.value_lr)
        self._rollout: list[tuple] = []
        self._last = {"loss": float("nan"), "value_loss": float("nan"), "entropy": float("nan")}

    def start_episode(self, observation: dict[str, Any]) -> None:
        super().start_episode(observation)
        self._ep.update(self._last)

    def _record(self, x, a, r, x2, terminated, truncated) -> None:
        logp_old = float(np.log(max(self._probs(x)[a], 1e-12)))
        self._rollout.append((x, a, r, x2, terminated, terminated or truncated, logp_old))
        if len(self._rollout) >= self.params.n_steps:
            self._update()

    def _update(self) -> None:
        p = self.params
        xs, acts, rews, x2s, terms, ends, logp_old = zip(*self._rollout, strict=True)
        self._rollout = []
        x = torch.from_numpy(np.stack(xs))
        a = torch.tensor(acts, dtype=torch.int64)
        with torch.no_grad():
            v = self.value_net(x)[:, 0].double().numpy()
            v2 = self.value_net(torch.from_numpy(np.stack(x2s)))[:, 0].double().numpy()
        ends_arr = np.array(ends)
        # the rollout's last step bootstraps from v(s') even if its episode goes on
        adv = gae(np.array(rews), v, v2, np.array(terms), ends_arr, p.gamma, p.gae_lambda)
        ret = torch.from_numpy(adv + v).float()
        if p.normalise_advantages and len(adv) > 1:
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        adv_t = torch.from_numpy(adv).float()
        old = torch.tensor(logp_old, dtype=torch.float32)
        n = len(adv)
        if p.clip is None:
            batches = [np.arange(n)]
        else:
            batches = [
                perm[i : i + p.minibatch_size]
                for _ in range(p.epochs)
                for perm in [self.rng.permutation(n)]
                for i in range(0, n, p.minibatch_size)
            ]
        for idx in batches:
            ti = torch.from_numpy(idx)
            logp = torch.log_softmax(self.policy_net(x[ti]), dim=1)
            chosen = logp.gather(1, a[ti][:, None])[:, 0]
            entropy = -(logp.exp() * logp).sum(dim=1).mean()
            if p.clip is None:
                surrogate = (adv_t[ti] * chosen).mean()
            else:
                ratio = torch.exp(chosen - old[ti])
                clipped = torch.clamp(ratio, 1.0 - p.clip, 1.0 + p.clip)
                surrogate = torch.min(ratio * adv_t[ti], clipped * adv_t[ti]).mean()
            loss = -surrogate - p.entropy_coef * entropy
            self._step_optimizer(self.policy_optimizer, loss, self.policy_net)
            value_loss = 0.5 * ((ret[ti] - self.value_net(x[ti])[:, 0]) ** 2).mean()
            self._step_optimizer(self.value_optimizer, value_loss, self.value_net)
        self._last = {
            "loss": float(loss.item()),
            "value_loss": float(value_loss.item()),
            "entropy": float(entropy.item()),
        }
        self._ep.update(self._last)
        self._policy_changed()


class PPOParams(ActorCriticParams):
    clip: float | None = Field(
        0.2, gt=0.0, lt=1.0, description="PPO clip range epsilon (None: plain A2C)"
    )
    n_steps: int = Field(128, ge=1, le=100_000, description="environment steps per update")


class PPOLearner(ActorCriticLearner):
    """:class:`ActorCriticLearner` with PPO's clipping on by default (``clip = 0.2``)."""

    description: ClassVar[str] = (
        "PPO (clipped surrogate, GAE) on the flattened observation, torch: actor_critic, clip 0.2"
    )
    Params: ClassVar[type[LearnerParams]] = PPOParams
    params: PPOParams
