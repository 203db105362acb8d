"""DQN on the flattened raw observation: flattening, seeding, and learning a chain MDP."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from gymnasium import spaces

import hri
from agents.rl.dqn import DQNLearner, ObservationFlattener, ReplayBuffer


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Tiny networks run faster on one thread (the machine is shared); restored after."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


class Chain:
    """``n`` states in a row, start at 0; action 1 right, 0 left (a wall at 0);
    reward 1 on reaching ``n - 1`` (terminal); truncated after ``horizon`` steps.
    The observation is a Dict like the robot's: a state and a (silent) feedback."""

    def __init__(self, n=8, horizon=20):
        self.n, self.horizon = n, horizon
        self.observation_space = spaces.Dict(
            {"state": spaces.Discrete(n), "feedback": spaces.Box(-1.0, 1.0, (1,), np.float32)}
        )
        self.action_space = spaces.Discrete(2)

    def _obs(self):
        return {"state": self.s, "feedback": np.zeros(1, np.float32)}

    def reset(self):
        self.s, self.t = 0, 0
        return self._obs()

    def step(self, a):
        self.s = max(0, self.s - 1) if a == 0 else self.s + 1
        self.t += 1
        term = self.s == self.n - 1
        return (
            self._obs(),
            float(term),
            term,
            (not term) and self.t >= self.horizon,
            {"executed_action": a},
        )


def run(learner, env, n_episodes, seed):
    learner.setup(env.observation_space, env.action_space, np.random.default_rng(seed))
    returns = []
    for _ in range(n_episodes):
        obs = env.reset()
        learner.start_episode(obs)
        done = False
        while not done:
            obs, r, term, trunc, info = env.step(learner.act(obs))
            learner.observe(obs, r, term, trunc, info)
            done = term or trunc
        learner.end_episode()
        returns.append(learner.stats()["return"])
    return np.array(returns)


PARAMS = {"hidden": [32], "learning_starts": 100, "epsilon_steps": 500, "target_update": 100,
          "batch_size": 32, "gamma": 0.9}  # fmt: skip


def test_flattener_one_hot_and_scaled_boxes():
    space = spaces.Dict({"a": spaces.Discrete(3), "b": spaces.Box(-2.0, 2.0, (2,), np.float32)})
    f = ObservationFlattener(space)
    x = f({"a": 1, "b": np.array([-2.0, 1.0], np.float32)})
    np.testing.assert_allclose(x, [0, 1, 0, 0.0, 0.75])
    assert ObservationFlattener(space, exclude=("b",)).n_features == 3
    env = hri.make("grid/fetch-v0", layout="open")
    obs, _ = env.reset(seed=0)
    g = ObservationFlattener(env.observation_space("robot"))
    v = g(obs["robot"])
    assert v.shape == (g.n_features,) and v.dtype == np.float32 and np.all((v >= 0) & (v <= 1))


def test_replay_buffer_ring_and_sampling():
    buf = ReplayBuffer(3, 2)
    for i in range(5):
        buf.add(np.full(2, i), i % 2, float(i), np.full(2, i + 1), i == 4)
    assert len(buf) == 3 and sorted(buf.r.tolist()) == [2.0, 3.0, 4.0]
    x, a, r, x2, done = buf.sample(8, np.random.default_rng(0))
    assert x.shape == (8, 2) and set(r.tolist()) <= {2.0, 3.0, 4.0}
    np.testing.assert_allclose(x2[:, 0] - x[:, 0], 1.0)


def test_dqn_learns_the_chain_and_beats_random():
    seed = 0
    env = Chain()
    learner = DQNLearner(**PARAMS)
    returns = run(learner, env, 80, seed)
    rng = np.random.default_rng(seed)
    random_success = np.mean([_random_episode(env, rng) for _ in range(200)])
    greedy = DQNLearner(**{**PARAMS, "epsilon_start": 0.0, "epsilon_end": 0.0})
    greedy.setup(env.observation_space, env.action_space, np.random.default_rng(1))
    greedy.q_net = learner.q_net
    obs, steps, done = env.reset(), 0, False
    while not done:
        obs, r, term, trunc, _ = env.step(greedy.act(obs))
        steps, done = steps + 1, term or trunc
    losses = np.array(learner.losses_)
    print(
        f"seed {seed}: success rate random {random_success:.2f}, DQN last 20 episodes {returns[-20:].mean():.2f}; "
        f"greedy steps to the end {steps} (optimal 7); loss first/last 100 steps {losses[:100].mean():.4f}/{losses[-100:].mean():.4f}"
    )
    assert returns[-20:].mean() >= 0.95 > random_success + 0.3
    assert steps == env.n - 1 and term
    assert losses[-100:].mean() < losses[:100].mean()


def _random_episode(env, rng):
    env.reset()
    while True:
        _, r, term, trunc, _ = env.step(int(rng.integers(2)))
        if term or trunc:
            return r


@pytest.mark.parametrize("double", [False, True])
def test_dqn_is_reproducible_from_the_generator(double):
    short = {**PARAMS, "learning_starts": 20, "epsilon_steps": 100, "double": double}
    a = DQNLearner(**short)
    b = DQNLearner(**short)
    ra, rb = run(a, Chain(), 8, seed=3), run(b, Chain(), 8, seed=3)
    np.testing.assert_array_equal(ra, rb)
    assert a.losses_ == b.losses_ and len(a.losses_) > 0 and np.isfinite(a.losses_).all()
    for pa, pb in zip(a.q_net.parameters(), b.q_net.parameters(), strict=True):
        assert torch.equal(pa, pb)
    c = DQNLearner(**short)
    run(c, Chain(), 8, seed=4)
    assert c.losses_ != a.losses_


def test_dqn_runs_on_the_grid_scene_with_demonstrations():
    env = hri.make("grid/fetch-v0", layout="open", max_cycles=30)
    learner = DQNLearner(hidden=[16], learning_starts=10, batch_size=8)
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(0)
    )
    obs, _ = env.reset(seed=0)
    learner.start_episode(obs["robot"])
    done, shown = False, []
    while not done:
        a = learner.act(obs["robot"])
        demo = int(np.flatnonzero(obs["tutor_0"]["optimal_actions"])[-1]) + 1
        shown.append(demo - 1)
        obs, r, term, trunc, info = env.step(
            {"robot": a, "tutor_0": {"point": 0, "gaze": 0, "feedback": 1, "demo": demo}}
        )
        learner.observe(obs["robot"], r["robot"], term["robot"], trunc["robot"], info["robot"])
        done = term["robot"] or trunc["robot"]
    learner.end_episode()
    n = len(learner.buffer)
    assert n == 7 and term["robot"]
    # the replay holds the demonstrated actions, not the proposed ones
    assert learner.buffer.a[:n].tolist() == shown
    assert shown[-1] == 6  # the last demonstrated action is "place"


class JudgedChain(Chain):
    """The chain with a tutor whose feedback judges the action before the one just
    executed (lag 1, as in the scenes with no feedback delay): +1 for a move right,
    -1 for a move left."""

    def reset(self):
        self._actions = []
        return super().reset()

    def _obs(self):
        judged = self._actions[-2] if len(getattr(self, "_actions", [])) >= 2 else None
        fb = 0.0 if judged is None else (1.0 if judged == 1 else -1.0)
        return {"state": self.s, "feedback": np.array([fb], np.float32)}

    def step(self, a):
        self._actions.append(a)
        return super().step(a)


def test_dqn_feedback_shapes_the_stored_reward_of_the_judged_transition():
    env = JudgedChain(horizon=15)
    learner = DQNLearner(**{**PARAMS, "learning_starts": 10_000, "feedback_beta": 0.25})
    run(learner, env, 1, seed=5)
    n = len(learner.buffer)
    a, r = learner.buffer.a[:n], learner.buffer.r[:n]
    base = np.zeros(n)
    base[-1] = 1.0 if learner.buffer.done[n - 1] else 0.0
    expected = base + 0.25 * np.where(a == 1, 1.0, -1.0)
    expected[-1] = base[-1]  # the last step's judgement never arrives
    print(f"seed 5: actions {a.tolist()}, stored rewards {np.round(r, 2).tolist()}")
    np.testing.assert_allclose(r, expected)
