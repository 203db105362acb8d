"""One registry for scenes, tutors and learners, backed by entry points.

Groups: ``hri.scenes``, ``hri.tutors``, ``hri.learners``. Values are
``"module:attr"`` strings, imported only when the plugin is first used, so a
broken plugin can never break ``import hri``. The project's own built-ins are
declared in ``pyproject.toml`` exactly like a third party's.

Set ``HRI_DISABLE_PLUGIN_AUTOLOAD=1`` to ignore every entry point that does not
come from the ``hri-sim`` distribution itself (as pytest does with
``PYTEST_DISABLE_PLUGIN_AUTOLOAD``).

Plugins can also be named directly by a ``"package.module:Attr"`` string. Importing a
module runs its code, so ids that come from files (scenario files, study specs) and
from the command line may do that only after an explicit opt-in: ``allow_import=True``,
the environment variable ``HRI_ALLOW_IMPORT=1``, or the CLI flag ``--allow-import``
(see ``docs/security.md``). :func:`load` called from Python keeps its default
(``allow_import=None``: allowed, the caller writes code anyway); the scenario validator
passes :func:`imports_allowed`. Whatever its origin, a loaded object must be of the
group's kind (a scene factory, a tutor class, a :class:`~hri.learner_api.Learner`
subclass, a segmenter function) before anything calls it.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from hri.errors import PluginLoadError, UnknownPluginError

__all__ = [
    "ALLOW_IMPORT_ENV",
    "GROUPS",
    "Entry",
    "entries",
    "imports_allowed",
    "load",
    "load_object",
    "names",
    "register",
]

GROUPS = ("hri.scenes", "hri.tutors", "hri.learners", "hri.segmenters", "hri.tutor_fitters")
OWN_DISTRIBUTION = "hri-sim"
DISABLE_ENV = "HRI_DISABLE_PLUGIN_AUTOLOAD"
#: set to 1 to let scenario files and CLI flags name plugins as "package.module:Attr"
ALLOW_IMPORT_ENV = "HRI_ALLOW_IMPORT"
_TRUE = ("1", "true", "True", "yes")

#: validators run on a plugin when it is loaded: group -> callable(obj, name), or a
#: "module:attr" string imported on first use (so a plugin is checked even when
#: nothing imported the module that defines its protocol)
_validators: dict[str, Callable[[Any, str], None] | str] = {
    "hri.scenes": "hri.registry:validate_scene_factory",
    "hri.tutors": "hri.tutor_api:validate_tutor_class",
    "hri.learners": "hri.registry:validate_learner_class",
    "hri.segmenters": "hri.registry:validate_segmenter",
    "hri.tutor_fitters": "hri.fit_tutor:validate_fitter",
}
#: plugins registered in-process (tests, notebooks): group -> name -> target
_registered: dict[str, dict[str, str | Any]] = {g: {} for g in GROUPS}
_cache: dict[tuple[str, str], Any] = {}


@dataclass(frozen=True)
class Entry:
    """One registered plugin: its id, its ``module:attr`` target and where it came from."""

    name: str
    target: str | Any
    distribution: str


def _autoload_disabled() -> bool:
    return os.environ.get(DISABLE_ENV, "").strip() not in ("", "0", "false", "False")


def imports_allowed() -> bool:
    """Whether ids from files and flags may be ``"package.module:Attr"`` (``HRI_ALLOW_IMPORT``)."""
    return os.environ.get(ALLOW_IMPORT_ENV, "").strip() in _TRUE


def entries(group: str) -> dict[str, Entry]:
    """Every plugin of ``group`` by id, without importing any of them."""
    if group not in GROUPS:
        raise ValueError(f"unknown plugin group {group!r}; expected one of {GROUPS}")
    found = dict(_installed(group))
    for name, target in _registered[group].items():
        found[name] = Entry(name, target, "<registered>")
    return dict(sorted(found.items()))


def _installed(group: str) -> dict[str, Entry]:
    """The installed entry points of ``group``, read once per process: importlib reads every
    distribution's metadata for each call (~10-25 ms), and ``hri list`` asks once per plugin.
    Keyed by the autoload switch and the reader itself, so a test that swaps either (or
    resets ``_cache``) reads afresh."""
    disabled = _autoload_disabled()
    key = ("<entry points>", group, disabled, metadata.entry_points)
    found = _cache.get(key)
    if found is None:
        found = {}
        for ep in metadata.entry_points(group=group):
            dist = ep.dist.name if ep.dist is not None else "?"
            if disabled and dist != OWN_DISTRIBUTION:
                continue
            found[ep.name] = Entry(ep.name, ep.value, dist)
        _cache[key] = found
    return found


def names(group: str) -> list[str]:
    """The ids of every plugin in ``group``, sorted."""
    return list(entries(group))


def register(group: str, name: str, target: str | Any) -> None:
    """Register a plugin in this process (a ``"module:attr"`` string or the object)."""
    entries(group)  # validates the group
    _registered[group][name] = target
    _cache.pop((group, name), None)


def unregister(group: str, name: str) -> None:
    _registered[group].pop(name, None)
    _cache.pop((group, name), None)


def set_validator(group: str, validator: Callable[[Any, str], None]) -> None:
    """Check every plugin of ``group`` when it loads (raise PluginLoadError if bad)."""
    _validators[group] = validator


def load_object(target: str, *, what: str = "plugin") -> Any:
    """Import ``"package.module:attr"`` (attr may be dotted) with a clear error."""
    if not isinstance(target, str) or ":" not in target:
        raise PluginLoadError(f"{what} {target!r} is not of the form 'package.module:Attr'")
    module_name, _, attr = target.partition(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except SystemExit as exc:  # a module that exits on import ended hri without a word
        raise PluginLoadError(
            f"{what} {target!r}: importing module {module_name!r} called sys.exit({exc.code!r})"
        ) from None
    except Exception as exc:  # a broken plugin must say which plugin it is
        raise PluginLoadError(
            f"{what} {target!r} failed to import module {module_name!r}: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise PluginLoadError(
                f"{what} {target!r}: module {module_name!r} has no attribute {attr!r}"
            ) from None
    return obj


def load(group: str, name: str, *, allow_import: bool | None = None) -> Any:
    """The object registered as ``name`` in ``group``, imported and validated.

    ``name`` may also be a ``"package.module:Attr"`` string naming the object
    directly, unless ``allow_import`` is False (then only registered ids load;
    ``None``, the default for Python callers, allows it). Unknown names raise
    :class:`UnknownPluginError` listing the known ids; an object that is not of
    the group's kind raises :class:`PluginLoadError` before anything calls it.
    """
    if not isinstance(name, str) or not name or len(name) > 200 or "\x00" in name:
        raise UnknownPluginError(f"{group.split('.')[-1][:-1]} id {name!r} is not a plugin id")
    key = (group, name)
    if ":" not in name and key in _cache:
        # a registered id loaded before: skip reading the entry points again (importlib
        # reads every distribution's metadata, ~25 ms, which each run would pay)
        return _cache[key]
    kind = group.split(".")[-1][:-1]  # "scene", "tutor", "learner", "segmenter"
    known = entries(group)
    if name not in known and ":" in name and allow_import is False:
        raise UnknownPluginError(
            f"{kind} {name!r} names a Python module, which is imported only with --allow-import "
            f"or {ALLOW_IMPORT_ENV}=1 (importing runs its code; see docs/security.md); "
            f"registered {kind}s: {', '.join(known) or '(none)'}"
        )
    if key in _cache:
        return _cache[key]
    if name in known:
        target = known[name].target
        obj = load_object(target, what=f"{kind} {name!r}") if isinstance(target, str) else target
    elif ":" in name:
        obj = load_object(name, what=kind)
    else:
        import difflib

        close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise UnknownPluginError(
            f"unknown {kind} {name!r}{hint}; known {kind}s: {', '.join(known) or '(none)'}"
            f" (or give 'package.module:Attr' with --allow-import)"
        )
    validator = _validators.get(group)
    if isinstance(validator, str):
        validator = _validators[group] = load_object(validator, what="validator")
    if validator is not None:
        validator(obj, name)
    _cache[key] = obj
    return obj


# -- what each group's objects must be ---------------------------------------------------


def validate_scene_factory(obj: Any, name: str) -> None:
    """A scene plugin is a :class:`hri.scenes.spec.SceneFactory` (scene class + presets)."""
    from hri.scenes.spec import SceneFactory

    if not isinstance(obj, SceneFactory):
        raise PluginLoadError(
            f"scene {name!r}: expected a hri.scenes.spec.SceneFactory, got "
            f"{type(obj).__name__} {getattr(obj, '__qualname__', '')}".rstrip()
        )


def validate_learner_class(obj: Any, name: str) -> None:
    """A learner plugin is a subclass of :class:`hri.learner_api.Learner`."""
    from hri.learner_api import Learner

    if not (isinstance(obj, type) and issubclass(obj, Learner)):
        raise PluginLoadError(
            f"learner {name!r}: expected a subclass of hri.learner_api.Learner, got "
            f"{type(obj).__name__} {getattr(obj, '__qualname__', '')}".rstrip()
        )


def validate_segmenter(obj: Any, name: str) -> None:
    """A segmenter plugin is a Python function ``(demos, out, *, n_states, seed) -> Path``."""
    import inspect

    ok = inspect.isfunction(obj)
    if ok:
        try:
            inspect.signature(obj).bind("demos.npz", "out.json", n_states=None, seed=0)
        except TypeError:
            ok = False
    if not ok:
        raise PluginLoadError(
            f"segmenter {name!r}: expected a function segment_file(demos, out, *, n_states, seed), "
            f"got {type(obj).__name__} {getattr(obj, '__qualname__', '')}".rstrip()
        )
