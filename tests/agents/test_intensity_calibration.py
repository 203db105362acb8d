"""Graded feedback read as the teacher's confidence (agents.rl.feedback.calibration)."""

from __future__ import annotations

import numpy as np
import pytest

from agents.rl.feedback.calibration import IntensityCalibration
from hri.cues import feedback_index, feedback_value
from tutors.intensity import Intensity


def heard_labels(c: float, n: int, levels: int, seed: int) -> list[tuple[int, float]]:
    """``n`` labels of the human model's intensity distribution, as the robot hears them."""
    return [(0, h) for h, _, _ in judged_labels(c, n, levels, seed, steps=None)]


def judged_labels(
    c: float, n: int, levels: int, seed: int, steps: int | None, loud_mistakes: bool = False
):
    """``n`` labels ``(value, step judged, right)`` on ``steps`` steps of fixed true
    evaluation, each label on a step drawn at random (``steps=None``: every label judges
    its own step). ``loud_mistakes``: a teacher unlike the human model, who says its
    mistakes as loudly as the model says right labels and its right labels as softly as
    the model's mistakes."""
    rng = np.random.default_rng(seed)
    voice = Intensity(levels)
    truths = rng.choice([-1, 1], steps or 1)
    out = []
    for _ in range(n):
        step = int(rng.integers(steps)) if steps else None
        truth = truths[step] if steps else (1 if rng.random() < 0.5 else -1)
        said = truth if rng.random() < c else -truth
        value = voice.say(said, (said == truth) != loud_mistakes, rng)
        out.append((feedback_value(feedback_index(value, levels), levels), step, said == truth))
    return out


def _calibrated(labels, with_steps: bool) -> IntensityCalibration:
    cal = IntensityCalibration(0.8)
    for h, step, _ in labels:
        cal.see_labels([(0, h)], [step if with_steps else None])
    cal.episode_ended()
    return cal


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_an_always_right_tutor_has_none_of_its_labels_read_as_mistakes(seed):
    """The intensity mixture alone always found two components (the intensities are clipped
    at 1 and quantised): 12-37% of a perfect tutor's labels counted against what they said
    (6 seeds; its consistency read 0.63-0.82). Labels that judge the same step must agree
    where right, and these always do."""
    labels = judged_labels(1.0, 200, 5, seed, steps=30)
    cal = _calibrated(labels, with_steps=True)
    weights = np.array([cal.weight(0, h) for h, _, _ in labels])
    assert (weights > 0).all()
    assert all(cal.consistency(0, s) > 0.95 for s in (1, -1))  # (NaN: not fitted)
    alone = _calibrated(labels, with_steps=False)  # what the intensities say by themselves
    assert np.mean([alone.weight(0, h) < 0 for h, _, _ in labels]) > 0.15


@pytest.mark.parametrize("c", [0.95, 0.7, 0.6])
def test_agreement_on_judged_steps_finds_the_consistency_and_the_mistakes(c):
    """Measured over 6 seeds x 30-300 steps (300 labels): the consistency's mean within 0.02
    of the truth (single fits 0.51-0.65 at C = 0.6), and a label's sign of weight wrong
    about its being a mistake for 3-7% of labels at C = 0.95, 12-20% at 0.7 and 0.6, against
    16-46% and 14-23% from the intensities alone."""
    labels = judged_labels(c, 300, 5, 3, steps=100)
    cal, alone = _calibrated(labels, True), _calibrated(labels, False)
    est = np.mean([cal.consistency(0, s) for s in (1, -1)])
    assert abs(est - c) < 0.06

    def misread(calibration):
        return np.mean([(calibration.weight(0, h) < 0) == right for h, _, right in labels])

    assert misread(cal) <= min(0.2, misread(alone))
    w = [cal.weight(0, lv) for lv in (0.2, 0.4, 0.6, 0.8, 1.0)]
    assert w[4] >= w[2] >= w[0]  # the louder the praise, the more it counts
    assert w[4] > w[0] and w[0] < 0  # weak praise is more often a mistake than right


@pytest.mark.parametrize("c", [0.9, 0.7])
def test_a_teacher_who_says_mistakes_loudly_is_not_read_inverted_where_steps_repeat(c):
    """Every fit has a mirror image of equal likelihood (C read as 1 - C, right and mistaken
    intensities swapped); the order of the means alone read this teacher inverted, 82-94%
    of labels the wrong way round (6 seeds). With agreement on repeated steps, a reading
    worse than chance is taken as the mirror: measured 6-8% / 13-18% misread at C = 0.9 /
    0.7, against binary labels' 10% / 30%."""
    read = []
    for seed in range(4):  # single fits: 0.86-0.93 at C = 0.9, 0.59-0.71 at 0.7 (8 seeds)
        labels = judged_labels(c, 300, 5, seed, steps=100, loud_mistakes=True)
        cal = _calibrated(labels, with_steps=True)
        read.append(np.mean([cal.consistency(0, s) for s in (1, -1)]))
        misread = np.mean([(cal.weight(0, h) < 0) == right for h, _, right in labels])
        assert misread < 1 - c  # better than taking every label at its sign (binary)
        assert cal.weight(0, 1.0) < cal.weight(0, 0.2)  # the loud praise is the suspect one
        # the intensities alone cannot tell the mirror images apart: still inverted there
        alone = _calibrated(labels, with_steps=False)
        assert np.mean([(alone.weight(0, h) < 0) == right for h, _, right in labels]) > 0.5
    assert abs(np.mean(read) - c) < 0.04


@pytest.mark.parametrize("seed", [0, 1])
def test_the_mixture_finds_the_consistency_and_which_intensities_are_mistakes(seed):
    cal = IntensityCalibration(0.8)
    cal.see_labels(heard_labels(0.7, 600, 5, seed))
    cal.episode_ended()
    c = [cal.consistency(0, s) for s in (1, -1)]
    w = {s: [cal.weight(0, s * lv) for lv in (0.2, 0.4, 0.6, 0.8, 1.0)] for s in (1, -1)}
    print("estimated C (praise, blame)", c, "weights", w)
    # the mixture's weight is only a rough estimate of C: quantisation and the clipping at
    # 1 / levels and 1 bend the two Gaussians (measured 0.51-0.66 for a true 0.7)
    assert all(0.45 <= ci <= 0.8 for ci in c)
    # strong praise is right far more often than C = 0.7 says; weak praise is a mistake
    assert w[1][4] > 2.0 and w[1][3] > 1.0 and w[1][0] < 0 and w[1][1] < 0
    assert w[-1][3] > 1.0 and w[-1][0] < 0  # blame is said 0.2 softer, the same shape


def test_binary_feedback_and_too_few_labels_count_one_each():
    cal = IntensityCalibration(0.8, min_labels=20)
    cal.see_labels(heard_labels(0.7, 500, 1, 0))  # binary: one intensity per sign
    cal.episode_ended()
    assert {cal.weight(0, h) for h in (1.0, -1.0)} == {1.0}
    few = IntensityCalibration(0.8, min_labels=20)
    few.see_labels(heard_labels(0.7, 15, 5, 2))
    few.episode_ended()
    assert {few.weight(0, h) for _, h in heard_labels(0.7, 15, 5, 2)} == {1.0}


def test_with_a_binary_tutor_calibrated_gives_the_same_rows_as_magnitude():
    from hri.runner import run_scenario
    from hri.scenario import load_scenario

    sc = load_scenario("scenarios/grid/active_fetch.toml")
    d = sc.model_dump()
    d["scene"]["options"]["robot_signals"] = False
    d["budget"].update(practice_episodes=6, stop_at_criterion=False)
    d["tutors"] = [{"id": "human", "params": {"consistency": 0.7, "likelihood": 0.5}}]
    rows = {}
    for mode in ("magnitude", "calibrated"):
        d["learner"]["params"] = {"ask": "never", "feedback_intensity": mode}
        rows[mode] = run_scenario(type(sc).model_validate(d), 0).rows
    assert rows["magnitude"] == rows["calibrated"]
    assert sum(r["feedback_pos"] + r["feedback_neg"] for r in rows["magnitude"]) > 20


def test_calibrated_intensity_and_trust_are_not_combined():
    """Both weigh a label by its tutor's reliability: together they would count it twice."""
    from agents.skills.params import SkillParams

    with pytest.raises(ValueError, match="choose one"):
        SkillParams(trust=True, feedback_intensity="calibrated")
    assert SkillParams(trust=True).trust and SkillParams(feedback_intensity="calibrated")


@pytest.mark.parametrize("learner_id", ["tabular", "combined"])
def test_both_learners_tell_the_calibration_which_step_a_label_judged(learner_id):
    """With one-step credit, every label names its step, and steps are judged repeatedly
    (the agreement the calibration reads); a perfect graded tutor then has none of its
    labels counted against it."""
    from hri.scenario import load_scenario
    from tests.agents.study_helpers import learner_after

    sc = load_scenario("scenarios/grid/active_fetch.toml")
    d = sc.model_dump()
    d["scene"]["options"].update(robot_signals=False, layout="open", n_objects=1)
    d["scene"]["options"]["target"] = "red ball"
    d["tutors"] = [
        {
            "id": "human",
            "practice_channels": ["feedback"],
            "params": {
                "consistency": 1.0,
                "likelihood": 0.5,
                "delay_min": 0,
                "delay_max": 0,
                "feedback_levels": 5,
            },
        }
    ]
    params = {
        "feedback": "policy_shaping",
        "feedback_lag": 1,
        "credit": "point",
        "feedback_intensity": "calibrated",
        "consistency": 0.9,
    }
    if learner_id == "tabular":
        params.update(state="directions", exploration="softmax", temperature=0.05)
    d["learner"] = {"id": learner_id, "params": params}
    learner = learner_after(type(sc).model_validate(d), 15)[0]
    labels = learner.calibration_._labels[0]
    repeats = [n for (step, _, _), n in labels.on_steps.items()]
    assert sum(repeats) > 40 and not labels.alone and max(repeats) >= 2
    heard = [(s, lv) for (_, s, lv) in labels.on_steps]
    assert all(learner.calibration_.log_odds(0, s * lv) is not None for s, lv in heard)
    assert all(learner.calibration_.weight(0, s * lv) > 0 for s, lv in heard)
