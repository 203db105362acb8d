"""Which run a free pool worker takes next: the longest expected first.

A study's runs can differ a hundredfold in cost (a learner that reaches its criterion in 20
episodes beside one that needs 700), and a pool that takes them in plan order may end with
one worker on a long run while the others wait. Taking the longest first (LPT scheduling)
leaves the short runs for the end, where they fill the gaps.

What a run costs is not known before it runs, so it is learned per cell (all seeds of a cell
cost about the same): first one run of every cell, in plan order; then the cells whose first
run is still running (it is taking long: likely a long cell); then the measured cells, most
expensive first. The order changes only where runs execute, never what they compute: every
run has its own seed, and the store exports episodes in plan order.
"""

from __future__ import annotations

from collections import deque
from typing import Any

__all__ = ["LongestFirst"]


class LongestFirst:
    """A queue of tasks (dicts with an optional ``"cell"`` key) ordered as above.

    :meth:`pop` gives the next task, :meth:`put_back` returns one that could not be submitted
    (it is taken again next), :meth:`finished` learns from a task's outcome (its
    ``cpu_seconds``, else its wall time).
    """

    def __init__(self, tasks: list[dict[str, Any]]) -> None:
        self._cells: dict[Any, deque[dict[str, Any]]] = {}
        for task in tasks:
            self._cells.setdefault(task.get("cell", task.get("run_id")), deque()).append(task)
        self._order = {cell: i for i, cell in enumerate(self._cells)}
        self._started: set[Any] = set()
        self._cost: dict[Any, list[float]] = {}
        self._again: list[dict[str, Any]] = []

    def __len__(self) -> int:
        return len(self._again) + sum(len(q) for q in self._cells.values())

    def _rank(self, cell: Any) -> tuple[int, float]:
        if cell not in self._started:
            return (0, self._order[cell])
        costs = self._cost.get(cell)
        if not costs:
            return (1, self._order[cell])
        return (2, -sum(costs) / len(costs))

    def pop(self) -> dict[str, Any]:
        if self._again:
            return self._again.pop()
        cell = min((c for c, q in self._cells.items() if q), key=self._rank)
        self._started.add(cell)
        queue = self._cells[cell]
        task = queue.popleft()
        if not queue:
            del self._cells[cell]
        return task

    def put_back(self, task: dict[str, Any]) -> None:
        self._again.append(task)

    def finished(self, task: dict[str, Any], outcome: dict[str, Any]) -> None:
        cost = outcome.get("cpu_seconds")
        if cost is None and outcome.get("started") is not None:
            cost = outcome["finished"] - outcome["started"]
        if cost is not None:
            self._cost.setdefault(task.get("cell", task.get("run_id")), []).append(float(cost))
