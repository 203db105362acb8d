"""Feedback strategies and credit assignment, unit by unit, with numbers."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from agents.rl import (
    StepHistory,
    TabularLearner,
    TDControl,
    credit_weights,
    epsilon_greedy_probs,
    make_strategy,
)
from agents.rl.feedback import (
    STRATEGIES,
    ActionBiasing,
    ControlSharing,
    FeedbackStrategy,
    HumanRewardModel,
    PolicyShaping,
    RewardShaping,
    Tamer,
    advise_probability,
)


def _explore(q):
    return epsilon_greedy_probs(q, 0.0)


# -- credit ---------------------------------------------------------------------------
def test_credit_weights_point_uniform_gamma():
    np.testing.assert_allclose(credit_weights("point", lag=2), [0, 0, 1])
    np.testing.assert_allclose(credit_weights("uniform", lag=2, spread=1), [0, 1 / 3, 1 / 3, 1 / 3])
    np.testing.assert_allclose(credit_weights("uniform", lag=0, spread=2), [1 / 3, 1 / 3, 1 / 3])
    g = credit_weights("gamma", lag=3, shape=4.0)
    print("gamma credit lag 3 shape 4:", np.round(g, 3))
    assert g.sum() == pytest.approx(1.0) and int(np.argmax(g)) == 3
    with pytest.raises(ValueError, match="shape > 1"):
        credit_weights("gamma", lag=1, shape=1.0)
    with pytest.raises(ValueError, match="credit kind"):
        credit_weights("triangle")


def test_step_history_pairs_lags_with_weights_and_drops_missing_steps():
    h = StepHistory(3)
    assert h.credited(credit_weights("point", lag=1)) == []  # nothing to judge yet
    h.push("s0", 0)
    assert h.credited(credit_weights("point", lag=1)) == []  # lag 1 does not exist yet
    h.push("s1", 1)
    h.push("s2", 2)
    assert h.at(0) == ("s2", 2) and h.at(1) == ("s1", 1) and h.at(5) is None
    assert h.credited(credit_weights("point", lag=1)) == [("s1", 1, 1.0)]
    h.push("s3", 3)  # maxlen 3: s0 falls out
    got = h.credited(credit_weights("uniform", lag=2, spread=2))  # lags 0..4, only 0..2 exist
    assert [(s, a) for s, a, _ in got] == [("s3", 3), ("s2", 2), ("s1", 1)]
    np.testing.assert_allclose([w for *_, w in got], [1 / 3] * 3)


# -- reward shaping ----------------------------------------------------------------------
def test_reward_shaping_credits_beta_h_to_the_judged_transition():
    td = TDControl(3, alpha=0.5)
    rs = RewardShaping(beta=2.0)
    rs.setup(3)
    rs.give([("a", 1, 0.75), ("b", 2, 0.25)], -1.0, td)
    assert td.q.get("a", 1) == pytest.approx(0.5 * 2.0 * -1.0 * 0.75)
    assert td.q.get("b", 2) == pytest.approx(-0.25)
    assert rs.stats()["feedback_signals"] == 1.0


# -- Advise ------------------------------------------------------------------------------------
def test_advise_probability_matches_griffith_eq_2():
    c = 0.8
    for delta in (-3, -1, 0, 1, 2, 5):
        expected = c**delta / (c**delta + (1 - c) ** delta)
        assert advise_probability(np.array([delta]), c)[0] == pytest.approx(expected)
    assert np.isfinite(advise_probability(np.array([1e4, -1e4]), 0.99)).all()


def test_policy_shaping_multiplies_the_q_policy_by_the_feedback_policy():
    td = TDControl(3)
    ps = PolicyShaping(consistency=0.8)
    ps.setup(3)
    ps.give([("s", 2, 1.0)], +1.0, td)
    ps.give([("s", 2, 1.0)], +1.0, td)
    ps.give([("s", 0, 1.0)], -1.0, td)
    assert ps.delta_.row("s").tolist() == [-1.0, 0.0, 2.0]
    base = np.array([0.5, 0.3, 0.2])
    got = ps.action_probs("s", np.zeros(3), lambda q: base)
    pf = np.array([0.2, 0.5, 0.64 / 0.68])
    np.testing.assert_allclose(got, base * pf / (base * pf).sum())
    # no feedback in a state: the Q policy unchanged
    np.testing.assert_allclose(ps.action_probs("other", np.zeros(3), lambda q: base), base)
    with pytest.raises(ValueError, match="consistency"):
        PolicyShaping(consistency=1.0).setup(3)


@pytest.mark.parametrize("estimate", ["self_agreement", "greedy_agreement"])
@pytest.mark.parametrize("true_c", [0.7, 0.95])
def test_policy_shaping_estimates_the_teachers_consistency_online(estimate, true_c):
    seed = 0
    rng = np.random.default_rng(seed)
    ps = PolicyShaping(estimate=estimate)
    ps.setup(4)
    td = TDControl(4)
    for s in range(20):
        td.q.set(s, 0, 1.0)  # action 0 is right everywhere, and greedy
    for _ in range(2000):
        s, a = int(rng.integers(20)), int(rng.integers(4))
        right = 1.0 if a == 0 else -1.0
        ps.give([(s, a, 1.0)], right if rng.random() < true_c else -right, td)
    print(f"seed {seed} {estimate}: C={true_c} estimated {ps.consistency_:.3f}")
    assert ps.consistency_ == pytest.approx(true_c, abs=0.04)


# -- TAMER --------------------------------------------------------------------------------------
def test_human_reward_model_gradient_step_with_credit():
    m = HumanRewardModel(2, alpha=0.5)
    m.h.set("a", 0, 0.4)
    credited = [("a", 0, 0.5), ("b", 1, 0.5)]
    assert m.predict(credited) == pytest.approx(0.2)
    err = m.update(credited, 1.0)
    assert err == pytest.approx(0.8)
    assert m.h.get("a", 0) == pytest.approx(0.4 + 0.5 * 0.5 * 0.8)
    assert m.h.get("b", 1) == pytest.approx(0.5 * 0.5 * 0.8)
    for _ in range(60):  # full credit on one step: H converges to the signal
        m.update([("c", 1, 1.0)], 1.0)
    assert m.h.get("c", 1) == pytest.approx(1.0, abs=1e-6)
    assert m.informative("c") and not m.informative("nowhere")


def test_tamer_acts_on_h_and_falls_back_to_q_where_h_is_blank():
    t = Tamer(alpha_h=1.0)
    t.setup(3)
    t.give([("s", 1, 1.0)], +1.0, TDControl(3))
    q = np.array([5.0, 0.0, 0.0])
    assert t.action_probs("s", q, _explore).tolist() == [0.0, 1.0, 0.0]
    assert t.action_probs("blank", q, _explore).tolist() == [1.0, 0.0, 0.0]


def test_action_biasing_explores_on_q_plus_annealed_w_h():
    ab = ActionBiasing(weight=2.0, decay=0.5, alpha_h=1.0)
    ab.setup(2)
    ab.give([("s", 1, 1.0)], +1.0, TDControl(2))  # H(s, 1) = 1
    q = np.array([1.5, 0.0])
    seen = []
    ab.action_probs("s", q, lambda v: seen.append(v.copy()) or _explore(v))
    np.testing.assert_allclose(seen[-1], [1.5, 2.0])
    ab.start_episode(2)  # w = 2 * 0.5**2 = 0.5
    assert ab.current_weight() == pytest.approx(0.5)
    assert ab.action_probs("s", q, _explore).tolist() == [1.0, 0.0]


def test_control_sharing_mixes_argmax_h_with_annealed_probability():
    cs = ControlSharing(probability=0.8, decay=0.5, alpha_h=1.0)
    cs.setup(3)
    cs.give([("s", 2, 1.0)], +1.0, TDControl(3))
    q = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(cs.action_probs("s", q, _explore), [0.2, 0.0, 0.8])
    cs.start_episode(1)
    np.testing.assert_allclose(cs.action_probs("s", q, _explore), [0.6, 0.0, 0.4])
    np.testing.assert_allclose(cs.action_probs("blank", q, _explore), [1.0, 0.0, 0.0])


def test_strategies_by_name():
    assert sorted(STRATEGIES) == sorted(
        ["none", "reward_shaping", "policy_shaping", "action_biasing", "control_sharing", "tamer"]
    )
    for name in STRATEGIES:
        s = make_strategy(name)
        s.setup(3)
        assert s.name == name
        assert "feedback_signals" in s.stats()
        assert (s.__doc__ or "").strip(), name
    with pytest.raises(ValueError, match="unknown feedback strategy"):
        make_strategy("telepathy")


# -- the scenes' timing convention, end to end ----------------------------------------------------
class _Recorder(FeedbackStrategy):
    """Records which (state, action) each signal was credited to."""

    name = "recorder"

    def setup(self, n_actions):
        super().setup(n_actions)
        self.log = []

    def give(self, credited, h, td):
        super().give(credited, h, td)
        self.log.append((h, [(a, w) for _, a, w in credited]))


EAST = 4


@pytest.mark.parametrize("delay", [0, 2])
def test_feedback_lag_one_plus_delay_credits_the_judged_action(delay):
    """The tutor says +1 exactly when the robot's last action was EAST (-1 otherwise);
    with ``feedback_lag = 1 + feedback_delay`` every +1 lands on an EAST step."""
    seed = 11
    env = hri.make("grid/fetch-v0", layout="open", feedback_delay=delay, max_cycles=60)
    credited_at = {}
    for lag in (1 + delay, 2 + delay):
        learner = TabularLearner(epsilon=1.0, feedback_lag=lag)
        learner.setup(
            env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(seed)
        )
        learner.strategy = _Recorder()
        learner.strategy.setup(7)
        obs, _ = env.reset(seed=seed)
        learner.start_episode(obs["robot"])
        done = False
        while not done:
            a = learner.act(obs["robot"])
            last = int(obs["tutor_0"]["last_action"])
            fb = 1 if last == 0 else (2 if last - 1 == EAST else 0)
            obs, r, term, trunc, info = env.step(
                {"robot": a, "tutor_0": {"point": 0, "gaze": 0, "feedback": fb, "demo": 0}}
            )
            learner.observe(obs["robot"], r["robot"], term["robot"], trunc["robot"], info["robot"])
            done = term["robot"] or trunc["robot"]
        pos = [acts for h, acts in learner.strategy.log if h > 0]
        neg = [acts for h, acts in learner.strategy.log if h < 0]
        credited_at[lag] = (
            np.mean([a == EAST for acts in pos for a, _ in acts]),
            np.mean([a == EAST for acts in neg for a, _ in acts]),
        )
    print(
        f"seed {seed}, feedback_delay {delay}: fraction of +1 / -1 credited to EAST by lag: {credited_at}"
    )
    assert credited_at[1 + delay] == (1.0, 0.0)
    assert credited_at[2 + delay][0] < 0.6  # one step off: the credit misses
