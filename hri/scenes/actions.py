"""Checked actions: a wrong action is one clear :class:`ActionError`, never a silent cast.

In the spirit of PettingZoo's ``AssertOutOfBoundsWrapper``, but always on and
with a message naming the agent, the key, the value and the space. The checks
are written for speed (a scene steps tens of thousands of times a second):
plain type tests and comparisons, no ``Space.contains``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from hri.errors import HRIError

__all__ = ["ActionError", "check_box", "check_discrete", "check_tutor_action", "is_plain_action"]


class ActionError(HRIError, ValueError):
    """An action that is not in its agent's action space (wrong type, range or keys).

    ``agent``: the agent whose action it was (None if the actions dict itself was wrong).
    """

    def __init__(self, message: str, agent: str | None = None) -> None:
        super().__init__(message)
        self.agent = agent


def _fail(agent: str, key: str | None, value: Any, space: Any, problem: str) -> ActionError:
    where = f"{agent}[{key!r}]" if key is not None else agent
    return ActionError(
        f"action of {where} = {value!r}: {problem}; expected an element of {space}", agent
    )


def check_discrete(agent: str, key: str | None, value: Any, space: spaces.Discrete) -> int:
    """``value`` as an int if it is an integer (not a bool, not a float) inside ``space``."""
    if type(value) is not int:  # the common case first: a plain int
        is_int = isinstance(value, np.integer) or (
            isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iu"
        )
        if isinstance(value, bool) or not is_int:
            raise _fail(agent, key, value, space, f"not an integer ({type(value).__name__})")
        value = int(value)
    start = int(space.start)
    if not start <= value < start + int(space.n):
        raise _fail(agent, key, value, space, "out of range")
    return value


def check_box(agent: str, value: Any, space: spaces.Box) -> np.ndarray:
    """``value`` as an array of ``space``'s dtype if it has its shape and lies within it."""
    try:
        arr = np.asarray(value, dtype=space.dtype)
    except (TypeError, ValueError):
        raise _fail(agent, None, value, space, "not numeric") from None
    if isinstance(value, str) or arr.shape != space.shape:
        raise _fail(agent, None, value, space, f"shape {arr.shape}, not {space.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < space.low) or np.any(arr > space.high):
        raise _fail(agent, None, value, space, "outside the bounds (or not finite)")
    return arr


def check_tutor_action(agent: str, action: Any, space: spaces.Dict) -> dict[str, int]:
    """A tutor's action as ``{channel: int}``: exactly the space's keys, each value in range."""
    if not isinstance(action, dict):
        raise _fail(agent, None, action, space, f"not a dict ({type(action).__name__})")
    parts = space.spaces
    if action.keys() != parts.keys():
        missing, unknown = sorted(parts.keys() - action.keys()), sorted(action.keys() - parts)
        raise _fail(agent, None, action, space, f"missing keys {missing}, unknown keys {unknown}")
    return {key: check_discrete(agent, key, action[key], sub) for key, sub in parts.items()}


def is_plain_action(action: Any, bounds: tuple[tuple[str, int], ...]) -> bool:
    """Whether ``action`` is a dict of exactly the keys of ``bounds`` (``(key, n)`` pairs),
    each a plain int in ``[0, n)``: the fast test a scene runs before the full check."""
    if type(action) is not dict or len(action) != len(bounds):
        return False
    for key, n in bounds:
        value = action.get(key)
        if type(value) is not int or not 0 <= value < n:
            return False
    return True
