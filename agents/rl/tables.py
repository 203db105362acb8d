"""Tables of values indexed by hashable state keys.

A tabular learner does not know its state set in advance (the grid scene's
state is a tuple of cells built from the observation), so the tables grow: a
``state -> row`` index (``dict``) in front of a list of rows. Rows of unseen states read as the
initial value without being created (``row(s)``), and are created on the first
write (``ensure(s)``).
"""

from __future__ import annotations

from collections.abc import Hashable, Iterator

import numpy as np

__all__ = ["ActionValueTable", "StateValueTable"]


class ActionValueTable:
    """``Q(s, a)`` for hashable states ``s`` and actions ``a in 0..n_actions-1``.

    Parameters
    ----------
    n_actions : number of actions (columns).
    init : value of every entry of a state never written (optimistic if > 0).

    The rows are lists of Python floats: a learner reads and writes a handful of
    numbers per step, where numpy's per-call cost would dominate; the arithmetic is the
    same IEEE double arithmetic as on a float64 array.
    """

    def __init__(self, n_actions: int, init: float = 0.0) -> None:
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        self.n_actions = int(n_actions)
        self.init = float(init)
        self.index: dict[Hashable, int] = {}
        #: row ``index[s]`` holds ``Q(s, .)``, in the order states were first written
        self.rows: list[list[float]] = []
        self._unseen = [self.init] * self.n_actions  # read-only: what an unseen state reads

    def __len__(self) -> int:
        return len(self.index)

    def __contains__(self, state: Hashable) -> bool:
        return state in self.index

    def states(self) -> Iterator[Hashable]:
        return iter(self.index)

    def ensure(self, state: Hashable) -> int:
        """The row of ``state``, created (filled with ``init``) if new."""
        i = self.index.get(state)
        if i is None:
            i = self.index[state] = len(self.rows)
            self.rows.append([self.init] * self.n_actions)
        return i

    def row(self, state: Hashable) -> np.ndarray:
        """``(n_actions,)`` values of ``state`` (a copy; ``init`` if unseen)."""
        return np.array(self.values(state))

    def values(self, state: Hashable) -> list[float]:
        """The values of ``state`` as a list (``init`` if unseen): read it, never write it."""
        i = self.index.get(state)
        return self._unseen if i is None else self.rows[i]

    def get(self, state: Hashable, action: int) -> float:
        i = self.index.get(state)
        return self.init if i is None else self.rows[i][action]

    def set(self, state: Hashable, action: int, value: float) -> None:
        self.rows[self.ensure(state)][action] = float(value)

    def add(self, state: Hashable, action: int, delta: float) -> None:
        self.rows[self.ensure(state)][action] += float(delta)

    def as_array(self) -> np.ndarray:
        """``(n_states, n_actions)`` values in the order states were first written."""
        return np.array(self.rows, dtype=float).reshape(len(self.rows), self.n_actions)


class StateValueTable:
    """``V(s)`` for hashable states, ``init`` for states never written."""

    def __init__(self, init: float = 0.0) -> None:
        self.init = float(init)
        self.values: dict[Hashable, float] = {}

    def __len__(self) -> int:
        return len(self.values)

    def __getitem__(self, state: Hashable) -> float:
        return self.values.get(state, self.init)

    def __setitem__(self, state: Hashable, value: float) -> None:
        self.values[state] = float(value)

    def vector(self, states: list[Hashable]) -> np.ndarray:
        """``(len(states),)`` values of the given states, in that order."""
        return np.array([self[s] for s in states], dtype=float)
