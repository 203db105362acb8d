"""Each feedback strategy (and the cue bias) learns the grid fetch faster than plain Q-learning.

A tiny driver loop stands in for the run loop and for a tutor: the simulated
oracle reads the tutor observation's ``last_action_optimal`` and answers +1
(feedback index 2) for an optimal action, -1 (index 0) for a wrong one; the
pointing tutor points (and looks) at the current subgoal's referent
(``target``). Agents never import ``tutors/``: the oracle lives here.
"""

from __future__ import annotations

import numpy as np
import pytest

import hri
from agents.rl import TabularLearner

SEEDS = (0, 1)
N_EPISODES = 40
BASE = {"alpha": 0.5, "gamma": 0.95, "epsilon": 0.1}


def run_fetch(
    params,
    seed,
    n_episodes=N_EPISODES,
    feedback=True,
    point=False,
    teacher_c=1.0,
    out=None,
    **scene,
):
    """Steps per episode ``(n_episodes,)`` of a TabularLearner on grid/fetch-v0 'open'.

    ``teacher_c``: the oracle's consistency (each label flipped with probability
    ``1 - teacher_c``, drawn from its own generator seeded ``1000 + seed``).
    ``out``: a list that receives the learner's last stats.
    """
    env = hri.make("grid/fetch-v0", layout="open", random_start=True, **scene)
    learner = TabularLearner(**params)
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(seed)
    )
    teacher_rng = np.random.default_rng(1000 + seed)
    steps = []
    for ep in range(n_episodes):
        obs, _ = env.reset(seed=seed * 1000 + ep)
        learner.start_episode(obs["robot"])
        done = False
        while not done:
            action = learner.act(obs["robot"])
            tutor = obs["tutor_0"]
            fb = {0: 1, 1: 2, 2: 0}[int(tutor["last_action_optimal"])] if feedback else 1
            if fb != 1 and teacher_c < 1.0 and teacher_rng.random() >= teacher_c:
                fb = 2 - fb  # a wrong label
            ref = int(tutor["target"]) if point else 0
            cue = {"point": ref, "gaze": ref, "feedback": fb, "demo": 0}
            obs, rew, term, trunc, info = env.step({"robot": action, "tutor_0": cue})
            learner.observe(
                obs["robot"], rew["robot"], term["robot"], trunc["robot"], info["robot"]
            )
            done = term["robot"] or trunc["robot"]
        learner.end_episode()
        steps.append(learner.stats()["steps"])
    if out is not None:
        out.append(learner.stats())
    return np.array(steps)


def mean_steps(params, **kw):
    return float(np.mean([run_fetch(params, s, **kw) for s in SEEDS]))


def test_an_inconsistent_teacher_still_helps_and_advise_estimates_its_consistency(baseline):
    """The oracle is right with probability C = 0.8. Advise multiplies the Q policy:
    with epsilon-greedy the greedy mass on untried actions swamps a factor C/(1-C),
    so it is run with a softmax over Q (as in Griffith et al. 2013)."""
    res, stats = {}, []
    softmax = {"exploration": "softmax", "temperature": 0.05}
    for name, extra in (
        ("policy_shaping", softmax),
        ("reward_shaping", {}),
        ("action_biasing", {}),
        ("tamer", {}),
    ):
        out = stats if name == "policy_shaping" else None
        res[name] = float(
            np.mean(
                [
                    run_fetch({**BASE, **extra, "feedback": name}, s, teacher_c=0.8, out=out)
                    for s in SEEDS
                ]
            )
        )
    c_hat = [s["consistency"] for s in stats]
    print(
        f"seeds {SEEDS}, teacher C=0.8, mean steps/episode: none {baseline:.1f}, {res}; Advise C estimates {np.round(c_hat, 3)}"
    )
    assert all(v < 0.8 * baseline for v in res.values())
    assert np.allclose(c_hat, 0.8, atol=0.06)


@pytest.fixture(scope="module")
def baseline():
    return mean_steps({**BASE, "feedback": "none"})


@pytest.mark.parametrize(
    "strategy", ["reward_shaping", "policy_shaping", "action_biasing", "control_sharing", "tamer"]
)
def test_feedback_strategy_learns_faster_than_none(strategy, baseline):
    got = mean_steps({**BASE, "feedback": strategy})
    print(
        f"seeds {SEEDS}, {N_EPISODES} episodes, mean steps/episode: none {baseline:.1f}, {strategy} {got:.1f}"
    )
    assert got < 0.6 * baseline


def test_the_right_feedback_lag_matters_when_feedback_is_delayed():
    """feedback_delay=1: the signal judges the action 2 steps back (lag 2).
    A learner assuming lag 1 credits the wrong step; uniform credit around the
    wrong lag recovers most of the benefit."""
    res = {
        (lag, credit): mean_steps(
            {**BASE, "feedback": "tamer", "feedback_lag": lag, "credit": credit}, feedback_delay=1
        )
        for lag, credit in ((1, "point"), (2, "point"), (1, "uniform"))
    }
    print(f"seeds {SEEDS}, tamer with feedback_delay=1, mean steps/episode by (lag, credit):", res)
    assert res[(2, "point")] < 0.5 * res[(1, "point")]
    assert res[(1, "uniform")] < 0.7 * res[(1, "point")]


def test_cue_bias_learns_faster_than_none_without_feedback(baseline):
    got = mean_steps({**BASE, "use_cues": True, "cue_weight": 0.8}, feedback=False, point=True)
    print(
        f"seeds {SEEDS}, no feedback, pointing+gaze at the target: none {baseline:.1f}, use_cues {got:.1f}"
    )
    assert got < 0.8 * baseline
