"""Tables of values indexed by hashable state keys.

A tabular learner does not know its state set in advance (the grid scene's
state is a tuple of cells built from the observation), so the tables grow: a
``state -> row`` index (``dict``) in front of a ``(n_rows, n_actions)`` float
array that doubles its capacity when full. Rows of unseen states read as the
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
    """

    def __init__(self, n_actions: int, init: float = 0.0, capacity: int = 64) -> None:
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        self.n_actions = int(n_actions)
        self.init = float(init)
        self.index: dict[Hashable, int] = {}
        self._values = np.full((max(int(capacity), 1), self.n_actions), self.init)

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
            i = len(self.index)
            if i == len(self._values):
                grown = np.full((2 * len(self._values), self.n_actions), self.init)
                grown[:i] = self._values
                self._values = grown
            self.index[state] = i
        return i

    def row(self, state: Hashable) -> np.ndarray:
        """``(n_actions,)`` values of ``state`` (a copy; ``init`` if unseen)."""
        i = self.index.get(state)
        if i is None:
            return np.full(self.n_actions, self.init)
        return self._values[i].copy()

    def get(self, state: Hashable, action: int) -> float:
        i = self.index.get(state)
        return self.init if i is None else float(self._values[i, action])

    def set(self, state: Hashable, action: int, value: float) -> None:
        i = self.ensure(state)  # before indexing: ensure() may reallocate the array
        self._values[i, action] = value

    def add(self, state: Hashable, action: int, delta: float) -> None:
        i = self.ensure(state)
        self._values[i, action] += delta

    def as_array(self) -> np.ndarray:
        """``(n_states, n_actions)`` values in the order states were first written."""
        return self._values[: len(self.index)].copy()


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
