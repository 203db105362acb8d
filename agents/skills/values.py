"""Options and their values: what an option is, which state its value is keyed on, and the
three-level table (state, what the option is about in this task, in any task) it is read from.

The symbolic state is ``(held, at, relations, task)`` (:mod:`agents.skills.symbols`, the task
added by the learner); an option key is ``(skill name, referent key or None)``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import NamedTuple

from agents.skills.library import Skill
from agents.skills.symbols import Referent

__all__ = [
    "Option",
    "OptionValues",
    "Running",
    "act_key",
    "key_state",
    "local_state",
    "task_part",
    "walk_key",
]


class Option(NamedTuple):
    """A skill bound to a referent (or a primitive, ``referent`` None); a named tuple, which
    a learner builds several times per step faster than a frozen dataclass."""

    skill: Skill
    referent: Referent | None

    @property
    def key(self) -> tuple:
        return (self.skill.name, None if self.referent is None else self.referent.key)


@dataclass
class Running:
    """The option under way and what it has collected since it started."""

    option: Option
    state: Hashable
    ret: float = 0.0  # discounted return so far
    tau: int = 0  # steps so far
    done: bool = False
    arrival: tuple | None = None  # (state, refs, cell, ret, tau) when it reached its referent
    cued: int | None = None  # the referent the cues last pointed to with confidence
    in_view: frozenset | None = None  # a search: the objects in view when it started


def task_part(state: tuple) -> tuple:
    """What is held, what lies where, and the task: the part of the state an option changes."""
    return state[0], state[2], state[3]


def key_state(state: tuple, okey: tuple) -> tuple:
    """The state an option's value is keyed on: options about a referent find it wherever the
    robot stands, so they see only the task part; a primitive acts where the robot is, so it
    also sees what the robot stands on (a state abstraction per option, as in MAXQ)."""
    return state if okey[1] is None else task_part(state)


def local_state(state: tuple, okey: tuple) -> tuple:
    """What an option is about, for states never met: the relations of its own referent (an
    object's place, or what lies at a place), or for a primitive those at the robot's cell;
    the task last."""
    held, at, relations, task = state
    ref = okey[1]
    if ref is None:
        return held, at, tuple(r for r in relations if r[0] in at or r[1] in at), task
    if ref[0] == "object":
        return held, tuple(r for r in relations if r[0] == ref), task
    return held, tuple(r for r in relations if r[1] == ref), task


class OptionValues:
    """``Q(state, option)`` with back-off: a state never met reads the value learned where the
    option was about the same thing in this task (``local``), then, with ``transfer``, in any
    task (``shared``), then ``q_init``. Every update writes all three levels. Transfer is off
    by default: on the curriculum fetch -> put -> sort it made sort fail 16.4 practice
    episodes against 2.2 from scratch (5 seeds), and 1.4 without it."""

    def __init__(self, q_init: float = 0.0, transfer: bool = False) -> None:
        self.q_init = q_init
        self.transfer = transfer  # False: a new task starts from q_init, not other tasks' values
        self.full: dict[tuple, float] = {}
        self.local: dict[tuple, float] = {}
        self.shared: dict[tuple, float] = {}

    def __len__(self) -> int:
        return len(self.full)

    def value(self, state: tuple, okey: tuple) -> float:
        v = self.full.get((key_state(state, okey), okey))
        if v is None:
            about = local_state(state, okey)
            v = self.local.get((about, okey))
            if v is None:
                v = (
                    self.shared.get((about[:-1], okey), self.q_init)
                    if self.transfer
                    else self.q_init
                )
        return v

    def trained(self, state: tuple, okey: tuple) -> bool:
        """Whether an update ever reached this option's value in ``state`` (its own, or where
        the option was about the same thing in this task), as opposed to ``q_init``."""
        return (key_state(state, okey), okey) in self.full or (
            local_state(state, okey),
            okey,
        ) in self.local

    def update(self, state: tuple, okey: tuple, target: float, alpha: float) -> None:
        """Move every level's value toward ``target`` by step size ``alpha``."""
        q = self.value(state, okey)
        self.full[(key_state(state, okey), okey)] = q + alpha * (target - q)
        about = local_state(state, okey)
        for table, key in ((self.local, (about, okey)), (self.shared, (about[:-1], okey))):
            old = table.get(key, q)
            table[key] = old + alpha * (target - old)

    def set(self, state: tuple, okey: tuple, value: float) -> None:
        """Set the state's own value (the levels below keep theirs)."""
        self.full[(key_state(state, okey), okey)] = value

    def nudge(self, state: tuple, okey: tuple, delta: float) -> None:
        """Add ``delta`` to the state's own value (reward shaping by feedback)."""
        self.set(state, okey, self.value(state, okey) + delta)

    def tables(self) -> dict[str, dict[tuple, float]]:
        return {"q": self.full, "q_local": self.local, "q_shared": self.shared}


def walk_key(kind: str, referent: tuple) -> tuple:
    """The option key of the innate walk to ``referent`` (of ``kind`` object or place)."""
    return (f"walk:{kind}", referent)


def act_key(action: int) -> tuple:
    """The option key of the primitive ``action`` done where the robot stands."""
    return (f"act:a{action}", None)
