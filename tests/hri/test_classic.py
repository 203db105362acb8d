"""The classic scenes reproduce the published dynamics, returns and values exactly."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from hri.cues import referent_angles
from hri.scenes.classic import true_values
from hri.scenes.classic.mdp import model_arrays, policy_evaluation, value_iteration
from hri.tutor_api import no_cue

UP, RIGHT, DOWN, LEFT = range(4)
NORTH, EAST, SOUTH, WEST = range(4)
SCENE_IDS = [
    "classic/cliff-walking-v0",
    "classic/windy-gridworld-v0",
    "classic/random-walk-v0",
    "classic/gridworld-4x3-v0",
]


def run(env, actions, seed=0):
    """Play ``actions`` from a fresh reset; return (rewards, final obs, final terms, final infos)."""
    obs, infos = env.reset(seed=seed)
    rewards, terms = [], {}
    for a in actions:
        assert env.agents, "the episode ended before the action sequence did"
        obs, rew, terms, _truncs, infos = env.step({"robot": a})
        rewards.append(rew["robot"])
    return rewards, obs, terms, infos


# -- cliff walking (Example 6.6) -------------------------------------------------------
def test_cliff_model_matches_gymnasium_cliffwalking():
    import gymnasium as gym

    ref = gym.make("CliffWalking-v1").unwrapped.P
    P = hri.make("classic/cliff-walking-v0").transition_model()
    for s in range(47):  # 47 is the goal: absorbing here, a live cell in Gymnasium's table
        for a in range(4):
            ((p, sn, r, d),) = ref[s][a]
            assert P[s][a] == [(p, int(sn), float(r), d)], (s, a)
    assert P[47][0] == [(1.0, 47, 0.0, True)]


def test_cliff_optimal_path_along_the_edge_returns_minus_13():
    env = hri.make("classic/cliff-walking-v0")
    rewards, obs, terms, infos = run(env, [UP] + [RIGHT] * 11 + [DOWN])
    assert sum(rewards) == -13 and rewards == [-1.0] * 13
    assert terms["robot"] and infos["robot"]["success"] and not env.agents
    assert obs["robot"]["state"] == 47 and obs["robot"]["position"].tolist() == [3, 11]


def test_cliff_safe_path_along_the_top_returns_minus_17():
    rewards, _, terms, _ = run(
        hri.make("classic/cliff-walking-v0"), [UP] * 3 + [RIGHT] * 11 + [DOWN] * 3
    )
    assert sum(rewards) == -17 and terms["robot"]


def test_cliff_step_costs_100_and_returns_to_start_without_ending():
    env = hri.make("classic/cliff-walking-v0")
    rewards, obs, terms, _ = run(env, [UP, RIGHT, RIGHT, DOWN])  # (2,2) -> down into the cliff
    assert rewards == [-1.0, -1.0, -1.0, -100.0]
    assert obs["robot"]["state"] == 36 and not terms["robot"] and env.agents
    rewards, obs, _, _ = run(env, [RIGHT])  # straight off the start
    assert rewards == [-100.0] and obs["robot"]["position"].tolist() == [3, 0]


def test_cliff_moves_off_the_grid_stay_and_cost_one():
    rewards, obs, _, _ = run(hri.make("classic/cliff-walking-v0"), [LEFT, DOWN])
    assert rewards == [-1.0, -1.0] and obs["robot"]["state"] == 36


def test_cliff_oracle_is_the_exact_optimal_policy():
    env = hri.make("classic/cliff-walking-v0", n_tutors=1)
    assert env.optimal_values()[36] == pytest.approx(-13.0)
    obs, _ = env.reset(seed=0)
    assert obs["tutor_0"]["optimal_actions"].tolist() == [1, 0, 0, 0]  # only up from the start
    total, steps = 0.0, 0
    while env.agents:  # follow the oracle's first optimal action
        a = int(np.flatnonzero(obs["tutor_0"]["optimal_actions"])[0])
        obs, rew, *_ = env.step({"robot": a, "tutor_0": no_cue()})
        total, steps = total + rew["robot"], steps + 1
    assert (total, steps) == (-13.0, 13)


def test_a_robot_without_an_action_takes_action_0():
    env = hri.make("classic/cliff-walking-v0")
    env.reset(seed=0)
    obs, *_, infos = env.step({})
    assert infos["robot"]["executed_action"] == UP and obs["robot"]["position"].tolist() == [2, 0]


# -- windy gridworld (Example 6.5) -------------------------------------------------------
BOOK_PATH = [RIGHT] * 9 + [DOWN] * 4 + [LEFT] * 2


def test_windy_book_path_takes_15_steps():
    env = hri.make("classic/windy-gridworld-v0")
    rewards, obs, terms, infos = run(env, BOOK_PATH)
    assert sum(rewards) == -15 and terms["robot"] and infos["robot"]["success"]
    assert obs["robot"]["position"].tolist() == [3, 7]
    assert env.optimal_values()[env.start_state] == pytest.approx(-15.0)


def test_windy_uses_the_wind_of_the_column_moved_from():
    env = hri.make("classic/windy-gridworld-v0")
    P = env.transition_model()
    s = 3 * 10 + 5  # (3, 5): wind 1; the column moved to, 6, has wind 2
    assert P[s][RIGHT] == [(1.0, 2 * 10 + 6, -1.0, False)]
    assert P[3 * 10 + 7 - 1][RIGHT] == [(1.0, 1 * 10 + 7, -1.0, False)]  # (3,6) wind 2 -> (1,7)
    assert P[0 * 10 + 6][UP] == [(1.0, 0 * 10 + 6, -1.0, False)]  # clipped at the top
    assert P[6 * 10 + 7][DOWN] == [(1.0, 5 * 10 + 7, -1.0, False)]  # down 1, wind 2 up


@pytest.mark.parametrize(
    ("moves", "n_actions", "steps"), [("standard", 4, 15), ("king", 8, 7), ("king_stay", 9, 7)]
)
def test_windy_shortest_paths_by_move_set(moves, n_actions, steps):
    env = hri.make("classic/windy-gridworld-v0", moves=moves)
    assert env.action_space("robot").n == n_actions
    assert env.optimal_values()[env.start_state] == pytest.approx(-steps)


def test_windy_stochastic_wind_varies_by_one_with_probability_one_third():
    P = hri.make("classic/windy-gridworld-v0", stochastic_wind=True).transition_model()
    out = sorted(P[3 * 10 + 6][LEFT], key=lambda o: o[1])  # (3,6): mean wind 2
    assert [(round(p, 12), sn) for p, sn, _, _ in out] == [
        (round(1 / 3, 12), 5 + k * 10) for k in range(3)
    ]
    assert P[3 * 10 + 1][RIGHT] == [(1.0, 32, -1.0, False)]  # calm column: unchanged


# -- random walk (Example 6.2) -------------------------------------------------------
def test_random_walk_exact_values_are_one_sixth_to_five_sixths():
    env = hri.make("classic/random-walk-v0")
    T, R = env.model_arrays()
    expected = np.array([0, 1, 2, 3, 4, 5, 0]) / 6
    V_pe = policy_evaluation(T, R, 1.0, np.ones((7, 1)), env.terminal)
    V_vi, _, _ = value_iteration(T, R, 1.0)
    np.testing.assert_allclose(V_pe, expected, atol=1e-12)
    np.testing.assert_allclose(V_vi, expected, atol=1e-8)
    np.testing.assert_allclose(true_values(), expected)
    np.testing.assert_allclose(model_arrays(env.transition_model())[0], T)


def test_random_walk_19_states_with_minus_one_on_the_left():
    env = hri.make("classic/random-walk-v0", size=19, left_reward=-1.0)
    T, R = env.model_arrays()
    V = policy_evaluation(T, R, 1.0, np.ones((21, 1)), env.terminal)
    np.testing.assert_allclose(V[1:-1], np.arange(1, 20) / 10 - 1, atol=1e-12)
    np.testing.assert_allclose(true_values(19, -1.0), V, atol=1e-12)


def test_random_walk_empirical_values_and_exit_frequency():
    seed, n_episodes = 2024, 3000
    print(f"seed {seed}")
    env = hri.make("classic/random-walk-v0")
    env.reset(seed=seed)
    returns, visits = np.zeros(7), np.zeros(7)
    right_exits = 0
    for _ in range(n_episodes):
        obs, _ = env.reset()  # the generator carries on from the seeded reset
        seen, G = [obs["robot"]["state"]], 0.0
        while env.agents:
            obs, rew, *_, infos = env.step({"robot": 0})
            G += rew["robot"]
            seen.append(obs["robot"]["state"])
        right_exits += infos["robot"]["success"]
        assert seen[-1] in (0, 6) and G == float(seen[-1] == 6)
        for s in set(seen[:-1]):  # first-visit Monte Carlo
            returns[s] += G
            visits[s] += 1
    freq = right_exits / n_episodes
    # binomial sd of the exit frequency: sqrt(0.25 / 3000) = 0.0091; allow 4 sd
    assert abs(freq - 0.5) < 0.037, freq
    V = returns[1:6] / visits[1:6]
    np.testing.assert_allclose(V, np.arange(1, 6) / 6, atol=0.04)


def test_random_walk_ignores_the_robot_action():
    env = hri.make("classic/random-walk-v0", n_actions=3)

    def states(choose):
        obs, _ = env.reset(seed=7)
        trace = [obs["robot"]["state"]]
        while env.agents:
            obs, *_ = env.step({"robot": choose(len(trace))})
            trace.append(obs["robot"]["state"])
        return trace

    always_0, varied = states(lambda t: 0), states(lambda t: t % 3)
    assert always_0 == varied and len(always_0) > 2
    assert env.optimal_actions(3).all()


# -- the book's learning results (Figures 6.3 and 6.4), with a minimal TD learner ---------
def td_control(env, method, seed, *, n_episodes=None, n_steps=None, alpha=0.5, eps=0.1):
    """Tabular Sarsa or Q-learning with epsilon-greedy actions (ties broken at random).

    Stops after ``n_episodes`` episodes or ``n_steps`` steps. Returns
    ``(Q (S, A), returns of each finished episode, episodes finished)``.
    """
    rng = np.random.default_rng(seed)
    n_actions = env.action_space("robot").n
    Q = np.zeros((env.n_states, n_actions))

    def pick(s):
        if rng.random() < eps:
            return int(rng.integers(n_actions))
        best = np.flatnonzero(Q[s] == Q[s].max())
        return int(best[rng.integers(best.size)])

    returns, t = [], 0
    env.reset(seed=seed)
    while (n_episodes is None or len(returns) < n_episodes) and (n_steps is None or t < n_steps):
        obs, _ = env.reset()
        s, G = obs["robot"]["state"], 0.0
        a = pick(s)
        while env.agents and (n_steps is None or t < n_steps):
            obs, rew, terms, *_ = env.step({"robot": a})
            r, s2, t, G = rew["robot"], obs["robot"]["state"], t + 1, G + rew["robot"]
            a2 = pick(s2)
            nxt = 0.0 if terms["robot"] else (Q[s2].max() if method == "q" else Q[s2, a2])
            Q[s, a] += alpha * (r + nxt - Q[s, a])
            s, a = s2, a2
            if terms["robot"]:
                returns.append(G)
    return Q, np.array(returns), len(returns)


def greedy_return(env, Q, limit=100):
    obs, _ = env.reset(seed=0)
    G = 0.0
    while env.agents and env._t < limit:
        obs, rew, *_ = env.step({"robot": int(Q[obs["robot"]["state"]].argmax())})
        G += rew["robot"]
    return G


def test_cliff_q_learning_learns_the_edge_and_sarsa_earns_more_online():
    """Figure 6.4: Q-learning's greedy path is the optimal one along the cliff
    (-13); epsilon-greedy Sarsa earns more per episode online (book: about -25
    vs -50; measured over seeds 0-9, episodes 100-500: -29.4 vs -48.5)."""
    env = hri.make("classic/cliff-walking-v0")
    online = {"sarsa": [], "q": []}
    for seed in range(5):
        for method in online:
            Q, returns, _ = td_control(env, method, seed, n_episodes=300)
            online[method].append(returns[100:].mean())
            if method == "q":
                assert greedy_return(env, Q) == -13.0, seed
    print({m: np.round(v, 1).tolist() for m, v in online.items()})
    assert np.mean(online["sarsa"]) > np.mean(online["q"]) + 5


def test_windy_sarsa_finishes_about_170_episodes_in_8000_steps():
    """Figure 6.3 (Sarsa, alpha 0.5, epsilon 0.1): about 170 episodes in 8000
    steps (measured over seeds 0-7: 140-172)."""
    env = hri.make("classic/windy-gridworld-v0")
    counts = [td_control(env, "sarsa", seed, n_steps=8000)[2] for seed in range(3)]
    print(counts)
    assert all(135 <= n <= 190 for n in counts), counts


# -- the 4x3 gridworld (Russell & Norvig, CS188) ------------------------------------------
CS188_VALUES = {  # (x, y) from the bottom-left -> value after convergence, discount 0.9, noise 0.2
    (0, 2): 0.64, (1, 2): 0.74, (2, 2): 0.85, (3, 2): 1.00,
    (0, 1): 0.57, (2, 1): 0.57, (3, 1): -1.00,
    (0, 0): 0.49, (1, 0): 0.43, (2, 0): 0.48, (3, 0): 0.28,
}  # fmt: skip


def test_gridworld_value_iteration_gives_the_cs188_reference_values():
    env = hri.make("classic/gridworld-4x3-v0")
    T, R = env.model_arrays()
    V, _, sweeps = value_iteration(T, R, env.discount)
    assert env.discount == 0.9 == env.metadata["discount"]
    for (x, y), ref in CS188_VALUES.items():
        assert V[env.state_at_xy(x, y)] == pytest.approx(ref, abs=0.01), (x, y)
    assert V[env.start_state] == pytest.approx(0.49, abs=0.005)
    np.testing.assert_allclose(env.optimal_values(), V)
    assert sweeps < 400


def test_gridworld_optimal_policy_matches_cs188():
    env = hri.make("classic/gridworld-4x3-v0")
    policy = {
        xy: np.flatnonzero(env.optimal_actions(env.state_at_xy(*xy))).tolist()
        for xy in CS188_VALUES
    }
    assert policy[(0, 0)] == [NORTH] and policy[(0, 1)] == [NORTH] and policy[(2, 1)] == [NORTH]
    assert policy[(0, 2)] == [EAST] and policy[(1, 2)] == [EAST] and policy[(2, 2)] == [EAST]
    assert policy[(1, 0)] == [WEST] and policy[(3, 0)] == [WEST] and policy[(2, 0)] == [NORTH]
    assert policy[(3, 2)] == policy[(3, 1)] == [0, 1, 2, 3]  # every action is the exit


def test_gridworld_noise_statistics_from_a_fixed_seed():
    seed, n = 11, 5000
    print(f"seed {seed}")
    env = hri.make("classic/gridworld-4x3-v0")
    env.reset(seed=seed)
    s = env.state_at_xy(2, 0)  # all three outcomes of "north" land in distinct cells
    where = {
        env.state_at_xy(2, 1): "intended",
        env.state_at_xy(3, 0): "east",
        env.state_at_xy(1, 0): "west",
    }
    counts = dict.fromkeys(where.values(), 0)
    for _ in range(n):
        env.state = s
        obs, *_ = env.step({"robot": NORTH})
        counts[where[obs["robot"]["state"]]] += 1
    # sds: sqrt(0.8*0.2/n) = 0.0057, sqrt(0.1*0.9/n) = 0.0042; allow about 4.5 sd
    assert abs(counts["intended"] / n - 0.8) < 0.025, counts
    assert abs(counts["east"] / n - 0.1) < 0.02 and abs(counts["west"] / n - 0.1) < 0.02, counts


def test_gridworld_exits_give_their_value_and_end_the_episode():
    env = hri.make("classic/gridworld-4x3-v0", action_noise=0.0, living_reward=-0.04)
    rewards, obs, terms, infos = run(env, [NORTH, NORTH, EAST, EAST, EAST, SOUTH])
    assert rewards == pytest.approx([-0.04] * 5 + [1.0])  # the exit carries no living reward
    assert terms["robot"] and infos["robot"]["success"] and obs["robot"]["state"] == 11
    rewards, obs, terms, infos = run(env, [EAST, EAST, NORTH, EAST, NORTH])  # north = exit here
    assert rewards == pytest.approx([-0.04] * 4 + [-1.0])
    assert terms["robot"] and obs["robot"]["position"].tolist() == [1, 3]


def test_gridworld_minus_one_exit_is_not_a_success():
    env = hri.make("classic/gridworld-4x3-v0", action_noise=0.0)
    rewards, obs, terms, infos = run(env, [EAST, EAST, EAST, NORTH, WEST])
    assert rewards == [0.0, 0.0, 0.0, 0.0, -1.0]
    assert terms["robot"] and not infos["robot"]["success"] and obs["robot"]["state"] == 12


def test_gridworld_wall_blocks_and_leaves_the_agent_in_place():
    P = hri.make("classic/gridworld-4x3-v0", action_noise=0.0).transition_model()
    s = hri.make("classic/gridworld-4x3-v0").state_at_xy(1, 0)
    assert P[s][NORTH] == [(1.0, s, 0.0, False)]


def test_policy_evaluation_rejects_a_policy_that_never_ends():
    env = hri.make("classic/cliff-walking-v0")
    T, R = env.model_arrays()
    always_left = np.zeros((env.n_states, 4))
    always_left[:, LEFT] = 1.0
    with pytest.raises(ValueError, match="does not terminate"):
        policy_evaluation(T, R, 1.0, always_left, env.terminal)
    with pytest.raises(ValueError, match="summing to 1"):
        policy_evaluation(T, R, 1.0, always_left * 2, env.terminal)


def test_value_iteration_reports_divergence():
    T = np.ones((1, 1, 1))  # one state that pays +1 forever, undiscounted
    with pytest.raises(RuntimeError, match="did not converge in 50 sweeps"):
        value_iteration(T, np.ones((1, 1)), 1.0, max_iter=50)


# -- common to every scene -------------------------------------------------------------
@pytest.mark.parametrize("scene_id", SCENE_IDS)
def test_model_is_a_distribution_and_terminals_absorb(scene_id):
    env = hri.make(scene_id)
    T, R = env.model_arrays()
    np.testing.assert_allclose(T.sum(axis=2), 1.0)
    assert env.metadata["discount"] == env.discount == (0.9 if "4x3" in scene_id else 1.0)
    for t in np.flatnonzero(env.terminal):
        assert (T[t, :, t] == 1).all() and (R[t] == 0).all()
    for row in env.transition_model().values():
        for outcomes in row.values():
            assert all(done == bool(env.terminal[sn]) for _, sn, _, done in outcomes)


@pytest.mark.parametrize("scene_id", SCENE_IDS)
def test_tutor_stands_outside_the_grid_and_points_through_the_goal(scene_id):
    env = hri.make(scene_id, n_tutors=1, point_noise=0.0)
    obs, _ = env.reset(seed=0)
    hand = obs["tutor_0"]["hand"]
    rows, cols = env.shape
    assert hand[1] < 0 and 0 <= hand[0] <= cols  # above the top edge
    assert env.referent_names()[0] in ("goal", "right end", "+1 exit")
    obs, *_ = env.step({"robot": 0, "tutor_0": {"point": 1, "gaze": 0, "feedback": 1, "demo": 0}})
    ray = obs["robot"]["point"][0]
    assert ray[0] == 1.0
    angles = referent_angles(ray[1:3], ray[3:5], env._referent_positions())
    assert angles[0] < 1e-5 and angles.argmin() == 0


@pytest.mark.parametrize("scene_id", SCENE_IDS)
def test_renders_show_the_agent(scene_id):
    env = hri.make(scene_id, render_mode="rgb_array", n_tutors=1)
    env.reset(seed=0)
    img = env.render()
    rows, cols = env.shape
    assert img.shape == ((rows + 2) * 32, (cols + 2) * 32, 3) and img.dtype == np.uint8
    r, c = env.state_cells[env.start_state]
    assert img[(r + 1) * 32 + 16, (c + 1) * 32 + 16].tolist() == [40, 40, 40]  # the agent's disc
    text = hri.make(scene_id, render_mode="ansi")
    text.reset(seed=0)
    assert "@" in text.render().splitlines()[r]


@pytest.mark.parametrize(
    ("scene_id", "kwargs", "match"),
    [
        ("classic/random-walk-v0", {"size": 4}, "size"),
        ("classic/windy-gridworld-v0", {"moves": "queen"}, "moves"),
        ("classic/gridworld-4x3-v0", {"action_noise": 1.5}, "action_noise"),
        ("classic/cliff-walking-v0", {"slippery": True}, "slippery: unknown option"),
    ],
)
def test_invalid_options_name_the_option(scene_id, kwargs, match):
    with pytest.raises(hri.OptionError, match=match):
        hri.make(scene_id, **kwargs)


@pytest.mark.parametrize("scene_id", SCENE_IDS)
def test_no_tutor_by_default(scene_id):
    env = hri.make(scene_id)
    assert env.possible_agents == ["robot"]
    assert env.observation_space("robot")["state"].n == env.n_states
