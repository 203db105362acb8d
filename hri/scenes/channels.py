"""Cue channels, declared once: what a tutor can show and what the robot perceives of it.

A channel is one object. It names its key in a tutor's action (``point``), the
effort columns it counts (``pointing``), the action value that shows nothing
(:attr:`Channel.rest`), its action space, in which episodes the tutor session lets it
through by default, and -- for a cue -- the key and space of what the robot
perceives, its delay, and how a tutor's choice becomes that percept through the
tutor's body (with motor noise). Everything that lists channels derives from
:func:`registered`: the tutor action space, the robot's observation, the effort
counters and CSV columns, the default masks, the names a tutor may declare.

Built-ins, in the order of the effort columns: ``demo`` (kinesthetic teaching,
executed by the scene's step, see :class:`~hri.scenes.base.SocialScene`),
``point`` and ``gaze`` (rays from the hand and the head), ``feedback``.

A third-party channel is one :class:`CueChannel` subclass registered under the
entry-point group ``hri.channels`` (``nod = "my_pkg.channels:Nod"``); every scene
made afterwards has it (``HRI_DISABLE_PLUGIN_AUTOLOAD=1`` ignores it, as for other
plugins). Tutors that do not know it leave it at its rest value: the tutor
session fills in every channel a tutor does not use.
"""

from __future__ import annotations

import functools
import os
from importlib import metadata
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from gymnasium import spaces

from hri.cues import cue_space, feedback_value
from hri.errors import PluginLoadError

if TYPE_CHECKING:
    from hri.scenes.base import SocialScene
    from hri.scenes.bodies import TutorBody

__all__ = [
    "BUILTIN",
    "ENTRY_POINT_GROUP",
    "Channel",
    "CueChannel",
    "DemoChannel",
    "FeedbackChannel",
    "RayChannel",
    "clear_cache",
    "effort_columns",
    "registered",
]

ENTRY_POINT_GROUP = "hri.channels"


class Channel:
    """One way a tutor can act on the robot. Subclasses set the class attributes."""

    #: the key in a tutor's action and in ``Tutor.channels``
    name: ClassVar[str]
    #: the effort columns this channel counts (one per kind of cue it gives)
    effort: ClassVar[tuple[str, ...]]
    #: the action value that shows nothing
    rest: ClassVar[int] = 0
    #: the episode kinds ("demo", "practice") the tutor session lets it through in by default
    default_in: ClassVar[frozenset[str]] = frozenset({"demo", "practice"})

    def action_space(self, scene: SocialScene) -> spaces.Discrete:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class DemoChannel(Channel):
    """Kinesthetic teaching: ``a + 1`` drives the robot with action ``a`` this very step.

    The scene's step takes the demonstration first (the first demonstrating tutor
    wins); the robot perceives it as ``obs["demonstrated"] == 1``.
    """

    name = "demo"
    effort = ("demos",)
    default_in = frozenset({"demo"})

    def action_space(self, scene: SocialScene) -> spaces.Discrete:
        return spaces.Discrete(scene.n_robot_actions + 1)


class CueChannel(Channel):
    """A cue: a tutor's choice that reaches the robot's perception after a delay.

    Per step the scene calls, for every tutor: :meth:`aim` before the world
    moves, :meth:`emit` after it (the cue in flight, or None); then
    :meth:`perceive` for every cue that arrives, into the array :meth:`blank`
    made, which :meth:`observe` hands to the robot.
    """

    #: the key of what the robot perceives in its observation
    percept: ClassVar[str]
    #: the scene option giving this channel's delay in steps
    delay_option: ClassVar[str] = "cue_delay"
    #: order of emission within a tutor's step: the order of the noise draws is part of
    #: what a seed means, so it never changes for a shipped channel
    emit_rank: ClassVar[int] = 100

    def percept_space(self, scene: SocialScene) -> spaces.Space:
        raise NotImplementedError

    def blank(self, scene: SocialScene) -> np.ndarray:
        """What the robot perceives of this channel when nothing arrives."""
        space = self.percept_space(scene)
        return np.zeros(space.shape, space.dtype)

    def aim(self, scene: SocialScene, body: TutorBody, value: int, referents: np.ndarray) -> None:
        """Before the world moves: the body may turn toward what it is about to cue."""

    def emit(
        self, scene: SocialScene, tutor: int, body: TutorBody, value: int, referents: Any
    ) -> Any | None:
        """The cue tutor ``tutor`` (its ``body``) sends for action ``value``, which is not the
        rest value (None: nothing after all); counts its effort with ``scene.count_effort``.
        ``referents``: the referents' positions after the world moved (rows)."""
        raise NotImplementedError

    def perceive(self, scene: SocialScene, seen: np.ndarray, tutor: int, cue: Any) -> None:
        """Write an arriving cue into ``seen`` (at most one per tutor and step)."""
        seen[tutor] = cue

    def observe(self, scene: SocialScene, seen: np.ndarray) -> np.ndarray:
        """What the robot gets: a copy of ``seen`` within :meth:`percept_space`."""
        return seen.copy()


class RayChannel(CueChannel):
    """Pointing or gaze: ``k + 1`` sends a ray from a body part toward referent ``k``.

    The ray's direction carries angular motor noise (option ``noise_option``,
    radians, per tutor); the robot perceives one row per tutor,
    ``[active, origin (dim), direction (dim)]``.
    """

    #: the body part the ray starts from: a position attribute of the body ("hand" or "head")
    part: ClassVar[str]
    #: the scene option (and ``Tutor.body_options`` key) of its angular noise
    noise_option: ClassVar[str]

    def action_space(self, scene: SocialScene) -> spaces.Discrete:
        return spaces.Discrete(scene.n_referents + 1)

    def percept_space(self, scene: SocialScene) -> spaces.Box:
        return cue_space(scene.options.n_tutors, scene.dim, scene.extent)

    def aim(self, scene: SocialScene, body: TutorBody, value: int, referents: np.ndarray) -> None:
        if value > 0:
            body.aim(self.part, referents[value - 1])

    def emit(
        self, scene: SocialScene, tutor: int, body: TutorBody, value: int, referents: Any
    ) -> Any | None:
        sigma = scene.body_noise(self.noise_option, tutor)
        origin, seen = scene.noisy_ray(getattr(body, self.part), referents[value - 1], sigma)
        body.show(self.part, origin, seen)
        scene.count_effort(tutor, self.effort[0])
        return origin, seen

    def perceive(self, scene: SocialScene, seen: np.ndarray, tutor: int, cue: Any) -> None:
        origin, direction = cue
        seen[tutor] = (1.0, *origin, *direction)
        # the active flag and a unit direction stay within any extent >= 1, so only the
        # origin can leave the bounds (after the float32 cast a unit component is at most 1)
        ext = scene.extent
        if ext < 1.0 or max(origin) > ext or min(origin) < -ext:
            scene.rays_out_of_bounds = True

    def observe(self, scene: SocialScene, seen: np.ndarray) -> np.ndarray:
        if scene.rays_out_of_bounds:
            return np.clip(seen, -scene.extent, scene.extent)
        return seen.copy()  # clipping would change nothing


class PointChannel(RayChannel):
    name = "point"
    effort = ("pointing",)
    percept = "point"
    part = "hand"
    noise_option = "point_noise"
    emit_rank = 1


class GazeChannel(RayChannel):
    name = "gaze"
    effort = ("gaze",)
    percept = "gaze"
    part = "head"
    noise_option = "gaze_noise"
    emit_rank = 0  # gaze before point: the draw order of the shipped scenes


class FeedbackChannel(CueChannel):
    """Evaluative feedback with an intensity: index -> value by :func:`~hri.cues.feedback_value`.

    With the scene's ``feedback_levels = 1`` (the default) it is binary: 0 is -1, 1 none,
    2 +1. With ``L`` levels the space has ``2 L + 1`` indices and a value is ``+-k / L``
    (prosody-like graded feedback, :func:`~hri.cues.feedback_index`). It judges the robot
    action the tutor saw; the robot perceives one value in [-1, 1] per tutor after
    ``feedback_delay`` steps (0: none); effort counts one label by its sign.
    """

    name = "feedback"
    effort = ("feedback_pos", "feedback_neg")
    rest = 1
    default_in = frozenset({"practice"})
    percept = "feedback"
    delay_option = "feedback_delay"
    emit_rank = 2

    def action_space(self, scene: SocialScene) -> spaces.Discrete:
        return spaces.Discrete(2 * scene.options.feedback_levels + 1)

    def percept_space(self, scene: SocialScene) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (scene.options.n_tutors,), np.float32)

    def emit(
        self, scene: SocialScene, tutor: int, body: TutorBody, value: int, referents: Any
    ) -> Any | None:
        fb = feedback_value(value, scene.options.feedback_levels)
        if fb == 0:
            return None
        scene.count_effort(tutor, "feedback_pos" if fb > 0 else "feedback_neg")
        return fb


#: the shipped channels, in the order of the effort columns
BUILTIN: tuple[Channel, ...] = (DemoChannel(), PointChannel(), GazeChannel(), FeedbackChannel())


def _autoload_disabled() -> bool:
    return os.environ.get("HRI_DISABLE_PLUGIN_AUTOLOAD", "").strip() not in ("", "0", "false")


def _plugin(ep: metadata.EntryPoint) -> Channel:
    try:
        cls = ep.load()
    except Exception as exc:  # a broken plugin names itself
        raise PluginLoadError(
            f"channel {ep.name!r} ({ep.value}) failed to load: {type(exc).__name__}: {exc}"
        ) from exc
    if not (isinstance(cls, type) and issubclass(cls, CueChannel)):
        raise PluginLoadError(
            f"channel {ep.name!r} ({ep.value}) must be a subclass of hri.scenes.channels.CueChannel"
        )
    channel = cls()
    names = {c.name for c in BUILTIN} | {col for c in BUILTIN for col in c.effort}
    if channel.name in names or set(channel.effort) & names:
        raise PluginLoadError(f"channel {ep.name!r}: name or effort columns clash with {names}")
    return channel


@functools.cache
def registered() -> tuple[Channel, ...]:
    """Every channel: the built-ins, then plugins from ``hri.channels`` by name.

    Cached; :func:`clear_cache` forgets it (tests that install a channel).
    """
    if _autoload_disabled():
        return BUILTIN
    found = sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda ep: ep.name)
    return BUILTIN + tuple(_plugin(ep) for ep in found)


def clear_cache() -> None:
    registered.cache_clear()


def effort_columns(channels: tuple[Channel, ...] | None = None) -> tuple[str, ...]:
    """The effort columns of ``channels`` (default: every registered one), in order."""
    return tuple(col for c in (channels or registered()) for col in c.effort)
