"""``hri run`` on a curriculum file: every stage for each seed, with one learner."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from hri.commands.preflight import preflight
from hri.commands.run import ERRORS_LOG, STOPS, run_failure
from hri.errors import HRIError, interrupt_status


def main(args: argparse.Namespace) -> int:
    """``hri run`` on a curriculum: each seed runs every stage with one learner
    (:mod:`hri.curriculum`); each stage's results go to ``OUT/STAGE/`` as a scenario's would.
    A seed whose stages are not all done reruns from the first stage (the same seed gives the
    same episodes), and only the missing stages' rows are added."""
    from hri.curriculum import load_curriculum, run_curriculum
    from hri.results import RunDir, in_seed_order, plot_metric, summarise
    from hri.run_summary import print_summary
    from hri.scenario import MAX_SEEDS

    stages = load_curriculum(args.scenario)
    if args.log_steps is not None:
        raise HRIError("--log-steps: not supported for curricula yet (run a stage's scenario)")
    first = stages[0].scenario
    if args.seeds is not None and not 1 <= args.seeds <= MAX_SEEDS:
        raise HRIError(f"--seeds {args.seeds}: expected 1..{MAX_SEEDS}")
    seeds = (
        first.seeds.values()
        if args.seeds is None
        else list(range(first.seeds.start, first.seeds.start + args.seeds))
    )
    name = first.name.rsplit("-", 1)[0]
    out = Path(args.out) if args.out else first.out_dir().parent / name
    for stage in stages:
        preflight(stage.scenario)
    dirs = [RunDir(out / st.name, st.scenario, force=args.force) for st in stages]
    for d in dirs:
        d.check()
    print(
        f"running curriculum {name}: {' -> '.join(st.name for st in stages)}, "
        f"learner {first.learner.id}, {len(seeds)} seed(s) -> {out}/",
        file=sys.stderr,
    )
    stage_seconds = dict.fromkeys((st.name for st in stages), 0.0)  # each stage's own time
    failed: list[int] = []
    with contextlib.ExitStack() as stack:
        for d in dirs:
            stack.enter_context(d.lock())
            d.open()
        out.mkdir(parents=True, exist_ok=True)
        (out / ERRORS_LOG).unlink(missing_ok=True)  # this attempt's failures only
        try:
            for seed in seeds:
                ids = [f"{st.scenario.name}-s{seed}" for st in stages]
                if all(d.done(i) for d, i in zip(dirs, ids, strict=True)):
                    continue
                try:
                    results = run_curriculum(stages, seed)
                except STOPS:
                    raise
                except (Exception, SystemExit) as exc:  # a plugin's bug: the other seeds run
                    print(run_failure(out, seed, exc), file=sys.stderr)
                    failed.append(seed)
                    continue
                for d, i, res, st in zip(dirs, ids, results, stages, strict=True):
                    if not d.done(i):
                        d.add(i, seed, res.rows, res.summary)
                        stage_seconds[st.name] += res.seconds or 0.0
                print(f"seed {seed}: done", file=sys.stderr)
        except KeyboardInterrupt as exc:
            print(
                f"interrupted: finished seeds kept in {out}/; run the same command again to resume",
                file=sys.stderr,
            )
            return interrupt_status(exc)
        for st, d in zip(stages, dirs, strict=True):
            if not d.per_run:  # every seed failed: nothing to summarise
                continue
            summary = summarise(d.rows, d.per_run, st.scenario.metric)
            summary["scenario"] = st.scenario.name
            summary["seconds"] = round(stage_seconds[st.name], 2)
            d.write_summary(summary)
            plot_metric(in_seed_order(d.rows), st.scenario.metric, d.out / "learning_curve.png")
            print_summary(st.scenario, summary, d.out, d.rows)
    if failed:
        print(
            f"error: {len(failed)} seed(s) failed ({', '.join(map(str, failed))}): their "
            f"tracebacks are in {out / ERRORS_LOG}; finished seeds are kept, and running the "
            "same command again runs only the failed ones",
            file=sys.stderr,
        )
        return 1
    return 0
