"""Which code made a result: a digest of the file that defines each plugin a run uses.

Resuming keeps a finished run keyed on its scenario and seed (``hri run``'s run.json, a
study's store). A plugin whose code was edited since (the usual case while writing a
tutor-policy plugin) would then mix results of the old code with those of the new one
without a word. So the runs record, per plugin, the SHA-256 of its source files (every
``.py`` of the package directory that holds the plugin's module, or its one file), and a
resume compares: ``hri run`` refuses a directory made by other code (``--force`` runs it
again), ``hri eval`` says which finished runs it reuses from earlier code.

The files are found without importing anything (the parent of a study imports no plugin).
An edit outside the plugin's package directory (a module of another package it imports)
is not seen, nor is an upgrade of a library.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["changed_plugins", "module_file", "plugin_code", "plugins_of_scenario", "source_files"]


def module_file(module: str) -> Path | None:
    """The source file of ``module`` (``a.b.c``), found without importing it: from
    ``sys.modules`` if loaded, else under the location the import system gives its top-level
    package (an editable install's finder included; finding a top-level name imports
    nothing)."""
    loaded = sys.modules.get(module)
    path = getattr(loaded, "__file__", None) if loaded is not None else None
    if path:
        return Path(path)
    parts = module.split(".")
    if not all(p.isidentifier() for p in parts):
        return None
    try:
        spec = importlib.util.find_spec(parts[0])
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if not spec.submodule_search_locations:  # a one-file module
        return Path(spec.origin) if len(parts) == 1 and spec.origin else None
    for root in spec.submodule_search_locations:
        base = Path(root).joinpath(*parts[1:])
        for candidate in (base / "__init__.py", base.with_suffix(".py")):
            if candidate.is_file():
                return candidate
    return None


def source_files(module: str) -> list[Path]:
    """The files whose code a plugin of ``module`` runs, as far as can be told without
    importing: every ``.py`` of the package directory that holds it (a package's
    ``__init__`` usually only re-exports: ``agents.skills:SkillLearner`` is defined in
    ``agents/skills/learner.py``), or the module's own file when it is not in a package."""
    path = module_file(module)
    if path is None:
        return []
    if not (path.parent / "__init__.py").is_file():
        return [path]
    return sorted(p for p in path.parent.rglob("*.py") if "__pycache__" not in p.parts)


def _module_of(group: str, plugin_id: str) -> str | None:
    if ":" in plugin_id:
        return plugin_id.split(":", 1)[0]
    from hri import registry

    entry = registry.entries(group).get(plugin_id)
    if entry is None:
        return None
    if isinstance(entry.target, str):
        return entry.target.split(":", 1)[0]
    return getattr(entry.target, "__module__", None)


def plugin_code(plugins: Iterable[tuple[str, str]]) -> dict[str, str]:
    """``"group id"`` -> SHA-256 of the plugin's :func:`source_files`, for each ``(group, id)``
    whose files are found (a plugin defined in a notebook or an unreadable file is left out)."""
    out: dict[str, str] = {}
    for group, plugin_id in plugins:
        module = _module_of(group, plugin_id)
        files = source_files(module) if module else []
        if not files:
            continue
        digest = hashlib.sha256()
        try:
            for path in files:
                digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
        except OSError:
            continue
        out[f"{group.removeprefix('hri.')} {plugin_id}"] = digest.hexdigest()
    return dict(sorted(out.items()))


def plugins_of_scenario(scenario: Any) -> list[tuple[str, str]]:
    """``(group, id)`` of the scene, every tutor and the learner of a scenario: a validated
    :class:`~hri.scenario.Scenario`, or the resolved dict a study stores for each run.
    A KeyError/TypeError for a dict of another shape (a custom scenario function's)."""
    data = scenario if isinstance(scenario, dict) else scenario.model_dump()
    found = [("hri.scenes", data["scene"]["id"])]
    found.append(("hri.learners", (data.get("learner") or {}).get("id", "random")))
    found += [("hri.tutors", t["id"]) for t in data.get("tutors") or []]
    return sorted(set(found))


def changed_plugins(recorded: Any, now: dict[str, str]) -> list[str]:
    """The plugins whose file differs from the one ``recorded`` (plugins either side does not
    name are not compared: a run.json from before this record names none)."""
    if not isinstance(recorded, dict):
        return []
    return sorted(k for k, sha in now.items() if k in recorded and recorded[k] != sha)
