"""Continuous demonstrations in the tabletop scene, their segmentation and GMR reproduction.

The segmentation tolerance is 6 control ticks (0.1 s at 60 Hz).
"""

from __future__ import annotations

import numpy as np
import pytest

from hri.scenes.tabletop import (
    PHASES,
    TabletopScene,
    demo_arrays,
    load_demos,
    record_demo,
    save_demos,
)
from hri.scenes.tabletop.demo import FEATURES

TRAIN_SEEDS = range(6)
HELD_OUT_SEEDS = (40, 41)
REPRO_SEEDS = range(100, 110)  # new object and bin positions, never demonstrated
TOL = 6  # ticks


def _demo(seed: int):
    scene = TabletopScene(n_tutors=0)
    scene.reset(seed=seed)
    demo = record_demo(scene)
    scene.close()
    return demo


@pytest.fixture(scope="module")
def demos():
    return {seed: _demo(seed) for seed in (*TRAIN_SEEDS, *HELD_OUT_SEEDS)}


def test_demonstrations_succeed_and_walk_through_the_phases_in_order(demos):
    for seed, d in demos.items():
        assert d.success, seed
        assert list(np.unique(d.phases)) == list(range(len(PHASES)))
        assert np.all(np.diff(d.phases) >= 0) and len(d.boundaries()) == len(PHASES) - 1


def test_demo_arrays_have_documented_shapes(demos):
    X, phases = demo_arrays(demos[0])
    assert X.shape == (len(demos[0]), len(FEATURES)) == (len(phases), 16)
    np.testing.assert_allclose(np.diff(X[:, 0]), 1 / 60, atol=1e-9)  # 60 Hz record
    np.testing.assert_allclose(
        np.linalg.norm(X[:, 4:8], axis=1), 1.0, atol=1e-6
    )  # unit quaternions


def test_the_same_seed_gives_the_same_demonstration_and_others_differ(demos):
    again = _demo(0)
    a, _ = demo_arrays(demos[0])
    b, _ = demo_arrays(again)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(demos[0].phases, again.phases)
    assert len(demos[0]) != len(demos[1]) or not np.array_equal(demos[0].ee_pos, demos[1].ee_pos)


def test_demonstrations_vary_like_a_person(demos):
    lengths = np.array([len(d) for d in demos.values()])
    assert lengths.std() > 5  # durations vary (log-normal timing)
    # the hand trembles: the path is not a piecewise-smooth min-jerk curve
    d = demos[0]
    jerk = np.diff(d.ee_pos, n=3, axis=0)
    assert np.median(np.linalg.norm(jerk, axis=1)) > 1e-5


def test_save_and_load_round_trip(demos, tmp_path):
    path = tmp_path / "demos.npz"
    save_demos(str(path), [demos[0], demos[1]])
    back = load_demos(str(path))
    assert len(back) == 2
    for a, b in zip([demos[0], demos[1]], back, strict=True):
        np.testing.assert_array_equal(demo_arrays(a)[0], demo_arrays(b)[0])
        np.testing.assert_array_equal(a.phases, b.phases)
        np.testing.assert_array_equal(a.object_pos, b.object_pos)
        assert (a.object_index, a.bin_index, a.success) == (b.object_index, b.bin_index, b.success)


@pytest.fixture(scope="module")
def learner(demos):
    from agents.tabletop import PickPlaceImitation

    return PickPlaceImitation(random_state=0).fit([demos[s] for s in TRAIN_SEEDS])


def test_segmentation_finds_the_phases_of_the_scenes_demos(demos, learner):
    from agents.imitation.metrics import boundary_f1
    from agents.tabletop import segmentation_features

    held_out = [demos[s] for s in HELD_OUT_SEEDS]
    train = [demos[s] for s in TRAIN_SEEDS]
    for name, ds in (("train", train), ("held-out", held_out)):
        pred = [learner.segmenter_.boundaries(segmentation_features(d)) for d in ds]
        score = boundary_f1(pred, [d.boundaries() for d in ds], tol=TOL)
        print(f"{name}: boundary F1 {score.f1:.3f} (tol {TOL} ticks)")
        assert score.f1 >= 0.9, name


def test_gmr_reproductions_succeed_at_new_positions(learner):
    scene = TabletopScene(n_tutors=0)
    results = []
    for seed in REPRO_SEEDS:
        scene.reset(seed=seed)
        ok, rep = learner.perform(scene)
        results.append(ok)
    scene.close()
    rate = float(np.mean(results))
    print(f"reproduction success {sum(results)}/{len(results)}")
    print("planned imitation cost per phase", np.round(rep.costs, 2))
    print("executed imitation cost per phase", np.round(learner.executed_costs_, 2))
    assert rep.costs.shape == learner.executed_costs_.shape == (5,)
    assert rate >= 0.9
    assert rep.positions.shape == (len(rep.gripper), 3) and set(np.unique(rep.phases)) == set(
        range(5)
    )


def test_reproduction_follows_the_new_object_not_the_demonstrated_one(learner, demos):
    obj = np.array([0.6, -0.25, 0.02])
    bin_ = np.array([0.4, 0.25, 0.0])
    rep = learner.reproduce(obj, bin_, start=np.array([0.43, 0.0, 0.44]))
    at_grasp = rep.positions[rep.phases == 1].mean(axis=0)
    at_release = rep.positions[rep.phases == 3].mean(axis=0)
    assert np.linalg.norm(at_grasp[:2] - obj[:2]) < 0.01
    assert np.linalg.norm(at_release[:2] - bin_[:2]) < 0.02
    assert np.all(np.linalg.norm(np.diff(rep.positions, axis=0), axis=1) < 0.02)  # continuous path


def test_the_lqr_reproduction_costs_less_than_the_blended_mean(learner):
    from sklearn.base import clone

    blend = clone(learner).set_params(controller="blend")
    blend.__dict__.update({k: v for k, v in learner.__dict__.items() if k.endswith("_")})
    obj, bin_, start = (
        np.array([0.6, -0.25, 0.02]),
        np.array([0.4, 0.25, 0.0]),
        np.array([0.43, 0.0, 0.44]),
    )
    lqr_cost = learner.reproduce(obj, bin_, start).costs
    blend_cost = blend.reproduce(obj, bin_, start).costs
    print("imitation cost per phase: lqr", np.round(lqr_cost, 2), "blend", np.round(blend_cost, 2))
    assert lqr_cost.sum() < blend_cost.sum()


def test_frames_are_found_from_the_demonstrations(learner):
    """No frame is told: each phase's TP-GMR finds the one its demonstrations agree in."""
    print("frames found per phase:", learner.phase_frames_)
    assert learner.phase_frames_[:2] == ("object", "object")  # reach, grasp end at the object
    assert learner.phase_frames_[2:4] == ("bin", "bin")  # transport, release end at the bin
    assert "frames" not in learner.get_params()


def test_the_learner_follows_estimator_conventions(learner):
    from sklearn.base import clone

    params = learner.get_params()
    assert params["n_phases"] == 5 and params["random_state"] == 0
    fresh = clone(learner)
    assert not hasattr(fresh, "models_") and fresh.get_params() == params
    with pytest.raises((RuntimeError, ValueError), match="not fitted"):
        fresh.reproduce(np.zeros(3), np.ones(3), np.zeros(3))
    assert learner.random_state == 0  # the seed is kept as given
    assert len(learner.models_) == 5 and learner.durations_.shape == (5,)


def _cued_placement(learner, seed: int, point_noise: float):
    """A tutor points at (and looks at) the object for 3 steps, then at the bin for 3 steps.

    The test plays the tutor (it knows the task); the learner only sees the rays.
    """
    rng = np.random.default_rng(seed)
    probe = TabletopScene(n_tutors=0)
    names, bins = probe.object_names, probe.bin_names
    probe.close()
    what, where = int(rng.integers(len(names))), int(rng.integers(len(bins)))
    scene = TabletopScene(
        n_tutors=1,
        point_noise=point_noise,
        target=names[what],
        destination=bins[where],
        skill_steps=40,
    )
    scene.reset(seed=seed)
    seen = []
    for referent in (what,) * 3 + (len(names) + where,) * 3:
        cue = {"point": referent + 1, "gaze": referent + 1, "feedback": 1, "demo": 0}
        obs, *_ = scene.step({"robot": 0, "tutor_0": cue})
        seen.append(obs["robot"])
    read = learner.read_target(seen, point_noise=max(point_noise, 0.01))
    ok, _ = learner.perform(scene, target=read[:2])
    scene.close()
    return (what, where), read, ok


def test_the_target_is_read_from_the_tutors_cues(learner):
    for seed in (200, 201, 202):
        truth, (obj, bin_, post), ok = _cued_placement(learner, seed, point_noise=0.05)
        print(
            f"seed {seed}: truth {truth}, read ({obj}, {bin_}), posterior {np.round(post, 2)}, success {ok}"
        )
        assert (obj, bin_) == truth
        assert ok
