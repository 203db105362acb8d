"""When to show a referential cue: lag, duration and repetition after a target change.

Joint attention in people: the eyes go to the referent first and the hand
follows (gaze leads, pointing confirms; gaze onset precedes pointing onset by a
few hundred ms). A :class:`CueSchedule` counts the steps since the current
subgoal's referent (``observation["target"]``) last changed, and says whether
a cue is shown now:

    shown(s) = s >= lag and (s - lag) mod period < duration     (period > 0)
    shown(s) = s >= lag and (s - lag) < duration                (period = 0)

with ``duration=0`` meaning "held until the target changes" (0 rather than
None so that a scenario file in TOML, which has no null, can say it).
"""

from __future__ import annotations

from pydantic import Field, model_validator

from hri.tutor_api import TutorParams

__all__ = ["CueSchedule", "ScheduleParams"]


class ScheduleParams(TutorParams):
    """Timing of one referential cue channel (see :mod:`tutors.schedule`)."""

    lag: int = Field(0, ge=0, description="steps after the target changes before the cue starts")
    duration: int = Field(
        0, ge=0, description="steps the cue is held each time (0: until the target changes)"
    )
    repeat_every: int = Field(
        0, ge=0, description="repeat the cue every this many steps (0: show it once per target)"
    )

    @model_validator(mode="after")
    def _repeat_longer_than_duration(self) -> ScheduleParams:
        if self.repeat_every and (self.duration == 0 or self.repeat_every <= self.duration):
            raise ValueError(
                "repeat_every must be 0 or greater than a nonzero duration "
                f"(got repeat_every={self.repeat_every}, duration={self.duration})"
            )
        return self


class CueSchedule:
    """Step counter since the target changed, and the on/off rule of the module docstring."""

    def __init__(self, lag: int, duration: int, repeat_every: int) -> None:
        self.lag = lag
        self.duration = duration
        self.repeat_every = repeat_every
        self.reset()

    def reset(self) -> None:
        self.target: int | None = None
        self.since = 0

    def update(self, target: int) -> bool:
        """Advance one step with the current ``target`` (k + 1, 0 none); True if a cue is shown."""
        if target != self.target:
            self.target, self.since = target, 0
        else:
            self.since += 1
        if target <= 0:
            return False
        return self.shown(self.since)

    @property
    def changed(self) -> bool:
        """True on the step the target changed (after :meth:`update`)."""
        return self.since == 0

    def shown(self, since: int) -> bool:
        s = since - self.lag
        if s < 0:
            return False
        if self.duration == 0:
            return True
        if self.repeat_every:
            s %= self.repeat_every
        return s < self.duration
