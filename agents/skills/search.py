"""Looking for what is out of view: the innate ``search`` option of the skill learner.

With a limited view (the grid scene's ``view_radius``) the objects a task needs may be out
of sight, and every skill and walk is bound to a referent in view: with the target unseen
the robot could only act in place. ``search`` walks to the nearest cell it has not yet had
in view this episode (breadth-first over the learned wall map) and ends as soon as the
objects in view change, so that the values choose again with what it now sees. It is
offered only while some object is out of view, so with a full view nothing changes. Once
every reachable cell has been in view and an object is still out of sight (it was seen and
left behind), the sweep begins again from the cells in view.

How far the robot sees is not given: the search reads it from its own observations, as
the farthest distance at which it has seen an object (a lower bound of the true radius, so
it looks again at cells it may already have seen, never skips one). The cells seen are
forgotten every episode: objects are placed anew.
"""

from __future__ import annotations

import math

from agents.skills.library import Skill
from agents.skills.navigation import WallMap
from agents.skills.symbols import Referent

__all__ = ["SEARCH", "ViewSearch"]

#: the option template: no referent, no end action (its own policy, see ViewSearch)
SEARCH = Skill("search", None, None, "any")


def out_of_view(refs: list[Referent]) -> bool:
    """Whether some object of the view is out of sight (places are always in view)."""
    return any(r.cell is None for r in refs if r.kind == "object")


class ViewSearch:
    """Which cells the robot has had in view this episode, and the way to the nearest other."""

    def __init__(self) -> None:
        self.radius = 0.0  # the farthest an object was seen from the robot's cell
        self.seen: set[tuple[int, int]] = set()
        self._offsets: list[tuple[int, int]] = [(0, 0)]
        self._goal: tuple[int, int] | None = None
        self._in_view: set[tuple[int, int]] = set()  # the cells in view at the last look
        #: sweeps begun again this episode (every reachable cell seen, an object still unseen)
        self.sweeps = 0

    def start_episode(self) -> None:
        self.seen = set()
        self._goal = None
        self._in_view = set()
        self.sweeps = 0

    def see(self, cell: tuple[int, int], refs: list[Referent]) -> None:
        """The robot at ``cell`` sees ``refs``: widen the radius and mark what is in view."""
        x, y = cell
        far = max(
            (
                math.hypot(r.cell[0] - x, r.cell[1] - y)
                for r in refs
                if r.kind == "object" and r.cell
            ),
            default=0.0,
        )
        if far > self.radius:
            self.radius = far
            n = int(far)
            self._offsets = [
                (dx, dy)
                for dx in range(-n, n + 1)
                for dy in range(-n, n + 1)
                if dx * dx + dy * dy <= far * far + 1e-9
            ]
        self._in_view = {(x + dx, y + dy) for dx, dy in self._offsets}
        self.seen.update(self._in_view)
        if self._goal in self.seen:
            self._goal = None

    def goal(self, cell: tuple[int, int], walls: WallMap) -> tuple[int, int] | None:
        """The nearest reachable cell not seen this sweep (None: nothing left to look at).

        Every reachable cell seen, yet an object still out of sight: it was seen and left
        behind (sort: the third object, passed on the way to the first two), so the sweep
        begins again from what is in view now. Without it the search was no longer offered
        and the robot waited and placed in turn on a bin until the step limit."""
        if self._goal is None:
            self._goal = walls.nearest_outside(cell, self.seen)
            if self._goal is None and self.seen - self._in_view:
                self.seen = set(self._in_view)
                self.sweeps += 1
                self._goal = walls.nearest_outside(cell, self.seen)
        return self._goal

    def step(self, cell: tuple[int, int], walls: WallMap) -> int | None:
        """The next move of the search from ``cell`` (None: nothing left to look at)."""
        for _ in range(2):  # a goal the map no longer reaches is dropped once
            goal = self.goal(cell, walls)
            if goal is None:
                return None
            a = walls.step_toward(cell, goal)
            if a is not None:
                return a
            self.seen.add(goal)
            self._goal = None
        return None
