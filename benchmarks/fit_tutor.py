"""hri fit-tutor: parameter recovery and fit time (issue 16).

Simulates the ``human`` tutor with random known parameters teaching a robot whose skill
rises over a 50-episode session (grid/fetch-v0, two rooms, objects placed anew), fits the
model to the step log and prints, per parameter, the median and worst error over the sets
against the targets: C and L within 0.05, mean delay within 0.3 steps, pointing and gaze
noise within 10%. Also the time of one fit of a 50-episode log against the 10 s target.

    .venv/bin/python benchmarks/fit_tutor.py                 # 20 sets (about 2-3 minutes)
    .venv/bin/python benchmarks/fit_tutor.py --sets 3        # a quick look
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tutors.fit.feedback import delay_pmf
from tutors.fit.human import fit_human
from tutors.fit.simulate import simulate_log

TARGETS = {  # parameter: (target, relative?)
    "consistency": (0.05, False),
    "likelihood": (0.05, False),
    "mean_delay": (0.3, False),
    "point_noise": (0.10, True),
    "gaze_noise": (0.10, True),
    "positive_bias": (None, False),
    "fatigue_tau": (None, True),
    "wrong_referent_rate": (None, False),
}


def random_params(rng: np.random.Generator) -> dict:
    low = int(rng.integers(0, 3))
    return {
        "consistency": float(rng.uniform(0.6, 0.95)),
        "likelihood": float(rng.uniform(0.3, 0.9)),
        "delay_distribution": "uniform",
        "delay_min": low,
        "delay_max": low + int(rng.integers(0, 3)),
        "positive_bias": float(rng.uniform(0.0, 0.5)),
        "fatigue_tau": float(rng.uniform(1500, 8000)),
        "attention_floor": float(rng.uniform(0.2, 0.5)),
        "point_noise": float(rng.uniform(0.03, 0.3)),
        "gaze_noise": float(rng.uniform(0.05, 0.4)),
        "wrong_referent_rate": float(rng.uniform(0.0, 0.2)),
    }


def mean_delay(p: dict) -> float:
    pmf = delay_pmf(
        p["delay_distribution"], p["delay_min"], p["delay_max"], p.get("delay_p", 0.5), 60
    )
    return float(pmf @ np.arange(len(pmf)))


def errors(true: dict, fitted: dict) -> dict[str, float]:
    out = {}
    for key, (_, relative) in TARGETS.items():
        if key == "mean_delay":
            t, f = mean_delay(true), mean_delay(fitted)
        else:
            t = true[key]
            f = fitted[key] if fitted[key] is not None else float("inf")
        out[key] = abs(f - t) / t if relative else abs(f - t)
    return out


def recovery(n_sets: int, episodes: int, seed: int) -> tuple[list[dict], list[float]]:
    rng = np.random.default_rng(seed)
    rows, seconds = [], []
    for i in range(n_sets):
        true = random_params(rng)
        log = simulate_log(true, episodes=episodes, seed=seed * 1000 + i, skill=(0.1, 0.6))
        t0 = time.perf_counter()
        fit = fit_human([log])
        seconds.append(time.perf_counter() - t0)
        rows.append(errors(true, fit["params"]))
        print(
            f"set {i:2d}: {fit['data']['steps']} steps, {fit['data']['labels']} labels, "
            f"fit {seconds[-1]:.2f} s; C {true['consistency']:.3f}->{fit['params']['consistency']:.3f} "
            f"L {true['likelihood']:.3f}->{fit['params']['likelihood']:.3f} "
            f"delay {mean_delay(true):.2f}->{mean_delay(fit['params']):.2f}",
            flush=True,
        )
    return rows, seconds


def default_log_seconds(episodes: int = 50) -> tuple[float, int]:
    """Fit time of a step log of the default scenario (its human tutor and combined learner),
    ``episodes`` episodes, seed 0; returns (seconds, steps)."""
    import tempfile
    from pathlib import Path

    from hri.runner import run_scenario
    from hri.scenario import load_scenario
    from hri.steplog import StepLogPlan, read_step_log

    sc = load_scenario(Path(__file__).parents[1] / "scenarios" / "default.toml")
    budget = sc.budget.model_copy(update={"practice_episodes": episodes - sc.budget.demo_episodes})
    sc = sc.model_copy(update={"budget": budget})
    with tempfile.TemporaryDirectory() as tmp:
        run_scenario(sc, 0, step_log=StepLogPlan(Path(tmp)))
        log = read_step_log(Path(tmp) / "default-s0.npz")
        t0 = time.perf_counter()
        fit_human([log])
        return time.perf_counter() - t0, int(log.episodes["steps"].sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", type=int, default=20)
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only-time", action="store_true", help="only the default scenario's fit time")
    args = ap.parse_args()
    if args.only_time:
        sec, steps = default_log_seconds()
        print(
            f"fit time of a 50-episode log of scenarios/default.toml ({steps} steps): {sec:.2f} s; "
            f"target <= 10 s (measured / target = {sec / 10:.2f})"
        )
        return
    print(f"seed {args.seed}: {args.sets} random parameter sets, {args.episodes} episodes each")
    rows, seconds = recovery(args.sets, args.episodes, args.seed)
    print(
        f"\n{'parameter':22s} {'median err':>11s} {'worst err':>10s} {'target':>8s}  within target"
    )
    for key, (target, relative) in TARGETS.items():
        errs = np.array([r[key] for r in rows])
        unit = " (relative)" if relative else ""
        if target is None:
            print(
                f"{key:22s} {np.median(errs):11.3f} {errs.max():10.3f} {'-':>8s}  (no target){unit}"
            )
        else:
            ok = int((errs <= target).sum())
            print(
                f"{key:22s} {np.median(errs):11.3f} {errs.max():10.3f} {target:8.2f}  {ok}/{len(errs)} sets{unit}"
            )
    s = np.array(seconds)
    print(
        f"\nfit time of the {args.episodes}-episode recovery logs: median {np.median(s):.2f} s, "
        f"worst {s.max():.2f} s; target <= 10 s (worst / target = {s.max() / 10:.2f})"
    )
    sec, steps = default_log_seconds()
    print(
        f"fit time of a 50-episode log of scenarios/default.toml ({steps} steps): {sec:.2f} s; "
        f"target <= 10 s (measured / target = {sec / 10:.2f})"
    )


if __name__ == "__main__":
    main()
