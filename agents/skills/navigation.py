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
        self._dist: dict[tuple[int, int], list[list[int]]] = {}
        self.forget()

    def forget(self) -> None:
        """Forget every wall learned (the floor's edge stays known): the map of another floor."""
        self.blocked = np.zeros((self.size, self.size, 5), dtype=bool)  # [y, x, action]
        for a, (dx, dy) in MOVES.items():
            if dx < 0:
                self.blocked[:, 0, a] = True
            if dx > 0:
                self.blocked[:, -1, a] = True
            if dy < 0:
                self.blocked[0, :, a] = True
            if dy > 0:
                self.blocked[-1, :, a] = True
        self._sync()

    def _sync(self) -> None:
        # the search reads plain nested lists: numpy's per-element indexing costs more than the BFS
        self._open = (~self.blocked).tolist()  # [y][x][action]
        self._dist.clear()

    def observe(self, cell: tuple[int, int], action: int, next_cell: tuple[int, int]) -> None:
        """Learn from one executed transition (a move that left the robot in place is blocked)."""
        if action in MOVES and tuple(next_cell) == tuple(cell):
            x, y = cell
            if not self.blocked[y, x, action]:
                self.blocked[y, x, action] = True
                self._open[y][x][action] = False
                self._forget_paths_through(x, y, action)

    def _forget_paths_through(self, x: int, y: int, action: int) -> None:
        """Drop the distances the new wall (move ``action`` from cell ``(x, y)``) changes.

        A goal's distances change only if that move was the cell's only open move to a cell
        one step nearer: otherwise the cell keeps its distance, and so does every other cell
        (a shortest path through the wall has an equally short way round)."""
        size, open_ = self.size, self._open[y][x]
        for goal, d in list(self._dist.items()):
            here = d[y][x]
            if here <= 0:  # the goal itself, or a cell with no path: nothing changes
                continue
            nearer = False
            for a, (dx, dy) in MOVES.items():
                x2, y2 = x + dx, y + dy
                if open_[a] and 0 <= x2 < size and 0 <= y2 < size and d[y2][x2] == here - 1:
                    nearer = True
                    break
            if not nearer:
                del self._dist[goal]

    def restore(self, blocked: np.ndarray) -> None:
        """Take the blocked moves ``(size, size, 5)`` of a saved map (paths recomputed)."""
        self.blocked = np.asarray(blocked, dtype=bool)
        self._sync()

    def _distances(self, goal: tuple[int, int]) -> list[list[int]]:
        """``[y][x]`` steps to ``goal`` (-1: no path), cached until a new wall changes them."""
        d = self._dist.get(goal)
        if d is not None:
            return d
        size, open_ = self.size, self._open
        d = [[UNREACHABLE] * size for _ in range(size)]
        d[goal[1]][goal[0]] = 0
        queue = deque([goal])
        moves = list(MOVES.items())
        while queue:  # backward search: a cell reaches c' if its move toward c' is open
            x2, y2 = queue.popleft()
            here = d[y2][x2] + 1
            for a, (dx, dy) in moves:
                x, y = x2 - dx, y2 - dy
                if 0 <= x < size and 0 <= y < size and d[y][x] < 0 and open_[y][x][a]:
                    d[y][x] = here
                    queue.append((x, y))
        self._dist[goal] = d
        return d

    def distances(self, goal: tuple[int, int]) -> np.ndarray:
        """``(size, size)`` steps from each cell to ``goal`` over known-open moves (-1: no path)."""
        return np.array(self._distances((int(goal[0]), int(goal[1]))), dtype=np.int64)

    def step_toward(self, cell: tuple[int, int], goal: tuple[int, int]) -> int | None:
        """A move that shortens the known path from ``cell`` to ``goal``; None if there or no path."""
        d = self._distances((int(goal[0]), int(goal[1])))
        x, y = cell
        here = d[y][x]
        if here <= 0:
            return None
        open_here = self._open[y][x]
        for a, (dx, dy) in MOVES.items():
            if open_here[a] and 0 <= d[y + dy][x + dx] < here:
                return a
        return None

    def nearest_outside(
        self, cell: tuple[int, int], cells: set[tuple[int, int]]
    ) -> tuple[int, int] | None:
        """The cell nearest ``cell`` (breadth-first over the moves not known to be blocked, in
        a fixed move order) that is not in ``cells``; None if every reachable one is."""
        size, open_ = self.size, self._open
        start = (int(cell[0]), int(cell[1]))
        visited = {start}
        queue = deque([start])
        moves = list(MOVES.items())
        while queue:
            x, y = queue.popleft()
            if (x, y) not in cells:
                return (x, y)
            for a, (dx, dy) in moves:
                nxt = (x + dx, y + dy)
                if open_[y][x][a] and 0 <= nxt[0] < size and 0 <= nxt[1] < size:
                    if nxt not in visited:
                        visited.add(nxt)
                        queue.append(nxt)
        return None

    def n_walls(self) -> int:
        """Blocked moves learned so far (the edge of the floor excluded)."""
        return int(self.blocked.sum()) - 4 * self.size
