"""``hri run``: a scenario (or a curriculum) for each seed, resumable, into one output directory."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from hri.commands.preflight import preflight
from hri.errors import HRIError, interrupt_status


def main(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from hri.results import RunDir, in_seed_order, plot_metric, summarise
    from hri.run_summary import print_summary
    from hri.runner import run_scenario
    from hri.scenario import MAX_SEED, MAX_SEEDS, load_scenario, read_toml

    if str(args.scenario).endswith(".toml") and "curriculum" in read_toml(args.scenario):
        from hri.commands.curriculum import main as run_curriculum

        return run_curriculum(args)
    # everything is validated before the output directory is touched
    sc = load_scenario(args.scenario)
    seeds = sc.seeds.values()
    if args.seeds is not None:
        if not 1 <= args.seeds <= MAX_SEEDS:
            raise HRIError(f"--seeds {args.seeds}: expected 1..{MAX_SEEDS}")
        if sc.seeds.start + args.seeds - 1 > MAX_SEED:
            raise HRIError(f"--seeds {args.seeds}: the last seed would pass {MAX_SEED}")
        seeds = list(range(sc.seeds.start, sc.seeds.start + args.seeds))
    if args.out is not None and not args.out.strip():
        raise HRIError("--out '': expected a directory (leave --out out for the scenario's own)")
    out = Path(args.out) if args.out else sc.out_dir()
    step_log = step_log_plan(args, out)
    n_eps = sc.budget.demo_episodes + sc.budget.practice_episodes
    if step_log is not None and step_log.episodes is not None:
        if not any(e < n_eps for e in step_log.episodes):  # a log of no episode at all
            raise HRIError(  # is a file that fit-tutor refuses as corrupt
                f"--log-steps {args.log_steps}: no episode of the budget's {n_eps} "
                f"(0..{n_eps - 1}) would be logged"
            )
    preflight(sc)
    rundir = RunDir(out, sc, force=args.force)
    rundir.check()
    t0 = time.perf_counter()
    with rundir.lock():
        bar = None
        try:  # from the moment the lock is held: an interrupt always ends with the message below
            rundir.open()
            for note in rundir.notes:
                print(note, file=sys.stderr)
            todo = [s for s in seeds if not rundir.done(f"{sc.name}-s{s}")]
            if todo:  # errors.log tells of this attempt's failures, not of those fixed since
                (out / ERRORS_LOG).unlink(missing_ok=True)
            if step_log is not None and len(todo) < len(seeds):
                print(
                    f"--log-steps: {len(seeds) - len(todo)} finished run(s) are kept, not run "
                    f"again, so their steps are not logged (to log them, run into another --out, or "
                    f"delete {out} first)",
                    file=sys.stderr,
                )
            print(
                f"running {sc.name}: scene {sc.scene.id}, tutors {sc.tutor_label()}, learner {sc.learner.id}, "
                f"{len(todo)} seed(s) x {n_eps} episodes (at most {len(todo) * n_eps} episodes) -> {out}/",
                file=sys.stderr,
            )
            bar = tqdm(
                total=len(todo) * n_eps, unit="ep", disable=args.quiet or None, file=sys.stderr
            )
            failed: list[int] = []
            for seed in todo:

                def tick(row: dict[str, Any]) -> None:
                    bar.update(1)
                    bar.set_postfix(seed=row["seed"], success=row["success"])

                run_id = f"{sc.name}-s{seed}"
                try:
                    result = run_scenario(
                        sc, seed, run_id=run_id, on_episode=tick, step_log=step_log
                    )
                except STOPS:
                    raise
                except (Exception, SystemExit) as exc:  # a plugin's (or our) bug: the rest run
                    bar.clear()
                    print(run_failure(out, seed, exc), file=sys.stderr)
                    failed.append(seed)
                    continue
                rundir.add(run_id, seed, result.rows, result.summary)
        except KeyboardInterrupt as exc:
            if bar is not None:
                bar.close()
            print(
                f"interrupted: {len(rundir.per_run)} finished run(s) kept in {out}/; "
                "run the same command again to resume",
                file=sys.stderr,
            )
            return interrupt_status(exc)
        bar.close()
        if not rundir.per_run:  # every run failed: nothing to summarise
            print(
                f"error: all {len(failed)} run(s) failed; see {out / ERRORS_LOG}", file=sys.stderr
            )
            return 1
        summary = summarise(rundir.rows, rundir.per_run, sc.metric)
        summary["scenario"] = sc.name
        summary["seconds"] = round(time.perf_counter() - t0, 2)
        rundir.write_summary(summary)
        rows = in_seed_order(rundir.rows)  # the same rows give the same figure
        plot_metric(rows, sc.metric, out / "learning_curve.png")
    print_summary(sc, summary, out, rows)
    if failed:
        print(
            f"error: {len(failed)} of {len(todo)} run(s) failed (seed(s) "
            f"{', '.join(map(str, failed))}): their tracebacks are in {out / ERRORS_LOG}; the "
            f"{len(rundir.per_run)} finished run(s) are kept, and running the same command "
            "again runs only the failed seeds",
            file=sys.stderr,
        )
        return 1
    return 0


#: where hri run appends the traceback of a run that raised
ERRORS_LOG = "errors.log"
#: what stops hri run rather than fail one seed: our own errors (one line), an interrupt,
#: and the machine's (a full disk or no memory would fail every seed alike)
STOPS = (HRIError, KeyboardInterrupt, OSError, MemoryError)


def run_failure(out: Path, seed: int, exc: BaseException) -> str:
    """Append ``exc``'s traceback to ``OUT/errors.log``; the one line that says what failed
    and where (the innermost frame: in a plugin's bug, the plugin's own line)."""
    import traceback

    text = "".join(traceback.format_exception(exc))
    try:
        with (out / ERRORS_LOG).open("a", encoding="utf-8") as fh:
            fh.write(f"--- seed {seed} ---\n{text}\n")
    except OSError:
        pass
    where = ""
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        last = frames[-1]
        where = f" (at {last.filename}:{last.lineno}, in {last.name})"
    message = str(exc).splitlines()[0] if str(exc) else ""
    if len(message) > 300:
        message = message[:300] + "..."
    return f"seed {seed} failed: {type(exc).__name__}: {message}{where}"


def step_log_plan(args: argparse.Namespace, out: Path):
    """``--log-steps [EPISODES]``: the episodes to log, into ``OUT/steps/`` (hri.steplog)."""
    if args.log_steps is None:
        return None
    from hri.steplog import StepLogPlan, parse_episodes

    return StepLogPlan(out / "steps", parse_episodes(args.log_steps))
