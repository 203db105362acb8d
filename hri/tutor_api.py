"""The tutor plugin protocol: a teacher's mind.

A tutor policy sees its tutor's privileged observation (the task goal, the
current subgoal's referent, the optimal robot actions, the robot's last action
and whether it was optimal; see :class:`hri.scenes.base.SocialScene`) and
returns one structured cue action per step::

    {"point": k+1 or 0, "gaze": k+1 or 0, "feedback": 0/1/2 (-1/none/+1), "demo": a+1 or 0}

The scene is the body: it turns that decision into a noisy ray, a delayed
feedback signal, or a demonstrated robot action.

Write a plugin by subclassing :class:`Tutor`; declare its ``channels`` and a
``Params`` pydantic model (every parameter, with its default and a description),
and register it under the entry-point group ``hri.tutors``. Check it with
:func:`hri.testing.check_tutor`.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict

__all__ = ["CHANNEL_NAMES", "NO_CUE", "Tutor", "TutorParams", "no_cue"]

#: the channels a tutor can declare
CHANNEL_NAMES = frozenset({"demo", "point", "gaze", "feedback"})


def no_cue() -> dict[str, int]:
    """The action of a tutor that shows and says nothing this step."""
    return {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}


NO_CUE = no_cue()


class TutorParams(BaseModel):
    """Base of a tutor's parameters: strict (an unknown key is an error)."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class Tutor:
    """Base class of tutor policies.

    Lifecycle, driven by the run loop: ``__init__(**params)`` once per run;
    ``reset(generator)`` at the start of every episode (the generator is spawned
    from the scene's seed: all the tutor's randomness must come from it);
    ``act(observation)`` every step; ``end_episode()`` after the episode (for
    models with memory across episodes, such as fatigue).
    """

    #: which of "demo", "point", "gaze", "feedback" this tutor may use
    channels: ClassVar[frozenset[str]] = frozenset()
    #: one line shown by ``hri list tutors``
    description: ClassVar[str] = ""
    Params: ClassVar[type[TutorParams]] = TutorParams

    def __init__(self, **params: Any) -> None:
        self.params = self.Params(**params)
        self.rng = np.random.default_rng(0)

    def reset(self, generator: np.random.Generator) -> None:
        self.rng = generator

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        raise NotImplementedError

    def end_episode(self) -> None:
        """Called once after each episode; default does nothing."""
