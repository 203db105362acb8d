"""Warm worker processes: a forkserver that has imported what the study's runs need.

A spawned worker starts a fresh interpreter and imports numpy, gymnasium, the plugins and
their libraries (the combined learner's HMM segmentation pulls in scikit-learn and
hmmlearn) before its first run: about 3 s, during which two cores run nothing. With the
``forkserver`` start method, one server process does those imports once, *while the
parent is still reading and validating the study*, and every worker is then forked from it
ready to run. Workers still inherit nothing from the parent (no generators, files or
threads): the server is a fresh interpreter too, and it only imports modules.

What to import: ``hri.runner`` and ``hri.eval.worker``, the modules of the plugins the
study names (read from its TOML files without importing anything), and the modules each
plugin class declares in ``worker_preload`` (:class:`hri.learner_api.Learner`). A plugin
this misses is imported by the worker on demand, as before: preloading only moves work.

The server is started once per process (:func:`start`); importing this module *in the
server* (it is the server's preload) does the imports listed in :data:`PLUGINS_ENV`.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import tomllib
from pathlib import Path
from typing import Any

__all__ = ["CONTEXT", "PLUGINS_ENV", "context", "plugins_of_study", "start"]

#: the start method of the local pool: forkserver where the platform has it, else spawn
CONTEXT = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
#: the plugins the forkserver imports, as ``group=id`` entries separated by ``;``
PLUGINS_ENV = "HRI_WORKER_PLUGINS"
_GROUPS = {"scene": "hri.scenes", "tutors": "hri.tutors", "learner": "hri.learners"}
#: the plugins the running server preloaded
_preloaded: set[tuple[str, str]] = set()


def context() -> Any:
    """The multiprocessing context of the local pool (:data:`CONTEXT`)."""
    return multiprocessing.get_context(CONTEXT)


def plugins_of_study(spec_path: str | Path) -> list[tuple[str, str]]:
    """``(group, id)`` of every plugin the study's files name, best effort and import-free.

    Reads the spec's ``scenarios`` and each scenario's ``scene.id``, ``tutors[].id`` and
    ``learner.id``, plus string values of ``*.id`` keys in the spec's ``grid``,
    ``overrides`` and conditions' ``set``. Anything unreadable is skipped: the study's
    own validation reports it properly.
    """
    found: set[tuple[str, str]] = set()
    try:
        spec_path = Path(spec_path)
        spec = tomllib.loads(spec_path.read_text())
        for name in spec.get("scenarios", []):
            try:
                sc = tomllib.loads((spec_path.parent / name).read_text())
            except (OSError, tomllib.TOMLDecodeError, TypeError):
                continue
            _add(found, "scene", sc.get("scene", {}).get("id"))
            _add(found, "learner", sc.get("learner", {}).get("id"))
            for tutor in sc.get("tutors", []):
                _add(found, "tutors", tutor.get("id") if isinstance(tutor, dict) else None)
        tables = [spec.get("grid", {}), spec.get("overrides", {})]
        tables += [c.get("set", {}) for c in spec.get("conditions", []) if isinstance(c, dict)]
        for table in tables:
            for key, value in table.items() if isinstance(table, dict) else ():
                parts = str(key).split(".")
                if parts[-1] == "id" and parts[0] in _GROUPS:
                    for v in value if isinstance(value, list) else [value]:
                        _add(found, parts[0], v)
    except (OSError, tomllib.TOMLDecodeError, AttributeError, TypeError):
        pass
    return sorted(found)


def _add(found: set[tuple[str, str]], kind: str, plugin_id: Any) -> None:
    if isinstance(plugin_id, str) and plugin_id and ":" not in plugin_id:
        found.add((_GROUPS[kind], plugin_id))


def start(plugins: list[tuple[str, str]]) -> bool:
    """Start this process's forkserver preloading ``plugins``; False where there is none.

    Returns at once: the server imports in the background while the caller goes on. The
    server (and so every worker forked from it) starts with SIGINT blocked, so a Ctrl-C
    while a worker is still starting cannot kill it with a traceback (the pool's
    initializer then ignores SIGINT; the parent stops the pool). A server already running
    is kept if it preloaded these plugins, else replaced by one that does.
    """
    if CONTEXT != "forkserver":
        return False
    from multiprocessing import forkserver

    global _preloaded
    server = getattr(forkserver, "_forkserver", None)
    running = server is not None and getattr(server, "_forkserver_pid", None) is not None
    if running and not set(plugins) <= _preloaded:
        # a server that preloaded another study's plugins: start one for this study (a pool
        # of the earlier study has been shut down; workers already forked are unaffected)
        stop = getattr(server, "_stop", None)
        if stop is None:  # pragma: no cover - a Python without it: workers import on demand
            return True
        stop()
        running = False
    if running:
        return True
    _preloaded = set(plugins)
    ctx = context()
    ctx.set_forkserver_preload(["hri.eval.warm"])
    old_env = os.environ.get(PLUGINS_ENV)
    os.environ[PLUGINS_ENV] = ";".join(f"{g}={n}" for g, n in plugins)
    mask = getattr(signal, "pthread_sigmask", None)
    old_mask = mask(signal.SIG_BLOCK, {signal.SIGINT}) if mask else None
    try:
        forkserver.ensure_running()
    finally:
        if mask:
            mask(signal.SIG_SETMASK, old_mask)
        if old_env is None:
            os.environ.pop(PLUGINS_ENV, None)
        else:
            os.environ[PLUGINS_ENV] = old_env
    return True


def die_with_parent() -> None:
    """Linux: be sent SIGTERM when the process that started this one dies, whatever kills
    it. A SIGKILL of ``hri eval`` left its forkserver and workers running for good, holding
    memory and cores; its own Ctrl-C and SIGTERM stop the pool as before. A no-op
    elsewhere."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        parent = os.getppid()
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
            return
        if os.getppid() != parent:  # the parent died before the request: go too
            os.kill(os.getpid(), signal.SIGTERM)
    except (OSError, AttributeError):  # pragma: no cover - no libc prctl: nothing to do
        pass


#: prctl's request number (linux/prctl.h)
_PR_SET_PDEATHSIG = 1


def _preload_in_server() -> None:
    """What the server imports (this module is its preload); never raises."""
    if multiprocessing.current_process().name != "MainProcess" or PLUGINS_ENV not in os.environ:
        return  # imported by a worker or by the parent: nothing to do
    die_with_parent()  # the study's process: its workers die with this server in turn
    import importlib

    try:
        import hri.eval.worker  # noqa: F401
        import hri.runner  # noqa: F401
        from hri import registry

        for entry in os.environ[PLUGINS_ENV].split(";"):
            group, _, name = entry.partition("=")
            try:
                plugin = registry.load(group, name, allow_import=False)
                for module in getattr(plugin, "worker_preload", ()):
                    importlib.import_module(module)
            except Exception:  # a broken plugin fails in its run, with its own message
                continue
    except Exception:  # pragma: no cover - the server must start whatever happens here
        pass
    except KeyboardInterrupt:  # a Ctrl-C while it imports: stop preloading, quietly (the
        pass  # parent ends the study; a worker would import what it needs on demand)


_preload_in_server()
