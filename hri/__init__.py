"""hri: a simulator for social human-robot interaction learning.

Scenes (``hri.make``) are PettingZoo Parallel envs in which tutors demonstrate,
point, gaze and give feedback to a robot learner.
"""

from __future__ import annotations

import importlib as _importlib
from importlib import metadata as _metadata
from typing import TYPE_CHECKING

from hri.errors import HRIError, OptionError, PluginLoadError, ScenarioError, UnknownPluginError
from hri.make import make, make_aec, scene_ids  # light: the scenes load at first make()

if TYPE_CHECKING:
    from hri.gym_env import as_gymnasium
    from hri.scenes.actions import ActionError
    from hri.session import TutorSession

    Session = TutorSession

#: public names imported at first use (PEP 562), so that ``import hri`` and the CLI's
#: start-up do not pay for gymnasium, PettingZoo and the scenes until they are needed
_LAZY = {
    "ActionError": "hri.scenes.actions",
    "Session": "hri.session:TutorSession",  # the public name of the tutor session
    "TutorSession": "hri.session",
    "as_gymnasium": "hri.gym_env",
}


def __getattr__(name: str):
    target = _LAZY.get(name)
    if target is None:
        raise AttributeError(f"module 'hri' has no attribute {name!r}")
    module, _, attr = target.partition(":")
    value = getattr(_importlib.import_module(module), attr or name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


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
