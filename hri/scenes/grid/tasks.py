"""Grid tasks as ordered subgoals: move object *what* to place *where*.

Every task compiles to a list of ``(object index, place index)`` subgoals.
``fetch X``: X to ``home`` (where the tutor stands). ``put X in Y``: X into
container Y. ``sort``: every object into the bin of its colour, in any order.
``sequence``: an ordered list of placements, each only counting once the ones
before it are done.

The ground-truth phases count placements: with ``k`` subgoals done, phase
``2k`` is reaching the next object (and picking it up) and ``2k + 1`` carrying
it and placing it; phase ``2n`` is "done". For ordered tasks ``k`` is the
subgoal index; for sort, whatever object comes ``k``-th.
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
