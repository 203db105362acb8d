"""What ``hri list`` printed about each installed plugin, kept between runs.

Describing a plugin means importing its module (numpy, Gymnasium, PettingZoo, the plugin's
own code) and building its pydantic options model: most of ``hri list``'s time. What is
printed depends only on the installed code, so each installed plugin's lines and data are
stored in one JSON file per Python environment (per ``sys.prefix``) in the user's cache directory
(``$HRI_CACHE_DIR``, else ``$XDG_CACHE_HOME/hri``, else ``~/.cache/hri``), and used again
only while nothing they depend on has changed:

- the environment: ``sys.prefix``, the Python version, and the modification time of every
  site-packages directory (installing, upgrading or removing a distribution changes it);
- the plugin's entry: group, id, ``module:attr`` target and distribution;
- the size and modification time of every file of the plugin's top-level package and of
  ``hri`` itself (an edited source file in an editable install is seen at once).

Plugins registered in-process and plugins that fail to load are never stored, so an error
is always the current one. A plugin whose options come from a third, editable-installed
package is not tracked through that package: set ``HRI_NO_CACHE=1`` to describe every plugin
afresh. An unreadable or unwritable cache is ignored (the listing is then computed as if
there were none).
"""

from __future__ import annotations

import hashlib
import json
import os
import site
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hri.registry import Entry

__all__ = ["NO_CACHE_ENV", "CACHE_DIR_ENV", "PluginCache"]

CACHE_DIR_ENV = "HRI_CACHE_DIR"
NO_CACHE_ENV = "HRI_NO_CACHE"
FORMAT = 1  # bump when what a record holds changes


def cache_dir() -> Path | None:
    """Where the records are kept; None (no cache) when there is no absolute place for them
    (no home directory: ``~`` would be a folder named ``~`` here)."""
    if os.environ.get(CACHE_DIR_ENV):
        return Path(os.environ[CACHE_DIR_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hri" if os.path.isabs(base) else None


def _digest(parts: list[str]) -> str:
    return hashlib.sha256("\0".join(parts).encode("utf-8", "surrogatepass")).hexdigest()[:24]


def _environment_key() -> str:
    parts = [str(FORMAT), sys.prefix, sys.version]
    dirs = set(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        dirs.add(site.getusersitepackages())
    for d in sorted(dirs):
        try:
            parts.append(f"{d}:{os.stat(d).st_mtime_ns}")
        except OSError:
            parts.append(f"{d}:-")
    return _digest(parts)


def _files_key(roots: list[str]) -> list[str]:
    """``path:size:mtime`` of every file under ``roots`` (``__pycache__`` aside), sorted."""
    out = []
    stack = list(roots)
    while stack:
        path = stack.pop()
        try:
            if not os.path.isdir(path):
                st = os.stat(path)
                out.append(f"{path}:{st.st_size}:{st.st_mtime_ns}")
                continue
            with os.scandir(path) as it:
                for e in it:
                    if e.is_dir():
                        if e.name != "__pycache__":
                            stack.append(e.path)
                    else:
                        st = e.stat()
                        out.append(f"{e.path}:{st.st_size}:{st.st_mtime_ns}")
        except OSError:
            out.append(f"{path}:-")
    return sorted(out)


def _package_roots(top: str) -> list[str] | None:
    """Where the top-level module ``top`` lives, found without importing it; None if unknown."""
    import importlib.util

    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if spec.submodule_search_locations:
        return list(spec.submodule_search_locations)
    return [spec.origin] if spec.origin and os.path.exists(spec.origin) else None


class PluginCache:
    """The stored records of one environment; :meth:`get` describes a plugin, from the store
    while it is current, else by ``describe`` (and keeps the new record for :meth:`save`)."""

    def __init__(self) -> None:
        self.enabled = os.environ.get(NO_CACHE_ENV, "").strip() in ("", "0", "false", "False")
        self._packages: dict[str, str | None] = {}
        self._records: dict[str, Any] = {}
        self._dirty = False
        self.hits = self.misses = 0
        where = cache_dir() if self.enabled else None
        self.enabled = where is not None
        if where is not None:
            # one file per environment, replaced when the environment changes
            self.path = where / f"plugins-{_digest([sys.prefix])}.json"
            self._environment = _environment_key()
            try:
                data = json.loads(self.path.read_text(encoding="utf-8"))
                if isinstance(data, dict) and data.get("environment") == self._environment:
                    records = data.get("records")
                    self._records = records if isinstance(records, dict) else {}
            except (OSError, ValueError):
                pass

    def _package_key(self, top: str) -> str | None:
        if top not in self._packages:
            roots = _package_roots(top)
            own = _package_roots("hri")
            self._packages[top] = (
                None if roots is None or own is None else _digest(_files_key(roots + own))
            )
        return self._packages[top]

    def _key(self, group: str, entry: Entry) -> tuple[str, str] | None:
        """``(record key, fingerprint)``, or None for a plugin that is never stored."""
        if not isinstance(entry.target, str) or entry.distribution == "<registered>":
            return None
        top = entry.target.partition(":")[0].split(".")[0]
        pkg = self._package_key(top)
        if pkg is None:
            return None
        return _digest([group, entry.name, entry.target, entry.distribution]), pkg

    def get(
        self, group: str, entry: Entry, describe: Callable[[], dict[str, Any]]
    ) -> dict[str, Any]:
        """The record of one plugin (``describe()`` makes one; a record with ``"error"`` is
        never stored)."""
        key = self._key(group, entry) if self.enabled else None
        if key is not None:
            stored = self._records.get(key[0])
            if isinstance(stored, dict) and stored.get("fingerprint") == key[1]:
                self.hits += 1
                return stored["record"]
        self.misses += 1
        record = describe()
        if key is not None and "error" not in record.get("data", {}):
            self._records[key[0]] = {"fingerprint": key[1], "record": record}
            self._dirty = True
        return record

    def save(self) -> None:
        """Write the records back (atomically) if any is new; errors are ignored."""
        if not (self.enabled and self._dirty):
            return
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            tmp = self.path.with_name(f"{self.path.name}.{os.getpid()}.tmp")
            data = {"environment": self._environment, "records": self._records}
            tmp.write_text(json.dumps(data), encoding="utf-8")
            os.replace(tmp, self.path)
            self._dirty = False
        except OSError:
            pass
