"""Windy gridworld (Sutton & Barto, 2nd ed., Example 6.5): ``classic/windy-gridworld-v0``.

A 7 x 10 grid with a crosswind blowing up through the middle columns. The
agent starts at (row 3, col 0) and must reach the goal at (row 3, col 7).

======================  =====================================================
states                  ``Discrete(70)``: ``row * 10 + col``; start 30, goal
                        37 (terminal)
robot actions           ``moves="standard"`` (default): ``Discrete(4)``: 0 up,
                        1 right, 2 down, 3 left. ``"king"`` (Exercise 6.9):
                        ``Discrete(8)``, then 4 up-right, 5 down-right, 6
                        down-left, 7 up-left. ``"king_stay"``: ``Discrete(9)``,
                        8 = no move (only the wind acts). There is no no-op in
                        the standard set: a robot that gives no action moves up
                        (the base scene substitutes action 0)
wind                    strength per column ``0 0 0 1 1 1 2 2 1 0``, cells up;
                        the wind of the column the agent moves *from* is added
                        to the move, then the result is clipped to the grid.
                        ``stochastic_wind=True`` (Exercise 6.10): in a windy
                        column the strength is the mean, one more or one less,
                        each with probability 1/3
rewards                 -1 per step until the goal is reached
discount                1 (undiscounted)
ends                    at the goal; truncated after ``max_cycles``
referents               0 goal, 1 start
======================  =====================================================

The shortest path with standard moves takes 15 steps (return -15); with king's
moves 7.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pettingzoo.utils import parallel_to_aec
from pydantic import Field

from hri.scenes.classic._tabular import COMPASS, TabularOptions, TabularScene
from hri.scenes.classic.mdp import Outcome
from hri.scenes.spec import SceneFactory

__all__ = [
    "WIND",
    "WindyGridworld",
    "WindyOptions",
    "env",
    "parallel_env",
    "raw_env",
    "windy_gridworld_v0",
]

ROWS, COLS = 7, 10
START, GOAL = (3, 0), (3, 7)
#: upward push of each column, in cells
WIND = (0, 0, 0, 1, 1, 1, 2, 2, 1, 0)
KING = ((-1, 1), (1, 1), (1, -1), (-1, -1))
MOVE_NAMES = (
    "up",
    "right",
    "down",
    "left",
    "up-right",
    "down-right",
    "down-left",
    "up-left",
    "stay",
)


class WindyOptions(TabularOptions):
    moves: Literal["standard", "king", "king_stay"] = Field(
        "standard",
        description="'standard' 4 moves; 'king' 8 (Exercise 6.9); 'king_stay' 8 + no move",
    )
    stochastic_wind: bool = Field(
        False, description="Exercise 6.10: windy columns blow mean-1, mean or mean+1, 1/3 each"
    )


class WindyGridworld(TabularScene):
    """Sutton & Barto's windy gridworld; see :mod:`hri.scenes.classic.windy`."""

    metadata = {**TabularScene.metadata, "name": "classic_windy_gridworld_v0", "discount": 1.0}
    Options = WindyOptions
    options: WindyOptions
    discount = 1.0

    def _setup(self) -> None:
        n_moves = {"standard": 4, "king": 8, "king_stay": 9}[self.options.moves]
        self.action_names = MOVE_NAMES[:n_moves]
        self._deltas = (COMPASS + KING + ((0, 0),))[:n_moves]
        rows = [["."] * COLS for _ in range(ROWS)]
        rows[START[0]][START[1]], rows[GOAL[0]][GOAL[1]] = "S", "G"
        self.layout = tuple("".join(r) for r in rows)
        self.column_labels = "".join(str(w) for w in WIND)
        self.state_cells = np.array(
            [(r, c) for r in range(ROWS) for c in range(COLS)], dtype=np.int64
        )
        self.start_state = START[0] * COLS + START[1]
        self.goal_state = GOAL[0] * COLS + GOAL[1]
        self.terminal = np.zeros(ROWS * COLS, dtype=bool)
        self.terminal[self.goal_state] = True
        self.success_states = frozenset({self.goal_state})
        self.referents = [("goal", GOAL), ("start", START)]

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        row, col = divmod(state, COLS)
        dr, dc = self._deltas[action]
        wind = WIND[col]
        winds = [(1.0, wind)]
        if self.options.stochastic_wind and wind > 0:
            winds = [(1 / 3, wind - 1), (1 / 3, wind), (1 / 3, wind + 1)]
        out = []
        for prob, w in winds:
            r = min(max(row + dr - w, 0), ROWS - 1)
            c = min(max(col + dc, 0), COLS - 1)
            nxt = r * COLS + c
            out.append((prob, nxt, -1.0, nxt == self.goal_state))
        return out


windy_gridworld_v0 = SceneFactory(
    WindyGridworld,
    {},
    "Windy gridworld (Sutton & Barto Example 6.5): 7x10, upward wind, -1 per step.",
)


def parallel_env(**options: Any) -> WindyGridworld:
    """The windy gridworld, Parallel API; options validated as for ``hri.make``."""
    return windy_gridworld_v0(**options)


def raw_env(**options: Any):
    """The windy gridworld as an AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env
