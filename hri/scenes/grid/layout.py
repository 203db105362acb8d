"""Grid maps: walls, rooms, and the fixed places of bins, named locations and tutors.

A layout is drawn as text so that a reader sees the room: ``#`` wall, ``.``
floor. Special cells are listed beside the drawing, in ``(x, y)`` with ``y``
growing downward (row index).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

__all__ = ["LAYOUTS", "Layout", "bfs_distances"]

COLOURS = ("red", "green", "blue")
SHAPES = ("ball", "cube", "cup")


@dataclass(frozen=True)
class Layout:
    name: str
    rows: tuple[str, ...]
    robot: tuple[int, int]
    tutors: tuple[tuple[int, int], ...]
    bins: tuple[tuple[int, int], ...]  # one per colour, in COLOURS order
    locations: tuple[tuple[str, tuple[int, int]], ...]

    @property
    def width(self) -> int:
        return len(self.rows[0])

    @property
    def height(self) -> int:
        return len(self.rows)

    def walls(self) -> np.ndarray:
        """``(height, width)`` bool, True where there is a wall."""
        return np.array([[c == "#" for c in row] for row in self.rows])


LAYOUTS: dict[str, Layout] = {
    "open": Layout(
        "open",
        (
            "#########",
            "#.......#",
            "#.......#",
            "#.......#",
            "#.......#",
            "#.......#",
            "#.......#",
            "#.......#",
            "#########",
        ),
        robot=(4, 4),
        tutors=((1, 7), (7, 7), (1, 1), (7, 1)),
        bins=((3, 1), (5, 1), (7, 4)),
        locations=(("home", (2, 7)), ("table", (1, 4))),
    ),
    "two_rooms": Layout(
        "two_rooms",
        (
            "#############",
            "#.....#.....#",
            "#.....#.....#",
            "#...........#",
            "#.....#.....#",
            "#.....#.....#",
            "#############",
        ),
        robot=(2, 3),
        tutors=((1, 5), (11, 5), (1, 1), (11, 1)),
        bins=((9, 1), (10, 3), (9, 5)),
        locations=(("home", (2, 5)), ("table", (4, 1))),
    ),
    "four_rooms": Layout(
        "four_rooms",
        (
            "#############",
            "#.....#.....#",
            "#.....#.....#",
            "#...........#",
            "#.....#.....#",
            "#.....#.....#",
            "##.####.#####",
            "#.....#.....#",
            "#.....#.....#",
            "#...........#",
            "#.....#.....#",
            "#.....#.....#",
            "#############",
        ),
        robot=(3, 3),
        tutors=((1, 11), (11, 11), (1, 1), (11, 1)),
        bins=((9, 8), (11, 9), (9, 10)),
        locations=(("home", (2, 11)), ("table", (9, 2))),
    ),
}


def bfs_distances(walkable: np.ndarray, target: tuple[int, int]) -> np.ndarray:
    """Shortest-path step counts to ``target`` over 4-connected ``walkable`` cells.

    ``walkable``: ``(height, width)`` bool. Returns ``(height, width)`` int, -1
    where ``target`` cannot be reached. The target itself counts as walkable.
    """
    h, w = walkable.shape
    dist = np.full((h, w), -1, dtype=np.int64)
    tx, ty = target
    dist[ty, tx] = 0
    queue = deque([(tx, ty)])
    while queue:
        x, y = queue.popleft()
        d = dist[y, x] + 1
        for nx, ny in ((x, y - 1), (x, y + 1), (x - 1, y), (x + 1, y)):
            if 0 <= nx < w and 0 <= ny < h and walkable[ny, nx] and dist[ny, nx] < 0:
                dist[ny, nx] = d
                queue.append((nx, ny))
    return dist
