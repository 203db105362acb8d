"""The learner plugin protocol: how a robot learner meets the run loop.

The run loop calls, per run::

    learner.setup(observation_space, action_space, generator)
    for each episode:
        learner.start_episode(obs)
        while not done:
            a = learner.act(obs)                  # may be overridden by a demonstration
            obs, r, term, trunc, info = scene.step(...)
            learner.observe(obs, r, term, trunc, info)
        learner.end_episode()

The learner sees only the robot's observation: its own state, the objects it
can see, the perceived rays, feedback values, and whether the step was
demonstrated (``obs["demonstrated"] == 1``; the executed action is
``obs["last_action"] - 1``). ``info`` carries the executed action and the step,
never the task or the phase (those are for scoring only; the tutor session
removes them, see :data:`ROBOT_INFO_KEYS`).

Optional hooks, declared here with their defaults (pluggy's "declare the
contract once"): :attr:`Learner.requires_model` with :meth:`Learner.set_model`
(planners handed a scene's exact model), :meth:`Learner.demo_segmentation`
(scored against the ground-truth phases), :meth:`Learner.stats` (extra result
columns), :meth:`Learner.save` / :meth:`Learner.load` (lifelong learning),
:meth:`Learner.run_episode` (a whole tutor-free episode of a classic scene at once).
Check a learner with :func:`hri.testing.check_learner`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import ConfigDict

from hri.plain_values import PlainValues

__all__ = ["ROBOT_INFO_KEYS", "Learner", "LearnerParams", "demo_features"]

#: what a learner's ``info`` holds: the action the scene executed (a demonstration
#: may override the learner's) and the step count; nothing a robot could not perceive
ROBOT_INFO_KEYS = ("executed_action", "step")


def demo_features(observation: dict[str, Any]) -> np.ndarray | None:
    """What a demonstration records of the robot each step: ``(dim + 1,)`` float,
    its ``position`` then its holding state (1.0 while holding anything, else 0.0).

    None for an observation without a ``position`` (e.g. the tabletop's). The run
    loop records these to score segmentations; learners record the same.
    """
    if "position" not in observation:
        return None
    pos = np.asarray(observation["position"], dtype=float).ravel()
    holding = float(int(np.asarray(observation.get("holding", 0)).ravel()[0]) > 0)
    return np.append(pos, holding)


class LearnerParams(PlainValues):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Learner:
    """Base class of robot learners (see the module docstring for the protocol)."""

    description: ClassVar[str] = ""
    Params: ClassVar[type[LearnerParams]] = LearnerParams
    #: planners set this True: the run loop then calls :meth:`set_model` after :meth:`setup`
    requires_model: ClassVar[bool] = False
    #: modules a worker process should import before its first run (those the learner
    #: imports lazily, e.g. its segmentation library): a study's forkserver preloads them
    #: while the study is being prepared (:mod:`hri.eval.warm`); a hint, never required
    worker_preload: ClassVar[tuple[str, ...]] = ()

    def __init__(self, **params: Any) -> None:
        self.params = self.Params(**params)

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        self.observation_space = observation_space
        self.action_space = action_space
        self.rng = generator

    def start_episode(self, observation: dict[str, Any]) -> None:
        pass

    def act(self, observation: dict[str, Any]) -> Any:
        """The robot's action, an element of ``action_space`` (an int for ``Discrete``,
        a float array for ``Box``)."""
        raise NotImplementedError

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        pass

    def end_episode(self) -> None:
        pass

    def stats(self) -> dict[str, float]:
        """Per-episode figures for the results table (e.g. segmentation F1); default none."""
        return {}

    # -- optional hooks ---------------------------------------------------------
    def set_model(self, transitions: np.ndarray, rewards: np.ndarray, discount: float) -> None:
        """The scene's exact model, given when :attr:`requires_model` is True.

        ``transitions``: ``(S, A, S)`` probabilities; ``rewards``: ``(S, A)`` expected reward.
        """
        raise NotImplementedError(
            f"{type(self).__name__} sets requires_model = True but does not implement set_model()"
        )

    def run_episode(self, episode: Any) -> bool:
        """The run loop's fast path: play the whole episode ``episode`` -- a scene without
        tutors as a plain state machine (:class:`hri.scenes.classic.episode_model.TabularEpisode`:
        ``state``, ``step(action) -> (next state, reward, terminated, truncated)``) -- doing
        what :meth:`act` and :meth:`observe` would have done at every step, observations
        being the state index with blank percepts. Return False, before any step, if this
        learner cannot (the run loop then steps the scene as usual); default False.
        """
        return False

    def demo_segmentation(self) -> list[np.ndarray]:
        """Skill labels ``(n_steps + 1,)`` per recorded demonstration, in the order they were
        shown, scored against the scene's ground-truth phases; default ``[]`` (nothing to score)."""
        return []

    def save(self, path: str | Path) -> None:
        """Write what this learner has learned to ``path`` (lifelong learning)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement save()")

    def load(self, path: str | Path) -> Learner:
        """Restore what :meth:`save` wrote into this learner; return ``self``."""
        raise NotImplementedError(f"{type(self).__name__} does not implement load()")
