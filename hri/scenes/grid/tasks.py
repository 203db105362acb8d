"""Grid tasks as ordered subgoals: move object *what* to place *where*.

Every task compiles to a list of ``(object index, place index)`` subgoals.
``fetch X``: X to ``home`` (where the tutor stands). ``put X in Y``: X into
container Y. ``sort``: every object into the bin of its colour, in any order.
``sequence``: an ordered list of placements, each only counting once the ones
before it are done.

The ground-truth phases of subgoal ``j`` are ``2j`` (reach the object and pick
it up) and ``2j + 1`` (carry it and place it); phase ``2n`` is "done".
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Task"]


@dataclass(frozen=True)
class Task:
    kind: str  # "fetch" | "put" | "sort" | "sequence"
    subgoals: tuple[tuple[int, int], ...]  # (object index, place index)
    ordered: bool  # False: subgoals may be done in any order (sort)

    @property
    def n_phases(self) -> int:
        return 2 * len(self.subgoals) + 1
