"""Scenes: the worlds and bodies robots and tutors share (PettingZoo Parallel envs)."""

from hri.scenes.base import CHANNELS, Oracle, SceneOptions, SocialScene
from hri.scenes.spec import SceneFactory

__all__ = ["CHANNELS", "Oracle", "SceneFactory", "SceneOptions", "SocialScene"]
