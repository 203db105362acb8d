"""Run functions for the batch-evaluation tests (importable by name in worker processes).

``slow_run`` and ``run_or_fail`` wrap the real run loop; ``synthetic_run`` makes
learning curves with known properties (for the report tests) without a scene.
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from hri.runner import run_scenario


def slow_run(scenario, seed: int, *, run_id: str):
    """The real run, then a pause: lets a test kill a study between and during runs."""
    result = run_scenario(scenario, seed, run_id=run_id)
    time.sleep(0.15)
    return result


def noisy_run(scenario, seed: int, *, run_id: str):
    """The real run, logging a warning the way a library without handlers does."""
    logging.getLogger("fake.library").warning("degenerate solution for seed %d", seed)
    return run_scenario(scenario, seed, run_id=run_id)


def run_or_crash(scenario, seed: int, *, run_id: str):
    """The real run, except that seed 1 kills its worker process outright."""
    if seed == 1:
        os._exit(3)
    return run_scenario(scenario, seed, run_id=run_id)


def run_or_fail(scenario, seed: int, *, run_id: str):
    """The real run, except that seed 1 raises (a run that fails)."""
    if seed == 1:
        raise RuntimeError(f"injected failure of seed {seed}")
    return run_scenario(scenario, seed, run_id=run_id)


@dataclass
class _Result:
    rows: list[dict[str, Any]]
    summary: dict[str, Any]


def synthetic_run(scenario: dict, seed: int, *, run_id: str):
    """A learner whose success probability ramps up after ``learner.params.onset`` episodes.

    Takes the scenario dict itself (``scenario_fn=None``). Success in episode e
    is Bernoulli(min(1, max(0, (e - onset) / ramp))); demonstration episodes
    (``budget.demo_episodes``) always succeed; ``seg_f1`` is reported from the
    end of the demonstrations on, ``seg_ari`` never (all NaN). The seed
    ``learner.params.fail_seed`` raises. With ``budget.stop_at_criterion`` the
    run stops once 20 episodes in a row reach a 0.95 success rate.
    """
    rng = np.random.default_rng(seed)
    params = scenario["learner"]["params"]
    if params.get("fail_seed") == seed:
        raise ValueError(f"synthetic failure of seed {seed}")
    onset, ramp = float(params["onset"]), float(params.get("ramp", 5.0))
    quality = float(params.get("quality", 0.8))
    n_demo = int(scenario["budget"].get("demo_episodes", 0))
    n = n_demo + int(scenario["budget"]["practice_episodes"])
    pointing = int(scenario.get("tutors", [{}])[0].get("params", {}).get("pointing", 1))
    stop = bool(scenario["budget"].get("stop_at_criterion", False))
    rows = []
    for e in range(n):
        if stop and len(rows) >= 20 and np.mean([r["success"] for r in rows[-20:]]) >= 0.95:
            break
        demo = e < n_demo
        p = 1.0 if demo else min(1.0, max(0.0, (e - onset) / ramp))
        success = int(rng.random() < p)
        rows.append(
            {
                "run_id": run_id,
                "scenario": scenario["name"],
                "scene": "synthetic",
                "tutor": "synthetic",
                "learner": "synthetic",
                "seed": seed,
                "episode": e,
                "kind": "demo" if demo else "practice",
                "return": float(success) - 0.01 * e,
                "success": success,
                "steps": 10,
                "demos": int(demo),
                "pointing": pointing,
                "gaze": 0,
                "feedback_pos": success,
                "feedback_neg": 1 - success,
                "seg_f1": quality + 0.05 * rng.standard_normal() if e >= n_demo else float("nan"),
                "seg_ari": float("nan"),
            }
        )
    return _Result(rows, {"episodes": n})


def preload_probe(scenario, seed: int, *, run_id: str):
    """The real run, with a summary saying which of its libraries were imported before it
    started (a pool worker forked from the study's warm server has them all)."""
    import sys

    before = {m: m in sys.modules for m in ("hri.runner", "agents.skills", "hmmlearn", "sklearn")}
    result = run_scenario(scenario, seed, run_id=run_id)
    result.summary.update({f"had_{m}": float(v) for m, v in before.items()})
    return result
