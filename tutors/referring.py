"""Tutors that refer to the current target on one channel (pointing or gaze)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from hri.tutor_api import Tutor, no_cue
from tutors.observation import other_referent
from tutors.schedule import CueSchedule

__all__ = ["ReferringTutor"]


class ReferringTutor(Tutor):
    """Base of tutors that refer to the current target on one channel (``point``/``gaze``)."""

    channel: ClassVar[str] = ""

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        p = self.params
        self._schedule = CueSchedule(p.lag, p.duration, p.repeat_every)
        self._referent = 0

    def reset(self, generator: np.random.Generator) -> None:
        super().reset(generator)
        self._schedule.reset()
        self._referent = 0

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        action = no_cue()
        target = int(observation["target"])
        shown = self._schedule.update(target)
        if self._schedule.changed:
            self._referent = target
            rate = self.params.wrong_referent_rate
            if target > 0 and rate and self.rng.random() < rate:
                n = len(observation["referents"])
                self._referent = other_referent(target - 1, n, self.rng) + 1
        if shown:
            action[self.channel] = self._referent
        return action
