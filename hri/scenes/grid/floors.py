"""Generated floor plans: ``layout="generated"`` draws a new map from ``floor_seed``.

The three hand-drawn maps (``open``, ``two_rooms``, ``four_rooms``) are the ones the
learners were developed on. A generated floor is one nobody tuned anything on: its size
(9-13 x 7-13 cells), one or two inner walls with one or two doors each, and the cells
of the robot's start, the tutors, the three bins, ``home`` and ``table`` are all drawn
from ``floor_seed``. Every generated floor is checked: each free cell, place and start
is reachable from every other with the tutors' bodies in the way, and enough free cells
remain for ``MAX_OBJECTS`` objects. The same seed always gives the same floor.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from hri.scenes.grid.layout import Layout

__all__ = ["MAX_ATTEMPTS", "generate_floor"]

WIDTHS = (9, 11, 13)
HEIGHTS = (7, 9, 11, 13)
N_TUTOR_SPOTS = 4
#: cells an object may be placed on, beyond the special ones (MAX_OBJECTS = 6, with room)
MIN_OBJECT_CELLS = 12
MAX_ATTEMPTS = 200


def _inner_walls(rng: np.random.Generator, grid: np.ndarray) -> None:
    """One or two straight walls across the floor, each with one or two doors."""
    h, w = grid.shape
    used_x: list[int] = []
    used_y: list[int] = []
    for _ in range(int(rng.integers(1, 3))):
        vertical = bool(rng.integers(2))
        if vertical:
            candidates = [x for x in range(3, w - 3) if all(abs(x - u) >= 3 for u in used_x)]
            if not candidates:
                continue
            x = int(rng.choice(candidates))
            used_x.append(x)
            grid[1 : h - 1, x] = True
            span = [y for y in range(1, h - 1) if y not in used_y]  # no door into a crossing wall
            for y in rng.choice(span, size=min(len(span), int(rng.integers(1, 3))), replace=False):
                grid[int(y), x] = False
        else:
            candidates = [y for y in range(3, h - 3) if all(abs(y - u) >= 3 for u in used_y)]
            if not candidates:
                continue
            y = int(rng.choice(candidates))
            used_y.append(y)
            grid[y, 1 : w - 1] = True
            span = [x for x in range(1, w - 1) if x not in used_x]
            for x in rng.choice(span, size=min(len(span), int(rng.integers(1, 3))), replace=False):
                grid[y, int(x)] = False


def _reachable(open_cells: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    seen = np.zeros_like(open_cells)
    seen[start[1], start[0]] = True
    queue = deque([start])
    while queue:
        x, y = queue.popleft()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nx, ny = x + dx, y + dy
            if open_cells[ny, nx] and not seen[ny, nx]:
                seen[ny, nx] = True
                queue.append((nx, ny))
    return seen


def _attempt(rng: np.random.Generator, seed: int) -> Layout | None:
    w, h = int(rng.choice(WIDTHS)), int(rng.choice(HEIGHTS))
    walls = np.zeros((h, w), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    _inner_walls(rng, walls)
    free = [(x, y) for y in range(h) for x in range(w) if not walls[y, x]]

    # tutors stand against a wall (where people stand in a room), never in a doorway
    def against_wall(c: tuple[int, int]) -> bool:
        x, y = c
        sides = [walls[y, x - 1], walls[y, x + 1], walls[y - 1, x], walls[y + 1, x]]
        return sum(sides) == 1 or (sides[0] != sides[1] and sides[2] != sides[3])

    spots = [c for c in free if against_wall(c)]
    if len(spots) < N_TUTOR_SPOTS + 5:
        return None
    picks = rng.choice(len(spots), size=N_TUTOR_SPOTS, replace=False)
    tutors = tuple(spots[int(i)] for i in picks)
    rest = [c for c in free if c not in tutors]
    chosen = rng.choice(len(rest), size=6, replace=False)
    robot, *places = (rest[int(i)] for i in chosen)
    open_cells = ~walls
    for x, y in tutors:
        open_cells[y, x] = False
    seen = _reachable(open_cells, robot)
    if not all(seen[y, x] for y in range(h) for x in range(w) if open_cells[y, x]):
        return None  # a tutor's body (or a wall) cuts the floor in two
    if int(open_cells.sum()) - 6 < MIN_OBJECT_CELLS:
        return None
    rows = tuple("".join("#" if walls[y, x] else "." for x in range(w)) for y in range(h))
    return Layout(
        f"generated-{seed}",
        rows,
        robot=robot,
        tutors=tutors,
        bins=tuple(places[:3]),
        locations=(("home", places[3]), ("table", places[4])),
    )


def generate_floor(seed: int) -> Layout:
    """The floor plan of ``floor_seed = seed`` (deterministic)."""
    rng = np.random.default_rng([int(seed), 0xF1])  # its own stream: never an episode's seed
    for _ in range(MAX_ATTEMPTS):
        layout = _attempt(rng, seed)
        if layout is not None:
            return layout
    raise RuntimeError(f"no valid floor for floor_seed={seed} in {MAX_ATTEMPTS} attempts")
