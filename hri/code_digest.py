"""Which code made a result: a digest of the file that defines each plugin a run uses.

Resuming keeps a finished run keyed on its scenario and seed (``hri run``'s run.json, a
study's store). A plugin whose code was edited since (the usual case while writing a
tutor-policy plugin) would then mix results of the old code with those of the new one
without a word. So the runs record, per plugin, the SHA-256 of the source file that
defines it, and a resume compares: ``hri run`` refuses a directory made by other code
(``--force`` runs it again), ``hri eval`` says which finished runs it reuses from earlier
code.

The file is found on ``sys.path`` from the module's name, without importing anything: the
parent of a study imports no plugin. Only that one file is read: an edit to a module the
plugin imports is not seen, nor is an upgrade of a library.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["changed_plugins", "module_file", "plugin_code", "plugins_of_scenario"]


def module_file(module: str) -> Path | None:
    """The source file of ``module`` (``a.b.c``), found on ``sys.path`` without importing."""
    loaded = sys.modules.get(module)
    path = getattr(loaded, "__file__", None) if loaded is not None else None
    if path:
        return Path(path)
    parts = module.split(".")
    if not all(p.isidentifier() for p in parts):
        return None
    for root in sys.path:
        base = Path(root or ".").joinpath(*parts)
        for candidate in (base.with_suffix(".py"), base / "__init__.py"):
            if candidate.is_file():
                return candidate
    return None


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
    """``"group id"`` -> SHA-256 of the file defining the plugin, for each ``(group, id)``
    whose file is found (a plugin defined in a notebook or an unreadable file is left out)."""
    out: dict[str, str] = {}
    for group, plugin_id in plugins:
        module = _module_of(group, plugin_id)
        path = module_file(module) if module else None
        if path is None:
            continue
        try:
            out[f"{group.removeprefix('hri.')} {plugin_id}"] = hashlib.sha256(
                path.read_bytes()
            ).hexdigest()
        except OSError:
            continue
    return dict(sorted(out.items()))


def plugins_of_scenario(scenario: Any) -> list[tuple[str, str]]:
    """``(group, id)`` of the scene, every tutor and the learner of a validated scenario."""
    found = [("hri.scenes", scenario.scene.id), ("hri.learners", scenario.learner.id)]
    found += [("hri.tutors", t.id) for t in scenario.tutors]
    return sorted(set(found))


def changed_plugins(recorded: Any, now: dict[str, str]) -> list[str]:
    """The plugins whose file differs from the one ``recorded`` (plugins either side does not
    name are not compared: a run.json from before this record names none)."""
    if not isinstance(recorded, dict):
        return []
    return sorted(k for k, sha in now.items() if k in recorded and recorded[k] != sha)
