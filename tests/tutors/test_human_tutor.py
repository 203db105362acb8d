"""The human-teacher model: C, L, delay, positive bias, guidance, COACH, fatigue, reference.

Scene runs use ``grid/fetch-v0`` with scene noise and delays 0 (what the robot
perceives is what the tutor decided) and a random robot; demonstrations are
masked as in a practice episode, so the robot acts and the tutor judges it.
Seeds are printed; every statistical bound is stated with its standard deviation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hri
from hri.cues import FEEDBACK_VALUES, referent_angles
from hri.testing import rollout
from tutors.human import HumanTutor
from tutors.observation import next_referent

EXACT = {"point_noise": 0.0, "gaze_noise": 0.0, "cue_delay": 0, "feedback_delay": 0}
PRACTICE = frozenset({"point", "gaze", "feedback"})
#: a human with every imperfection switched off
PERFECT = dict(
    consistency=1.0,
    likelihood=1.0,
    delay_min=0,
    delay_max=0,
    positive_bias=0.0,
    guidance_rate=0.0,
    fatigue_tau=None,
    attention_initial=1.0,
    wrong_referent_rate=0.0,
    demo_random_action_rate=0.0,
    demo_detour_rate=0.0,
    demo_hesitation_rate=0.0,
)
SEEDS = list(range(300, 330))


def human(**params) -> HumanTutor:
    return HumanTutor(**{**PERFECT, **params})


def practice(tutor, seeds=SEEDS, **options):
    print("seeds", seeds[0], "..", seeds[-1])
    env = hri.make("grid/fetch-v0", n_tutors=1, **{**EXACT, **options})
    return rollout(tutor, env, seeds, allowed_channels=PRACTICE)


def labels(steps) -> tuple[np.ndarray, np.ndarray]:
    """(perceived feedback, true evaluation of the action judged at that tutor step) per step.

    Truth is 0 on steps with nothing to judge (the first step of an episode).
    """
    seen = np.array([float(s.robot_obs["feedback"][0]) for s in steps])
    flag = np.array([int(s.tutor_obs["last_action_optimal"]) for s in steps])
    truth = np.select([flag == 1, flag == 2], [1, -1], 0)
    return seen, truth


def mutual_information(x: np.ndarray, y: np.ndarray) -> float:
    """Plug-in mutual information (bits) of two discrete arrays."""
    mi = 0.0
    for a in np.unique(x):
        for b in np.unique(y):
            pxy = np.mean((x == a) & (y == b))
            if pxy > 0:
                mi += pxy * math.log2(pxy / (np.mean(x == a) * np.mean(y == b)))
    return mi


# -- perfect settings --------------------------------------------------------------


def test_perfect_human_feedback_equals_optimality_and_cues_hit_the_target():
    steps = practice(human())
    seen, truth = labels(steps)
    np.testing.assert_array_equal(seen, truth)
    n_point = 0
    for s in steps:
        target = int(s.tutor_obs["target"])
        gaze = np.asarray(s.robot_obs["gaze"][0], float)
        assert gaze[0] == 1 and s.action["gaze"] == target  # gaze held on the target
        refs = s.next_tutor_obs["referents"]
        assert referent_angles(gaze[1:3], gaze[3:5], refs)[target - 1] < 1e-5
        point = np.asarray(s.robot_obs["point"][0], float)
        if point[0]:
            assert referent_angles(point[1:3], point[3:5], refs)[target - 1] < 1e-5
            n_point += 1
    assert n_point > 100


def test_the_human_demonstrates_when_the_protocol_allows():
    env = hri.make("grid/fetch-v0", n_tutors=1, **EXACT)
    steps = rollout(human(), env, SEEDS[:5])
    assert all(s.robot_obs["demonstrated"] == 1 for s in steps)
    assert sum(s.info["success"] for s in steps) == 5
    seen, _ = labels(steps)
    assert not seen.any()  # its own demonstrations are not judged (judge_demonstrations=False)


# -- consistency, likelihood, delay, bias ----------------------------------------------


def test_consistency_one_half_carries_no_information():
    seen, truth = labels(practice(human(consistency=0.5), seeds=list(range(300, 360))))
    given = (seen != 0) & (truth != 0)
    n = int(given.sum())
    corr = float(np.corrcoef(seen[given], truth[given])[0, 1])
    mi = mutual_information(seen[given], truth[given])
    print("C=0.5: n", n, "corr", corr, "MI bits", mi)
    assert n > 4000
    assert abs(corr) < 0.06  # sd of a null correlation ~ 1/sqrt(n) = 0.015
    assert mi < 0.003  # null plug-in MI ~ chi2(1) / (2 n ln 2): mean 1e-4 bits
    seen9, truth9 = labels(practice(human(consistency=0.9), seeds=list(range(300, 320))))
    given9 = (seen9 != 0) & (truth9 != 0)
    corr9 = float(np.corrcoef(seen9[given9], truth9[given9])[0, 1])
    print("C=0.9: corr", corr9)
    assert corr9 > 0.7  # the same statistic does see information when there is some


@pytest.mark.parametrize("likelihood", [0.3, 0.7])
def test_observed_feedback_rate_matches_likelihood(likelihood):
    seen, truth = labels(practice(human(likelihood=likelihood)))
    rate = float(np.mean(seen[truth != 0] != 0))
    print("L", likelihood, "observed rate", rate, "n", int((truth != 0).sum()))
    assert abs(rate - likelihood) < 0.03  # n ~ 3000: sd <= 0.009


@pytest.mark.parametrize("delay", [1, 3])
def test_a_fixed_delay_shifts_feedback_by_that_many_steps(delay):
    steps = practice(human(delay_min=delay, delay_max=delay))
    seen, truth = labels(steps)
    episodes = np.array([s.episode for s in steps])
    for e in np.unique(episodes):
        s_e, t_e = seen[episodes == e], truth[episodes == e]
        assert not s_e[:delay].any()  # nothing said before the first reaction
        np.testing.assert_array_equal(s_e[delay:], t_e[: len(t_e) - delay])


def test_random_delays_spread_feedback_over_the_window():
    """Uniform delays on [1, 3]: each label is heard 1-3 steps late, never earlier or later."""
    steps = practice(human(delay_min=1, delay_max=3, likelihood=0.2))
    seen, truth = labels(steps)
    episodes = np.array([s.episode for s in steps])
    heard = 0
    for e in np.unique(episodes):
        s_e, t_e = seen[episodes == e], truth[episodes == e]
        for i in np.flatnonzero(s_e):
            # the label heard at i judges one of the actions of tutor steps i-3 .. i-1
            window = t_e[max(0, i - 3) : i]
            assert s_e[i] in window
        heard += np.flatnonzero(s_e).size
    assert heard > 400


def test_positive_bias_moves_the_ratio_of_praise_to_blame():
    def praise_blame(**params) -> tuple[int, int]:
        seen, _ = labels(practice(human(**params)))
        return int((seen > 0).sum()), int((seen < 0).sum())

    p0, b0 = praise_blame(positive_bias=0.0)
    p1, b1 = praise_blame(positive_bias=0.5)
    pf, bf = praise_blame(positive_bias=0.5, bias_mode="flip")
    print("praise/blame: none", p0, b0, "suppress", p1, b1, "flip", pf, bf)
    assert p1 == p0  # suppressing blame leaves praise alone (same seeds, same draws)
    assert abs(b1 / b0 - 0.5) < 0.06  # n ~ 2000 blames: sd of the ratio ~ 0.015
    assert abs((p1 / b1) / (p0 / b0) - 2.0) < 0.25
    assert abs(bf / b0 - 0.5) < 0.06 and pf - p0 == b0 - bf  # flipped blames became praise


# -- guidance -------------------------------------------------------------------


def test_next_referent_reads_the_goal_sequence():
    goal = np.array([[0, 6], [2, 4], [-1, -1]])
    assert next_referent({"target": 1, "goal": goal, "phase": 0}) == 6
    assert next_referent({"target": 7, "goal": goal, "phase": 1}) == 2
    assert next_referent({"target": 5, "goal": goal, "phase": 3}) == -1
    assert next_referent({"target": 0, "goal": goal, "phase": 0}) == -1
    repeated = np.array([[0, 6], [1, 6], [2, 5]])  # place 6 twice: the phase says which
    assert next_referent({"target": 7, "goal": repeated, "phase": 3}) == 2
    assert next_referent({"target": 7, "goal": repeated, "phase": 9}) == 1  # first occurrence


def test_guidance_looks_and_points_at_what_comes_next():
    rate = 0.3
    steps = practice(human(guidance_rate=rate, point_lag=0, point_duration=0, point_repeat_every=0))
    reach = [s for s in steps if next_referent(s.tutor_obs) >= 0]
    ahead = np.array([s.action["gaze"] == next_referent(s.tutor_obs) + 1 for s in reach])
    for s, a in zip(reach, ahead, strict=True):
        expected = next_referent(s.tutor_obs) + 1 if a else int(s.tutor_obs["target"])
        assert s.action["gaze"] == s.action["point"] == expected
    print("guidance fraction", ahead.mean(), "n", len(reach))
    assert abs(ahead.mean() - rate) < 0.03  # n ~ 2900: sd 0.009


# -- policy-dependent feedback (COACH) -----------------------------------------------


def synthetic(optimal: bool) -> dict:
    """A tutor observation judging one robot action (no scene needed)."""
    return {
        "target": 1,
        "optimal_actions": np.array([0, 1, 0, 0, 0, 0, 0], np.int8),
        "last_action": 2,
        "last_action_optimal": 1 if optimal else 2,
        "demonstrated": 0,
        "phase": 0,
        "goal": np.array([[0, 6]]),
        "referents": np.zeros((8, 2)),
    }


def said(tutor, history: list[bool]) -> np.ndarray:
    tutor.reset(np.random.default_rng(0))
    return np.array([FEEDBACK_VALUES[tutor.act(synthetic(o))["feedback"]] for o in history])


def test_policy_dependent_feedback_praises_improvement_then_expects_it():
    history = [False] * 50 + [True] * 100
    plain = said(human(), history)
    coach = said(human(policy_dependent=True), history)
    assert (plain[:50] == -1).all() and (plain[50:] == 1).all()
    assert (coach[50:60] == 1).all()  # the robot got better: praise
    assert not coach[-20:].any()  # good behaviour has become expected: no more praise
    assert (coach[:10] == -1).all() and not coach[40:50].any()  # bad behaviour, once expected
    # a steadily random robot: labels follow its recent luck, not each action
    rng = np.random.default_rng(1)
    random_history = list(rng.random(2000) < 0.5)
    labels_ = said(human(policy_dependent=True), random_history)
    given = labels_ != 0
    agree = np.mean(labels_[given] == np.where(np.array(random_history)[given], 1, -1))
    print("COACH on a random robot: labelled", given.mean(), "agreement with optimality", agree)
    assert given.mean() > 0.5 and agree > 0.9  # fast average moves with the last action


# -- attention and fatigue ---------------------------------------------------------


def test_attention_falls_over_the_session_as_configured():
    tau, floor = 800.0, 0.25
    tutor = human(fatigue_tau=tau, attention_floor=floor)
    steps = practice(tutor)
    assert tutor.session_steps == len(steps)  # counted across episodes
    seen, truth = labels(steps)
    judged = truth != 0
    session = np.arange(len(steps))
    for lo in range(0, len(steps) - 500, 500):
        sel = judged & (session >= lo) & (session < lo + 500)
        expected = np.mean([max(floor, math.exp(-n / tau)) for n in session[sel]])
        observed = float(np.mean(seen[sel] != 0))
        print(
            f"session steps {lo}-{lo + 500}: feedback rate {observed:.3f} expected {expected:.3f}"
        )
        assert abs(observed - expected) < 0.07  # n ~ 480 per bin: sd <= 0.023
    assert tutor.attention() == pytest.approx(max(floor, math.exp(-len(steps) / tau)))


def test_inattention_silences_every_cue_but_demonstrations():
    tutor = human(attention_initial=0.5)
    env = hri.make("grid/fetch-v0", n_tutors=1, **EXACT)
    steps = rollout(tutor, env, SEEDS, allowed_channels=PRACTICE)
    gazing = np.array([s.action["gaze"] > 0 for s in steps])
    print("gaze fraction with attention 0.5", gazing.mean(), "n", len(steps))
    assert abs(gazing.mean() - 0.5) < 0.03  # n = 3000: sd 0.009
    assert all(s.action["demo"] > 0 for s in steps)  # demonstration proposals go on


# -- reference accuracy --------------------------------------------------------------


def test_wrong_referent_rate_is_shared_by_gaze_and_hand():
    seed, rate, n = 5, 0.2, 4000
    print("seed", seed)
    tutor = human(wrong_referent_rate=rate, point_lag=0, point_duration=0, point_repeat_every=0)
    tutor.reset(np.random.default_rng(seed))
    wrong = 0
    for i in range(n):
        obs = {**synthetic(True), "target": 1 + i % 2}
        act = tutor.act(obs)
        assert act["gaze"] == act["point"]
        wrong += act["gaze"] != obs["target"]
    assert abs(wrong / n - rate) < 0.03  # sd 0.006


def test_body_options_set_the_angular_error_the_robot_perceives():
    tutor = human(
        point_noise=0.2, gaze_noise=0.1, point_lag=0, point_duration=0, point_repeat_every=0
    )
    body = tutor.body_options()
    assert body == {"point_noise": 0.2, "gaze_noise": 0.1}
    steps = practice(tutor, cue_delay=0, feedback_delay=0, **body)
    for kind, sigma in (("point", 0.2), ("gaze", 0.1)):
        errors = []
        for s in steps:
            row = np.asarray(s.robot_obs[kind][0], float)
            k = int(s.tutor_obs["target"]) - 1
            errors.append(referent_angles(row[1:3], row[3:5], s.next_tutor_obs["referents"])[k])
        # |N(0, sigma)| has mean sigma * sqrt(2 / pi); n = 3000: sd of the mean ~ 0.011 sigma
        print(
            kind, "mean angular error", np.mean(errors), "expected", sigma * math.sqrt(2 / math.pi)
        )
        assert np.mean(errors) == pytest.approx(sigma * math.sqrt(2 / math.pi), rel=0.06)


def test_session_memory_survives_reset_but_pending_labels_do_not():
    tutor = human(delay_min=5, delay_max=5)
    tutor.reset(np.random.default_rng(0))
    for _ in range(3):
        tutor.act(synthetic(True))
    tutor.end_episode()
    tutor.reset(np.random.default_rng(1))
    assert tutor.session_steps == 3
    assert all(FEEDBACK_VALUES[tutor.act(synthetic(True))["feedback"]] == 0 for _ in range(5))


def test_invalid_delay_window_is_rejected():
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="delay_max=1 must be >= delay_min=2"):
        HumanTutor(delay_min=2, delay_max=1)


def test_every_parameter_is_documented():
    for name, field in HumanTutor.Params.model_fields.items():
        assert field.description, name


def test_human_gaze_leads_and_pointing_follows_after_each_target_change():
    """Driven by its own demonstrations the target changes often; onsets follow the lags."""
    gaze_lag, point_lag = 1, 3
    tutor = human(gaze_lag=gaze_lag, point_lag=point_lag, point_duration=2, point_repeat_every=0)
    env = hri.make("grid/sort-v0", n_tutors=1, **EXACT)
    steps = rollout(tutor, env, SEEDS[:10])
    onsets: list[tuple[int, int]] = []
    since, previous, episode, gaze_on, point_on = 0, None, -1, None, None
    for s in steps + [None]:
        target = None if s is None else int(s.tutor_obs["target"])
        if s is None or s.episode != episode or target != previous:
            if previous is not None and previous > 0 and point_on is not None:
                onsets.append((gaze_on, point_on))
            if s is None:
                break
            since, previous, episode, gaze_on, point_on = 0, target, s.episode, None, None
        else:
            since += 1
        if s.action["gaze"] and gaze_on is None:
            gaze_on = since
        if s.action["point"] and point_on is None:
            point_on = since
    print("onsets (gaze, point) after target changes:", onsets[:10], "n", len(onsets))
    assert len(onsets) >= 30
    assert all(o == (gaze_lag, point_lag) for o in onsets)


def test_guidance_feedback_is_future_directed_praise():
    """With guidance_feedback, a guidance step says +1 whatever the robot just did."""
    params = dict(guidance_rate=0.5, likelihood=0.0)
    quiet = practice(human(**params), seeds=SEEDS[:10])
    assert not any(s.robot_obs["feedback"][0] for s in quiet)  # L = 0: no evaluative labels
    loud = practice(human(guidance_feedback=True, **params), seeds=SEEDS[:10])
    for s in loud:
        ahead = next_referent(s.tutor_obs)
        if ahead >= 0:  # guidance is visible as a look at the next referent
            guided = s.action["gaze"] == ahead + 1
            assert s.robot_obs["feedback"][0] == (1.0 if guided else 0.0)
        else:  # last referent of the task: guidance looks at the target itself
            assert s.robot_obs["feedback"][0] in (0.0, 1.0)
    seen, truth = labels(loud)
    given = seen != 0
    print("praise on non-optimal actions:", np.mean(truth[given] == -1), "n", int(given.sum()))
    assert np.mean(truth[given] == -1) > 0.4  # praise that is not about the last action
