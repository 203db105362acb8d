"""Robot-to-tutor signals: the robot shows what it thinks and asks for help, beside its moves.

With the scene option ``robot_signals = true`` the robot's action is a dict
``{"move": a, "look": k + 1 or 0, "ask": 0..3}`` (a plain move ``a`` still means "move, no
signal"). ``look`` turns the robot's head to referent ``k`` -- showing what it currently
believes the task is about (Sophie's Kitchen's transparency gaze, Thomaz & Breazeal 2008);
``ask`` requests help: :data:`ASKS` (1: a demonstration, 2: a point at what to go for,
3: a judgement of what it just did; Cakmak & Thomaz 2012, "Designing robot learners that
ask good questions", HRI).

Tutors perceive them in their observation (``robot_look``: the referent + 1 the robot
looks at, 0 none; ``robot_ask``: the request, 0 none), as people see a robot's head turn
and hear its question; what to do about them is the tutor policy's job
(:mod:`tutors.answering`). The session lets a demonstration through in a practice
episode on the step after the robot asked for one. Each signal has its own effort
column (``robot_looks``: steps the robot's gaze moved to a new referent, ``robot_asks``:
requests), beside the tutors' effort columns.

Only scenes whose class sets ``has_robot_signals = True`` (the grid) have these channels;
asking for them elsewhere is an :class:`~hri.errors.OptionError` naming the option.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces

from hri.errors import OptionError
from hri.scenes.actions import ActionError

if TYPE_CHECKING:
    from hri.scenes.base import SocialScene

__all__ = ["ASKS", "EFFORT", "RobotSignals", "check_supported"]

#: what the robot can ask for, by ``ask`` index
ASKS = ("none", "demo", "point", "judge")
ASK_DEMO, ASK_POINT, ASK_JUDGE = 1, 2, 3
#: the robot's effort columns
EFFORT = ("robot_looks", "robot_asks")
_KEYS = frozenset({"move", "look", "ask"})


def check_supported(scene: SocialScene) -> None:
    """Raise an OptionError if the scene is asked for robot signals it does not have."""
    if scene.options.robot_signals and not type(scene).has_robot_signals:
        raise OptionError(
            f"robot_signals: scene {type(scene).__name__} has no robot-to-tutor channels "
            "(look, ask); use a grid scene or leave robot_signals unset"
        )


class RobotSignals:
    """One scene's robot signals: the action space, the last signals, their effort."""

    def __init__(self, scene: SocialScene) -> None:
        self.n_referents = int(scene.n_referents)
        self.reset()

    def action_space(self, move: spaces.Space) -> spaces.Dict:
        return spaces.Dict(
            {
                "move": move,
                "look": spaces.Discrete(self.n_referents + 1),
                "ask": spaces.Discrete(len(ASKS)),
            }
        )

    def observation_space(self) -> dict[str, spaces.Space]:
        return {
            "robot_look": spaces.Discrete(self.n_referents + 1),
            "robot_ask": spaces.Discrete(len(ASKS)),
        }

    def reset(self) -> None:
        self.look = 0
        self.ask = 0
        self.effort = dict.fromkeys(EFFORT, 0)

    def read(self, action: Any) -> Any:
        """The move of a robot action; records its signals (a plain move signals nothing)."""
        if not isinstance(action, dict):
            self.ask = 0
            return action
        if not action.keys() <= _KEYS or "move" not in action:
            raise ActionError(
                f"robot action {action!r}: expected a dict with 'move' and optionally "
                "'look' (referent + 1, 0 none) and 'ask' (0 none, 1 demo, 2 point, 3 judge)",
                "robot",
            )
        look, ask = action.get("look", self.look), action.get("ask", 0)
        for key, value, n in (("look", look, self.n_referents + 1), ("ask", ask, len(ASKS))):
            if (
                isinstance(value, bool)
                or not isinstance(value, int | np.integer)
                or not 0 <= value < n
            ):
                raise ActionError(
                    f"robot action {key}={value!r}: expected an int in [0, {n})", "robot"
                )
        look, ask = int(look), int(ask)
        if look != self.look and look > 0:
            self.effort["robot_looks"] += 1
        if ask:
            self.effort["robot_asks"] += 1
        self.look, self.ask = look, ask
        return action["move"]

    def observe(self) -> dict[str, int]:
        """What every tutor sees of the robot's signals this step."""
        return {"robot_look": self.look, "robot_ask": self.ask}
