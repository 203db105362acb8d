"""A classic scene's episode as a plain state machine: the run loop's fast path.

With no tutor in the scene, a step of a classic scene is its MDP's transition and
nothing else: no cue can arrive, nothing is demonstrated, the robot's observation is
its state index (the percepts stay blank). :class:`TabularEpisode` is that episode,
started by the scene's ``reset``: ``step(action)`` draws the next state exactly as
:meth:`TabularScene._robot_act <hri.scenes.classic._tabular.TabularScene._robot_act>`
does (the same generator, the same draw), without building observation dicts, and
:meth:`TabularEpisode.finish` leaves the scene as its own steps would have.

A learner that can learn from ``(state, action, reward, next state)`` alone plays it
through :meth:`hri.learner_api.Learner.run_episode` (the tabular TD learner does);
the run loop offers it only when nothing watches the steps (no film, no step log,
no demonstration to record), so ``hri run`` writes the same rows either way
(``tests/hri/test_episode_model.py``).
"""

from __future__ import annotations

import bisect
import itertools
from typing import Any

__all__ = ["TabularEpisode"]


class TabularEpisode:
    """The episode a classic scene's ``reset`` started, stepped without observations.

    ``state``: the current state index (also the robot's tabular state key);
    ``t``: steps taken; ``ret``: the sum of their rewards, added in order.
    """

    def __init__(self, scene: Any) -> None:
        self.scene = scene
        self.state: int = int(scene.state)
        self.t = 0
        self.ret = 0.0
        self.max_steps = int(scene.options.max_cycles)
        self._table = _transition_table(scene)
        self._last: tuple[int, int, float] | None = None  # (state before, action, reward)

    def step(self, action: int) -> tuple[int, float, bool, bool]:
        """Do ``action`` (a valid index): ``(next state, reward, terminated, truncated)``."""
        cum, outcomes = self._table[self.state][action]
        k = 0
        if cum is not None:  # _robot_act's draw: searchsorted(cumsum, u * total, "right")
            x = self.scene.np_random.random() * cum[-1]
            k = min(bisect.bisect_right(cum, x), len(outcomes) - 1)
        s_next, reward, done = outcomes[k]
        self._last = (self.state, action, reward)
        self.state = s_next
        self.t += 1
        self.ret += reward
        return s_next, reward, done, (not done) and self.t >= self.max_steps

    def finish(self) -> tuple[dict, dict, dict, dict, dict]:
        """Put the scene where its own steps would have left it and return what its last
        ``step`` would have (observations, rewards, terminations, truncations, infos)."""
        if self._last is None:
            raise RuntimeError("finish() before any step")
        scene = self.scene
        before, action, reward = self._last
        scene.state = self.state
        scene._ended = bool(scene.terminal[self.state])
        scene._succeeded = scene._ended and self.state in scene.success_states
        scene._t = self.t
        scene._return = self.ret
        scene._last_action = action
        scene._last_optimal = 1 if scene._optimal[before][action] else 2
        scene._demonstrated = False
        return scene._finish_step(reward)


def _transition_table(scene: Any) -> list[list[tuple[list[float] | None, list[tuple]]]]:
    """Per state and action: the running sum of the outcome probabilities (None for a
    deterministic move, which draws nothing) and the ``(next, reward, done)`` outcomes.
    Built once per scene."""
    table = scene.__dict__.get("_episode_table")
    if table is None:
        table = []
        for s in range(scene.n_states):
            row = []
            for a in range(scene.n_robot_actions):
                outs = scene._P[s][a]
                # np.cumsum adds in order: the same running sums as accumulate
                cum = list(itertools.accumulate(o[0] for o in outs)) if len(outs) > 1 else None
                row.append((cum, [(int(o[1]), float(o[2]), bool(o[3])) for o in outs]))
            table.append(row)
        scene._episode_table = table
    return table
