"""hri: a simulator for social human-robot interaction learning.

Scenes (``hri.make``) are PettingZoo Parallel envs in which tutors demonstrate,
point, gaze and give feedback to a robot learner.
"""

from __future__ import annotations

from importlib import metadata as _metadata

from hri.errors import HRIError, OptionError, PluginLoadError, ScenarioError, UnknownPluginError
from hri.gym_env import as_gymnasium
from hri.make import make, make_aec, scene_ids
from hri.scenes.actions import ActionError
from hri.session import TutorSession

#: the public name of the tutor session (``hri.Session.make(scene_id, tutors=[...])``)
Session = TutorSession

try:
    __version__ = _metadata.version("hri-sim")
except _metadata.PackageNotFoundError:  # pragma: no cover - running from a bare checkout
    __version__ = "0+unknown"

__all__ = [
    "ActionError",
    "HRIError",
    "OptionError",
    "PluginLoadError",
    "ScenarioError",
    "Session",
    "TutorSession",
    "UnknownPluginError",
    "__version__",
    "as_gymnasium",
    "make",
    "make_aec",
    "scene_ids",
]
