"""``check_learner``: a learner plugin against the declared protocol, in a real scene.

The learner twin of :func:`hri.testing.check_tutor` (public as
``hri.testing.check_learner``). Every message is tested against a broken double.
"""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from hri.checks import global_random_state
from hri.errors import PluginLoadError
from hri.learner_api import Learner
from hri.scenes.actions import ActionError
from hri.session import TutorSession

__all__ = ["LearnerCheckError", "check_learner"]

_PROTOCOL = ("setup", "start_episode", "act", "observe", "end_episode")


class LearnerCheckError(PluginLoadError, AssertionError):
    """A learner plugin that fails :func:`check_learner`; the message names the plugin."""


def _fail(name: str, problem: str) -> LearnerCheckError:
    return LearnerCheckError(f"learner {name!r} failed check_learner: {problem}")


def _overrides(cls: type, hook: str) -> bool:
    return getattr(cls, hook) is not getattr(Learner, hook)


def _check_class(cls: Any, name: str) -> None:
    if not (isinstance(cls, type) and issubclass(cls, Learner)):
        raise _fail(
            name,
            f"must be a subclass of hri.learner_api.Learner (its optional hooks have their "
            f"defaults there), got {cls!r}",
        )
    if not _overrides(cls, "act"):
        raise _fail(name, "does not implement act(observation)")
    desc = cls.description
    if not isinstance(desc, str) or not desc.strip() or "\n" in desc.strip():
        raise _fail(
            name,
            f"description must be one non-empty line (shown by `hri list learners`), got {desc!r}",
        )
    params = cls.Params
    if not (isinstance(params, type) and issubclass(params, BaseModel)):
        raise _fail(
            name, f"Params must be a pydantic model (subclass LearnerParams), got {params!r}"
        )
    if params.model_config.get("extra") != "forbid":
        raise _fail(
            name, "Params must forbid unknown keys (subclass hri.learner_api.LearnerParams)"
        )
    for field, info in params.model_fields.items():
        if info.is_required():
            raise _fail(name, f"Params.{field} has no default; every learner parameter needs one")
        if not info.description:
            raise _fail(
                name, f"Params.{field} has no description (use Field(..., description=...))"
            )
    if cls.requires_model and not _overrides(cls, "set_model"):
        raise _fail(name, "sets requires_model = True but does not implement set_model()")
    if _overrides(cls, "save") != _overrides(cls, "load"):
        raise _fail(name, "implements only one of save() and load(); implement both or neither")


def _check_stats(name: str, stats: Any, where: str) -> None:
    if not isinstance(stats, dict):
        raise _fail(name, f"stats() must return a dict of name -> number, got {stats!r} {where}")
    for key, value in stats.items():
        number = isinstance(value, int | float | np.integer | np.floating)
        if not isinstance(key, str) or isinstance(value, bool) or not number:
            raise _fail(name, f"stats()[{key!r}] = {value!r} is not a number {where}")


def _check_segmentation(name: str, labels: Any) -> None:
    if not isinstance(labels, list) or not all(
        isinstance(x, np.ndarray) and x.ndim == 1 for x in labels
    ):
        raise _fail(name, f"demo_segmentation() must return a list of 1-D arrays, got {labels!r}")


def check_learner(
    learner: Any,
    scene_id: str = "grid/fetch-v0",
    *,
    n_episodes: int = 2,
    n_steps: int = 40,
    seed: int = 0,
    params: dict[str, Any] | None = None,
    scene_options: dict[str, Any] | None = None,
    tutors: list[Any] | None = None,
    name: str | None = None,
) -> None:
    """Check a learner class (or a fresh instance) against the protocol; raise LearnerCheckError.

    Checks, in order: it subclasses :class:`~hri.learner_api.Learner` and
    implements ``act``; ``description`` is one line; every ``Params`` field has a
    default and a description, unknown keys are refused; ``requires_model``
    comes with ``set_model`` (and the scene has a model); ``save``/``load`` come
    together. Then, over ``n_episodes`` episodes of at most ``n_steps`` steps in
    ``scene_id`` (with ``tutors``, default none) driven by a
    :class:`~hri.session.TutorSession`: every action is in the robot's action
    space; ``stats()`` is a dict of numbers; ``demo_segmentation()`` a list of
    1-D arrays; the global random state stays untouched; a second fresh learner
    with the same seed acts the same (determinism); and ``save`` then ``load``
    into a fresh learner (set up on the same spaces) returns a learner.
    """
    cls = learner if isinstance(learner, type) else type(learner)
    name = name or getattr(cls, "__name__", repr(cls))
    _check_class(cls, name)
    options = {"max_steps": n_steps, **(scene_options or {})}
    session = TutorSession.make(scene_id, tutors or [], **options)
    scene = session.scene
    if cls.requires_model and not hasattr(scene, "model_arrays"):
        raise _fail(
            name, f"requires a model but {scene_id!r} has none; check it on a classic scene"
        )

    def fresh() -> Learner:
        if not isinstance(learner, type):
            return copy.deepcopy(learner)
        try:
            return cls(**(params or {}))
        except (ValidationError, TypeError, ValueError) as exc:
            raise _fail(name, f"cannot be created with params {params or {}}: {exc}") from None

    def run() -> tuple[list[Any], Learner]:
        obj = fresh()
        before = global_random_state()

        def call(method: str, *args: Any) -> Any:
            out = getattr(obj, method)(*args)
            if global_random_state() != before:
                raise _fail(
                    name,
                    f"{method}() used the global random state (numpy.random or random); "
                    f"draw from the generator given to setup() (self.rng)",
                )
            return out

        learner_seed = session.seed(seed)
        call(
            "setup",
            scene.observation_space("robot"),
            scene.action_space("robot"),
            np.random.default_rng(learner_seed),
        )
        if cls.requires_model:
            call("set_model", *scene.model_arrays(), scene.discount)
        actions = []
        for episode in range(n_episodes):
            obs, _ = session.start_episode(episode)
            call("start_episode", obs)
            while not session.done:
                action = call("act", obs)
                try:
                    obs, reward, term, trunc, info = session.step(action)
                except ActionError as exc:
                    raise _fail(
                        name, f"act() returned an action outside the robot's space: {exc}"
                    ) from None
                actions.append(action)
                call("observe", obs, reward, term, trunc, info)
            call("end_episode")
            session.end_episode()
            _check_stats(name, call("stats"), f"(after episode {episode})")
        _check_segmentation(name, call("demo_segmentation"))
        return actions, obj

    first, trained = run()
    second, _ = run()
    for i, (a, b) in enumerate(zip(first, second, strict=False)):
        if not np.array_equal(np.asarray(a), np.asarray(b)):
            raise _fail(
                name,
                f"is not deterministic: two fresh learners with the same seed differ at step {i} "
                f"({a!r} vs {b!r}); draw only from the generator given to setup()",
            )
    if len(first) != len(second):
        raise _fail(name, "is not deterministic: two runs with the same seed had different lengths")
    if _overrides(cls, "save"):
        _check_save_load(name, trained, fresh(), scene)
    session.close()


def _check_save_load(name: str, trained: Learner, blank: Learner, scene: Any) -> None:
    """``save`` what ``trained`` learned, ``load`` it into ``blank`` (set up on the same spaces)."""
    blank.setup(
        scene.observation_space("robot"), scene.action_space("robot"), np.random.default_rng(0)
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "learner"
        trained.save(path)
        restored = blank.load(path)
    if not isinstance(restored, Learner):
        raise _fail(name, f"load() must return the learner (self), got {restored!r}")
