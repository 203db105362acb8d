"""Unseen floor plans: does the combined learner work on maps nobody developed it on?

Runs ``scenarios/studies/unseen_floors.toml`` through ``hri eval`` (resumable; the study
directory also gets the HTML report): fetch, put and sort with objects placed anew every
episode, on 10 generated floors (``layout = "generated"``), with and without
demonstrations. Prints per task and condition the median episodes to criterion over every
(floor, seed) run, the share of runs that reached it, and the floors where some seed did not,
then compares with the same tasks on the hand-drawn two_rooms map (targets of issue 9:
fetch <= 40, put <= 60, sort <= 150 episodes, demonstrations included).

    python benchmarks/unseen_floors.py [--seeds 5] [--workers 2] [--out DIR]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from study_tools import run_benchmark, score, task_of

from hri.eval.data import load_results

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "scenarios" / "studies" / "unseen_floors.toml"
TARGETS = {"fetch": 40, "put": 60, "sort": 150}


def table(out: Path) -> None:
    res = load_results(out)
    by: dict[tuple[str, str], dict[int, list[int]]] = {}
    budgets: dict[str, int] = {}
    for cell in res.cells:
        runs = res.runs_of(cell["label"])
        if not runs:
            continue
        task = task_of(runs[0])
        floor = int(cell["params"]["scene.options.floor_seed"])
        by.setdefault((task, cell["condition"]), {})[floor] = [
            score(r.numeric("success"), r.budget) for r in runs
        ]
        budgets[task] = runs[0].budget
    print("\nepisodes to criterion over every (floor, seed) run; budget + 1 = never")
    print(
        f"{'task':6s} {'condition':9s} {'median':>7s} {'p90':>6s} {'reached':>9s}  floors with a failing seed"
    )
    for (task, cond), floors in sorted(by.items()):
        scores = [s for f in floors.values() for s in f]
        failing = {f: sum(s > budgets[task] for s in v) for f, v in floors.items()}
        failing = {f: n for f, n in failing.items() if n}
        reached = sum(s <= budgets[task] for s in scores)
        line = (
            f"{task:6s} {cond:9s} {np.median(scores):7.1f} {np.percentile(scores, 90):6.1f} "
            f"{reached:4d}/{len(scores):<4d}  "
            + (", ".join(f"{f} ({n} seeds)" for f, n in sorted(failing.items())) or "none")
        )
        print(line)
        if cond == "full" and task in TARGETS:
            med = float(np.median(scores))
            verdict = "MET" if med <= TARGETS[task] else "NOT MET"
            print(
                f"  -> {task} on unseen floors: {med:.1f} episodes (target <= {TARGETS[task]}): {verdict}"
            )


def main() -> None:
    run_benchmark(__doc__, SPEC, 5, "runs/benchmarks/unseen_floors", table)


if __name__ == "__main__":
    main()
