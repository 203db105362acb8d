"""Run a study: expand the spec, skip what the store already holds, run the rest.

The parent process alone writes the store, one transaction per finished run,
so killing ``hri eval`` at any moment and starting it again loses no finished
run and repeats none. Runs that raise are recorded as failed (with their
traceback) and retried on the next start; the study goes on without them.
"""

from __future__ import annotations

import re
import sys
import threading
import time
import warnings
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from hri import registry
from hri.code_digest import changed_plugins, plugin_code, plugins_of_scenario
from hri.errors import OptionError, ScenarioError
from hri.eval import warm
from hri.eval.backends import check_backend, run_tasks
from hri.eval.data import load_results
from hri.eval.expand import DEFAULT_SCENARIO_FN, RunSpec, Study, expand_study, resolve_target
from hri.eval.metrics import CellSummary, format_table, summarise_cells
from hri.eval.spec import CONFIRM_RUNS
from hri.eval.store import Store
from hri.eval.worker import DEFAULT_RUN_FN

__all__ = ["MAX_WORKERS", "NOMINAL_STEPS_PER_SECOND", "StudyResult", "check_study", "run_study"]

#: the most parallel runs ``hri eval`` starts
MAX_WORKERS = 256
#: the step rate behind the time estimate printed before a study starts (per worker; a
#: grid scene with a tabular learner; the progress bar's ETA then measures the real one)
NOMINAL_STEPS_PER_SECOND = 2_000


@dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` did. ``exit_code`` is 0 when every run is done, 1 otherwise."""

    out_dir: Path
    planned: int
    reused: int
    ran: int
    done: int
    failed: int
    seconds: float
    cells: list[CellSummary]
    csv_path: Path

    @property
    def exit_code(self) -> int:
        return 0 if self.done == self.planned else 1


def run_study(
    spec_path: str | Path,
    out_dir: str | Path,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    force: bool = False,
    progress: bool = True,
    *,
    run_fn: str = DEFAULT_RUN_FN,
    scenario_fn: str | None = DEFAULT_SCENARIO_FN,
    yes: bool = False,
    run_kwargs: dict[str, Any] | None = None,
    prefetch: tuple[str, ...] = (),
) -> StudyResult:
    """Run every run of the study ``spec_path`` that ``out_dir`` does not hold yet.

    Parameters
    ----------
    spec_path : a study spec TOML file (``docs/studies.md``).
    out_dir : the study directory; created, or resumed if it holds this study.
    workers : parallel runs (1 runs in this process).
    backend : ``"local"`` (a process pool forked from a server that preloaded the study's
        modules, :mod:`hri.eval.warm`) or ``"ray"``
        (a local Ray instance with ``num_cpus=workers``, or the cluster at ``address``).
    force : accept a changed spec (or changed scenario files) in an existing directory;
        finished runs that are still planned are kept.
    progress : draw a progress bar on stderr and print the summary table on stdout.
    run_fn, scenario_fn : ``"module:function"`` of the run function
        ``(scenario, seed, *, run_id) -> RunResult`` and of the function that turns a
        resolved scenario dict into its argument (``None``: pass the dict).
    yes : run a study of more than :data:`~hri.eval.spec.CONFIRM_RUNS` runs (else refused).
    run_kwargs : extra keyword arguments of every call of the run function (builtins: they
        travel with each task to its worker), e.g. ``hri eval --log-steps``'s.
    prefetch : modules to import in a background thread while a pool runs the runs (``hri
        eval``: the report's, so that the report does not start with a second of imports
        after the last run); ignored with one worker, whose runs share this process.

    Raises :class:`~hri.errors.ScenarioError` for an invalid spec, a changed one
    without ``force``, a study too large, or an unusable store; a run that raises
    does not raise here.
    """
    t0 = time.perf_counter()
    if not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS:
        raise OptionError(f"workers must be a positive integer <= {MAX_WORKERS}, got {workers!r}")
    if backend == "local" and workers > 1:  # the pool's server imports while we validate
        warm.start(warm.plugins_of_study(spec_path))
    resolve_target(run_fn)  # a wrong run function is an error of the call, not of every run
    study = expand_study(
        spec_path, scenario_fn=scenario_fn, confirm_above=None if yes else CONFIRM_RUNS
    )
    check_backend(workers=workers, backend=backend, address=address)  # before DIR is touched
    store = Store(out_dir)
    store.refuse_foreign_results()
    prefetching = _import_in_background(prefetch) if workers > 1 and prefetch else None
    try:
        with store.lock():
            reused, todo, csv_path = _run(
                study,
                store,
                workers,
                backend,
                address,
                force,
                progress,
                run_fn,
                scenario_fn,
                run_kwargs or {},
            )
    finally:
        if prefetching is not None:  # done by the time we return (it only imports)
            prefetching.join()
    results = load_results(out_dir)
    cells = summarise_cells(results)
    n_done = sum(r.status == "done" for r in results.runs)
    n_failed = sum(r.status == "failed" for r in results.runs)
    result = StudyResult(
        out_dir=Path(out_dir),
        planned=len(study.runs),
        reused=reused,
        ran=len(todo),
        done=n_done,
        failed=n_failed,
        seconds=time.perf_counter() - t0,
        cells=cells,
        csv_path=csv_path,
    )
    if progress:
        print(format_table(cells, results.report.final_window))
        print(
            f"{n_done}/{len(study.runs)} runs done ({reused} reused, {len(todo)} run now), "
            f"{n_failed} failed, {result.seconds:.1f} s; episodes in {csv_path}"
        )
        if n_failed:
            for line in _failure_lines(results.runs):
                print(line)
            print(f"failed runs keep their traceback in {store.path} (table runs, column error)")
    return result


#: a traceback's line that names its exception: ``pkg.mod.SomeError: why``
_EXCEPTION_LINE = re.compile(r"^[A-Za-z_][\w.]*(Error|Exception|Exit|Interrupt)\b")


def _failure_lines(runs: list[Any], most: int = 3) -> list[str]:
    """What the failed runs died of: each distinct last line of their tracebacks, with how
    many runs and one run id (the reason was only in the store's runs.error)."""
    by_reason: dict[str, list[str]] = {}
    for run in runs:
        if run.status == "failed":
            lines = [ln.strip() for ln in (run.error or "").strip().splitlines() if ln.strip()]
            # the exception's own line (a pydantic error ends with a link, not the reason)
            named = [ln for ln in lines if _EXCEPTION_LINE.match(ln)]
            reason = (named or lines or ["no error recorded"])[-1]
            by_reason.setdefault(reason[:300], []).append(run.run_id)
    out = [
        f"  {len(ids)} run(s) failed with {reason} (e.g. {ids[0]})"
        for reason, ids in list(by_reason.items())[:most]
    ]
    if len(by_reason) > most:
        out.append(f"  ... and {len(by_reason) - most} other reason(s)")
    return out


def _run(
    study: Study,
    store: Store,
    workers: int,
    backend: str,
    address: str | None,
    force: bool,
    progress: bool,
    run_fn: str,
    scenario_fn: str | None,
    run_kwargs: dict[str, Any],
) -> tuple[int, list[RunSpec], Path]:
    """Record the plan, run what is not done, export the CSV; return (reused, ran, csv path)."""
    out_dir = store.out_dir
    conn = store.connect()
    try:
        store.init_study(conn, study, force=force)
        finished = store.finished(conn)
        broken = store.incomplete(conn)
        for run_id, *_ in broken:  # rows lost behind our back: run it again
            finished.pop(run_id, None)
        if broken and progress:
            run_id, want, got = broken[0]
            print(
                f"{store.path}: {len(broken)} finished run(s) lost episodes (e.g. {run_id}: "
                f"{got} of {want} rows); running them again",
                file=sys.stderr,
            )
        if progress:
            print(_size_line(study, workers), file=sys.stderr)
        todo = [r for r in study.runs if finished.get(r.run_id) != "done"]
        reused = len(study.runs) - len(todo)
        code = _CodeOf()
        if reused:
            _say_stale(
                store,
                conn,
                [r for r in study.runs if finished.get(r.run_id) == "done"],
                code,
                progress,
            )
        retried = sum(finished.get(r.run_id) == "failed" for r in todo)
        if progress and (reused or retried):
            print(
                f"{out_dir}: resuming: {reused} of {len(study.runs)} runs already done"
                + (f", retrying {retried} failed" if retried else ""),
                file=sys.stderr,
            )
        by_id = {r.run_id: r for r in todo}
        tasks = [
            {
                "run_id": r.run_id,
                "cell": r.cell.label,  # runs of a cell cost about the same (hri.eval.schedule)
                "scenario": r.scenario,
                "source": r.source,
                "seed": r.seed,
                "run_fn": run_fn,
                "scenario_fn": scenario_fn,
                "run_kwargs": run_kwargs,
                "allow_import": registry.imports_allowed(),
            }
            for r in todo
        ]
        bar = tqdm(
            total=len(study.runs),
            initial=reused,
            desc=study.spec.name,
            unit="run",
            file=sys.stderr,
            disable=not progress,
            dynamic_ncols=True,
        )
        counts = {"failed": 0, "log": 0}
        outcomes = run_tasks(tasks, workers=workers, backend=backend, address=address)
        try:
            # closing: an interrupt (Ctrl-C, SIGTERM) shuts the pool or Ray down at once
            with closing(outcomes):
                _record_all(outcomes, by_id, store, conn, bar, counts, code)
        finally:
            bar.close()
        logged = counts["log"]
        csv_path = store.export_csv(conn)
    finally:
        conn.close()
    if progress and logged:
        print(
            f"{logged} runs logged warnings; they are in {store.path} (table runs, column log)",
            file=sys.stderr,
        )
    return reused, todo, csv_path


def _import_in_background(modules: tuple[str, ...]) -> threading.Thread:
    """Import ``modules`` in a thread: this process mostly waits on the pool (the GIL is
    free), and a core is idle while the pool's server preloads. An error is left for the
    real import to report."""
    import importlib

    def run() -> None:
        for name in modules:
            try:
                importlib.import_module(name)
            except Exception:  # the caller's own import says what is wrong
                continue

    thread = threading.Thread(target=run, name="hri-prefetch")
    thread.start()
    return thread


class _CodeOf:
    """The digest of a resolved scenario's plugin files, read once per set of plugins."""

    def __init__(self) -> None:
        self._memo: dict[tuple, dict[str, str]] = {}

    def __call__(self, scenario: dict[str, Any]) -> dict[str, str]:
        try:
            key = tuple(plugins_of_scenario(scenario))
        except (KeyError, TypeError, AttributeError):  # a custom scenario function's dict
            return {}
        if key not in self._memo:
            self._memo[key] = plugin_code(key)
        return self._memo[key]


def _say_stale(store, conn, reused: list[RunSpec], code: _CodeOf, progress: bool) -> None:
    """Say which reused runs were made by other code of a plugin (its source changed since)."""
    recorded = store.run_code(conn)
    stale: dict[str, int] = {}
    for run in reused:
        for plugin in changed_plugins(recorded.get(run.run_id), code(run.scenario)):
            stale[plugin] = stale.get(plugin, 0) + 1
    if not stale:
        return
    what = ", ".join(f"{n} by earlier code of {plugin}" for plugin, n in sorted(stale.items()))
    message = (
        f"{store.out_dir}: of the finished runs it reuses, {what} (its source changed "
        "since); they are kept as they are: for results of this code, run the study into "
        "another --out"
    )
    if progress:
        print(message, file=sys.stderr)
    else:
        warnings.warn(message, stacklevel=3)


def _record_all(outcomes, by_id, store, conn, bar, counts: dict[str, int], code=None) -> None:
    for outcome in outcomes:
        spec = by_id[outcome["run_id"]]
        run_code = code(spec.scenario) if code is not None and outcome["status"] == "done" else None
        store.record(conn, outcome, spec.cell, spec.seed, run_code)
        counts["failed"] += outcome["status"] != "done"
        counts["log"] += bool(outcome.get("log"))
        bar.update(1)
        bar.set_postfix(failed=counts["failed"], refresh=False)


def _max_steps(scenario: dict[str, Any]) -> int | None:
    """A resolved scenario's step limit per episode (its budget, else its scene's default)."""
    steps = scenario.get("budget", {}).get("max_steps")
    if steps is not None:
        return int(steps)
    try:
        factory = registry.load("hri.scenes", scenario["scene"]["id"])
        options = {**factory.presets, **scenario["scene"].get("options", {})}
        return int(
            options.get("max_cycles", factory.options_model().model_fields["max_cycles"].default)
        )
    except Exception:  # a custom scenario function's dict: no estimate
        return None


def _size_line(study: Study, workers: int) -> str:
    """The study's size and a rough time estimate, printed before it starts."""
    episodes = steps = 0
    known = True
    for run in study.runs:
        budget = run.scenario.get("budget", {})
        n = int(budget.get("demo_episodes", 0)) + int(budget.get("practice_episodes", 20))
        episodes += n
        per = _max_steps(run.scenario)
        known = known and per is not None
        steps += n * (per or 0)
    line = (
        f"{study.spec.name}: {len(study.runs)} runs ({len(study.cells)} cells x seeds), "
        f"at most {episodes} episodes"
    )
    if known and steps:
        seconds = steps / (NOMINAL_STEPS_PER_SECOND * workers)
        line += (
            f" and {steps} steps; at most ~{_duration(seconds)} on {workers} worker(s) at "
            f"{NOMINAL_STEPS_PER_SECOND} steps/s each (episodes that end early take less)"
        )
    return line


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def check_study(out_dir: str | Path) -> list[tuple[str, int, int]]:
    """``hri eval --check``: the done runs of ``out_dir`` whose episodes are incomplete."""
    store = Store(out_dir)
    if not store.exists():
        raise ScenarioError(f"{out_dir}: no study store ({store.path} does not exist)")
    conn = store.connect()
    try:
        return store.incomplete(conn)
    finally:
        conn.close()
