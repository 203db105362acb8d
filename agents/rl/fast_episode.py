"""A whole tutor-free episode of a classic scene for the tabular TD learner, at once.

:meth:`TabularLearner.run_episode <agents.rl.learner.TabularLearner.run_episode>` calls
:func:`play_tabular_episode` with the scene's state machine
(:class:`hri.scenes.classic.episode_model.TabularEpisode`). Each step does what
``act`` and ``observe`` do on an observation whose percepts are blank -- the same
exploration arithmetic (:func:`~agents.rl.exploration.epsilon_greedy_list`), the same
draw (:func:`~agents.rl.exploration.sample_list`), the same TD update -- on the
state index alone, so the rows and the learner's state come out the same; only the
observation dicts, the tutor session and the scene's step pipeline are skipped.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from agents.rl.exact import np_max
from agents.rl.exploration import epsilon_greedy_list, sample, sample_list
from agents.rl.feedback import FeedbackStrategy

if TYPE_CHECKING:
    from agents.rl.learner import TabularLearner

__all__ = ["can_play", "play_tabular_episode"]

#: the methods whose per-step behaviour the fast path reproduces
_REPRODUCED = ("act", "observe", "action_probs", "_explore", "_td_step")


def can_play(learner: TabularLearner) -> bool:
    """Whether the fast path does what this learner's own steps do: epsilon-greedy
    exploration, no cue bias, a feedback strategy that leaves the exploration
    distribution alone, and none of those methods overridden by a subclass."""
    from agents.rl.learner import TabularLearner

    cls = type(learner)
    return (
        learner.params.exploration == "epsilon_greedy"
        and learner.cues_ is None
        and type(learner.strategy).action_probs is FeedbackStrategy.action_probs
        and all(getattr(cls, m) is getattr(TabularLearner, m) for m in _REPRODUCED)
    )


def play_tabular_episode(learner: TabularLearner, episode: Any) -> bool:
    """Play ``episode`` to its end with ``learner``; False (nothing done) if it cannot."""
    if not can_play(learner) or learner._state != episode.state:
        return False
    td, rng, eps = learner.td, learner.rng, learner.epsilon_
    q, history, ep = td.q, learner.history, learner._ep
    rows, index, alpha, gamma = q.rows, q.index, td.alpha, td.gamma
    q_learning = td.method == "q_learning"
    s = episode.state
    while True:
        vals = q.values(s)  # act: epsilon-greedy on Q(s, .), one draw
        if math.isnan(sum(vals)):  # the normal path's answer (numpy's), errors included
            a = sample(learner._explore(np.array(vals)), rng)
        else:
            a = sample_list(epsilon_greedy_list(vals, eps), rng)
        learner._proposed = a
        s2, r, terminated, truncated = episode.step(a)
        if q_learning:  # TDControl.update, spelled out on the table's rows
            target = r if terminated else r + gamma * np_max(q.values(s2))
            i = index.get(s)
            row = rows[i] if i is not None else rows[q.ensure(s)]
            row[a] += alpha * (target - row[a])
        else:
            learner._td_step(s, a, r, s2, terminated, truncated)
        history.push(s, a)
        ep["return"] += r
        ep["steps"] += 1
        s = learner._state = s2
        if terminated or truncated:
            return True
