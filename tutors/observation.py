"""Reading a tutor's privileged observation (scene-agnostic helpers).

The observation schema is :meth:`hri.scenes.base.SocialScene.observation_space`
for a tutor: ``target`` (current subgoal's referent + 1, 0 none),
``optimal_actions`` ``(n_robot_actions,)`` int8 mask, ``last_action`` (a + 1,
0 none), ``last_action_optimal`` (0 none, 1 optimal, 2 not), ``demonstrated``,
``phase``, ``goal`` ``(max_subgoals, 2)`` (what, where) referent pairs
(-1 padded), ``robot_position`` ``(dim,)``, ``referents`` ``(K, dim)``,
``hand`` ``(dim,)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hri.cues import feedback_index

__all__ = [
    "NONE",
    "NOT_OPTIMAL",
    "OPTIMAL",
    "evaluation",
    "feedback_action",
    "next_referent",
    "other_referent",
]

#: values of ``observation["last_action_optimal"]``
NONE, OPTIMAL, NOT_OPTIMAL = 0, 1, 2


def evaluation(observation: dict[str, Any]) -> int:
    """The true evaluation of the robot's last action: +1 optimal, -1 not, 0 none."""
    flag = int(observation["last_action_optimal"])
    return {NONE: 0, OPTIMAL: +1, NOT_OPTIMAL: -1}[flag]


def feedback_action(value: float, levels: int = 1) -> int:
    """The ``feedback`` action index of an evaluative value in [-1, 1] (``levels``: the
    scene's ``feedback_levels``; 1 is binary, every nonzero value its sign)."""
    return feedback_index(value, levels)


def next_referent(observation: dict[str, Any]) -> int:
    """Index of the referent after the current target in the task, -1 if none.

    The task ``goal`` read as a sequence ``what_0, where_0, what_1, where_1, ...``
    of referents: the one after the current ``target`` is what the robot will
    need next (where to carry the object it is reaching; the next object after
    a placement). ``phase`` disambiguates a referent that occurs twice when it
    indexes that sequence (as in the grid scenes); otherwise the first
    occurrence is used.
    """
    target = int(observation["target"]) - 1
    if target < 0:
        return -1
    goal = np.asarray(observation["goal"]).reshape(-1)
    seq = goal[goal >= 0]
    phase = int(observation.get("phase", -1))
    if 0 <= phase < len(seq) and seq[phase] == target:
        pos = phase
    else:
        hits = np.flatnonzero(seq == target)
        if hits.size == 0:
            return -1
        pos = int(hits[0])
    return int(seq[pos + 1]) if pos + 1 < len(seq) else -1


def other_referent(k: int, n_referents: int, rng: np.random.Generator) -> int:
    """A referent index other than ``k``, uniformly (``k`` itself if it is the only one)."""
    if n_referents <= 1:
        return k
    j = int(rng.integers(n_referents - 1))
    return j + 1 if j >= k else j
