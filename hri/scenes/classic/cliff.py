"""Cliff walking (Sutton & Barto, 2nd ed., Example 6.6): ``classic/cliff-walking-v0``.

A 4 x 12 grid. The agent starts in the bottom-left cell and must reach the
bottom-right cell; the cells between them on the bottom row are a cliff.

======================  =====================================================
states                  ``Discrete(48)``: ``row * 12 + col`` (as Gymnasium's
                        ``CliffWalking``); start 36, goal 47 (terminal); the
                        cliff cells 37..46 are never occupied
robot actions           ``Discrete(4)``: 0 up, 1 right, 2 down, 3 left (the
                        book has no no-op: a robot that gives no action moves
                        up, as the base scene substitutes action 0)
rewards                 -1 per step (the step into the goal too); -100 for a
                        step into the cliff, which also sends the agent back
                        to the start without ending the episode
discount                1 (undiscounted, :attr:`CliffWalking.discount`)
ends                    on reaching the goal; truncated after ``max_cycles``
referents               0 goal, 1 start
======================  =====================================================

Moves off the grid leave the agent where it is (and cost -1). The optimal
path runs along the cliff edge (up, 11 x right, down: return -13); the book's
"safe path" along the top row (3 x up, 11 x right, 3 x down) returns -17.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pettingzoo.utils import parallel_to_aec

from hri.scenes.classic._tabular import COMPASS, TabularScene
from hri.scenes.classic.mdp import Outcome
from hri.scenes.spec import SceneFactory

__all__ = ["CLIFF_REWARD", "CliffWalking", "cliff_walking_v0", "env", "parallel_env", "raw_env"]

ROWS, COLS = 4, 12
CLIFF_REWARD = -100.0
STEP_REWARD = -1.0


class CliffWalking(TabularScene):
    """Sutton & Barto's cliff walking; see :mod:`hri.scenes.classic.cliff`."""

    metadata = {**TabularScene.metadata, "name": "classic_cliff_walking_v0", "discount": 1.0}
    discount = 1.0
    action_names = ("up", "right", "down", "left")

    def _setup(self) -> None:
        self.layout = ("." * COLS,) * (ROWS - 1) + ("S" + "~" * (COLS - 2) + "G",)
        self.state_cells = np.array(
            [(r, c) for r in range(ROWS) for c in range(COLS)], dtype=np.int64
        )
        self.start_state = (ROWS - 1) * COLS
        self.goal_state = ROWS * COLS - 1
        self.terminal = np.zeros(ROWS * COLS, dtype=bool)
        self.terminal[self.goal_state] = True
        self.success_states = frozenset({self.goal_state})
        self.cliff = frozenset(range(self.start_state + 1, self.goal_state))
        self.referents = [("goal", (ROWS - 1, COLS - 1)), ("start", (ROWS - 1, 0))]

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        row, col = divmod(state, COLS)
        dr, dc = COMPASS[action]
        nxt = min(max(row + dr, 0), ROWS - 1) * COLS + min(max(col + dc, 0), COLS - 1)
        if nxt in self.cliff:
            return [(1.0, self.start_state, CLIFF_REWARD, False)]
        return [(1.0, nxt, STEP_REWARD, nxt == self.goal_state)]


cliff_walking_v0 = SceneFactory(
    CliffWalking,
    {},
    "Cliff walking (Sutton & Barto Example 6.6): 4x12, -1 per step, -100 and back to start at the cliff.",
)


def parallel_env(**options: Any) -> CliffWalking:
    """Cliff walking, Parallel API; options validated as for ``hri.make``."""
    return cliff_walking_v0(**options)


def raw_env(**options: Any):
    """Cliff walking as an AEC env (PettingZoo's converter, order enforcing included)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env
