"""The random walk (Sutton & Barto, 2nd ed., Example 6.2): ``classic/random-walk-v0``.

A Markov reward process for prediction: states A, B, C, D, E in a row between
two terminal ends. Every walk starts in the centre state C and moves left or
right with probability 1/2 each, drawn from the scene's generator. **The
robot's action is ignored**: the robot has one action, "wait" (``n_actions``
adds more, all ignored, for learners that need a given action space), so every
action is optimal and the problem is to learn the values, not a policy.

======================  =====================================================
states                  ``Discrete(size + 2)``: 0 the left end (terminal),
                        1..size the walk states (A..E for ``size=5``),
                        ``size + 1`` the right end (terminal); start: the centre
robot actions           ``Discrete(n_actions)`` (default 1), all ignored
rewards                 +1 on exiting right, ``left_reward`` (default 0) on
                        exiting left, 0 otherwise
discount                1 (undiscounted)
true values             ``V(i) = i / (size + 1)``: 1/6, 2/6, ..., 5/6 for A..E
                        (with ``left_reward = -1``: ``2 i / (size + 1) - 1``)
ends                    at either end; truncated after ``max_cycles``
referents               0 right end (the rewarded exit), 1 left end, 2 start
======================  =====================================================

``size=19, left_reward=-1`` is the 19-state walk of Example 7.1. The walk is
drawn in one row; position is ``(0, state)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pettingzoo.utils import parallel_to_aec
from pydantic import Field, field_validator

from hri.scenes.classic._tabular import TabularOptions, TabularScene
from hri.scenes.classic.mdp import Outcome
from hri.scenes.spec import SceneFactory

__all__ = [
    "RandomWalk",
    "RandomWalkOptions",
    "env",
    "parallel_env",
    "random_walk_v0",
    "raw_env",
    "true_values",
]


class RandomWalkOptions(TabularOptions):
    size: int = Field(
        5,
        ge=1,
        le=99,
        description="number of non-terminal states (odd: the walk starts in the centre)",
    )
    left_reward: float = Field(
        0.0, description="reward for exiting on the left (-1 in Example 7.1)"
    )
    n_actions: int = Field(1, ge=1, le=9, description="number of robot actions; all are ignored")

    @field_validator("size")
    @classmethod
    def _odd(cls, v: int) -> int:
        if v % 2 == 0:
            raise ValueError("size must be odd so that the walk has a centre")
        return v


def true_values(size: int = 5, left_reward: float = 0.0) -> np.ndarray:
    """``(size + 2,)`` exact state values (terminal ends 0) of the undiscounted walk."""
    i = np.arange(size + 2, dtype=float)
    p_right = i / (size + 1)  # probability of leaving on the right (gambler's ruin)
    v = p_right + left_reward * (1.0 - p_right)
    v[[0, -1]] = 0.0
    return v


class RandomWalk(TabularScene):
    """Sutton & Barto's random walk; see :mod:`hri.scenes.classic.random_walk`."""

    metadata = {**TabularScene.metadata, "name": "classic_random_walk_v0", "discount": 1.0}
    Options = RandomWalkOptions
    options: RandomWalkOptions
    discount = 1.0
    phase_name = "walk"

    def _setup(self) -> None:
        n = self.options.size
        k = self.options.n_actions
        self.action_names = ("wait",) if k == 1 else tuple(f"wait_{i}" for i in range(k))
        letters = "abcdefghijklmnopqrstuvwxyz"
        self.layout = (
            "[" + "".join(letters[i] if i < len(letters) else "." for i in range(n)) + "]",
        )
        self.state_cells = np.array([(0, c) for c in range(n + 2)], dtype=np.int64)
        self.start_state = (n + 1) // 2
        self.terminal = np.zeros(n + 2, dtype=bool)
        self.terminal[[0, n + 1]] = True
        self.success_states = frozenset({n + 1})
        self.referents = [
            ("right end", (0, n + 1)),
            ("left end", (0, 0)),
            ("start", (0, self.start_state)),
        ]

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        right_end = self.options.size + 1
        left = (0.5, state - 1, self.options.left_reward if state == 1 else 0.0, state == 1)
        right = (0.5, state + 1, 1.0 if state + 1 == right_end else 0.0, state + 1 == right_end)
        return [left, right]


random_walk_v0 = SceneFactory(
    RandomWalk,
    {},
    "Random walk (Sutton & Barto Example 6.2): a 5-state Markov reward process, +1 on exiting right.",
)


def parallel_env(**options: Any) -> RandomWalk:
    """The random walk, Parallel API; options validated as for ``hri.make``."""
    return random_walk_v0(**options)


def raw_env(**options: Any):
    """The random walk as an AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env
