"""The tabletop tutor's body: the scene's step moves the pybullet avatar through it."""

from __future__ import annotations

from typing import Any

import numpy as np

from hri.scenes.bodies import TutorBody
from hri.scenes.tabletop.avatar import TutorAvatar

__all__ = ["AvatarBody"]


class AvatarBody(TutorBody):
    """A :class:`TutorBody` that poses a :class:`TutorAvatar`.

    Pointing: before the world moves the hand goes onto the line from the
    shoulder to the chosen referent (so the ray starts at the hand); once the
    ray is drawn the forearm is laid along it, noise included. A step without
    pointing lowers the arm. The head always faces the body's heading.
    """

    moves = True

    def __init__(self, avatar: TutorAvatar) -> None:
        super().__init__(avatar.rest_hand, avatar.head, avatar.heading)
        self.avatar = avatar
        self._pointed = False

    def aim(self, part: str, target: np.ndarray) -> None:
        if part == "hand":
            self.hand = self.avatar.aim_hand(target)

    def show(self, part: str, origin: Any, direction: Any) -> None:
        super().show(part, origin, direction)
        if part == "hand":
            self.avatar.pose_arm(self.hand, np.asarray(direction, float))
            self._pointed = True

    def rest(self) -> None:
        if not self._pointed:
            self.avatar.pose_arm(None, None)
            self.hand = self.avatar.rest_hand.copy()
        self._pointed = False
        self.avatar.pose_head(self.heading)
