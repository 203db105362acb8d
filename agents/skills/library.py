"""Skills from segmented demonstrations: each segment is tied to the referent it ends at.

A demonstration is recorded step by step (:class:`DemoStep`). The HMM
(:class:`agents.imitation.HMMSegmenter`) segments its features into phases;
each boundary is then grounded in what the robot's hand did: it is snapped to
the nearest *hand event* (a step after which the robot holds something else)
within ``snap`` steps, boundaries with no event nearby are dropped (the HMM
split a walk), and events the HMM missed are added (one segment never handles
two referents). Every segment then ends at an event, at a referent:

    segment = walk to the referent, then the event's action
    skill   = (kind of referent: object | place, the end action, hand empty | holding at its start)

Segments of the same kind make one :class:`Skill`, parameterised by its
referent: "go to an object and do action 5 there" is one skill, bound to the
blue cup in one demonstration and to the red ball in another. Skills are
options (Sutton, Precup & Singh 1999): the initiation is the hand condition,
the policy walks to the bound referent (:class:`~agents.skills.navigation.WallMap`)
and ends with the learned action, the termination is that action's event.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from agents.skills.symbols import Referent, SymbolicState

__all__ = ["DemoStep", "Segment", "Skill", "learn_skills", "segment_demo"]


@dataclass(frozen=True)
class Skill:
    """An option template: walk to a referent of ``referent_kind``, then do ``end_action``.

    ``needs``: ``"empty"`` (hand empty at the start), ``"holding"`` or ``"any"``.
    ``referent_kind`` None: a primitive (one step of ``end_action`` where the robot is).
    ``end_action`` None: walk only (ends on arrival).
    """

    name: str
    referent_kind: str | None
    end_action: int | None
    needs: str = "any"
    learned: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class DemoStep:
    """One demonstrated step: where the robot was, what it did, what followed."""

    cell: tuple[int, int]
    state: SymbolicState
    refs: list[Referent]  # before the step
    action: int
    reward: float
    next_state: SymbolicState
    terminated: bool
    next_refs: list[Referent]
    next_cell: tuple[int, int]


@dataclass(frozen=True)
class Segment:
    """Steps ``start .. end`` (inclusive) of a demonstration, ending with a hand event at ``referent``."""

    start: int
    end: int
    referent: tuple  # the referent's key
    referent_kind: str
    end_action: int
    needs: str


def hand_events(steps: list[DemoStep]) -> list[int]:
    """Steps after which the robot holds something else (picked, placed)."""
    return [t for t, s in enumerate(steps) if s.state[0] != s.next_state[0]]


def _referent_at(step: DemoStep, kind: str) -> tuple | None:
    for r in step.refs:
        if r.kind == kind and r.cell == step.cell:
            return r.key
    return None


def segment_demo(
    steps: list[DemoStep], labels: np.ndarray | None, snap: int = 3
) -> tuple[list[Segment], dict[str, int]]:
    """Segments of one demonstration from HMM ``labels`` ``(len(steps) + 1,)`` (None: events only).

    Returns the segments and counts: ``hmm`` boundaries found, ``snapped`` to an
    event, ``dropped`` (no event within ``snap`` steps), ``added`` (events the HMM missed).
    """
    events = hand_events(steps)
    # label t describes the observation after t steps: a change between t-1 and t is a
    # boundary after step t-1
    found = [] if labels is None else [int(t) - 1 for t in np.flatnonzero(np.diff(labels)) + 1]
    snapped, dropped = set(), 0
    for b in found:
        near = [e for e in events if abs(e - b) <= snap]
        if near:
            snapped.add(min(near, key=lambda e: (abs(e - b), e)))
        else:
            dropped += 1
    added = [e for e in events if e not in snapped]
    counts = {"hmm": len(found), "snapped": len(snapped), "dropped": dropped, "added": len(added)}
    segments, start = [], 0
    for e in sorted(snapped | set(added)):
        step = steps[e]
        picked = step.next_state[0] is not None and step.state[0] is None
        kind = "object" if picked else "place"
        ref = step.next_state[0] if picked else _referent_at(step, "place")
        if ref is None:  # put down on bare floor: no referent to tie the segment to
            start = e + 1
            continue
        needs = "empty" if steps[start].state[0] is None else "holding"
        segments.append(Segment(start, e, ref, kind, step.action, needs))
        start = e + 1
    return segments, counts


def learn_skills(segments: list[Segment]) -> list[Skill]:
    """One skill per distinct (referent kind, end action, hand condition), in order of first use."""
    seen: dict[tuple, Skill] = {}
    for s in segments:
        sig = (s.referent_kind, s.end_action, s.needs)
        if sig not in seen:
            name = f"{s.referent_kind}:a{s.end_action}:{s.needs}"
            seen[sig] = Skill(name, s.referent_kind, s.end_action, s.needs, learned=True)
    return list(seen.values())
