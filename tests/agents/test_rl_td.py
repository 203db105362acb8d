"""Tabular building blocks: tables, exploration, TD control and prediction, planning."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from agents.rl import (
    ActionValueTable,
    ConstantAlphaMC,
    DecaySchedule,
    TD0Prediction,
    TDControl,
    argmax_random,
    epsilon_greedy_probs,
    from_toy_text,
    policy_evaluation,
    q_from_v,
    sample,
    softmax_probs,
    value_iteration,
)
from agents.rl.planning import value_iteration as vi


# -- tables -------------------------------------------------------------------------
def test_action_value_table_grows_and_reads_init_for_unseen_states():
    q = ActionValueTable(3, init=0.5)
    assert q.row(("never", 1)).tolist() == [0.5, 0.5, 0.5]
    assert q.values(("never", 1)) == [0.5, 0.5, 0.5]
    assert len(q) == 0  # reading does not create a row
    for i in range(10):
        q.add(i, i % 3, 1.0)
    q.row(7)[1] = 99.0  # row() is a copy
    assert q.values(7) == [0.5, 1.5, 0.5]
    assert len(q) == 10
    assert q.get(7, 1) == 1.5 and q.get(7, 0) == 0.5
    assert q.as_array().shape == (10, 3)
    q.set("x", 2, -4.0)
    assert q.row("x").tolist() == [0.5, 0.5, -4.0]
    with pytest.raises(ValueError, match="n_actions"):
        ActionValueTable(0)


# -- exploration ----------------------------------------------------------------------
def test_epsilon_greedy_shares_greedy_mass_between_ties():
    p = epsilon_greedy_probs(np.array([1.0, 3.0, 3.0, 0.0]), 0.2)
    np.testing.assert_allclose(p, [0.05, 0.45, 0.45, 0.05])
    with pytest.raises(ValueError, match="epsilon"):
        epsilon_greedy_probs(np.zeros(2), 1.5)


def test_softmax_matches_boltzmann_and_is_greedy_at_zero_temperature():
    v = np.array([0.0, 1.0, 2.0])
    np.testing.assert_allclose(softmax_probs(v, 1.0), np.exp(v) / np.exp(v).sum())
    np.testing.assert_allclose(softmax_probs(np.array([1.0, 5.0, 5.0]), 0.0), [0, 0.5, 0.5])
    assert np.isfinite(softmax_probs(np.array([1e6, 0.0]), 1e-3)).all()


def test_ties_are_broken_at_random_from_the_generator():
    rng = np.random.default_rng(0)
    picks = [argmax_random(np.array([2.0, 2.0, 1.0, 2.0]), rng) for _ in range(3000)]
    counts = np.bincount(picks, minlength=4)
    print("tie counts (seed 0):", counts)
    assert counts[2] == 0 and min(counts[[0, 1, 3]]) > 900
    again = [
        argmax_random(np.array([2.0, 2.0, 1.0, 2.0]), np.random.default_rng(0)) for _ in range(5)
    ]
    assert len(set(again)) == 1  # same generator state -> same choice
    assert sample(np.array([0.0, 1.0]), rng) == 1


def test_decay_schedule():
    s = DecaySchedule(1.0, 0.5, 0.1)
    assert [s(k) for k in range(5)] == [1.0, 0.5, 0.25, 0.125, 0.1]


# -- TD control -------------------------------------------------------------------------
def test_td_targets_by_hand():
    td = TDControl(2, "q_learning", alpha=0.5, gamma=0.9)
    td.q.set("b", 0, 1.0)
    td.q.set("b", 1, 3.0)
    err = td.update("a", 0, 1.0, "b", terminal=False)
    assert err == pytest.approx(1.0 + 0.9 * 3.0)
    assert td.q.get("a", 0) == pytest.approx(0.5 * 3.7)
    sarsa = TDControl(2, "sarsa", alpha=1.0, gamma=0.9)
    sarsa.q.set("b", 0, 1.0)
    sarsa.update("a", 1, 0.0, "b", terminal=False, next_action=0)
    assert sarsa.q.get("a", 1) == pytest.approx(0.9)
    exp = TDControl(2, "expected_sarsa", alpha=1.0, gamma=0.5)
    exp.q.set("b", 0, 2.0)
    exp.q.set("b", 1, 4.0)
    exp.update("a", 0, 1.0, "b", terminal=False, next_probs=np.array([0.25, 0.75]))
    assert exp.q.get("a", 0) == pytest.approx(1.0 + 0.5 * 3.5)
    exp.update("a", 1, 1.0, "b", terminal=True)
    assert exp.q.get("a", 1) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="next_action"):
        sarsa.update("a", 0, 0.0, "b", terminal=False)
    with pytest.raises(ValueError, match="method"):
        TDControl(2, "dyna")


def _random_mdp(rng, n_s=6, n_a=3):
    P = rng.dirichlet(np.ones(n_s), size=(n_s, n_a))
    R = rng.normal(size=(n_s, n_a))
    return P, R


@pytest.mark.parametrize("method", ["q_learning", "expected_sarsa"])
def test_td_control_converges_to_value_iteration_on_a_random_mdp(method):
    seed = 3
    rng = np.random.default_rng(seed)
    P, R = _random_mdp(rng)
    gamma = 0.8
    v_star, _ = value_iteration(P, R, gamma)
    q_star = q_from_v(P, R, v_star, gamma)
    td = TDControl(3, method, alpha=0.05, gamma=gamma)
    s = 0
    # uniformly random behaviour: off-policy for Q-learning; expected Sarsa targets the greedy policy
    for _ in range(40_000):
        a = int(rng.integers(3))
        s2 = int(rng.choice(6, p=P[s, a]))
        greedy = np.eye(3)[int(np.argmax(td.q.row(s2)))]
        td.update(s, a, R[s, a], s2, False, next_probs=greedy)
        s = s2
    err = np.max(np.abs(td.q.as_array()[np.argsort(list(td.q.index))] - q_star))
    print(f"seed {seed} {method}: max |Q - Q*| = {err:.3f} (|Q*| max {np.abs(q_star).max():.2f})")
    assert err < 0.25


class _Model:
    """Sample a classic scene's exact model (faster than stepping the scene)."""

    def __init__(self, scene_id):
        env = hri.make(scene_id)
        self.P, self.R, self.terminal = from_toy_text(env.transition_model())
        self.start = env.start_state
        self.cum = np.cumsum(self.P, axis=2)

    def step(self, s, a, rng):
        s2 = int(np.searchsorted(self.cum[s, a], rng.random() * self.cum[s, a, -1]))
        return s2, self.R[s, a], bool(self.terminal[s2])


def _run_td(model, td, explore, n_episodes, seed, horizon=200):
    """Episodes of TD control on a model; returns per-episode returns."""
    rng = np.random.default_rng(seed)
    n_a = model.P.shape[1]
    returns = []
    for _ in range(n_episodes):
        s, ret = model.start, 0.0
        a = sample(explore(td.q.row(s)), rng)
        for _ in range(horizon):
            s2, r, term = model.step(s, a, rng)
            a2 = sample(explore(td.q.row(s2)), rng)
            td.update(s, a, r, s2, term, next_action=a2, next_probs=explore(td.q.row(s2)))
            s, a, ret = s2, a2, ret + r
            if term:
                break
        returns.append(ret)
    assert n_a == td.q.n_actions
    return np.array(returns)


def _greedy_return(model, td):
    s, ret = model.start, 0.0
    for _ in range(100):
        s, r, term = model.step(s, int(np.argmax(td.q.row(s))), np.random.default_rng(0))
        ret += r
        if term:
            break
    return ret


def test_cliff_walking_example_6_6_q_learning_optimal_path_sarsa_safe_path():
    """Sutton & Barto Example 6.6: eps=0.1, alpha=0.5, averaged over seeds 0-2.
    Q-learning learns the optimal path along the cliff (-13) but earns less
    online than Sarsa, which learns a safer path (-17 on the top row)."""
    model = _Model("classic/cliff-walking-v0")
    explore = lambda q: epsilon_greedy_probs(q, 0.1)  # noqa: E731
    online = {"q_learning": [], "sarsa": []}
    greedy = {"q_learning": [], "sarsa": []}
    for seed in range(3):
        for method in online:
            td = TDControl(4, method, alpha=0.5, gamma=1.0)
            online[method].append(_run_td(model, td, explore, 250, seed=seed)[100:].mean())
            greedy[method].append(_greedy_return(model, td))
    print("seeds 0-2, episodes 100-250: mean online return", online, "greedy return", greedy)
    assert greedy["q_learning"] == [-13.0] * 3
    # Sarsa values the eps-greedy policy, whose greedy path keeps off the cliff edge
    # (after 250 episodes it is not always a clean -17: one seed still loops)
    assert all(g < -13.0 for g in greedy["sarsa"])
    assert np.mean(online["sarsa"]) > np.mean(online["q_learning"]) + 10.0


# -- prediction ---------------------------------------------------------------------------
def test_td0_and_mc_updates_by_hand():
    td = TD0Prediction(alpha=0.5, gamma=1.0, v_init=0.5)
    td.update("A", 0.0, "B", False)  # 0 + 0.5 - 0.5 = 0
    td.update("B", 1.0, "end", True)
    assert td.v["A"] == 0.5 and td.v["B"] == 0.75
    mc = ConstantAlphaMC(alpha=0.5, gamma=1.0, v_init=0.5)
    mc.start_episode()
    mc.update("A", 0.0, "B", False)
    mc.update("B", 1.0, "end", True)
    assert mc.v["A"] == 0.5  # nothing before the episode ends
    mc.end_episode()
    assert mc.v["A"] == 0.75 and mc.v["B"] == 0.75


# -- planning -----------------------------------------------------------------------------------
def test_value_iteration_matches_the_classic_scenes_exact_values():
    for scene_id in ("classic/cliff-walking-v0", "classic/gridworld-4x3-v0"):
        env = hri.make(scene_id)
        P, R, terminal = from_toy_text(env.transition_model())
        v, policy = vi(P, R, env.discount, terminal=terminal)
        np.testing.assert_allclose(v, env.optimal_values(), atol=1e-6)
        v_pi = policy_evaluation(P, R, policy, env.discount, terminal=terminal)
        np.testing.assert_allclose(v_pi, v, atol=1e-6)
        print(scene_id, "V*(start) =", v[env.start_state])


def test_policy_evaluation_matches_a_linear_solve_and_rejects_bad_models():
    rng = np.random.default_rng(5)
    P, R = _random_mdp(rng)
    pi = rng.dirichlet(np.ones(3), size=6)
    gamma = 0.9
    P_pi = np.einsum("sa,sat->st", pi, P)
    r_pi = (pi * R).sum(1)
    exact = np.linalg.solve(np.eye(6) - gamma * P_pi, r_pi)
    np.testing.assert_allclose(policy_evaluation(P, R, pi, gamma), exact, atol=1e-8)
    with pytest.raises(ValueError, match="sum to 1"):
        value_iteration(P * 2, R, gamma)
    with pytest.raises(ValueError, match="expected P"):
        value_iteration(P, R[:, :2], gamma)
    with pytest.raises(RuntimeError, match="did not converge"):
        policy_evaluation(np.ones((1, 1, 1)), np.ones((1, 1)), np.zeros(1, int), 1.0, max_iter=50)
