"""What a privileged tutor knows: the oracle's ground truth and the tutor's observation.

Scene-agnostic, so every tutor works in every scene: the scene computes the ground
truth (an :class:`Oracle`), the tutor decides what to do with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces

if TYPE_CHECKING:
    from hri.scenes.base import SocialScene

__all__ = ["Oracle", "tutor_observation", "tutor_observation_space"]


@dataclass
class Oracle:
    """Ground truth of the current state, as a privileged tutor may know it.

    ``optimal``: ``(n_robot_actions,)`` bool, the actions on a shortest path to
    the current subgoal. ``target``: referent index of the current subgoal's
    focus (``-1``: none). ``phase``: index of the ground-truth task phase.
    ``goal``: ``(max_subgoals, 2)`` int, the task as (what, where) referent
    pairs, ``-1``-padded.
    """

    optimal: np.ndarray
    target: int
    phase: int
    phase_name: str
    goal: np.ndarray


def tutor_observation_space(scene: SocialScene) -> spaces.Dict:
    """Every tutor's observation space (see docs/conventions.md for the index bases)."""
    ext = scene.extent
    return spaces.Dict(
        {
            "target": spaces.Discrete(scene.n_referents + 1),
            "optimal_actions": spaces.MultiBinary(scene.n_robot_actions),
            "last_action": spaces.Discrete(scene.n_robot_actions + 1),
            "last_action_optimal": spaces.Discrete(3),
            "demonstrated": spaces.Discrete(2),
            "phase": spaces.Discrete(scene.max_phases),
            "goal": spaces.Box(-1, scene.n_referents, (scene.max_subgoals, 2), np.int64),
            "robot_position": spaces.Box(-ext, ext, (scene.dim,), np.float32),
            "referents": spaces.Box(-ext, ext, (scene.n_referents, scene.dim), np.float32),
            "hand": spaces.Box(-ext, ext, (scene.dim,), np.float32),
        }
    )


def tutor_observation(
    scene: SocialScene,
    oracle: Oracle,
    hand: np.ndarray,
    last_action: int,
    last_optimal: int,
    demonstrated: bool,
) -> dict[str, Any]:
    """One tutor's observation: the oracle's truth, the robot's last action, its own hand.

    ``last_action``: the executed action + 1 (0: none yet); ``last_optimal``: 0 none,
    1 optimal, 2 not optimal.
    """
    return {
        "target": oracle.target + 1,
        "optimal_actions": oracle.optimal.astype(np.int8),
        "last_action": last_action,
        "last_action_optimal": last_optimal,
        "demonstrated": int(demonstrated),
        "phase": min(oracle.phase, scene.max_phases - 1),
        "goal": oracle.goal.astype(np.int64),
        "robot_position": scene._robot_position().astype(np.float32),
        "referents": scene._referent_positions().astype(np.float32),
        "hand": hand.astype(np.float32),
    }
