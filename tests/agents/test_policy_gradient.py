"""Policy-gradient learners (agents.rl.pg, agents.rl.actor_critic): returns and GAE by
hand, learning a chain, determinism from the run's generator, every scene through
the flattened observation, clear errors for bad parameters."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from gymnasium import spaces

from agents.rl.actor_critic import ActorCriticLearner, PPOLearner, gae
from agents.rl.pg import ReinforceLearner, discounted_returns
from hri import registry
from hri.errors import HRIError
from hri.runner import run_scenario
from hri.scenario import Scenario, load_scenario
from hri.testing import check_learner


@pytest.fixture(autouse=True)
def restore_torch_threads():
    """The learners set torch's thread count (process-wide): restore it after each test."""
    before = torch.get_num_threads()
    yield
    torch.set_num_threads(before)


class Chain:
    """``n`` states in a row, start at 0; action 1 right, 0 left (a wall at 0); reward
    +1 on reaching ``n - 1`` (terminal), -0.01 per other step; truncated after
    ``horizon`` steps. A Dict observation like the robot's."""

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
        trunc = (not term) and self.t >= self.horizon
        return self._obs(), 1.0 if term else -0.01, term, trunc, {"executed_action": a}


def run(learner, env, n_episodes, seed):
    """``(n_episodes,)`` success (reached the end) per episode."""
    learner.setup(env.observation_space, env.action_space, np.random.default_rng(seed))
    success = []
    for _ in range(n_episodes):
        obs = env.reset()
        learner.start_episode(obs)
        done = term = False
        while not done:
            obs, r, term, trunc, info = env.step(learner.act(obs))
            learner.observe(obs, r, term, trunc, info)
            done = term or trunc
        learner.end_episode()
        success.append(float(term))
    return np.array(success)


def test_discounted_returns_and_gae_by_hand():
    np.testing.assert_allclose(discounted_returns(np.array([1.0, 1.0, 1.0]), 0.5), [1.75, 1.5, 1])
    r = np.array([1.0, 0.0, 2.0])
    v = np.array([0.5, 1.0, 1.0])
    v2 = np.array([1.0, 1.0, 4.0])
    # step 1 ends its episode by truncation (bootstraps, no accumulation across), step 2
    # continues past the rollout (bootstraps from v(s') = 4)
    adv = gae(r, v, v2, np.array([False, False, False]), np.array([False, True, False]), 0.9, 0.5)
    d0, d1, d2 = 1 + 0.9 * 1 - 0.5, 0 + 0.9 * 1 - 1, 2 + 0.9 * 4 - 1
    np.testing.assert_allclose(adv, [d0 + 0.45 * d1, d1, d2])
    term = gae(r, v, v2, np.array([False, True, False]), np.array([False, True, False]), 0.9, 0.5)
    np.testing.assert_allclose(term[1], 0 - 1)  # terminated: no bootstrap


LEARNERS = {
    "reinforce": (ReinforceLearner, {"hidden": [16], "value_hidden": [16], "lr": 0.01, "value_lr": 0.01}),
    "actor_critic": (ActorCriticLearner, {"hidden": [16], "value_hidden": [16], "lr": 0.01, "n_steps": 16}),
    "ppo": (PPOLearner, {"hidden": [16], "value_hidden": [16], "lr": 0.003, "n_steps": 64}),
}  # fmt: skip


def test_a_random_policy_seldom_reaches_the_end_of_the_chain():
    rng = np.random.default_rng(0)
    env, hits = Chain(), 0
    for _ in range(400):
        env.reset()
        term = trunc = False
        while not (term or trunc):
            _, _, term, trunc, _ = env.step(int(rng.integers(2)))
        hits += term
    print(f"random policy: success {hits / 400:.2f}")
    assert hits / 400 < 0.4  # so 19 of 20 successes cannot come by chance


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_each_learns_the_chain(name):
    cls, params = LEARNERS[name]
    for seed in (0, 1, 2):
        success = run(cls(gamma=0.95, **params), Chain(), 150, seed)
        print(
            f"{name} seed {seed}: success, first 20 {success[:20].mean():.2f}, last 20 {success[-20:].mean():.2f}"
        )
        assert success[-20:].mean() >= 0.95


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_the_same_seed_gives_the_same_learner_and_another_seed_does_not(name):
    cls, params = LEARNERS[name]
    runs = []
    for seed in (3, 3, 4):
        learner = cls(**params)
        success = run(learner, Chain(horizon=8), 12, seed)
        weights = torch.cat([w.detach().flatten() for w in learner.policy_net.parameters()])
        runs.append((success, weights, learner.stats()))
    assert np.array_equal(runs[0][0], runs[1][0]) and torch.equal(runs[0][1], runs[1][1])
    assert runs[0][2] == runs[1][2]
    assert not torch.equal(runs[0][1], runs[2][1])


@pytest.mark.parametrize("name", sorted(LEARNERS))
@pytest.mark.parametrize(
    "scene_id", ["grid/fetch-v0", "classic/cliff-walking-v0", "classic/short-corridor-v0"]
)
def test_the_protocol_on_scenes(name, scene_id):
    check_learner(
        registry.load("hri.learners", name), scene_id, n_steps=30, params=LEARNERS[name][1]
    )


def _scenario(learner: str, params: dict) -> Scenario:
    return Scenario.model_validate(
        {
            "name": "pg",
            "scene": {"id": "grid/fetch-v0"},
            "tutors": [{"id": "demonstrator"}],
            "learner": {"id": learner, "params": params},
            "budget": {"demo_episodes": 1, "practice_episodes": 3},
        }
    )


@pytest.mark.parametrize("name", ["actor_critic", "ppo", "reinforce"])
def test_hri_runs_on_the_grid_with_episode_statistics_and_is_deterministic(name):
    params = {**LEARNERS[name][1], "n_steps": 16} if name != "reinforce" else LEARNERS[name][1]
    a = run_scenario(_scenario(name, params), seed=5).rows
    b = run_scenario(_scenario(name, params), seed=5).rows
    assert repr(a) == repr(b) and len(a) == 4  # repr: NaN (no update yet) equals itself
    for key in ("return", "steps", "loss", "updates", "pi[0]"):
        assert key in a[-1], key
    assert a[-1]["updates"] > 0
    if name != "reinforce":
        assert {"value_loss", "entropy"} <= set(a[-1])


def test_bad_parameters_are_clear_errors(tmp_path):
    env = Chain()
    with pytest.raises(ValueError, match="init_logits has 3 values; the scene has 2 actions"):
        ReinforceLearner(init_logits=[0, 0, 0], hidden=[]).setup(
            env.observation_space, env.action_space, np.random.default_rng(0)
        )
    with pytest.raises(ValueError, match=r"exclude names \['positon'\], not keys"):
        ActorCriticLearner(exclude=["positon"]).setup(
            env.observation_space, env.action_space, np.random.default_rng(0)
        )
    with pytest.raises(TypeError, match="needs a Discrete action space"):
        PPOLearner().setup(env.observation_space, spaces.Box(-1, 1, (2,)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="clip"):
        ActorCriticLearner(clip=1.5)
    with pytest.raises(ValueError, match="Extra inputs are not permitted"):
        ReinforceLearner(baselines="value")
    path = tmp_path / "bad.toml"
    path.write_text(
        '[scene]\nid = "grid/fetch-v0"\n[learner]\nid = "reinforce"\nparams = { baseline = "mean" }\n'
    )
    with pytest.raises(HRIError, match="baseline"):
        load_scenario(path)
