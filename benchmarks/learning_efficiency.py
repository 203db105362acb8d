"""Learning efficiency on the default grid task: episodes to criterion per learner and tutor.

Criterion: success rate >= 0.95 over a 20-episode window; demonstration
episodes count as episodes. A run that never reaches it within the budget
counts as budget + 1 (and is reported). Figure: the median over seeds.

Conditions (the default task of scenarios/default.toml: open layout, fetch the blue cup):
  plain Q-learning (no tutor) is the baseline, run in the same process;
  each feedback strategy (reward shaping, policy shaping/Advise, action biasing,
  control sharing, TAMER) with a feedback tutor; imitation alone (demonstrations
  only); the combined learner (every channel);
  each with an oracle tutor (C=1, L=1, no delay) and with the human-teacher
  model (C=0.8, L=0.5, delay 1-3 steps).
Targets: combined <= 1/10 of plain Q's episodes with the oracle and <= 1/3 with
the human model; policy shaping beats reward shaping when C <= 0.8 (Griffith
et al. 2013). Tutor effort (cues and feedback given, per run) is printed beside
each figure.

    python benchmarks/learning_efficiency.py [--seeds 20] [--workers 2] [--budget 1000]
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import scenario_from_dict

SCENE = {"id": "grid/fetch-v0", "options": {"layout": "open", "target": "blue cup"}}
BASE = {"alpha": 0.5, "gamma": 0.99, "epsilon": 0.1, "epsilon_decay": 0.99}
N_DEMOS = 3
STRATEGIES = ["reward_shaping", "policy_shaping", "action_biasing", "control_sharing", "tamer"]
HUMAN = {"consistency": 0.8, "likelihood": 0.5, "delay_min": 1, "delay_max": 3}
ORACLE_FB = {"consistency": 1.0, "likelihood": 1.0}
# the human model's timing: feedback judges the action 1 + delay steps back
HUMAN_CREDIT = {"feedback_lag": 3, "credit": "uniform", "credit_spread": 1}


def conditions() -> dict[str, dict[str, Any]]:
    """Condition name -> scenario dict (without budget and seeds)."""
    c: dict[str, dict[str, Any]] = {
        "plain Q-learning": {"tutors": [], "learner": {"id": "tabular", "params": BASE}, "demos": 0},
    }
    for tutor_name, fb_tutor, credit in (
        ("oracle", {"id": "feedback", "params": ORACLE_FB}, {}),
        ("human", {"id": "human", "params": HUMAN, "practice_channels": ["feedback"]}, HUMAN_CREDIT),
    ):
        for strat in STRATEGIES:
            c[f"{strat} / {tutor_name}"] = {
                "tutors": [fb_tutor],
                "learner": {"id": "tabular", "params": {**BASE, "feedback": strat, **credit}},
                "demos": 0,
            }
        demo_tutor = {"id": "demonstrator", "when": "demo"} if tutor_name == "oracle" else {
            "id": "human", "params": HUMAN, "when": "demo"}
        c[f"imitation alone / {tutor_name}"] = {
            "tutors": [demo_tutor],
            "learner": {"id": "combined", "params": {**BASE, "feedback": "none", "use_cues": False}},
            "demos": N_DEMOS,
        }
        team = (
            [{"id": "demonstrator", "when": "demo"}, {"id": "pointer", "when": "practice"},
             {"id": "gazer", "when": "practice"}, {"id": "feedback", "params": ORACLE_FB, "when": "practice"}]
            if tutor_name == "oracle" else [{"id": "human", "params": HUMAN}]
        )
        c[f"combined / {tutor_name}"] = {
            "tutors": team,
            "learner": {"id": "combined", "params": {**BASE, "feedback": "policy_shaping", "use_cues": True, **credit}},
            "demos": N_DEMOS,
        }
    return c


def run_one(args: tuple[str, dict[str, Any], int, int]) -> tuple[str, int, int, dict[str, int]]:
    name, cond, seed, budget = args
    data = {
        "name": name.replace(" / ", "-").replace(" ", "_"),
        "scene": SCENE,
        "tutors": cond["tutors"],
        "learner": cond["learner"],
        "budget": {"demo_episodes": cond["demos"], "practice_episodes": budget - cond["demos"],
                   "max_steps": 100, "stop_at_criterion": True},
    }
    rows = run_scenario(scenario_from_dict(data, f"<{name}>"), seed).rows
    etc = episodes_to_criterion([r["success"] for r in rows])
    effort = {k: sum(r[k] for r in rows) for k in ("demos", "pointing", "gaze", "feedback_pos", "feedback_neg")}
    return name, seed, (budget + 1 if etc is None else etc), effort


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget", type=int, default=1000, help="episodes per run at most (demonstrations included)")
    ap.add_argument("--only", nargs="*", help="run only conditions whose name contains one of these")
    args = ap.parse_args()
    conds = conditions()
    if args.only:
        conds = {k: v for k, v in conds.items() if k == "plain Q-learning" or any(o in k for o in args.only)}
    jobs = [(name, c, seed, args.budget) for name, c in conds.items() for seed in range(args.seeds)]
    t0 = time.perf_counter()
    results: dict[str, list[tuple[int, dict[str, int]]]] = {k: [] for k in conds}
    with ProcessPoolExecutor(args.workers) as pool:
        for i, (name, seed, etc, effort) in enumerate(pool.map(run_one, jobs, chunksize=1), 1):
            results[name].append((etc, effort))
            print(f"\r{i}/{len(jobs)} runs ({time.perf_counter() - t0:.0f} s)", end="", flush=True)
    print()
    med = {k: float(np.median([e for e, _ in v])) for k, v in results.items()}
    base = med["plain Q-learning"]
    print(f"\nepisodes to criterion (median over {args.seeds} seeds; budget {args.budget}, never reached = budget + 1)")
    print(f"{'condition':34s} {'median':>7s} {'ratio':>6s} {'reached':>8s}   mean effort per run (demos/points/gazes/fb+/fb-)")
    for k, v in results.items():
        reached = sum(e <= args.budget for e, _ in v)
        eff = {c: np.mean([ef[c] for _, ef in v]) for c in v[0][1]}
        print(f"{k:34s} {med[k]:7.1f} {med[k] / base:6.3f} {reached:4d}/{len(v):<3d}   "
              f"{eff['demos']:.0f}/{eff['pointing']:.0f}/{eff['gaze']:.0f}/{eff['feedback_pos']:.0f}/{eff['feedback_neg']:.0f}")
    print("\ntargets:")
    for tutor, target in (("oracle", 1 / 10), ("human", 1 / 3)):
        key = f"combined / {tutor}"
        if key in med:
            r = med[key] / base
            print(f"  combined / {tutor}: {r:.3f} of plain Q (target <= {target:.3f}) -> {'MET' if r <= target else 'NOT MET'}")
    if "policy_shaping / human" in med and "reward_shaping / human" in med:
        ps, rs = med["policy_shaping / human"], med["reward_shaping / human"]
        print(f"  policy shaping vs reward shaping at C=0.8: {ps:.1f} vs {rs:.1f} episodes -> "
              f"{'MET' if ps < rs else 'NOT MET'} (policy shaping should need fewer)")
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
