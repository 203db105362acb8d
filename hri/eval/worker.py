"""The code that executes one run, in whichever process or Ray worker gets it.

A task and its outcome are plain dicts of builtins, so they pickle across
process pools and Ray without importing anything from the parent. A worker
never writes to the store: it returns the outcome, and the parent writes it in
one transaction (see :mod:`hri.eval.store`).
"""

from __future__ import annotations

import logging
import math
import os
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from hri.eval.expand import resolve_target

__all__ = ["DEFAULT_RUN_FN", "execute_run", "failed_outcome", "to_builtin"]

#: the run function: ``(scenario, seed, *, run_id) -> RunResult`` with ``.rows`` and ``.summary``
DEFAULT_RUN_FN = "hri.runner:run_scenario"


def to_builtin(value: Any) -> Any:
    """``value`` as JSON/SQLite-friendly builtins (numpy scalars -> int/float, NaN kept)."""
    if isinstance(value, dict):
        return {str(k): to_builtin(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_builtin(v) for v in value]
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    item = getattr(value, "item", None)  # numpy scalar / 0-d array
    if callable(item):
        try:
            return to_builtin(item())
        except (TypeError, ValueError):
            pass
    if isinstance(value, float) and math.isnan(value):
        return value
    return str(value)


class _Collect(logging.Handler):
    """Keeps the formatted log records of one run."""

    def __init__(self) -> None:
        super().__init__(level=logging.WARNING)
        self.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        try:
            self.lines.append(self.format(record))
        except Exception:  # a record that cannot be formatted must not fail the run
            self.lines.append(f"{record.levelname} {record.name}: <unformattable record>")


@contextmanager
def _capture_logs() -> Iterator[_Collect]:
    """Collect the run's log warnings instead of letting them interleave with the progress bar.

    A handler on the root logger also stops :data:`logging.lastResort` from
    printing records of libraries (e.g. hmmlearn) that log without handlers;
    handlers the caller configured still receive everything.
    """
    handler = _Collect()
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        yield handler
    finally:
        root.removeHandler(handler)


@contextmanager
def _imports(allowed: bool) -> Iterator[None]:
    """Let this run's scenario name ``package.module:Attr`` plugins if the parent allowed it
    (``--allow-import``), also on a Ray worker that does not share the parent's environment."""
    from hri.registry import ALLOW_IMPORT_ENV

    old = os.environ.get(ALLOW_IMPORT_ENV)
    if allowed:
        os.environ[ALLOW_IMPORT_ENV] = "1"
    try:
        yield
    finally:
        if allowed:
            if old is None:
                os.environ.pop(ALLOW_IMPORT_ENV, None)
            else:
                os.environ[ALLOW_IMPORT_ENV] = old


def execute_run(task: dict[str, Any]) -> dict[str, Any]:
    """Run one task and return its outcome; never raises for an error of the run itself.

    ``task`` keys: ``run_id``, ``scenario`` (resolved dict), ``source`` (for
    error messages), ``seed``, ``run_fn`` and ``scenario_fn`` (``"module:function"``;
    ``scenario_fn`` may be ``None`` to pass the dict itself).

    Returns a dict with ``run_id``, ``status`` (``"done"`` or ``"failed"``),
    ``rows`` (one dict per episode), ``summary``, ``error`` (a traceback or
    ``None``), ``log`` (the run's log warnings, one per line), ``started`` and
    ``finished`` (Unix seconds) and ``pid``.
    """
    started = time.time()
    cpu0 = time.process_time()
    outcome: dict[str, Any] = {
        "run_id": task["run_id"],
        "status": "failed",
        "rows": [],
        "summary": {},
        "error": None,
        "log": "",
        "started": started,
        "finished": started,
        "pid": os.getpid(),
    }
    with _capture_logs() as logs, _imports(bool(task.get("allow_import"))):
        try:
            run_fn = resolve_target(task["run_fn"])
            data = task["scenario"]
            if task.get("scenario_fn"):
                source = task.get("source", "<study>")
                scenario = resolve_target(task["scenario_fn"])(data, source)
            else:
                scenario = data
            kwargs = task.get("run_kwargs") or {}
            result = run_fn(scenario, task["seed"], run_id=task["run_id"], **kwargs)
            rows = [to_builtin(dict(r)) for r in result.rows]
            if not rows:
                raise ValueError(f"{task['run_fn']} returned no episodes")
            outcome.update(rows=rows, summary=to_builtin(dict(result.summary)), status="done")
        except Exception:  # a failing run is data: record it and let the study go on
            outcome["error"] = traceback.format_exc()
            outcome["rows"] = []
    outcome["log"] = "\n".join(logs.lines)
    outcome["finished"] = time.time()
    outcome["cpu_seconds"] = time.process_time() - cpu0
    return outcome


def failed_outcome(task: dict[str, Any], error: str) -> dict[str, Any]:
    """The outcome of a task whose worker could not report one (it died, or Ray failed it)."""
    now = time.time()
    return {
        "run_id": task["run_id"],
        "status": "failed",
        "rows": [],
        "summary": {},
        "error": error,
        "log": "",
        "started": None,
        "finished": now,
        "cpu_seconds": None,
        "pid": None,
    }
