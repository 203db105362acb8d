"""Textbook reproduction through `hri run FILE --seeds N --out DIR` (Sutton & Barto 2nd ed.; CS188).

Each test runs a shipped scenario under scenarios/classic/ through the CLI and
compares the written episodes with the published figures. Seeds are fewer than
the book's averages (to keep the suite fast); tolerances are set for that.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from hri.cli import main

CLASSIC = Path(__file__).resolve().parents[2] / "scenarios" / "classic"


def run(name: str, seeds: int, out: Path) -> list[dict]:
    assert (
        main(["run", str(CLASSIC / f"{name}.toml"), "--seeds", str(seeds), "--out", str(out), "-q"])
        == 0
    )
    with (out / "episodes.csv").open() as fh:
        return list(csv.DictReader(fh))


def per_run(rows: list[dict], column: str) -> np.ndarray:
    """``(n_runs, n_episodes)`` of one column."""
    runs = sorted({r["run_id"] for r in rows})
    return np.array([[float(r[column]) for r in rows if r["run_id"] == run] for run in runs])


def test_example_6_2_random_walk_td_beats_constant_alpha_mc(tmp_path):
    """Figure of Example 6.2 (right): RMS error over the 5 states, averaged over runs.
    Book, at episode 100: TD(alpha=.05) about 0.05, MC(alpha=.01) about 0.1; TD lower throughout."""
    rms = {
        name: per_run(run(name, 40, tmp_path / name), "rms_error")
        for name in (
            "random_walk_td0_alpha0.05",
            "random_walk_td0_alpha0.1",
            "random_walk_mc_alpha0.01",
            "random_walk_mc_alpha0.02",
        )
    }
    mean = {k: v.mean(axis=0) for k, v in rms.items()}
    assert all(v.shape == (40, 100) for v in rms.values())
    assert (
        0.2 < mean["random_walk_td0_alpha0.05"][0] < 0.26
    )  # all 0.5 at start: RMS of the errors ~0.236
    assert 0.02 < mean["random_walk_td0_alpha0.05"][99] < 0.07
    assert 0.07 < mean["random_walk_mc_alpha0.01"][99] < 0.14
    for td in ("random_walk_td0_alpha0.05", "random_walk_td0_alpha0.1"):
        for mc in ("random_walk_mc_alpha0.01", "random_walk_mc_alpha0.02"):
            assert mean[td][20:].mean() < mean[mc][20:].mean()


def test_example_6_5_windy_gridworld_sarsa(tmp_path):
    """Figure 6.3: about 170 episodes completed in the first 8000 time steps."""
    steps = per_run(run("windy_gridworld_sarsa", 6, tmp_path / "w"), "steps")
    done_by_8000 = (np.cumsum(steps, axis=1) <= 8000).sum(axis=1)
    print("episodes by step 8000:", done_by_8000)
    assert 140 <= done_by_8000.mean() <= 190
    # late episodes are near the 15-step greedy path (epsilon-greedy adds a few)
    assert 15 <= steps[:, -20:].mean() <= 26


def test_example_6_6_cliff_walking_sarsa_vs_q_learning(tmp_path):
    """Figure 6.4: online return per episode, Sarsa about -25, Q-learning about -50."""
    sarsa = per_run(run("cliff_walking_sarsa", 5, tmp_path / "s"), "return")
    q = per_run(run("cliff_walking_q_learning", 5, tmp_path / "q"), "return")
    s_mean, q_mean = sarsa[:, 100:].mean(), q[:, 100:].mean()
    print(f"mean return, episodes 100-500: sarsa {s_mean:.1f}, q-learning {q_mean:.1f}")
    assert -35 < s_mean < -18
    assert -65 < q_mean < -38
    assert s_mean > q_mean + 10


def test_cs188_gridworld_value_iteration(tmp_path):
    rows = run("gridworld_4x3_value_iteration", 1, tmp_path / "v")
    v = {int(k[2:-1]): float(x) for k, x in rows[0].items() if k.startswith("V[")}
    reference = [0.64, 0.74, 0.85, 1.00, 0.57, 0.57, -1.00, 0.49, 0.43, 0.48, 0.28]
    assert [v[s] for s in range(11)] == pytest.approx(reference, abs=0.01)
