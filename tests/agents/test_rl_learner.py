"""TabularLearner and TDPredictionLearner through the learner protocol."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

import hri
from agents.rl import TabularLearner, TDPredictionLearner, executed_action, state_key
from hri.learner_api import Learner


def drive(learner, env, seed, demo=False, tutor=True):
    """One episode; ``demo``: the tutor drives the robot along an optimal action."""
    obs, _ = env.reset(seed=seed)
    learner.start_episode(obs["robot"])
    done = False
    while not done:
        action = learner.act(obs["robot"])
        actions = {"robot": action}
        if tutor:
            opt = obs["tutor_0"]["optimal_actions"]
            d = int(np.flatnonzero(opt)[0]) + 1 if demo else 0
            actions["tutor_0"] = {"point": 0, "gaze": 0, "feedback": 1, "demo": d}
        obs, rew, term, trunc, info = env.step(actions)
        learner.observe(obs["robot"], rew["robot"], term["robot"], trunc["robot"], info["robot"])
        done = term["robot"] or trunc["robot"]
    learner.end_episode()
    return learner.stats()


def make(env, seed=0, cls=TabularLearner, **params):
    learner = cls(**params)
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(seed)
    )
    return learner


def test_params_are_strict_and_documented():
    assert issubclass(TabularLearner, Learner) and issubclass(TDPredictionLearner, Learner)
    for cls in (TabularLearner, TDPredictionLearner):
        for name, field in cls.Params.model_fields.items():
            assert field.description, f"{cls.__name__}.{name} has no description"
    required = {"algorithm", "alpha", "gamma", "epsilon", "epsilon_decay", "exploration", "temperature",
                "feedback", "beta", "consistency", "feedback_lag", "use_cues", "cue_weight", "q_init"}  # fmt: skip
    assert required <= set(TabularLearner.Params.model_fields)
    with pytest.raises(ValidationError, match="extra"):
        TabularLearner(epsilom=0.1)
    with pytest.raises(ValidationError):
        TabularLearner(feedback="telepathy")
    with pytest.raises(ValidationError):
        TabularLearner(alpha=0.0)


def test_state_keys():
    grid = {
        "position": np.array([3, 4]),
        "holding": 1,
        "objects": np.array([[3, 4, 1, 0, 0], [-1, -1, 0, -1, -1]], np.float32),
        "places": np.zeros((5, 3)),
        "feedback": np.array([1.0]),
    }
    assert state_key(grid) == (3, 4, 1, ((3, 4), (-1, -1)))
    assert state_key({"state": np.int64(5), "position": np.array([0, 5])}) == 5
    assert state_key({"x": np.array([0.5, 1.0]), "feedback": np.zeros(1)}) == (("x", (0.5, 1.0)),)
    with pytest.raises(ValueError, match="no world state"):
        state_key({"feedback": np.zeros(1)})


def test_executed_action_prefers_info_then_last_action():
    assert executed_action({"last_action": 3}, {"executed_action": 5}, 0) == 5
    assert executed_action({"last_action": 3}, {}, 0) == 2
    assert executed_action({"last_action": 0}, {}, 4) == 4
    with pytest.raises(ValueError, match="executed"):
        executed_action({}, {}, None)


@pytest.mark.parametrize("algorithm", ["q_learning", "sarsa", "expected_sarsa"])
def test_demonstrated_steps_update_the_executed_action_not_the_proposed_one(algorithm):
    env = hri.make("grid/fetch-v0", layout="open")
    learner = make(env, algorithm=algorithm, alpha=0.5, gamma=0.95, epsilon=0.5)
    for ep in range(8):
        s = drive(learner, env, seed=ep, demo=True)
        assert s["demonstrated_steps"] == s["steps"] == 7.0
    q = learner.td.q
    assert len(q) == 7  # only the demonstrated path was visited
    for state in q.states():  # one updated action per state: the demonstrated one
        assert np.count_nonzero(q.row(state)) == 1, (state, q.row(state))
    if algorithm == "q_learning":  # off-policy: the greedy policy now follows the demonstration
        greedy = make(env, alpha=0.5, epsilon=0.0)
        greedy.td = learner.td
        s = drive(greedy, env, seed=99)
        print("greedy after 8 demonstrations (seed 0):", s)
        assert s["steps"] == 7.0 and s["demonstrated_steps"] == 0.0


def test_sarsa_truncated_episode_is_flushed_and_runs_are_reproducible():
    env = hri.make("grid/fetch-v0", layout="open", max_cycles=5)
    runs = []
    for _ in range(2):
        learner = make(
            env, seed=7, algorithm="sarsa", alpha=0.5, epsilon=0.3, exploration="epsilon_greedy"
        )
        stats = [drive(learner, env, seed=ep) for ep in range(5)]
        assert all(s["steps"] == 5.0 for s in stats)
        runs.append((stats, learner.td.q.as_array()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    # every executed (s, a) of an episode was updated, the last one included
    assert np.count_nonzero(runs[0][1]) > 0


def test_softmax_exploration_and_epsilon_decay():
    env = hri.make("grid/fetch-v0", layout="open", max_cycles=3)
    learner = make(env, exploration="softmax", temperature=0.5, feedback="policy_shaping")
    drive(learner, env, seed=0)
    probs = learner.action_probs(env.reset(seed=0)[0]["robot"])
    assert probs.shape == (7,) and probs.sum() == pytest.approx(1.0)
    decayed = make(env, epsilon=0.5, epsilon_decay=0.5, epsilon_min=0.1)
    eps = [drive(decayed, env, seed=k)["epsilon"] for k in range(4)]
    assert eps == [0.5, 0.25, 0.125, 0.1]


def test_use_cues_needs_a_grid_observation():
    env = hri.make("classic/cliff-walking-v0")
    with pytest.raises(ValueError, match="use_cues needs a grid observation"):
        make(env, use_cues=True)


def _random_walk_rms(algorithm, alpha, runs=10, episodes=100):
    env = hri.make("classic/random-walk-v0")
    truth = [1 / 6, 2 / 6, 3 / 6, 4 / 6, 5 / 6]
    curves = []
    for run in range(runs):
        learner = make(
            env, seed=run, cls=TDPredictionLearner, algorithm=algorithm, alpha=alpha,
            report_states=[1, 2, 3, 4, 5], true_values=truth,
        )  # fmt: skip
        curves.append(
            [
                drive(learner, env, seed=run * 1000 + ep, tutor=False)["rms_error"]
                for ep in range(episodes)
            ]
        )
    return np.mean(curves, axis=0), learner


def test_random_walk_example_6_2_td_beats_constant_alpha_mc():
    """Sutton & Barto Example 6.2 (right panel): RMS error over A..E, averaged over
    runs (seeds 0-9), after 100 episodes: TD(0) alpha=0.05 ~0.05, MC alpha=0.02 ~0.1."""
    td, learner = _random_walk_rms("td0", 0.05)
    mc, _ = _random_walk_rms("mc", 0.02)
    print(
        f"RMS after 1/10/100 episodes: TD(0.05) {td[[0, 9, 99]].round(3)}, MC(0.02) {mc[[0, 9, 99]].round(3)}"
    )
    assert td[99] < 0.07
    assert mc[99] > td[99]
    assert td[0] > 0.2  # starts from V = 0.5 everywhere (RMS 0.236 after one episode or less)
    stats = learner.stats()
    assert set(stats) == {"V[1]", "V[2]", "V[3]", "V[4]", "V[5]", "rms_error"}
    with pytest.raises(ValueError, match="report_states"):
        make(hri.make("classic/random-walk-v0"), cls=TDPredictionLearner, true_values=[0.5])
