"""The tutor plugin protocol: a teacher's mind.

A tutor policy sees its tutor's privileged observation (the task goal, the
current subgoal's referent, the optimal robot actions, the robot's last action
and whether it was optimal; see :class:`hri.scenes.base.SocialScene`) and
returns one structured cue action per step::

    {"point": k+1 or 0, "gaze": k+1 or 0, "feedback": 0/1/2 (-1/none/+1), "demo": a+1 or 0}

(one key per channel of :mod:`hri.scenes.channels`; start from :func:`no_cue` and
write feedback with :func:`hri.cues.feedback_index`, since its "nothing" is 1).

The scene is the body: it turns that decision into a noisy ray, a delayed
feedback signal, or a demonstrated robot action. A tutor may describe its own
body's accuracy through :meth:`Tutor.body_options` (e.g. a human model's
pointing error); the tutor session (:mod:`hri.session`) passes those to the scene as
per-tutor noise.

Write a plugin by subclassing :class:`Tutor`; declare its ``channels`` and a
``Params`` pydantic model (every parameter, with its default and a description),
and register it under the entry-point group ``hri.tutors``. Plugins are checked
by :func:`validate_tutor_class` when the registry loads them (a wrong signature
is a :class:`~hri.errors.PluginLoadError` at load, not a crash mid-run). Check
a plugin's behaviour in a real scene with :func:`hri.testing.check_tutor`.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict

from hri import registry
from hri.errors import PluginLoadError
from hri.plain_values import PlainValues
from hri.scenes import channels as channel_registry

__all__ = [
    "BODY_OPTIONS",
    "CHANNEL_NAMES",
    "DEMO_ANSWERS",
    "NO_CUE",
    "Tutor",
    "TutorParams",
    "body_options_of",
    "channel_names",
    "demo_answer_of",
    "no_cue",
    "validate_tutor_class",
]

#: the built-in channels a tutor can declare (:func:`channel_names` adds plugin channels)
CHANNEL_NAMES = frozenset(c.name for c in channel_registry.BUILTIN)
#: the keys :meth:`Tutor.body_options` may return (angular noise std, radians)
BODY_OPTIONS = frozenset(
    c.noise_option for c in channel_registry.BUILTIN if isinstance(c, channel_registry.RayChannel)
)

#: how long a tutor demonstrates when the robot asks for a demonstration
#: (:meth:`Tutor.demo_answer`): one step, until the task phase changes, to the episode's end
DEMO_ANSWERS = ("step", "phase", "episode")


def channel_names() -> frozenset[str]:
    """Every channel a tutor can declare: the built-ins and installed plugin channels."""
    return frozenset(c.name for c in channel_registry.registered())


def no_cue() -> dict[str, int]:
    """The action of a tutor that shows and says nothing this step (every channel at rest)."""
    global _no_cue
    channels = channel_registry.registered()  # cached: the same tuple until cleared
    if _no_cue[0] is not channels:  # tutors call this every step: build it once per registry
        _no_cue = (channels, {c.name: c.rest for c in channels})
    return dict(_no_cue[1])


#: (the channels it was built from, the action at rest) of :func:`no_cue`
_no_cue: tuple[Any, dict[str, int]] = ((), {})


#: the built-in channels at rest (kept for older imports; prefer :func:`no_cue`)
NO_CUE = {c.name: c.rest for c in channel_registry.BUILTIN}


class TutorParams(PlainValues):
    """Base of a tutor's parameters: strict (an unknown key is an error)."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class Tutor:
    """Base class of tutor policies.

    Lifecycle, driven by the tutor session: ``__init__(**params)`` once per run;
    ``reset(generator)`` at the start of every episode (the generator is spawned
    from the scene's seed: all the tutor's randomness must come from it);
    ``act(observation)`` every step; ``end_episode()`` after the episode (for
    models with memory across episodes, such as fatigue). The same object
    lives through every episode of a run.

    Each step ``act`` proposes every channel it declares; the session masks
    channels a protocol forbids (e.g. no demonstrations in practice episodes).
    """

    #: which of "demo", "point", "gaze", "feedback" this tutor may use
    channels: ClassVar[frozenset[str]] = frozenset()
    #: one line shown by ``hri list tutors``
    description: ClassVar[str] = ""
    Params: ClassVar[type[TutorParams]] = TutorParams

    def __init__(self, **params: Any) -> None:
        self.params = self.Params(**params)
        self.rng = np.random.default_rng(0)

    def reset(self, generator: np.random.Generator) -> None:
        self.rng = generator

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        raise NotImplementedError

    def end_episode(self) -> None:
        """Called once after each episode; default does nothing."""

    def body_options(self) -> dict[str, float]:
        """This tutor's body: ``{"point_noise": rad, "gaze_noise": rad}`` or a subset.

        The angular error of a pointing arm or a turning head belongs to the
        body, which the scene simulates; a tutor model that knows its body's
        accuracy (e.g. a human model) returns it here and the tutor session passes
        it to the scene for this tutor. Default ``{}``: the scene's own options.
        """
        return {}

    def feedback_levels(self) -> int:
        """Magnitudes per sign of this tutor's graded feedback (1: binary, the default).

        A tutor that grades its feedback (prosody-like intensity) writes it with
        ``hri.cues.feedback_index(value, levels)``; the tutor session gives the scene
        ``feedback_levels = levels`` so that the indices mean the same to both.
        """
        return 1

    def demo_answer(self) -> str:
        """How long this tutor demonstrates when the robot asks for a demonstration
        (:data:`DEMO_ANSWERS`; the session keeps its ``demo`` channel open that long).

        ``"step"`` (the default): the action for the state asked about, then the robot
        goes on (Chernova & Veloso 2009's confidence-based autonomy); ``"phase"``: until the
        task's phase changes (the sub-task the robot was stuck in is done); ``"episode"``:
        to the episode's end. The tutor may stop sooner by proposing no demonstration
        (``demo = 0``).
        """
        return "step"


def demo_answer_of(tutor: Any, name: str | None = None) -> str:
    """A tutor's :meth:`Tutor.demo_answer`, validated (``"step"`` if it has none).

    Raises :class:`~hri.errors.PluginLoadError` naming the tutor if it is not one of
    :data:`DEMO_ANSWERS`.
    """
    hook = getattr(tutor, "demo_answer", None)
    if hook is not None and not callable(hook):  # a class attribute, as channels is
        raise PluginLoadError(
            f"tutor {name or type(tutor).__name__!r}: demo_answer must be a method "
            f"returning one of {list(DEMO_ANSWERS)} (def demo_answer(self) -> str), "
            f"not the value {hook!r}"
        )
    answer = "step" if hook is None else hook()
    if answer not in DEMO_ANSWERS:
        raise PluginLoadError(
            f"tutor {name or type(tutor).__name__!r}: demo_answer() must be one of "
            f"{list(DEMO_ANSWERS)}, got {answer!r}"
        )
    return answer


def body_options_of(tutor: Any, name: str | None = None) -> dict[str, float]:
    """A tutor's :meth:`Tutor.body_options`, validated (``{}`` if it has none).

    Raises :class:`~hri.errors.PluginLoadError` naming the tutor if the result
    is not a mapping from :data:`BODY_OPTIONS` keys to non-negative numbers.
    """
    label = name or type(tutor).__name__
    hook = getattr(tutor, "body_options", None)
    if hook is None:
        return {}
    opts = hook()
    if not isinstance(opts, Mapping):
        raise PluginLoadError(
            f"tutor {label!r}: body_options() must return a dict, got {type(opts).__name__}"
        )
    unknown = sorted(set(opts) - BODY_OPTIONS)
    if unknown:
        raise PluginLoadError(
            f"tutor {label!r}: body_options() has unknown keys {unknown}; "
            f"allowed: {sorted(BODY_OPTIONS)}"
        )
    out: dict[str, float] = {}
    for key, value in opts.items():
        if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0:
            raise PluginLoadError(
                f"tutor {label!r}: body_options()[{key!r}] must be a number >= 0 (radians), "
                f"got {value!r}"
            )
        out[key] = float(value)
    return out


def _positional(fn: Any) -> tuple[int, bool]:
    """(required positional parameters after ``self``, has ``*args``) of a method."""
    params = list(inspect.signature(fn).parameters.values())[1:]
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    required = [p for p in params if p.kind in kinds and p.default is inspect.Parameter.empty]
    star = any(p.kind is inspect.Parameter.VAR_POSITIONAL for p in params)
    keyword_only = [
        p
        for p in params
        if p.kind is inspect.Parameter.KEYWORD_ONLY and p.default is inspect.Parameter.empty
    ]
    if keyword_only:  # a required keyword-only parameter can never be given by the run loop
        return -1, star
    return len(required), star


def validate_tutor_class(obj: Any, name: str) -> None:
    """Check that ``obj`` follows the tutor protocol; raise PluginLoadError if not.

    Checks: ``obj`` is a class; ``act``, ``reset`` and ``end_episode`` are
    plain methods; ``act(observation)`` and ``reset(generator)`` take exactly
    one positional parameter; ``channels`` is a set of names from
    :func:`channel_names`; ``description`` is a string; ``Params`` is a
    pydantic model that forbids unknown keys (``extra="forbid"``).

    Registered as the ``hri.tutors`` validator of :mod:`hri.registry`, so it
    runs whenever ``registry.load("hri.tutors", name)`` imports a plugin.
    """
    where = f"tutor {name!r}"
    if not isinstance(obj, type):
        raise PluginLoadError(
            f"{where}: expected a class (e.g. a subclass of hri.tutor_api.Tutor), "
            f"got {type(obj).__name__} {obj!r}"
        )
    where = f"tutor {name!r} ({obj.__module__}.{obj.__qualname__})"
    for method, arg in (("act", "observation"), ("reset", "generator"), ("end_episode", None)):
        raw = inspect.getattr_static(obj, method, None)
        if raw is None or not callable(getattr(obj, method, None)):
            raise PluginLoadError(f"{where}: has no method {method}()")
        if isinstance(raw, staticmethod | classmethod) or not inspect.isfunction(raw):
            raise PluginLoadError(
                f"{where}: {method} must be a plain method def {method}(self"
                f"{', ' + arg if arg else ''}), got {type(raw).__name__}"
            )
        n_required, star = _positional(raw)
        expected = 1 if arg else 0
        if n_required == -1 or (n_required != expected and not (star and n_required < expected)):
            sig = inspect.signature(raw)
            raise PluginLoadError(
                f"{where}: {method}{sig} must take exactly {expected} positional parameter"
                f"{'s' if expected != 1 else ''}: def {method}(self{', ' + arg if arg else ''})"
            )
    channels = getattr(obj, "channels", None)
    names = channel_names()
    if not isinstance(channels, set | frozenset) or not all(isinstance(c, str) for c in channels):
        raise PluginLoadError(
            f"{where}: channels must be a frozenset of channel names "
            f"(subset of {sorted(names)}), got {channels!r}"
        )
    unknown = sorted(set(channels) - names)
    if unknown:
        raise PluginLoadError(f"{where}: unknown channels {unknown}; allowed: {sorted(names)}")
    if not isinstance(getattr(obj, "description", None), str):
        raise PluginLoadError(f"{where}: description must be a one-line string")
    params = getattr(obj, "Params", None)
    if not (isinstance(params, type) and issubclass(params, BaseModel)):
        raise PluginLoadError(
            f"{where}: Params must be a pydantic model (subclass hri.tutor_api.TutorParams), "
            f"got {params!r}"
        )
    if params.model_config.get("extra") != "forbid":
        raise PluginLoadError(
            f"{where}: Params must forbid unknown keys (model_config extra='forbid'; "
            f"subclass hri.tutor_api.TutorParams) so that a misspelt parameter is an error"
        )


registry.set_validator("hri.tutors", validate_tutor_class)
