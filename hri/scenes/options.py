"""The options every social scene accepts; a scene's own ``Options`` model extends them."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from hri.plain_values import PlainValues

__all__ = ["NonNegAngle", "SceneOptions"]

NonNegAngle = Annotated[float, Field(ge=0.0, le=3.2)]


class SceneOptions(PlainValues):
    """Options every social scene accepts (subclasses add their own)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    n_tutors: int = Field(1, ge=0, le=8, description="number of tutors in the scene")
    point_noise: NonNegAngle | list[NonNegAngle] = Field(
        0.05,
        description="std of the pointing ray's angular motor noise (rad); one value or one per tutor",
    )
    gaze_noise: NonNegAngle | list[NonNegAngle] = Field(
        0.15,
        description="std of the gaze direction's angular jitter (rad); one value or one per tutor",
    )
    cue_delay: int = Field(
        0, ge=0, le=50, description="steps before a pointing/gaze cue is perceived"
    )
    feedback_delay: int = Field(0, ge=0, le=50, description="steps before feedback is perceived")
    feedback_levels: int = Field(
        1,
        ge=1,
        le=20,
        description="magnitudes per sign of graded feedback (1: binary +-1; L: +-k/L, k = 1..L)",
    )
    robot_signals: bool = Field(
        False,
        description="the robot may look at a referent and ask for a demo, a point or a "
        "judgement beside its moves (hri.scenes.robot_signals; grid scenes only)",
    )
    max_cycles: int = Field(
        200, ge=1, le=1_000_000, description="steps before the episode is truncated"
    )
    render_mode: Literal["rgb_array", "ansi", "human"] | None = Field(
        None, description="'rgb_array' (image), 'ansi' (text), 'human' (prints ansi)"
    )

    @model_validator(mode="after")
    def _noise_per_tutor(self):
        for key in ("point_noise", "gaze_noise"):
            value = getattr(self, key)
            if isinstance(value, list) and len(value) != self.n_tutors:
                raise ValueError(f"{key} lists {len(value)} values for n_tutors={self.n_tutors}")
        return self

    def noise(self, key: str, tutor: int) -> float:
        """The angular noise ``key`` ('point_noise'/'gaze_noise') of one tutor's body."""
        value = getattr(self, key)
        return float(value[tutor] if isinstance(value, list) else value)
