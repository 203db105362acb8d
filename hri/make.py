"""``hri.make`` and ``hri.scene_ids``: scenes by versioned id, from the registry."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from hri import registry

if TYPE_CHECKING:  # PettingZoo is imported with the first scene, not with ``import hri``
    from pettingzoo import AECEnv, ParallelEnv

__all__ = ["make", "make_aec", "scene_ids", "scene_factory"]


def scene_ids() -> list[str]:
    """Every registered scene id, sorted (``grid/fetch-v0``, ...)."""
    return registry.names("hri.scenes")


def scene_factory(scene_id: str) -> Any:
    """The factory registered for ``scene_id`` (imports its module)."""
    return registry.load("hri.scenes", scene_id)


def make(scene_id: str, **options: Any) -> ParallelEnv:
    """A new scene, Parallel API. Unknown ids and invalid options raise clear errors.

    >>> env = make("grid/fetch-v0", n_tutors=1)
    >>> obs, infos = env.reset(seed=0)
    """
    factory = scene_factory(scene_id)
    return factory(**options)


def make_aec(scene_id: str, **options: Any) -> AECEnv:
    """The same scene through PettingZoo's standard Parallel-to-AEC converter."""
    from pettingzoo.utils import parallel_to_aec

    return parallel_to_aec(make(scene_id, **options))
