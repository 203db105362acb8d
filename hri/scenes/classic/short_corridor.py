"""The short corridor with switched actions (Sutton & Barto, 2nd ed., Example 13.1):
``classic/short-corridor-v0``.

Three non-terminal states in a row, then the goal. In the first and the third
state the actions do what they say; in the second they are **reversed** (right
moves left, left moves right). Left in the first state bumps into the wall and
stays. Every step costs -1. The point of the example: the states look **the
same** to the agent, so the best it can do is a stochastic policy that goes
right with probability ``2 - sqrt(2) = 0.586`` (value ``-11.66`` from the
start), whereas an epsilon-greedy action-value method is stuck near one of the
two deterministic choices.

======================  =====================================================
states                  ``Discrete(4)``: 0 start, 1 the reversed state, 2,
                        3 the goal (terminal)
robot actions           ``Discrete(2)``: 0 left, 1 right
rewards                 -1 per step (the step into the goal too)
discount                1 (undiscounted)
robot observation       ``aliased = True`` (the book's example, the default):
                        ``state`` is ``Discrete(1)``, always 0, and there is
                        no ``position``: the robot cannot tell the states
                        apart. ``aliased = False``: ``state`` ``Discrete(4)``
                        and ``position`` ``(0, state)`` as in every classic scene
ends                    on reaching the goal; truncated after ``max_cycles``
referents               0 goal, 1 start
======================  =====================================================

The exact model (``model_arrays()``, the tutors' oracle) is the true 4-state
MDP whatever ``aliased`` says; its optimal deterministic policy (right, left,
right: return -3) needs to see the state. :func:`value_of_right_probability`
gives the value from the start of the state-blind policy ``P(right) = p``.

Version history
    v0: initial release.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo.utils import parallel_to_aec
from pydantic import Field

from hri.scenes.classic._tabular import TabularOptions, TabularScene
from hri.scenes.classic.mdp import Outcome
from hri.scenes.spec import SceneFactory

__all__ = [
    "OPTIMAL_RIGHT_PROBABILITY",
    "ShortCorridor",
    "ShortCorridorOptions",
    "env",
    "optimal_blind_value",
    "parallel_env",
    "raw_env",
    "short_corridor_v0",
    "value_of_right_probability",
]

LEFT, RIGHT = 0, 1
GOAL = 3
STEP_REWARD = -1.0
#: the best state-blind policy's probability of right, ``2 - sqrt(2)``
OPTIMAL_RIGHT_PROBABILITY = 2.0 - np.sqrt(2.0)


def value_of_right_probability(p: float) -> float:
    """Value from the start of the state-blind policy ``P(right) = p`` (``0 < p < 1``).

    Solves the three Bellman equations ``V0 = -1 + p V1 + (1-p) V0``,
    ``V1 = -1 + p V0 + (1-p) V2``, ``V2 = -1 + (1-p) V1`` (the goal is worth 0).
    """
    if not 0.0 < p < 1.0:
        raise ValueError(f"p must be in (0, 1) (the policy must reach the goal), got {p}")
    a = np.array([[p, -p, 0.0], [-p, 1.0, -(1.0 - p)], [0.0, -(1.0 - p), 1.0]])
    return float(np.linalg.solve(a, -np.ones(3))[0])


def optimal_blind_value() -> float:
    """The best state-blind value from the start: ``value_of_right_probability(2 - sqrt 2)``."""
    return value_of_right_probability(OPTIMAL_RIGHT_PROBABILITY)


class ShortCorridorOptions(TabularOptions):
    aliased: bool = Field(
        True,
        description="the robot cannot tell the states apart (the book's example); "
        "False: it observes its state and position",
    )


class ShortCorridor(TabularScene):
    """Sutton & Barto's short corridor; see :mod:`hri.scenes.classic.short_corridor`."""

    metadata = {**TabularScene.metadata, "name": "classic_short_corridor_v0", "discount": 1.0}
    Options = ShortCorridorOptions
    options: ShortCorridorOptions
    discount = 1.0
    action_names = ("left", "right")

    def _setup(self) -> None:
        self.layout = ("SrsG",)  # r: the reversed state
        self.state_cells = np.array([(0, c) for c in range(4)], dtype=np.int64)
        self.start_state = 0
        self.terminal = np.array([False, False, False, True])
        self.success_states = frozenset({GOAL})
        self.referents = [("goal", (0, GOAL)), ("start", (0, 0))]

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        step = 1 if action == RIGHT else -1
        if state == 1:
            step = -step  # the switched state
        nxt = min(max(state + step, 0), GOAL)
        return [(1.0, nxt, STEP_REWARD, nxt == GOAL)]

    def _robot_world_space(self) -> dict[str, spaces.Space]:
        if not self.options.aliased:
            return super()._robot_world_space()
        return {"state": spaces.Discrete(1)}

    def _robot_world_obs(self) -> dict[str, Any]:
        if not self.options.aliased:
            return super()._robot_world_obs()
        return {"state": 0}


short_corridor_v0 = SceneFactory(
    ShortCorridor,
    {},
    "Short corridor with switched actions (Sutton & Barto Example 13.1): 3 look-alike states, -1 per step.",
)


def parallel_env(**options: Any) -> ShortCorridor:
    """The short corridor, Parallel API; options validated as for ``hri.make``."""
    return short_corridor_v0(**options)


def raw_env(**options: Any):
    """The short corridor as an AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env
