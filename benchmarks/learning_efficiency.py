"""Learning efficiency on the default grid task: episodes to criterion per learner and tutor.

Runs the study ``scenarios/studies/learning_efficiency.toml`` through ``hri eval``
(resumable: rerun the same command after an interruption; the study directory
also gets the full report), then prints, per condition, the median episodes to
criterion over seeds, its ratio to plain Q-learning (the baseline, run in the
same study), how many runs reached the criterion, and the tutor effort.

Criterion: success rate >= 0.95 over a 20-episode window; demonstration
episodes count as episodes; a run that never reaches it within its budget
scores budget + 1. Targets: the combined learner needs <= 1/10 of plain
Q-learning's episodes with the oracle tutors and <= 1/3 with the human-teacher
model (C=0.8, L=0.5, delay 1-3 steps); policy shaping beats reward shaping at
C <= 0.8 (Griffith et al. 2013).

    python benchmarks/learning_efficiency.py [--out runs/benchmarks/learning_efficiency] [--workers 2] [--spec FILE]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from hri.eval import build_report, run_study
from hri.eval.cli import REPORT_IMPORTS
from hri.eval.data import EFFORT_COLUMNS, load_results
from hri.runner import episodes_to_criterion

SPEC = Path(__file__).resolve().parents[1] / "scenarios" / "studies" / "learning_efficiency.toml"


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--out",
        default="runs/benchmarks/learning_efficiency",
        help="study directory (resumed if it exists)",
    )
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--spec", default=str(SPEC), help="the study spec (default: the shipped one)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    study = run_study(
        args.spec, args.out, workers=args.workers, progress=True, prefetch=REPORT_IMPORTS
    )
    build_report(args.out)
    res = load_results(args.out)
    rows = []
    for cell in res.cells:
        runs = res.runs_of(cell["label"])
        scores, efforts = [], []
        for run in runs:
            etc = episodes_to_criterion(run.numeric("success"))
            scores.append(run.budget + 1 if etc is None else etc)
            efforts.append([float(np.nansum(run.numeric(c))) for c in EFFORT_COLUMNS])
        rows.append(
            (cell["condition"], cell["label"], scores, np.mean(efforts, axis=0), run.budget)
        )
    med = {cond: float(np.median(s)) for cond, _, s, _, _ in rows}
    base = med["plain_q"]
    n_seeds = len(rows[0][2])
    print(
        f"\nepisodes to criterion, median over {n_seeds} seeds (never reached = budget + 1 = {rows[0][4] + 1})"
    )
    print(
        f"{'condition':28s} {'median':>7s} {'ratio':>6s} {'reached':>8s}   mean effort per run: demos/points/gazes/fb+/fb-"
    )
    for cond, label, scores, eff, budget in rows:
        reached = sum(s <= budget for s in scores)
        print(
            f"{label:28s} {med[cond]:7.1f} {med[cond] / base:6.3f} {reached:4d}/{len(scores):<3d}   "
            + "/".join(f"{e:.0f}" for e in eff)
        )
    print("\ntargets:")
    for tutor, target in (("oracle", 1 / 10), ("human", 1 / 3)):
        r = med[f"combined-{tutor}"] / base
        print(
            f"  combined / {tutor}: {r:.3f} of plain Q-learning (target <= {target:.3f}) -> {'MET' if r <= target else 'NOT MET'}"
        )
    ps, rs = med["policy_shaping-human"], med["reward_shaping-human"]
    print(
        f"  policy shaping vs reward shaping at C=0.8: {ps:.1f} vs {rs:.1f} episodes -> "
        f"{'MET' if ps < rs else 'NOT MET'} (policy shaping should need fewer)"
    )
    total = time.perf_counter() - t0
    if study.reused:  # a resumed study's time says nothing about the target
        verdict = f"not judged: {study.reused} of {study.planned} runs were already done"
    else:
        verdict = "MET" if total <= 60 else "NOT MET"
    print(
        f"report: {args.out}/report.html; total {total:.0f} s (a fresh study: target <= 60 s on "
        f"{args.workers} workers) -> {verdict}"
    )


if __name__ == "__main__":
    main()
