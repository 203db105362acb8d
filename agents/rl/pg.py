"""Policy-gradient learners on the flattened robot observation (torch, CPU): REINFORCE.

Source: R. J. Williams (1992), "Simple statistical gradient-following algorithms
for connectionist reinforcement learning", Machine Learning 8; Sutton & Barto
(2018), section 13.3 (REINFORCE) and 13.4 (REINFORCE with baseline). At the end
of each episode, with ``G_t`` the discounted return from step ``t``::

    theta <- theta + alpha       * sum_t gamma^t (G_t - b(S_t)) grad ln pi(A_t | S_t, theta)
    w     <- w     + alpha_w     * sum_t (G_t - v(S_t, w)) grad v(S_t, w)     (baseline = "value")

``update = "step"`` is the book's loop: the terms are applied one time step after
the other, each with the parameters the previous one left. ``update = "episode"``
(the default, faster) takes one optimizer step on their sum with the parameters of
the episode's start: the same to first order in the step sizes, but with plain SGD
a long episode multiplies the step (``alpha_w * T > 2`` makes a linear baseline
overshoot and diverge), so the textbook scenarios use ``"step"``.

The policy is a softmax over the outputs of a ReLU MLP (``hidden = []``: linear)
of the observation, flattened as :class:`agents.rl.dqn.ObservationFlattener`
does (``Discrete`` one-hot, bounded ``Box`` scaled to [0, 1]), minus the keys in
``exclude``. With every key excluded the policy sees nothing: its only
parameters are the output biases, one preference per action -- the book's
Example 13.1 parametrisation ``x(s, a) = one-hot(a)`` on the short corridor.

Demonstrated steps: the update uses the action the scene executed, so a
demonstration is (biased, off-policy) experience; policy gradients are meant
for practice episodes.

Randomness and determinism: weights are drawn from a ``torch.Generator`` seeded
from the run's numpy ``Generator`` (handed to :meth:`setup`), which also draws
every action; no global RNG is used. ``torch_threads`` (default 1) fixes the
number of intra-op threads (``torch.set_num_threads``, process-wide) so that
reductions add up in the same order on every run.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.rl.dqn import ObservationFlattener
from agents.rl.learner import executed_action
from hri.lazy import lazy_module
from hri.learner_api import Learner, LearnerParams

# imported at first use, so that listing the learners never imports torch
torch = lazy_module("torch")
nn = lazy_module("torch.nn")

__all__ = [
    "PolicyGradientLearner",
    "PolicyGradientParams",
    "ReinforceLearner",
    "ReinforceParams",
    "discounted_returns",
    "flattener",
    "network",
]

#: stats report the policy's action probabilities ``pi[a]`` at the episode's start
#: for action spaces up to this size
MAX_REPORTED_ACTIONS = 16


def network(
    n_in: int,
    n_out: int,
    hidden: list[int],
    generator: torch.Generator,
    out_bias: list[float] | None = None,
) -> nn.Sequential:
    """A ReLU MLP, weights uniform in PyTorch's default ranges drawn from ``generator``.

    ``n_in`` may be 0 (a network that sees nothing outputs its last biases).
    ``out_bias``: the output layer starts with zero weights and these biases.
    """
    if n_in == 0 and not hidden:  # the policy sees nothing: action preferences only
        from agents.rl.torch_layers import Preferences

        pref = Preferences(n_out)
        with torch.no_grad():
            pref.bias.copy_(torch.tensor(out_bias if out_bias is not None else [0.0] * n_out))
        if out_bias is not None and len(out_bias) != n_out:
            raise ValueError(
                f"init_logits has {len(out_bias)} values; the scene has {n_out} actions"
            )
        return nn.Sequential(pref)
    layers: list[nn.Module] = []
    sizes = [n_in, *hidden, n_out]
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        lin = nn.Linear(a, b)
        bound = 1.0 / np.sqrt(a) if a > 0 else 0.0
        with torch.no_grad():
            lin.weight.uniform_(-bound, bound, generator=generator)
            lin.bias.uniform_(-bound, bound, generator=generator)
        layers.append(lin)
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if out_bias is not None:
        if len(out_bias) != n_out:
            raise ValueError(
                f"init_logits has {len(out_bias)} values; the scene has {n_out} actions"
            )
        with torch.no_grad():
            layers[-1].weight.zero_()
            layers[-1].bias.copy_(torch.tensor(out_bias, dtype=torch.float32))
    return nn.Sequential(*layers)


class _Blind:
    """The flattener of an observation with every key excluded: ``(0,)`` features."""

    n_features = 0

    def __call__(self, observation: dict[str, Any]) -> np.ndarray:
        return np.zeros(0, np.float32)


def flattener(observation_space: spaces.Space, exclude: list[str]) -> Any:
    """:class:`ObservationFlattener` of ``observation_space`` minus ``exclude``; with every
    key excluded, a flattener of no features. Unknown keys are a ``ValueError``."""
    keys = list(getattr(observation_space, "spaces", {}))
    unknown = sorted(set(exclude) - set(keys))
    if unknown:
        raise ValueError(f"exclude names {unknown}, not keys of the robot observation {keys}")
    if keys and set(keys) <= set(exclude):
        return _Blind()
    return ObservationFlattener(observation_space, tuple(exclude))


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``(T,)`` returns ``G_t = sum_k gamma^k r_{t+k}`` of one episode's ``(T,)`` rewards."""
    g = np.zeros(len(rewards))
    acc = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        acc = float(rewards[t]) + gamma * acc
        g[t] = acc
    return g


class PolicyGradientParams(LearnerParams):
    hidden: list[Annotated[int, Field(ge=1, le=4096)]] = Field(
        [64],
        max_length=8,
        description="hidden layer widths of the policy ([]: linear; 1..4096 each)",
    )
    lr: float = Field(1e-3, gt=0.0, description="policy step size (alpha)")
    optimizer: Literal["adam", "sgd"] = Field(
        "adam", description="Adam, or plain SGD (the book's update: alpha times the gradient)"
    )
    gamma: float = Field(0.99, ge=0.0, le=1.0, description="discount factor")
    entropy_coef: float = Field(0.0, ge=0.0, description="weight of the policy-entropy bonus")
    grad_clip: float | None = Field(
        None, gt=0.0, description="max gradient norm per update (None: no clipping)"
    )
    exclude: list[str] = Field([], description="observation keys left out of the network input")
    init_logits: list[float] | None = Field(
        None,
        description="initial action preferences: the policy's output layer starts with zero "
        "weights and these biases (None: PyTorch's default initialisation)",
    )
    torch_threads: int = Field(1, ge=1, le=64, description="torch intra-op threads")


class PolicyGradientLearner(Learner):
    """Shared machinery of the policy-gradient learners: the flattener, a softmax
    policy network, sampling from the run's generator, episode statistics.

    Subclasses fill in ``_record`` (one transition, called by :meth:`observe`) and
    learn in it or in :meth:`end_episode`; they call ``_policy_changed`` after an update.
    """

    Params: ClassVar[type[LearnerParams]] = PolicyGradientParams
    params: PolicyGradientParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(
                f"{type(self).__name__} needs a Discrete action space, got {action_space}"
            )
        p = self.params
        torch.set_num_threads(p.torch_threads)
        self.n_actions = int(action_space.n)
        self.flatten = flattener(observation_space, list(p.exclude))
        self.torch_generator_ = torch.Generator().manual_seed(int(generator.integers(2**62)))
        self.policy_net = network(
            self.flatten.n_features, self.n_actions, list(p.hidden), self.torch_generator_,
            p.init_logits,
        )  # fmt: skip
        self.policy_optimizer = self._optimizer(self.policy_net.parameters(), p.lr)
        self.updates_ = 0
        self._probs_cache: dict[bytes, np.ndarray] = {}

    def _optimizer(self, parameters, lr: float) -> torch.optim.Optimizer:
        if self.params.optimizer == "sgd":
            return torch.optim.SGD(parameters, lr=lr)
        return torch.optim.Adam(parameters, lr=lr)

    # -- the policy -----------------------------------------------------------------
    def action_probabilities(self, observation: dict[str, Any]) -> np.ndarray:
        """``(n_actions,)`` float64 probabilities of the current policy."""
        return self._probs(self.flatten(observation)).copy()

    def _probs(self, x: np.ndarray) -> np.ndarray:
        key = x.tobytes()  # the policy changes only in an update, which clears the cache
        probs = self._probs_cache.get(key)
        if probs is None:
            with torch.no_grad():
                logits = self.policy_net(torch.from_numpy(x)[None])[0]
            probs = torch.softmax(logits.detach().double(), dim=0).numpy()
            if len(self._probs_cache) > 4096:
                self._probs_cache.clear()
            self._probs_cache[key] = probs
        return probs

    def _step_optimizer(self, optimizer: torch.optim.Optimizer, loss: torch.Tensor, net) -> None:
        optimizer.zero_grad()
        loss.backward()
        if self.params.grad_clip is not None:
            nn.utils.clip_grad_norm_(net.parameters(), self.params.grad_clip)
        optimizer.step()

    def _policy_changed(self) -> None:
        self._probs_cache.clear()
        self.updates_ += 1

    # -- the protocol ---------------------------------------------------------------
    def start_episode(self, observation: dict[str, Any]) -> None:
        self._x = self.flatten(observation)
        self._start_probs = self._probs(self._x).copy()
        self._proposed: int | None = None
        self._ep: dict[str, float] = {"return": 0.0, "steps": 0.0, "loss": float("nan")}

    def act(self, observation: dict[str, Any]) -> int:
        self._x = self.flatten(observation)  # the step's state is the observation acted on
        probs = self._probs(self._x)
        cum = np.cumsum(probs)
        a = int(np.searchsorted(cum, self.rng.random() * cum[-1], side="right"))
        self._proposed = min(a, self.n_actions - 1)
        return self._proposed

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        a = executed_action(observation, info, self._proposed)
        x2 = self.flatten(observation)
        self._record(self._x, a, float(reward), x2, bool(terminated), bool(truncated))
        self._x = x2
        self._ep["return"] += float(reward)
        self._ep["steps"] += 1

    def _record(self, x, a, r, x2, terminated, truncated) -> None:
        raise NotImplementedError

    def stats(self) -> dict[str, float]:
        """This episode's ``return``, ``steps``, ``loss`` (of the last update, NaN if none),
        the updates so far, and ``pi[a]``: the policy's probabilities at the episode's
        start (before its own update; up to 16 actions)."""
        out = {**self._ep, "updates": float(self.updates_)}
        if self.n_actions <= MAX_REPORTED_ACTIONS:
            out.update({f"pi[{a}]": float(p) for a, p in enumerate(self._start_probs)})
        return out


class ReinforceParams(PolicyGradientParams):
    baseline: Literal["none", "value"] = Field(
        "value", description="none: plain REINFORCE; value: a learned state value v(s, w)"
    )
    value_lr: float = Field(1e-3, gt=0.0, description="baseline step size (alpha_w)")
    value_hidden: list[Annotated[int, Field(ge=1, le=4096)]] = Field(
        [64], max_length=8, description="hidden layer widths of the value network (1..4096 each)"
    )
    update: Literal["episode", "step"] = Field(
        "episode",
        description="episode: one step on the episode's summed terms; step: the book's loop, "
        "one step per time step in order (slower; stable with SGD on long episodes)",
    )


class ReinforceLearner(PolicyGradientLearner):
    """REINFORCE (Williams 1992), optionally with a learned state-value baseline."""

    description: ClassVar[str] = (
        "REINFORCE (Williams 1992; S&B 13.3-13.4) with an optional value baseline, torch"
    )
    Params: ClassVar[type[LearnerParams]] = ReinforceParams
    params: ReinforceParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        p = self.params
        self.value_net: nn.Sequential | None = None
        if p.baseline == "value":
            self.value_net = network(
                self.flatten.n_features, 1, list(p.value_hidden), self.torch_generator_, [0.0]
            )
            self.value_optimizer = self._optimizer(self.value_net.parameters(), p.value_lr)

    def start_episode(self, observation: dict[str, Any]) -> None:
        super().start_episode(observation)
        self._xs: list[np.ndarray] = []
        self._actions: list[int] = []
        self._rewards: list[float] = []

    def _record(self, x, a, r, x2, terminated, truncated) -> None:
        self._xs.append(x)
        self._actions.append(a)
        self._rewards.append(r)

    def end_episode(self) -> None:
        if not self._rewards:
            return
        p = self.params
        x = torch.from_numpy(np.stack(self._xs))
        a = torch.tensor(self._actions, dtype=torch.int64)
        g = torch.from_numpy(discounted_returns(np.array(self._rewards), p.gamma)).float()
        discount = torch.from_numpy(p.gamma ** np.arange(len(self._rewards))).float()
        if p.update == "episode":
            self._learn(x, a, g, discount)
        else:  # the book's loop: each step's update with the parameters the previous left
            for t in range(len(self._rewards)):
                self._learn(x[t : t + 1], a[t : t + 1], g[t : t + 1], discount[t : t + 1])
        self._policy_changed()

    def _learn(self, x: torch.Tensor, a: torch.Tensor, g: torch.Tensor, discount) -> None:
        """One step of both networks on the summed terms of the steps given, shapes
        ``(T, F)``, ``(T,)``, ``(T,)`` returns and ``(T,)`` ``gamma^t``."""
        p = self.params
        delta = g
        if self.value_net is not None:
            v = self.value_net(x)[:, 0]
            delta = (g - v).detach()
            value_loss = 0.5 * ((g - v) ** 2).sum()
            self._step_optimizer(self.value_optimizer, value_loss, self.value_net)
            if "v_start" not in self._ep:
                self._ep["v_start"] = float(v[0].item())
        logp = torch.log_softmax(self.policy_net(x), dim=1)
        chosen = logp.gather(1, a[:, None])[:, 0]
        loss = -(discount * delta * chosen).sum()
        if p.entropy_coef > 0.0:
            loss = loss - p.entropy_coef * (-(logp.exp() * logp).sum(dim=1)).sum()
        self._step_optimizer(self.policy_optimizer, loss, self.policy_net)
        self._ep["loss"] = float(loss.item())
