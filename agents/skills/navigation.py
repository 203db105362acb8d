"""Getting to a referent: a map of the walls learned from the robot's own moves.

The robot is not given the map. Every move it makes (or is made to make in a
demonstration) that leaves it where it was tells it that this move is blocked
from this cell; nothing else is assumed, so unknown moves are optimistic (the
robot tries them, and learns). Distances to any goal cell are breadth-first
search over the moves not known to be blocked: the goal-conditioned value
``V(cell, goal) = -steps`` of every goal at once, updated by every transition
in hindsight and exact on the part of the map the robot has tried. Because the
map is learned in cells relative to nothing but itself, it serves every
layout of objects on the same floor.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from agents.rl.cues import GRID_MOVES

__all__ = ["MOVES", "WallMap"]

#: grid move actions -> cell displacement (x, y), y growing downward (hri.scenes.grid.ACTIONS)
MOVES = GRID_MOVES
UNREACHABLE = -1


class WallMap:
    """Blocked moves learned from transitions on a ``size x size`` floor of cells."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self.blocked = np.zeros((self.size, self.size, 5), dtype=bool)  # [y, x, action]
        for a, (dx, dy) in MOVES.items():  # the floor's edge is known
            if dx < 0:
                self.blocked[:, 0, a] = True
            if dx > 0:
                self.blocked[:, -1, a] = True
            if dy < 0:
                self.blocked[0, :, a] = True
            if dy > 0:
                self.blocked[-1, :, a] = True
        self._dist: dict[tuple[int, int], np.ndarray] = {}

    def observe(self, cell: tuple[int, int], action: int, next_cell: tuple[int, int]) -> None:
        """Learn from one executed transition (a move that left the robot in place is blocked)."""
        if action in MOVES and tuple(next_cell) == tuple(cell):
            x, y = cell
            if not self.blocked[y, x, action]:
                self.blocked[y, x, action] = True
                self._dist.clear()  # a new wall changes paths to every goal

    def restore(self, blocked: np.ndarray) -> None:
        """Take the blocked moves ``(size, size, 5)`` of a saved map (paths recomputed)."""
        self.blocked = np.asarray(blocked, dtype=bool)
        self._dist.clear()

    def distances(self, goal: tuple[int, int]) -> np.ndarray:
        """``(size, size)`` steps from each cell to ``goal`` over known-open moves (-1: no path)."""
        goal = (int(goal[0]), int(goal[1]))
        d = self._dist.get(goal)
        if d is not None:
            return d
        d = np.full((self.size, self.size), UNREACHABLE, dtype=np.int64)
        d[goal[1], goal[0]] = 0
        queue = deque([goal])
        while queue:  # backward search: a cell reaches c' if its move toward c' is open
            x2, y2 = queue.popleft()
            for a, (dx, dy) in MOVES.items():
                x, y = x2 - dx, y2 - dy
                if 0 <= x < self.size and 0 <= y < self.size and d[y, x] < 0:
                    if not self.blocked[y, x, a]:
                        d[y, x] = d[y2, x2] + 1
                        queue.append((x, y))
        self._dist[goal] = d
        return d

    def step_toward(self, cell: tuple[int, int], goal: tuple[int, int]) -> int | None:
        """A move that shortens the known path from ``cell`` to ``goal``; None if there or no path."""
        d = self.distances(goal)
        x, y = cell
        here = d[y, x]
        if here <= 0:
            return None
        for a, (dx, dy) in MOVES.items():
            x2, y2 = x + dx, y + dy
            if not self.blocked[y, x, a] and 0 <= d[y2, x2] < here:
                return a
        return None

    def n_walls(self) -> int:
        """Blocked moves learned so far (the edge of the floor excluded)."""
        return int(self.blocked.sum()) - 4 * self.size
