"""``pointer``: points at the current subgoal's referent, after the gaze.

Joint attention: gaze leads and pointing confirms, so the pointer's hand goes
up ``lag`` steps after the target (``observation["target"]``) changes, stays
``duration`` steps, and comes back every ``repeat_every`` steps (0: once per
target). See :mod:`tutors.schedule` for the rule; ``wrong_referent_rate``
points at another referent instead (drawn once per target change).
"""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from tutors.referring import ReferringTutor
from tutors.schedule import ScheduleParams

__all__ = ["Pointer", "PointerParams"]


class PointerParams(ScheduleParams):
    lag: int = Field(2, ge=0, description="steps after the target changes before the hand points")
    duration: int = Field(
        3, ge=0, description="steps the pointing is held each time (0: until the target changes)"
    )
    repeat_every: int = Field(
        8, ge=0, description="point again every this many steps (0: once per target)"
    )
    wrong_referent_rate: float = Field(
        0.0, ge=0.0, le=1.0, description="probability of referring to another referent (per target)"
    )


class Pointer(ReferringTutor):
    """Points at the current subgoal's referent, ``lag`` steps after its gaze would."""

    channels: ClassVar[frozenset[str]] = frozenset({"point"})
    channel: ClassVar[str] = "point"
    description: ClassVar[str] = (
        "points at the current subgoal's referent after a lag (options: lag, duration, repeat)"
    )
    Params = PointerParams
    params: PointerParams
