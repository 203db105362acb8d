"""A tutor's body in a scene: where its hand and head are, where it looks, what it has shown.

The scene's step moves a body in three calls (see :class:`~hri.scenes.base.SocialScene`):
:meth:`TutorBody.aim` before the world moves (turn toward what it is about to
cue), :meth:`TutorBody.show` once the cue is drawn (the ray as it leaves the
body, noise included), :meth:`TutorBody.rest` at the end of every step (what
was not shown returns to rest). The default body is fixed in place and only its
head turns; a scene with a real body (the tabletop avatar) subclasses it.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from hri.scenes.channels import BUILTIN, effort_columns

__all__ = ["CHANNELS", "TutorBody"]

#: the built-in effort columns, in order (the standard CSV columns; scenes use
#: ``scene.effort_columns``, which adds plugin channels)
CHANNELS = effort_columns(BUILTIN)


class TutorBody:
    """Where a tutor's hand and head are and which way its head faces.

    ``hand``, ``head``: ``(dim,)`` positions, the body parts rays start from;
    ``heading``: ``(dim,)`` unit vector; ``effort``: cues given this episode, by effort column.
    """

    #: whether :meth:`aim` and :meth:`rest` do anything (a fixed body lets the scene skip them)
    moves: ClassVar[bool] = False

    def __init__(self, hand: np.ndarray, head: np.ndarray, heading: np.ndarray) -> None:
        self.hand = hand
        self.head = head
        self.heading = heading
        self.effort: dict[str, int] = dict.fromkeys(effort_columns(), 0)

    def aim(self, part: str, target: np.ndarray) -> None:
        """Before the world moves: turn ``part`` toward ``target`` (default: stays put)."""

    def show(self, part: str, origin: Any, direction: Any) -> None:
        """The cue drawn from ``part``: a gaze turns the head where it looks."""
        if part == "head":
            self.heading = direction

    def rest(self) -> None:
        """End of a step: what was not shown this step returns to rest (default: nothing moves)."""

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
        return (
            f"{type(self).__name__}(hand={self.hand}, head={self.head}, heading={self.heading}, "
            f"effort={self.effort})"
        )
