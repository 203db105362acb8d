"""``deep_maxent_irl_grid``: maximum-entropy deep IRL on the grid (Wulfmeier et al. 2015).

Source: M. Wulfmeier, P. Ondruska, I. Posner (2015), "Maximum entropy deep inverse
reinforcement learning", arXiv:1507.04888. The reward is a neural network of the
features instead of a linear function; the MaxEnt gradient with respect to each
reward value is the difference of visitation counts, ``mu_D - E[mu]``, and is
back-propagated through the network.

Here the network reads **factored** attributes of each (state, action) of the grid
abstraction of :mod:`agents.irl.grid`: the action (pick, place or a move), the colour
and the shape of the object a pick would take or a place would put down, and the id
of the place it would be put at (or the floor). A linear reward of these factors
cannot say "picking *this* object is good" (it would reward every red object and
every ball alike); the network learns the conjunction. The abstraction, the wall
map, the planning and the protocol are :class:`~agents.irl.grid.GridMaxEntIRLLearner`'s.
Weights are drawn from a ``torch.Generator`` seeded from the run's generator.
"""

from __future__ import annotations

import math
from typing import Annotated, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.irl.grid import GridMaxEntIRLLearner, GridMaxEntIRLParams
from agents.rl.pg import network
from hri.lazy import lazy_module
from hri.learner_api import LearnerParams

torch = lazy_module("torch")  # imported at first use (listing never imports torch)

__all__ = ["DeepGridMaxEntIRLLearner", "DeepGridMaxEntIRLParams", "key_inputs"]

N_ATTR = 4  # colour / shape values 0..2 and "none"
N_PLACE = 7  # place ids 0..5 and the floor


def _one_hot(i: int | None, n: int) -> list[float]:
    out = [0.0] * n
    out[n - 1 if i is None or i < 0 or i >= n - 1 else i] = 1.0
    return out


def key_inputs(key: tuple) -> np.ndarray:
    """The network input of a feature key: ``(3 + 2 * 4 + 7,)`` float32 -- the kind of
    action (move, pick, place), the object's colour and shape, the place id."""
    kind = {"step": 0, "pick": 1, "place": 2}[key[0]]
    colour = key[1] if len(key) > 1 else None
    shape = key[2] if len(key) > 2 else None
    place = key[3] if key[0] == "place" else (N_PLACE - 1 if kind == 2 else None)
    x = _one_hot(kind, 4)[:3] + _one_hot(colour, N_ATTR) + _one_hot(shape, N_ATTR)
    x += [0.0] * N_PLACE if key[0] != "place" else _one_hot(place, N_PLACE)
    return np.array(x, np.float32)


class DeepGridMaxEntIRLParams(GridMaxEntIRLParams):
    lr: float = Field(0.05, gt=0.0, description="Adam step size of the reward network")
    hidden: list[Annotated[int, Field(ge=1, le=4096)]] = Field(
        [32, 32],
        max_length=8,
        description="hidden layer widths of the reward network (1..4096 each)",
    )


class DeepGridMaxEntIRLLearner(GridMaxEntIRLLearner):
    """Deep MaxEnt IRL (Wulfmeier et al. 2015) on the grid abstraction, factored inputs."""

    description: ClassVar[str] = (
        "maximum-entropy deep IRL (Wulfmeier 2015) on the grid: a reward network of attributes"
    )
    Params: ClassVar[type[LearnerParams]] = DeepGridMaxEntIRLParams
    params: DeepGridMaxEntIRLParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        torch.set_num_threads(1)
        self.torch_generator_ = torch.Generator().manual_seed(int(generator.integers(2**62)))
        n_in = len(key_inputs(("step",)))
        self.reward_net = network(n_in, 1, list(self.params.hidden), self.torch_generator_)
        self.optimizer = torch.optim.Adam(self.reward_net.parameters(), lr=self.params.lr)

    def _key_rewards(self) -> np.ndarray:
        """``(K,)`` the network's reward of every key in the vocabulary (a move's at most 0)."""
        x = torch.from_numpy(np.stack([key_inputs(k) for k in self.vocab_]))
        with torch.no_grad():
            r = self.reward_net(x)[:, 0].double().numpy()
        r[0] = min(r[0], 0.0)
        return r

    def _weights(self, k: int) -> np.ndarray:
        """Weights on the one-hot key features: the step feature (index 0, on every pair)
        carries the move reward; each other key its reward minus the move's."""
        if self.theta_ is None:
            return np.zeros(k)
        r = self._key_rewards()
        theta = r - r[0]
        theta[0] = r[0]
        return np.concatenate([theta, np.zeros(k - len(theta))])

    def fit(self) -> DeepGridMaxEntIRLLearner:
        """Refit the reward network on every demonstration so far."""
        p = self.params
        problems = [(self._abstraction(layout), steps) for layout, steps in self.demos_]
        feats = [abs_.features(self.vocab_) for abs_, _ in problems]
        k = len(self.vocab_)
        feats = [
            np.concatenate([F, np.zeros((*F.shape[:2], k - F.shape[2]))], axis=2) for F in feats
        ]
        mu_d = np.zeros(k)
        for (_, steps), F in zip(problems, feats, strict=True):
            for s, a in steps:
                mu_d += F[s, a]
        x = torch.from_numpy(np.stack([key_inputs(key) for key in self.vocab_]))
        self.theta_ = np.zeros(1)  # fitted from now on: _weights reads the network
        err, it = math.inf, 0
        while it < p.max_iter:
            it += 1
            theta = self._weights(k)
            mu = np.zeros(k)
            for (abs_, steps), F in zip(problems, feats, strict=True):
                mu += abs_.soft_counts(F @ theta, steps[0][0], len(steps), F)
            grad = mu_d - mu
            err = float(np.abs(grad).sum() / np.abs(mu_d).sum())
            if err < p.tol:
                break
            # d loglik / d r(key): visits of that key (a move: visits of no other key)
            g = grad.copy()
            g[0] = grad[0] - grad[1:].sum()
            r = self.reward_net(x)[:, 0]
            loss = -(torch.from_numpy(g / len(problems)).float() * r).sum()
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
        self._plan_key = None
        self._fit = {"feature_error": err, "irl_iterations": float(it)}
        return self

    def reward_table(self) -> dict[tuple, float]:
        """The network's reward of every key seen so far (a move's clipped at 0)."""
        r = self._key_rewards() if self.theta_ is not None else np.zeros(len(self.vocab_))
        return {key: float(r[i]) for i, key in enumerate(self.vocab_)}
