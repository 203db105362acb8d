"""Text shared by the 2-D scenes' ``ansi`` renderings."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hri.scenes.base import SocialScene

__all__ = ["cue_lines"]


def cue_lines(scene: SocialScene) -> list[str]:
    """One line per tutor: the rays the robot perceives now (origin, heading in
    degrees) and the feedback value, or ``-`` when it perceives nothing."""
    cues = scene.perceived_cues()
    lines = []
    for i in range(len(scene.tutor_bodies())):
        parts = []
        for kind in ("point", "gaze"):
            row = cues[kind][i]
            if row[0] > 0:
                ang = np.degrees(np.arctan2(row[4], row[3]))
                parts.append(f"{kind} from ({row[1]:.1f},{row[2]:.1f}) at {ang:.0f} deg")
        if cues["feedback"][i] != 0:
            parts.append(f"feedback {int(cues['feedback'][i]):+d}")
        lines.append(f"tutor_{i}: " + ("; ".join(parts) if parts else "-"))
    return lines
