"""Checks that every scene must pass, beyond PettingZoo's own.

PettingZoo's ``parallel_seed_test`` compares a single step, so a scene whose
randomness leaks (a global ``np.random`` call, an unseeded generator) can pass
it. :func:`check_determinism` compares whole trajectories.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv

__all__ = ["DeterminismError", "check_determinism", "global_random_state", "rollout"]


class DeterminismError(AssertionError):
    """A scene gave different results for the same seed (or the same for different seeds)."""


def _equal(a: Any, b: Any) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return (
            isinstance(b, (list, tuple))
            and len(a) == len(b)
            and all(_equal(x, y) for x, y in zip(a, b, strict=True))
        )
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def _actions_for(env: ParallelEnv, rng: np.random.Generator, step: int) -> dict[str, Any]:
    """Actions drawn from ``rng`` only (not from the spaces' own generators)."""
    actions = {}
    for agent in env.agents:
        space = env.action_space(agent)
        space.seed(int(rng.integers(2**31)))
        actions[agent] = space.sample()
    return actions


def rollout(
    env_fn: Callable[[], ParallelEnv], seed: int, n_steps: int, action_seed: int = 12345
) -> list[tuple]:
    """``n_steps`` transitions with seeded resets and seeded random actions.

    The scene is reset with ``seed`` and then, after each episode, with the next
    integer; actions come from ``action_seed`` only, so two rollouts with
    different ``seed`` and the same ``action_seed`` differ only through the scene.
    """
    env = env_fn()
    act_rng = np.random.default_rng(action_seed)
    obs, infos = env.reset(seed=seed)
    trace: list[tuple] = [("reset", obs, infos)]
    episode = 0
    for t in range(n_steps):
        if not env.agents:
            episode += 1
            obs, infos = env.reset(seed=seed + episode)
            trace.append(("reset", obs, infos))
        out = env.step(_actions_for(env, act_rng, t))
        trace.append(("step", *out))
    env.close()
    return trace


def check_determinism(
    env_fn: Callable[[], ParallelEnv],
    seed: int = 0,
    n_steps: int = 250,
    other_seed: int | None = None,
) -> None:
    """Raise :class:`DeterminismError` unless the same seed gives identical
    observations, rewards, terminations, truncations and infos over ``n_steps``
    steps (resets included), and a different seed gives a different trajectory."""
    a = rollout(env_fn, seed, n_steps)
    b = rollout(env_fn, seed, n_steps)
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        if not _equal(x, y):
            fields = ["kind", "observations", "rewards", "terminations", "truncations", "infos"]
            which = [fields[k] for k in range(1, len(x)) if not _equal(x[k], y[k])]
            raise DeterminismError(
                f"seed {seed}: entry {i} ({x[0]}) differs between two runs in {', '.join(which)}"
            )
    if other_seed is None:
        other_seed = seed + 1000
    c = rollout(env_fn, other_seed, n_steps)
    if all(_equal(x, y) for x, y in zip(a, c, strict=True)):
        raise DeterminismError(
            f"seeds {seed} and {other_seed} gave identical trajectories over {n_steps} steps"
        )


def global_random_state() -> tuple[tuple, Any]:
    """``numpy.random``'s and ``random``'s global states, comparable with ``==`` (a plugin
    checker takes one before and after each call into the plugin: they must not change)."""
    kind, keys, pos, has_gauss, cached = np.random.get_state()
    return (kind, tuple(keys.tolist()), pos, has_gauss, cached), random.getstate()
