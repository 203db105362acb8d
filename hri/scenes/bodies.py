"""A tutor's body in a scene: where its hand and head are, where it looks, what it has shown."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["CHANNELS", "TutorBody"]

#: cue channels, in the order effort is reported
CHANNELS = ("demos", "pointing", "gaze", "feedback_pos", "feedback_neg")


class TutorBody:
    """Where a tutor's hand and head are and which way its head faces."""

    def __init__(self, hand: np.ndarray, head: np.ndarray, heading: np.ndarray) -> None:
        self.hand = hand
        self.head = head
        self.heading = heading
        self.effort: dict[str, int] = dict.fromkeys(CHANNELS, 0)

    @property
    def heading(self) -> np.ndarray:
        """``(dim,)`` unit vector. Every gaze turns the head but few readers look, so a
        gaze stores a plain tuple and it becomes an array when read."""
        if not isinstance(self._heading, np.ndarray):
            self._heading = np.array(self._heading, dtype=float)
        return self._heading

    @heading.setter
    def heading(self, value: Any) -> None:
        self._heading = value

    def __repr__(self) -> str:
        return f"TutorBody(hand={self.hand}, head={self.head}, heading={self.heading}, effort={self.effort})"
