"""Demonstration quality: where does the combined learner stop profiting from demonstrations?

Runs ``scenarios/studies/demo_quality.toml`` through ``hri eval`` (resumable; the study
directory also gets the HTML report): the human-teacher model demonstrates fetch, put and
sort (objects placed anew every episode) with slip/detour/hesitation rates from 0 to
0.5 per step, beside no demonstrations. Prints, per task, the median episodes to criterion
over seeds (with the quartiles and how many seeds reached it), the ratio to the model's
default demonstrations, and a verdict per condition: demonstrations *help* where the
condition beats "no demonstrations" by >= 1.5x, gain *< 1.5x* otherwise, and *hurt* where
they do worse than none. Two floors bound the figures: the criterion window (20 episodes) and
the demonstrations themselves, which count in it (a demonstration that fails to finish in
max_steps costs an episode of the window).

    python benchmarks/demo_quality.py [--seeds 20] [--workers 2] [--out DIR]
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from study_tools import run_benchmark, score, task_of

from hri.eval.data import load_results

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "scenarios" / "studies" / "demo_quality.toml"
ORDER = ("flawless", "human", "sloppy", "very_sloppy", "chaotic", "no_demos")


def table(out: Path) -> dict[str, dict[str, list[int]]]:
    res = load_results(out)
    tasks: dict[str, dict[str, list[int]]] = {}
    budgets: dict[str, int] = {}
    for cell in res.cells:
        runs = res.runs_of(cell["label"])
        if not runs:
            continue
        task = task_of(runs[0])
        tasks.setdefault(task, {})[cell["condition"]] = [
            score(r.numeric("success"), r.budget) for r in runs
        ]
        budgets[task] = runs[0].budget
    print("\nepisodes to criterion (median [quartiles], seeds reaching it; budget + 1 = never)")
    print(
        f"{'task':6s} {'condition':12s} {'median':>7s} {'quartiles':>13s} {'reached':>8s} "
        f"{'vs human':>9s} {'vs none':>8s}  verdict"
    )
    for task, conds in sorted(tasks.items()):
        human = np.median(conds.get("human", [np.nan]))
        none = np.median(conds.get("no_demos", [np.nan]))
        for cond in [c for c in ORDER if c in conds]:
            scores = conds[cond]
            med = float(np.median(scores))
            q1, q3 = np.percentile(scores, [25, 75])
            reached = sum(s <= budgets[task] for s in scores)
            gain = none / med
            verdict = (
                ""
                if cond == "no_demos"
                else ("help" if gain >= 1.5 else "hurt" if gain < 1.0 else "< 1.5x")
            )
            print(
                f"{task:6s} {cond:12s} {med:7.1f} [{q1:5.1f}, {q3:5.1f}] {reached:4d}/{len(scores):<3d}"
                f" {med / human:9.2f} {gain:8.2f}  {verdict}"
            )
    return tasks


def main() -> None:
    run_benchmark(__doc__, SPEC, 20, "runs/benchmarks/demo_quality", table)


if __name__ == "__main__":
    main()
