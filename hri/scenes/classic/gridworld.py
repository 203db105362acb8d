"""The 4x3 gridworld of Russell & Norvig, as in Berkeley CS188: ``classic/gridworld-4x3-v0``.

Four columns by three rows with a wall in the middle. CS188 writes cells as
``(x, y)``, x the column from the left and y the row from the *bottom*: the
start is (0, 0), the wall (1, 1), the +1 exit (3, 2) and the -1 exit (3, 1).
This scene's ``position`` is ``(row, col)`` with row 0 at the top, i.e.
``row = 2 - y``, ``col = x`` (:meth:`Gridworld4x3.state_at_xy` converts).

======================  =====================================================
states                  ``Discrete(13)``: the 11 free cells in row-major order
                        (top row 0..3, middle row 4..6, bottom row 7..10; the
                        start is 7, the +1 exit cell 3, the -1 exit cell 6),
                        then 11 "exited at +1" and 12 "exited at -1", the two
                        absorbing terminal states (CS188's single
                        ``TERMINAL_STATE``, split in two so that the final
                        observation shows where the agent left)
robot actions           ``Discrete(4)``: 0 north, 1 east, 2 south, 3 west. In an
                        exit cell CS188's only legal action is ``exit``: here
                        every action index executes it (all four are optimal)
dynamics                ``action_noise`` (CS188's ``noise``, default 0.2): the
                        intended move happens with ``1 - action_noise``, each
                        perpendicular move with ``action_noise / 2``; a move
                        into the wall or off the grid leaves the agent where
                        it is
rewards                 ``exit`` gives the exit's value (+1 or -1) and ends the
                        episode; every move gives ``living_reward`` (default 0)
discount                0.9 (:attr:`Gridworld4x3.discount`, as in CS188's
                        defaults; the oracle optimises it)
ends                    after an exit; truncated after ``max_cycles``
referents               0 the +1 exit, 1 the -1 exit, 2 start
======================  =====================================================

Value iteration with the defaults converges to the CS188 reference values
(top row 0.64 0.74 0.85 1.00; middle 0.57, wall, 0.57, -1.00; bottom 0.49 0.43
0.48 0.28).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pettingzoo.utils import parallel_to_aec
from pydantic import Field

from hri.scenes.classic._tabular import COMPASS, TabularOptions, TabularScene
from hri.scenes.classic.mdp import Outcome
from hri.scenes.spec import SceneFactory

__all__ = [
    "Gridworld4x3",
    "Gridworld4x3Options",
    "env",
    "gridworld_4x3_v0",
    "parallel_env",
    "raw_env",
]

LAYOUT = ("...+", ".#.-", "S...")
EXIT_VALUE = {"+": 1.0, "-": -1.0}


class Gridworld4x3Options(TabularOptions):
    action_noise: float = Field(
        0.2,
        ge=0.0,
        le=1.0,
        description="probability that a move slips to a perpendicular direction",
    )
    living_reward: float = Field(0.0, description="reward of every move (not of the exit)")


class Gridworld4x3(TabularScene):
    """The CS188 / AIMA 4x3 gridworld; see :mod:`hri.scenes.classic.gridworld`."""

    metadata = {**TabularScene.metadata, "name": "classic_gridworld_4x3_v0", "discount": 0.9}
    Options = Gridworld4x3Options
    options: Gridworld4x3Options
    discount = 0.9
    action_names = ("north", "east", "south", "west")
    phase_name = "reach:+1"

    def _setup(self) -> None:
        self.layout = LAYOUT
        free = [(r, c) for r, line in enumerate(LAYOUT) for c, ch in enumerate(line) if ch != "#"]
        exits = [(r, c) for r, c in free if LAYOUT[r][c] in EXIT_VALUE]  # +1 then -1
        self._index = {cell: s for s, cell in enumerate(free)}
        self._exit_to = {self._index[cell]: len(free) + k for k, cell in enumerate(exits)}
        self.state_cells = np.array(free + exits, dtype=np.int64)
        self.start_state = self._index[(2, 0)]
        self.terminal = np.zeros(len(self.state_cells), dtype=bool)
        self.terminal[len(free) :] = True
        self.success_states = frozenset({len(free)})
        self.referents = [("+1 exit", exits[0]), ("-1 exit", exits[1]), ("start", (2, 0))]

    def state_at_xy(self, x: int, y: int) -> int:
        """The live state of CS188 cell ``(x, y)`` (y counted from the bottom)."""
        return self.state_index(len(LAYOUT) - 1 - y, x)

    def _move(self, row: int, col: int, direction: int) -> int:
        dr, dc = COMPASS[direction]
        r, c = row + dr, col + dc
        return self._index.get((r, c), self._index[(row, col)])  # wall or edge: stay

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        row, col = (int(v) for v in self.state_cells[state])
        if state in self._exit_to:
            return [(1.0, self._exit_to[state], EXIT_VALUE[LAYOUT[row][col]], True)]
        noise, living = self.options.action_noise, self.options.living_reward
        return [
            (1.0 - noise, self._move(row, col, action), living, False),
            (noise / 2, self._move(row, col, (action + 1) % 4), living, False),
            (noise / 2, self._move(row, col, (action + 3) % 4), living, False),
        ]


gridworld_4x3_v0 = SceneFactory(
    Gridworld4x3,
    {},
    "The 4x3 gridworld (Russell & Norvig, CS188): noise 0.2, exits +1/-1, discount 0.9.",
)


def parallel_env(**options: Any) -> Gridworld4x3:
    """The 4x3 gridworld, Parallel API; options validated as for ``hri.make``."""
    return gridworld_4x3_v0(**options)


def raw_env(**options: Any):
    """The 4x3 gridworld as an AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env
