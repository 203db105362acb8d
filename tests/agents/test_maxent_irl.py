"""Maximum-entropy IRL (agents.irl): feature counts matched, the demonstrator's
behaviour reproduced through `hri run`, and a demonstrated detour reproduced too
(it imitates the tutor, not the optimum)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import hri
from agents.irl import MaxEntIRLLearner
from agents.irl.maxent import absorbing_states, feature_tensor, maxent_irl
from hri import registry
from hri.cli import main
from hri.testing import check_learner

CLASSIC = Path(__file__).resolve().parents[2] / "scenarios" / "classic"
UP, RIGHT, DOWN, LEFT = range(4)


def cliff_path(moves: list[int]) -> list[tuple[int, int]]:
    """``(state, action)`` steps of ``moves`` from cliff walking's start (state 36)."""
    env = hri.make("classic/cliff-walking-v0")
    env.reset(seed=0)
    steps = []
    for a in moves:
        steps.append((env.state, a))
        env.step({"robot": a})
    assert env.terminal[env.state]
    return steps


EDGE = [UP] + [RIGHT] * 11 + [DOWN]  # the optimal path, return -13
SAFE = [UP] * 3 + [RIGHT] * 11 + [DOWN] * 3  # the book's safe path, return -17


def fitted(demos, **params) -> tuple[MaxEntIRLLearner, object]:
    env = hri.make("classic/cliff-walking-v0")
    learner = MaxEntIRLLearner(**params)
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(0)
    )
    learner.set_model(*env.model_arrays(), env.discount)
    learner.demos_ = demos
    return learner.fit(), env


def greedy_return(learner, env) -> float:
    obs, _ = env.reset(seed=0)
    total = 0.0
    for _ in range(100):
        obs, r, term, trunc, _ = env.step({"robot": learner.act(obs["robot"])})
        total += r["robot"]
        if term["robot"]:
            break
    return total


def test_features_and_absorbing_states():
    T, _ = hri.make("classic/cliff-walking-v0").model_arrays()
    assert np.flatnonzero(absorbing_states(T)).tolist() == [47]
    F = feature_tensor(T, "state")
    assert F.shape == (48, 4, 48) and np.all(F[47] == 0) and np.all(F[:47, :, -1] == 1)
    assert feature_tensor(T, "state_action").shape == (48, 4, 47 * 4 + 1)
    with pytest.raises(ValueError, match="unknown features 'cells'"):
        feature_tensor(T, "cells")
    with pytest.raises(ValueError, match="at least one non-empty demonstration"):
        maxent_irl(T, F, [[]])


@pytest.mark.parametrize("features", ["state", "state_action"])
@pytest.mark.parametrize("path", ["edge", "safe"])
def test_expected_feature_counts_match_the_demonstrations_within_5_percent(features, path):
    demos = [cliff_path(EDGE if path == "edge" else SAFE)] * 3
    learner, _ = fitted(demos, features=features)
    mu_d, mu = learner.expected_feature_counts()
    err = np.abs(mu_d - mu).sum() / np.abs(mu_d).sum()
    print(f"{features}/{path}: relative feature-count mismatch {err:.4f}, "
          f"steps {mu[-1]:.2f} vs {mu_d[-1]:.0f}")  # fmt: skip
    assert err < 0.05 and learner.stats()["feature_error"] < 0.05
    assert mu[-1] == pytest.approx(mu_d[-1], rel=0.05)  # the expected length, too


def test_it_reproduces_the_demonstrated_path_not_the_optimum():
    """Shown the safe path (-17), the plan on the learned reward walks the safe path;
    shown the edge (-13), the edge: the learned reward is the tutor's, not the task's."""
    for moves, expected in ((SAFE, -17.0), (EDGE, -13.0)):
        learner, env = fitted([cliff_path(moves)] * 3)
        assert greedy_return(learner, env) == expected


def test_cliff_walking_through_hri_run(tmp_path):
    """3 demonstrations, then 20 practice episodes: every one walks the edge (-13); the
    plan is optimal in states the demonstrations never visited (>= 90 % of live states)."""
    out = tmp_path / "irl"
    args = ["run", str(CLASSIC / "cliff_walking_maxent_irl.toml"), "--seeds", "2", "--out", str(out), "-q"]  # fmt: skip
    assert main(args) == 0
    with (out / "episodes.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    practice = [r for r in rows if r["kind"] == "practice"]
    assert len(practice) == 40
    assert {float(r["return"]) for r in practice} == {-13.0}
    agreement = [float(r["agreement"]) for r in practice]
    print(f"agreement {min(agreement):.3f}, reward_corr {practice[-1]['reward_corr']}")
    assert min(agreement) >= 0.9
    assert max(float(r["feature_error"]) for r in practice) < 0.05


def test_without_demonstrations_it_acts_at_random():
    env = hri.make("classic/cliff-walking-v0")
    learner = MaxEntIRLLearner()
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(0)
    )
    learner.set_model(*env.model_arrays(), env.discount)
    obs, _ = env.reset(seed=0)
    actions = {learner.act(obs["robot"]) for _ in range(40)}
    assert actions == {0, 1, 2, 3}
    assert np.isnan(learner.stats()["agreement"])
    with pytest.raises(RuntimeError, match="no demonstration yet"):
        learner.expected_feature_counts()


def test_the_protocol_and_clear_errors():
    check_learner(
        registry.load("hri.learners", "maxent_irl"), "classic/cliff-walking-v0", n_steps=30
    )
    corridor = hri.make("classic/short-corridor-v0")
    learner = MaxEntIRLLearner()
    learner.setup(
        corridor.observation_space("robot"),
        corridor.action_space("robot"),
        np.random.default_rng(0),
    )
    with pytest.raises(ValueError, match="observes 1 states but the model has 4"):
        learner.set_model(*corridor.model_arrays(), 1.0)
    grid = hri.make("grid/fetch-v0")
    with pytest.raises(ValueError, match="needs a robot observation with a Discrete 'state'"):
        MaxEntIRLLearner().setup(
            grid.observation_space("robot"), grid.action_space("robot"), np.random.default_rng(0)
        )
