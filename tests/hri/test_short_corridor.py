"""The short corridor (Sutton & Barto Example 13.1): dynamics, model, the aliased
observation, PettingZoo's checkers, and Figure 13.2 through `hri run`."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, render_test

import hri
from hri.checks import check_determinism
from hri.cli import main
from hri.scenes.classic.mdp import policy_evaluation
from hri.scenes.classic.short_corridor import (
    OPTIMAL_RIGHT_PROBABILITY,
    optimal_blind_value,
    value_of_right_probability,
)

LEFT, RIGHT = 0, 1
CLASSIC = Path(__file__).resolve().parents[2] / "scenarios" / "classic"


def walk(env, actions):
    obs, infos = env.reset(seed=0)
    states, rewards = [infos["robot"]["state"]], []
    for a in actions:
        obs, r, term, trunc, infos = env.step({"robot": a})
        states.append(infos["robot"]["state"])
        rewards.append(r["robot"])
    return states, rewards, term["robot"] and infos["robot"]["success"]


def test_the_middle_state_reverses_the_actions_and_left_at_the_start_bumps():
    env = hri.make("classic/short-corridor-v0")
    states, rewards, done = walk(env, [LEFT, RIGHT, RIGHT, LEFT, RIGHT])
    assert states == [0, 0, 1, 0, 0, 1]  # right in state 1 goes back to 0
    assert rewards == [-1.0] * 5 and not done
    states, rewards, done = walk(env, [RIGHT, LEFT, RIGHT])  # the optimal state-aware path
    assert states == [0, 1, 2, 3] and rewards == [-1.0] * 3 and done  # done: with success


def test_the_model_and_the_blind_policy_values():
    env = hri.make("classic/short-corridor-v0")
    T, R = env.model_arrays()
    assert T.shape == (4, 2, 4) and np.all(R[:3] == -1.0) and np.all(R[3] == 0.0)
    assert env.optimal_values() == pytest.approx([-3.0, -2.0, -1.0, 0.0])
    for p in (0.05, 0.3, OPTIMAL_RIGHT_PROBABILITY, 0.9):
        blind = np.tile([1.0 - p, p], (4, 1))
        exact = policy_evaluation(T, R, 1.0, blind, env.terminal)[0]
        assert value_of_right_probability(p) == pytest.approx(exact, abs=1e-9)
    grid = np.linspace(0.01, 0.99, 981)
    best = grid[np.argmax([value_of_right_probability(p) for p in grid])]
    assert best == pytest.approx(0.59, abs=0.01)  # the book's figures
    assert optimal_blind_value() == pytest.approx(-11.6, abs=0.1)
    assert value_of_right_probability(0.05) == pytest.approx(-82.1, abs=0.1)
    with pytest.raises(ValueError, match="p must be in"):
        value_of_right_probability(0.0)


def test_the_robot_cannot_tell_the_states_apart_unless_asked():
    env = hri.make("classic/short-corridor-v0")
    assert env.observation_space("robot")["state"].n == 1
    assert "position" not in env.observation_space("robot").spaces
    obs, _ = env.reset(seed=0)
    seen = {obs["robot"]["state"]}
    for a in (RIGHT, LEFT):
        obs, *_ = env.step({"robot": a})
        seen.add(obs["robot"]["state"])
    assert seen == {0}
    env = hri.make("classic/short-corridor-v0", aliased=False)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step({"robot": RIGHT})
    assert obs["robot"]["state"] == 1 and list(obs["robot"]["position"]) == [0, 1]


@pytest.mark.parametrize("opts", [{}, {"n_tutors": 1}, {"aliased": False, "n_tutors": 1}])
def test_pettingzoo_checkers_and_determinism(opts):
    parallel_api_test(hri.make("classic/short-corridor-v0", **opts), num_cycles=200)
    api_test(hri.make_aec("classic/short-corridor-v0", **opts), num_cycles=200)
    render_test(
        lambda render_mode=None: hri.make_aec(
            "classic/short-corridor-v0", **opts, render_mode=render_mode
        )
    )
    noisy = {**opts, "point_noise": 0.3} if opts.get("n_tutors") else opts
    if noisy.get("n_tutors"):
        check_determinism(lambda: hri.make("classic/short-corridor-v0", **noisy), seed=3)


def _curves(name: str, seeds: int, episodes: int, out: Path) -> tuple[np.ndarray, np.ndarray]:
    """``(seeds, episodes)`` returns and P(right) of a shipped scenario, run through
    ``hri run`` with its budget cut to ``episodes``."""
    text = (CLASSIC / f"{name}.toml").read_text()
    assert "practice_episodes = 1000" in text
    path = out.with_suffix(".toml")
    path.write_text(text.replace("practice_episodes = 1000", f"practice_episodes = {episodes}"))
    assert main(["run", str(path), "--seeds", str(seeds), "--out", str(out), "-q"]) == 0
    with (out / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    runs = sorted({r["run_id"] for r in rows})

    def column(key: str) -> np.ndarray:
        return np.array([[float(r[key]) for r in rows if r["run_id"] == run] for run in runs])

    return column("return"), column("pi[1]")


def test_figure_13_2_reinforce_with_baseline_learns_faster(tmp_path):
    """Figure 13.2's shape on 150 of its 1000 episodes, seeds 0-2 (the book: 100 runs).

    Both start at P(right) = 0.05 (value -82.1). With the baseline (alpha_theta 2^-9,
    alpha_w 2^-6) the policy is near the best state-blind one, P(right) = 0.59 (value
    -11.6), within about 150 episodes; plain REINFORCE (alpha 2^-13) is still far from
    it (it needs about 600 episodes, measured over 10 seeds: docs/irl_pg.md)."""
    seeds, n = 3, 150
    ret_b, right_b = _curves("short_corridor_reinforce_baseline", seeds, n, tmp_path / "b")
    ret_r, right_r = _curves("short_corridor_reinforce", seeds, n, tmp_path / "r")
    assert ret_b.shape == ret_r.shape == (seeds, n)
    late_b, late_r = ret_b[:, 75:].mean(), ret_r[:, 75:].mean()
    print(f"seeds 0-{seeds - 1}: mean return, episodes 75-149: baseline {late_b:.1f}, "
          f"plain {late_r:.1f}; P(right) at 149: {right_b[:, -1]} vs {right_r[:, -1]}")  # fmt: skip
    assert right_b[:, 0] == pytest.approx(0.05, abs=0.001)  # the book's start
    assert right_r[:, 0] == pytest.approx(0.05, abs=0.001)
    assert -14.5 < late_b < -11.0  # the best blind value is -11.66: never beaten on average
    assert late_r < -20.0
    assert late_b > late_r + 8.0
    # P(right) moves with every step of the policy: averaged over the last 50 episodes
    p_b, p_r = right_b[:, -50:].mean(axis=1), right_r[:, -50:].mean(axis=1)
    print("mean P(right) over episodes 100-149, per seed:", p_b, p_r)
    assert np.all((0.4 < p_b) & (p_b < 0.8)) and 0.5 < p_b.mean() < 0.68
    assert np.all(p_r < 0.25)
    p = p_b.mean()
    assert value_of_right_probability(p) == pytest.approx(optimal_blind_value(), abs=1.0)
