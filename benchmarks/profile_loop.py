"""Where the default scenario's full loop spends its time: cProfile around ``run_scenario``.

Prints the functions with the largest own time (cProfile's ``tottime``, which excludes
the functions they call) as a share of the whole, and the largest cumulative shares of
the loop's parts (scene step, tutors, learner act / observe, demonstrations).
Issue 12's criterion: no single function above 15% of the time that is not the scene's or
the learner's own arithmetic.

    python benchmarks/profile_loop.py [--scenario scenarios/default.toml] [--seeds 3] [--top 25]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: (label, file suffix, function name): the loop's parts, by cumulative time
PARTS = [
    ("run loop (hri.runner._run_episode)", "hri/runner.py", "_run_episode"),
    ("tutor session step (scene + tutors)", "hri/session.py", "step"),
    ("scene step (SocialScene.step)", "hri/scenes/base.py", "step"),
    ("tutors' act (TutorSession.tutor_actions)", "hri/session.py", "tutor_actions"),
    ("learner act", "agents/skills/learner.py", "act"),
    ("learner observe", "agents/skills/learner.py", "observe"),
    ("learner end_episode (segmentation, skills)", "agents/skills/learner.py", "end_episode"),
    ("scene reset", "hri/scenes/base.py", "reset"),
]


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "default.toml"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args()

    from hri.runner import run_scenario
    from hri.scenario import load_scenario

    sc = load_scenario(args.scenario)
    run_scenario(sc, args.seeds)  # imports and first-use caches outside the profile
    profile = cProfile.Profile()
    profile.enable()
    steps = sum(sum(r["steps"] for r in run_scenario(sc, s).rows) for s in range(args.seeds))
    profile.disable()
    stats = pstats.Stats(profile)
    total = stats.total_tt
    print(f"{args.scenario}: {args.seeds} seeds, {steps} steps, {total:.2f} s under the profiler")
    print(f"\n{'own time':>9} {'calls':>8}  function")
    rows = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)
    for (file, line, name), (_, ncalls, tottime, _, _) in rows[: args.top]:
        where = file.replace(str(ROOT) + "/", "")
        if "site-packages/" in where:
            where = where.split("site-packages/")[1]
        print(f"{100 * tottime / total:8.1f}% {ncalls:8d}  {where}:{line}({name})")
    print(f"\n{'cumulative':>10}  part of the loop")
    for label, suffix, func in PARTS:
        cum = sum(v[3] for (f, _, n), v in stats.stats.items() if f.endswith(suffix) and n == func)
        print(f"{100 * cum / total:9.1f}%  {label}")


if __name__ == "__main__":
    main()
