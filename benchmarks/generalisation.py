"""Generalisation: episodes to criterion with objects placed anew every episode, per task and map.

Runs ``scenarios/studies/generalisation.toml`` through ``hri eval`` (resumable; the
study directory also gets the HTML report), then prints, for each task and map,
the median episodes to criterion over seeds for the combined learner and each
ablation, the ablation's ratio to the full learner (a part "earns its place"
where removing it costs >= 1.5x), the baselines' success rate at the end of a
10x budget, and the tutor effort. Then the curriculum (fetch -> put -> sort ->
fetch again, ``scenarios/curricula/fetch_put_sort.toml``): forward transfer
(episodes to criterion on a stage after the earlier ones / from scratch, target
<= 0.5) and forgetting (fetch success when revisited, target >= 0.9).

Targets (issue 9): fetch <= 40 episodes, put <= 60, sort <= 150 (goals 25/40/100),
demonstrations included, median over seeds; the study ships 20 seeds.

    python benchmarks/generalisation.py [--seeds 20] [--workers 2] [--out DIR] [--curriculum-seeds 5]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from study_tools import score, study_paths, task_of

from hri.curriculum import load_curriculum, run_curriculum
from hri.eval import build_report, run_study
from hri.eval.data import EFFORT_COLUMNS, load_results

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "scenarios" / "studies" / "generalisation.toml"
CURRICULUM = ROOT / "scenarios" / "curricula" / "fetch_put_sort.toml"
TARGETS = {"fetch": (40, 25), "put": (60, 40), "sort": (150, 100)}
ABLATIONS = ("no_demos", "no_cues", "no_feedback", "imitation_alone", "first_round")


def study_table(out: Path) -> None:
    res = load_results(out)
    cells: dict[tuple[str, str], dict[str, list]] = {}
    for cell in res.cells:
        runs = res.runs_of(cell["label"])
        task = task_of(runs[0]) if runs else "?"
        layout = str(cell["params"].get("scene.options.layout", "?"))
        entry = cells.setdefault((task, layout), {})
        entry[cell["condition"]] = [
            [score(r.numeric("success"), r.budget) for r in runs],
            [float(np.mean(r.numeric("success")[-20:])) for r in runs],
            np.mean([[np.nansum(r.numeric(c)) for c in EFFORT_COLUMNS] for r in runs], axis=0),
            runs[0].budget,
        ]
    print(
        "\nepisodes to criterion (median over seeds; budget + 1 = never); ratio = ablation / full"
    )
    print(
        f"{'task':6s} {'map':10s} {'condition':18s} {'median':>7s} {'ratio':>6s} {'reached':>8s} {'final':>6s}  effort demos/points/gazes/fb+/fb-"
    )
    for (task, layout), conds in sorted(cells.items()):
        full = np.median(conds["full"][0]) if "full" in conds else np.nan
        for cond, (scores, final, eff, budget) in conds.items():
            med = float(np.median(scores))
            reached = sum(s <= budget for s in scores)
            print(
                f"{task:6s} {layout:10s} {cond:18s} {med:7.1f} {med / full:6.2f} {reached:4d}/{len(scores):<3d} "
                f"{np.mean(final):6.2f}  " + "/".join(f"{e:.0f}" for e in eff)
            )
        if "full" in conds and task in TARGETS:
            target, goal = TARGETS[task]
            verdict = "MET" if full <= target else "NOT MET"
            print(
                f"  -> {task} in {layout}: {full:.1f} episodes (target <= {target}, goal {goal}): {verdict}"
            )
    print("\nparts that earn their place (removing one costs >= 1.5x on at least one task/map):")
    for cond, ref in (
        ("no_demos", "full"),
        ("no_cues", "full"),
        ("no_feedback", "full"),
        ("no_demos_no_cues", "no_demos"),
        ("no_demos_no_feedback", "no_demos"),
    ):
        costs = [
            (np.median(c[cond][0]) / np.median(c[ref][0]), key)
            for key, c in cells.items()
            if cond in c and ref in c
        ]
        if not costs:
            continue
        worst = max(costs)
        verdict = "MET" if worst[0] >= 1.5 else "NOT MET"
        print(
            f"  {cond:20s} vs {ref:8s}: largest cost {worst[0]:.2f}x on {worst[1][0]}/{worst[1][1]} -> {verdict}"
        )


def curriculum_table(n_seeds: int) -> None:
    stages = load_curriculum(CURRICULUM)
    names = [s.name for s in stages]
    after = {n: [] for n in names}
    scratch = {n: [] for n in names}
    fails_after = {n: [] for n in names}
    fails_scratch = {n: [] for n in names}
    revisit = []
    for seed in range(n_seeds):
        results = run_curriculum(stages, seed)
        for name, res in zip(names, results, strict=True):
            after[name].append(score([r["success"] for r in res.rows], len(res.rows)))
            fails_after[name].append(_practice_failures(res.rows))
        revisit.append(
            float(np.mean([r["success"] for r in results[-1].rows if r["kind"] == "practice"]))
        )
        for k, stage in enumerate(stages[1:3], start=1):  # put and sort from scratch
            alone = run_curriculum([stage], seed + 7919 * k)
            scratch[stage.name].append(
                score([r["success"] for r in alone[0].rows], len(alone[0].rows))
            )
            fails_scratch[stage.name].append(_practice_failures(alone[0].rows))
    print(f"\ncurriculum {' -> '.join(names)} ({n_seeds} seeds; medians)")
    for name in names[1:3]:
        ratio = np.median(after[name]) / np.median(scratch[name])
        verdict = "MET" if ratio <= 0.5 else "NOT MET"
        print(
            f"  {name}: episodes to criterion {np.median(after[name]):.1f} after the earlier stages vs "
            f"{np.median(scratch[name]):.1f} from scratch: forward transfer {ratio:.2f} (target <= 0.5) -> {verdict}"
        )
        print(
            f"  {name}: failed practice episodes {np.mean(fails_after[name]):.1f} after vs "
            f"{np.mean(fails_scratch[name]):.1f} from scratch (mean)"
        )
    rate = float(np.mean(revisit))
    print(
        f"  forgetting: fetch success when revisited (after one reminder demonstration) {rate:.2f} "
        f"(target >= 0.9) -> {'MET' if rate >= 0.9 else 'NOT MET'}"
    )


def _practice_failures(rows) -> int:
    return sum(1 for r in rows if r["kind"] == "practice" and not r["success"])


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seeds", type=int, default=20, help="seeds per cell (the study ships 20)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--out", default="runs/benchmarks/generalisation", help="study directory (resumed)"
    )
    ap.add_argument("--curriculum-seeds", type=int, default=5)
    ap.add_argument("--curriculum", action="store_true", help="only the curriculum part")
    args = ap.parse_args()
    t0 = time.perf_counter()
    if not args.curriculum:
        spec, out = study_paths(SPEC, 20, args.seeds, args.out)
        run_study(spec, out, workers=args.workers, progress=True)
        build_report(out)
        study_table(out)
        print(f"report: {out}/report.html")
    curriculum_table(args.curriculum_seeds)
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
