"""Action distributions for exploration: epsilon-greedy and softmax (Boltzmann).

Every function returns a full probability vector ``(n_actions,)`` instead of an
action, so that feedback strategies and cue biases can reshape the
distribution before one draw from the learner's Generator (:func:`sample`).
Greedy ties share the greedy mass equally, which is "ties broken at random"
once the vector is sampled.

Source: Sutton & Barto (2018), *Reinforcement Learning: An Introduction*, 2nd
ed., sections 2.2-2.3 (epsilon-greedy) and 2.8/13.1 (soft-max in action
preferences).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "DecaySchedule",
    "argmax_random",
    "epsilon_greedy_probs",
    "greedy_probs",
    "sample",
    "softmax_probs",
]


def greedy_probs(values: np.ndarray, atol: float = 1e-12) -> np.ndarray:
    """Uniform over the maximisers of ``values`` ``(n,)`` (ties within ``atol``)."""
    values = np.asarray(values, float)
    best = values >= values.max() - atol
    return best / best.sum()


def argmax_random(values: np.ndarray, rng: np.random.Generator, atol: float = 1e-12) -> int:
    """An index of the maximum of ``values``, ties broken uniformly with ``rng``."""
    values = np.asarray(values, float)
    ties = np.flatnonzero(values >= values.max() - atol)
    return int(ties[0]) if ties.size == 1 else int(rng.choice(ties))


def epsilon_greedy_probs(values: np.ndarray, epsilon: float) -> np.ndarray:
    """``(1 - eps)`` on the greedy actions (shared) plus ``eps / n`` on every action."""
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")
    n = len(values)
    return (1.0 - epsilon) * greedy_probs(values) + epsilon / n


def softmax_probs(values: np.ndarray, temperature: float) -> np.ndarray:
    """Boltzmann distribution ``exp(v / T) / sum exp(v / T)``; ``T -> 0`` is greedy."""
    values = np.asarray(values, float)
    if temperature <= 0.0:
        return greedy_probs(values)
    z = (values - values.max()) / temperature
    p = np.exp(z)
    return p / p.sum()


def sample(probs: np.ndarray, rng: np.random.Generator) -> int:
    """One action drawn from ``probs`` ``(n,)`` (renormalised against round-off)."""
    p = np.asarray(probs, float)
    total = p.sum()
    if not np.isfinite(total) or total <= 0.0:
        raise ValueError(f"an action distribution must have positive finite mass, got {p}")
    return int(rng.choice(len(p), p=p / total))


@dataclass(frozen=True)
class DecaySchedule:
    """``value(k) = max(final, start * decay**k)`` for episode (or step) ``k``.

    ``decay = 1`` keeps the value constant. Used for epsilon, the softmax
    temperature, and the annealed weights of TAMER+RL (Knox & Stone 2012).
    """

    start: float
    decay: float = 1.0
    final: float = 0.0

    def __call__(self, k: int) -> float:
        return max(self.final, self.start * self.decay ** max(int(k), 0))
