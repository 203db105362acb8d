"""What the skill learner keeps of a grid observation: referents by attribute, and a symbolic state.

Nothing here is keyed on where things are. A referent is named by what it is:
an object by its colour and shape (``("object", colour, shape)``), a place by
its identity (``("place", k)``: the bins, then named places such as home, as
the scene lists them). The symbolic state is what the task is about:

    (what the robot holds (an object key or None),
     what it stands on (sorted keys of the referents in its cell, the held one excepted),
     which objects lie at which places (sorted (object key, place key) pairs))

so the same state, and the same learned values, recur whatever the layout.
Positions are read from each observation only to act (navigation, cues).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

__all__ = ["Referent", "SymbolicState", "grid_referents", "held_key", "symbolic_state"]

#: (held object key or None, keys at the robot's cell, sorted ((object key, place key), ...))
SymbolicState = tuple


class Referent(NamedTuple):
    """One thing the robot can see, in the scene's referent order (objects, then places).

    Immutable and hashed by its fields, as a frozen dataclass would be, but built about
    four times faster: a learner builds one per object and place of every new view."""

    key: tuple  # ("object", colour, shape) | ("place", k)
    kind: str  # "object" | "place"
    index: int  # position in the scene's referent order (the cue posterior's index)
    cell: tuple[int, int] | None  # None: out of view


def _object_key(row: np.ndarray) -> tuple:
    return ("object", int(row[3]), int(row[4]))


def grid_referents(obs: Mapping[str, Any]) -> list[Referent]:
    """Every object and place of a grid observation, objects first (the scene's referent order)."""
    objects = np.asarray(obs["objects"]).tolist()  # floats, exact: int() and > read the same
    places = np.asarray(obs["places"]).tolist()
    out = []
    for i, row in enumerate(objects):
        visible = row[2] > 0.5
        cell = (int(row[0]), int(row[1])) if visible else None
        key = _object_key(row) if visible else ("object", "unseen", i)
        out.append(Referent(key, "object", i, cell))
    n = len(objects)
    for j, row in enumerate(places):
        out.append(Referent(("place", int(row[2])), "place", n + j, (int(row[0]), int(row[1]))))
    return out


def held_key(obs: Mapping[str, Any]) -> tuple | None:
    """The key of the object in hand, or None."""
    held = int(np.asarray(obs["holding"]).ravel()[0]) - 1
    if held < 0:
        return None
    row = np.asarray(obs["objects"])[held]
    return _object_key(row) if row[2] > 0.5 else ("object", "unseen", held)


def symbolic_state(obs: Mapping[str, Any], refs: list[Referent] | None = None) -> SymbolicState:
    """The layout-free state of a grid observation (see the module docstring)."""
    refs = grid_referents(obs) if refs is None else refs
    held = held_key(obs)
    held_index = int(np.asarray(obs["holding"]).ravel()[0]) - 1
    here = tuple(int(v) for v in np.asarray(obs["position"]).ravel()[:2])
    at = tuple(sorted(r.key for r in refs if r.cell == here and r.index != held_index))
    place_at = {r.cell: r.key for r in refs if r.kind == "place"}
    relations = sorted(
        (r.key, place_at[r.cell])
        for r in refs
        if r.kind == "object" and r.index != held_index and r.cell in place_at
    )
    return (held, at, tuple(relations))
