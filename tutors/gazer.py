"""``gazer``: looks at the current subgoal's referent as soon as it changes.

Gaze leads in joint attention: by default the head turns to the new target on
the step it changes (``lag=0``) and holds it (``duration=0``). See
:mod:`tutors.schedule`; ``wrong_referent_rate`` looks at another referent
instead (drawn once per target change).
"""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from tutors.referring import ReferringTutor
from tutors.schedule import ScheduleParams

__all__ = ["Gazer", "GazerParams"]


class GazerParams(ScheduleParams):
    lag: int = Field(
        0, ge=0, description="steps after the target changes before the head turns to it"
    )
    duration: int = Field(
        0, ge=0, description="steps the gaze is held each time (0: until the target changes)"
    )
    repeat_every: int = Field(
        0, ge=0, description="look again every this many steps (0: once per target)"
    )
    wrong_referent_rate: float = Field(
        0.0, ge=0.0, le=1.0, description="probability of looking at another referent (per target)"
    )


class Gazer(ReferringTutor):
    """Looks at the current subgoal's referent from the step it becomes the target."""

    channels: ClassVar[frozenset[str]] = frozenset({"gaze"})
    channel: ClassVar[str] = "gaze"
    description: ClassVar[str] = (
        "looks at the current subgoal's referent as soon as it changes (options: lag, duration)"
    )
    Params = GazerParams
    params: GazerParams
