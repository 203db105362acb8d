"""Deep Q-network on the flattened raw observation (torch, CPU).

Source: V. Mnih et al. (2015), "Human-level control through deep reinforcement
learning", Nature 518: experience replay, a target network synchronised every
``target_update`` steps, epsilon annealed linearly, Huber loss on the TD error
``r + gamma * (1 - terminated) * max_a' Q_target(s', a') - Q(s, a)``; optional
double-DQN targets (van Hasselt et al. 2016). Truncation is not termination:
a truncated transition still bootstraps. With ``feedback_beta > 0`` the
tutors' evaluative feedback shapes the stored reward of the transition it
judges, ``r' = r + beta * h`` (the reward-shaping strategy of
:mod:`agents.rl.feedback.shaping`, applied in the replay buffer).

The robot's ``Dict`` observation is flattened with
:func:`gymnasium.spaces.flatten` (``Discrete`` -> one-hot, ``Box`` -> raveled)
and each ``Box`` coordinate with finite bounds is scaled to ``[0, 1]``.

Randomness: network initialisation and minibatch draws come from a
``torch.Generator`` and the numpy ``Generator`` handed to :meth:`DQNLearner.setup`
(no global ``torch`` or ``numpy`` state is seeded or used).
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.rl.learner import executed_action
from hri.lazy import lazy_module
from hri.learner_api import Learner, LearnerParams

# imported at first use, so that listing the learners never imports torch
torch = lazy_module("torch")
nn = lazy_module("torch.nn")

__all__ = ["DQNLearner", "ObservationFlattener", "ReplayBuffer", "mlp"]


class ObservationFlattener:
    """``Dict`` observation -> ``(n_features,)`` float32 vector, Box parts scaled to [0, 1].

    ``exclude``: top-level keys to leave out (e.g. social signals).
    """

    def __init__(self, observation_space: spaces.Space, exclude: tuple[str, ...] = ()) -> None:
        if isinstance(observation_space, spaces.Dict) and exclude:
            observation_space = spaces.Dict(
                {k: v for k, v in observation_space.spaces.items() if k not in exclude}
            )
        self.space = observation_space
        self.exclude = tuple(exclude)
        flat = spaces.flatten_space(observation_space)
        low, high = flat.low.astype(np.float64), flat.high.astype(np.float64)
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        self._offset = np.where(finite, low, 0.0).astype(np.float32)
        self._scale = np.where(finite, 1.0 / np.where(finite, high - low, 1.0), 1.0).astype(
            np.float32
        )
        self.n_features = int(flat.shape[0])

    def __call__(self, observation: dict[str, Any]) -> np.ndarray:
        if self.exclude and isinstance(observation, dict):
            observation = {k: v for k, v in observation.items() if k not in self.exclude}
        x = spaces.flatten(self.space, observation).astype(np.float32)
        return (x - self._offset) * self._scale


def mlp(n_in: int, n_out: int, hidden: list[int], generator: torch.Generator) -> nn.Sequential:
    """A ReLU MLP, weights drawn from ``generator`` (PyTorch's default uniform ranges)."""
    layers: list[nn.Module] = []
    sizes = [n_in, *hidden, n_out]
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        lin = nn.Linear(a, b)
        bound = 1.0 / np.sqrt(a)
        with torch.no_grad():
            lin.weight.uniform_(-bound, bound, generator=generator)
            lin.bias.uniform_(-bound, bound, generator=generator)
        layers.append(lin)
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class ReplayBuffer:
    """A ring buffer of transitions ``(x, a, r, x', terminated)``, ``x`` of shape ``(n_features,)``."""

    def __init__(self, capacity: int, n_features: int) -> None:
        self.capacity = int(capacity)
        self.x = np.zeros((capacity, n_features), np.float32)
        self.x2 = np.zeros((capacity, n_features), np.float32)
        self.a = np.zeros(capacity, np.int64)
        self.r = np.zeros(capacity, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.size = 0
        self._next = 0

    def __len__(self) -> int:
        return self.size

    def add(self, x: np.ndarray, a: int, r: float, x2: np.ndarray, terminated: bool) -> int:
        """Store one transition; returns its slot (for a later reward correction)."""
        i = self._next
        self.x[i], self.a[i], self.r[i], self.x2[i], self.done[i] = x, a, r, x2, float(terminated)
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)
        return i

    def sample(self, batch_size: int, rng: np.random.Generator) -> tuple[torch.Tensor, ...]:
        """A uniform minibatch (with replacement): tensors ``(B, F)``, ``(B,)``, ``(B,)``, ``(B, F)``, ``(B,)``."""
        idx = rng.integers(self.size, size=batch_size)
        return (
            torch.from_numpy(self.x[idx]),
            torch.from_numpy(self.a[idx]),
            torch.from_numpy(self.r[idx]),
            torch.from_numpy(self.x2[idx]),
            torch.from_numpy(self.done[idx]),
        )


class DQNParams(LearnerParams):
    hidden: list[Annotated[int, Field(ge=1, le=4096)]] = Field(
        [64, 64], max_length=8, description="hidden layer widths of the Q network (1..4096 each)"
    )
    lr: float = Field(1e-3, gt=0.0, description="Adam learning rate")
    gamma: float = Field(0.99, ge=0.0, le=1.0, description="discount factor")
    buffer_size: int = Field(
        10_000, ge=1, le=10_000_000, description="replay capacity (transitions)"
    )
    batch_size: int = Field(64, ge=1, le=65_536, description="minibatch size")
    learning_starts: int = Field(
        200, ge=0, description="steps of experience before training starts"
    )
    train_every: int = Field(1, ge=1, description="gradient steps happen every this many env steps")
    target_update: int = Field(
        200, ge=1, description="steps between target-network synchronisations"
    )
    epsilon_start: float = Field(1.0, ge=0.0, le=1.0, description="initial exploration probability")
    epsilon_end: float = Field(0.05, ge=0.0, le=1.0, description="final exploration probability")
    epsilon_steps: int = Field(2_000, ge=1, description="steps of linear epsilon annealing")
    double: bool = Field(False, description="double-DQN targets (van Hasselt et al. 2016)")
    grad_clip: float = Field(10.0, gt=0.0, description="max gradient norm")
    exclude: list[str] = Field([], description="observation keys left out of the network input")
    feedback_beta: float = Field(
        0.0,
        description="reward shaping r' = r + beta * h, added to the stored transition h judges (0: off)",
    )
    feedback_lag: int = Field(
        1,
        ge=0,
        le=50,
        description="steps back the feedback refers to (1 + the scene's feedback_delay)",
    )


class DQNLearner(Learner):
    """DQN with replay and a target network on the flattened robot observation."""

    description: ClassVar[str] = "DQN (Mnih et al. 2015) on the flattened raw observation"
    Params: ClassVar[type[LearnerParams]] = DQNParams
    params: DQNParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"DQNLearner needs a Discrete action space, got {action_space}")
        p = self.params
        self.n_actions = int(action_space.n)
        self.flatten = ObservationFlattener(observation_space, tuple(p.exclude))
        self.torch_generator_ = torch.Generator().manual_seed(int(generator.integers(2**62)))
        self.q_net = mlp(
            self.flatten.n_features, self.n_actions, list(p.hidden), self.torch_generator_
        )
        self.target_net = mlp(
            self.flatten.n_features, self.n_actions, list(p.hidden), self.torch_generator_
        )
        self.target_net.load_state_dict(self.q_net.state_dict())
        self.optimizer = torch.optim.Adam(self.q_net.parameters(), lr=p.lr)
        self.buffer = ReplayBuffer(p.buffer_size, self.flatten.n_features)
        self.steps_ = 0
        self.losses_: list[float] = []

    def epsilon(self) -> float:
        p = self.params
        frac = min(1.0, self.steps_ / p.epsilon_steps)
        return p.epsilon_start + frac * (p.epsilon_end - p.epsilon_start)

    def q_values(self, observation: dict[str, Any]) -> np.ndarray:
        """``(n_actions,)`` Q estimates of the online network."""
        with torch.no_grad():
            return (
                self.q_net(torch.from_numpy(self.flatten(observation))[None])[0]
                .numpy()
                .astype(float)
            )

    def start_episode(self, observation: dict[str, Any]) -> None:
        self._x = self.flatten(observation)
        self._proposed: int | None = None
        self._slots: list[int] = []  # replay slots of this episode's transitions, oldest first
        self._ep = {"return": 0.0, "steps": 0.0, "loss": float("nan")}
        self._ep_losses: list[float] = []

    def act(self, observation: dict[str, Any]) -> int:
        if self.rng.random() < self.epsilon():
            a = int(self.rng.integers(self.n_actions))
        else:
            q = self.q_values(observation)
            ties = np.flatnonzero(q >= q.max() - 1e-9)
            a = int(ties[0]) if ties.size == 1 else int(self.rng.choice(ties))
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
        p = self.params
        a = executed_action(observation, info, self._proposed)
        x2 = self.flatten(observation)
        self._slots.append(self.buffer.add(self._x, a, float(reward), x2, bool(terminated)))
        self._slots = self._slots[-(p.feedback_lag + 1) :]
        if p.feedback_beta != 0.0:
            self._shape_reward(observation)
        self._x = x2
        self.steps_ += 1
        self._ep["return"] += float(reward)
        self._ep["steps"] += 1
        if len(self.buffer) >= max(p.learning_starts, 1) and self.steps_ % p.train_every == 0:
            self._ep_losses.append(self.train_step())
        if self.steps_ % p.target_update == 0:
            self.target_net.load_state_dict(self.q_net.state_dict())

    def _shape_reward(self, observation: dict[str, Any]) -> None:
        """Add ``beta * h`` to the stored reward of the step each feedback signal judges.

        Lag 0 is the transition just stored; a slot already overwritten by the
        ring (capacity smaller than the lag) or from before this episode is skipped.
        """
        p = self.params
        h = float(np.sum(np.clip(np.asarray(observation.get("feedback", ()), float), -1.0, 1.0)))
        if h != 0.0 and len(self._slots) > p.feedback_lag and len(self.buffer) > p.feedback_lag:
            self.buffer.r[self._slots[-1 - p.feedback_lag]] += p.feedback_beta * h

    def train_step(self) -> float:
        """One gradient step on a replay minibatch; returns the Huber loss."""
        p = self.params
        x, a, r, x2, done = self.buffer.sample(p.batch_size, self.rng)
        q = self.q_net(x).gather(1, a[:, None])[:, 0]
        with torch.no_grad():
            if p.double:
                best = self.q_net(x2).argmax(dim=1, keepdim=True)
                boot = self.target_net(x2).gather(1, best)[:, 0]
            else:
                boot = self.target_net(x2).max(dim=1).values
            target = r + p.gamma * (1.0 - done) * boot
        loss = nn.functional.smooth_l1_loss(q, target)
        self.optimizer.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(self.q_net.parameters(), p.grad_clip)
        self.optimizer.step()
        value = float(loss.item())
        self.losses_.append(value)
        return value

    def end_episode(self) -> None:
        if self._ep_losses:
            self._ep["loss"] = float(np.mean(self._ep_losses))

    def stats(self) -> dict[str, float]:
        return {**self._ep, "epsilon": self.epsilon(), "buffer": float(len(self.buffer))}
