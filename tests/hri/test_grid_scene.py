"""The grid scene's behaviour: tasks, phases, rewards, demonstrations, cue physics, effort."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from hri.cues import referent_angles
from hri.scenes.grid.scene import PICK, PLACE, WAIT

NONE = {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}


def oracle_action(obs_tutor) -> int:
    return int(np.flatnonzero(obs_tutor["optimal_actions"])[0])


def drive_by_demo(env, seed=0, max_steps=200):
    """The tutor demonstrates the oracle's first optimal action every step."""
    obs, infos = env.reset(seed=seed)
    trace = [(infos["robot"]["phase"], None)]
    total = 0.0
    while env.agents:
        a = oracle_action(obs["tutor_0"])
        obs, rew, term, trunc, infos = env.step({"robot": WAIT, "tutor_0": {**NONE, "demo": a + 1}})
        total += rew["robot"]
        trace.append((infos["robot"]["phase"], a))
    return obs, infos, total, trace


@pytest.mark.parametrize(
    "scene_id,opts,n_subgoals",
    [
        ("grid/fetch-v0", {}, 1),
        ("grid/put-v0", {"layout": "four_rooms"}, 1),
        ("grid/sort-v0", {"n_objects": 3}, 3),
        ("grid/sequence-v0", {"n_objects": 4, "sequence_length": 3}, 3),
    ],
)
def test_oracle_demonstration_solves_every_task(scene_id, opts, n_subgoals):
    env = hri.make(scene_id, **opts, max_cycles=300)
    obs, infos, total, trace = drive_by_demo(env)
    assert infos["robot"]["success"] is True
    phases = [p for p, _ in trace]
    # phases run 0, 1, ..., 2n in order, each at least once, never backwards
    assert sorted(set(phases)) == list(range(2 * n_subgoals + 1))
    assert all(b >= a for a, b in zip(phases, phases[1:], strict=False))
    steps = len(trace) - 1
    assert total == pytest.approx(
        n_subgoals - 0.01 * steps
    )  # dense: +1 per subgoal, -0.01 per step
    assert infos["robot"]["effort"]["demos"] == steps
    assert obs["robot"]["demonstrated"] == 1


def test_fetch_shortest_path_length_and_sparse_reward():
    env = hri.make("grid/fetch-v0", reward="sparse")
    _, infos, total, trace = drive_by_demo(env)
    scene = env
    # red ball at (1, 4) from start (2, 3): 2 moves, pick, then to home (2, 5): 2 moves, place
    assert tuple(scene._fixed_objects[0]) == (1, 4)
    assert len(trace) - 1 == 6
    assert total == 1.0


def test_robot_actions_pick_and_place_rules():
    env = hri.make("grid/fetch-v0", n_tutors=1)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step({"robot": PICK, "tutor_0": NONE})  # nothing here
    assert obs["robot"]["holding"] == 0
    for a in (3, 2):  # west, south -> (1, 4): the red ball
        obs, *_ = env.step({"robot": a, "tutor_0": NONE})
    assert tuple(obs["robot"]["position"]) == (1, 4)
    obs, *_ = env.step({"robot": PICK, "tutor_0": NONE})
    assert obs["robot"]["holding"] == 1
    obs, *_ = env.step({"robot": 4, "tutor_0": NONE})  # carry east
    assert tuple(obs["robot"]["objects"][0, :2]) == (2, 4)  # the object moves with the robot
    obs, r, *_ = env.step(
        {"robot": PLACE, "tutor_0": NONE}
    )  # drop on bare floor: allowed, no reward
    assert obs["robot"]["holding"] == 0 and r["robot"] == pytest.approx(-0.01)


def test_walls_and_tutor_bodies_block_the_robot():
    env = hri.make("grid/fetch-v0")
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        obs, *_ = env.step({"robot": 1, "tutor_0": NONE})  # north into the wall
    assert tuple(obs["robot"]["position"]) == (2, 1)
    env.reset(seed=0)
    for a in (3, 2, 2, 3):  # to (1, 5)? the tutor stands there
        obs, *_ = env.step({"robot": a, "tutor_0": NONE})
    assert tuple(obs["robot"]["position"]) != (1, 5)


def test_zero_noise_pointing_ray_passes_through_its_target():
    env = hri.make("grid/sort-v0", n_tutors=2, point_noise=0.0, gaze_noise=0.0)
    obs, _ = env.reset(seed=1)
    refs = env._referent_positions()
    for k in range(env.n_referents):
        obs, *_ = env.step(
            {"robot": WAIT, "tutor_0": {**NONE, "point": k + 1}, "tutor_1": {**NONE, "gaze": k + 1}}
        )
        p, g = obs["robot"]["point"][0], obs["robot"]["gaze"][1]
        assert p[0] == 1 and g[0] == 1
        assert referent_angles(p[1:3], p[3:5], refs[k : k + 1])[0] < 1e-6
        assert referent_angles(g[1:3], g[3:5], refs[k : k + 1])[0] < 1e-6
        # the robot gets geometry, not the index: the ray is the only trace of k
        assert obs["robot"]["point"].shape == (2, 5)


@pytest.mark.parametrize("sigma", [0.05, 0.2, 0.5])
def test_pointing_noise_spread_matches_the_setting(sigma):
    seed = 7
    print("seed", seed)
    env = hri.make("grid/fetch-v0", point_noise=sigma, max_cycles=2000)
    env.reset(seed=seed)
    target = env._referent_positions()[6]  # home
    hand = env.tutor_bodies()[0].hand
    true = np.arctan2(*(target - hand)[::-1])
    errs = []
    for _ in range(1500):
        obs, *_ = env.step({"robot": WAIT, "tutor_0": {**NONE, "point": 7}})
        d = obs["robot"]["point"][0, 3:5]
        errs.append((np.arctan2(d[1], d[0]) - true + np.pi) % (2 * np.pi) - np.pi)
    errs = np.array(errs)
    # 1500 draws: the std estimate is within ~5% of sigma (3.6 standard errors); mean near 0
    assert np.std(errs) == pytest.approx(sigma, rel=0.07)
    assert abs(np.mean(errs)) < 4 * sigma / np.sqrt(len(errs))


def test_cue_and_feedback_delays_shift_perception_by_the_set_steps():
    env = hri.make("grid/fetch-v0", cue_delay=3, feedback_delay=2)
    env.reset(seed=0)
    seen_point, seen_fb = [], []
    for t in range(8):
        act = {**NONE, "point": 1, "feedback": 2} if t == 0 else NONE
        obs, *_ = env.step({"robot": WAIT, "tutor_0": act})
        seen_point.append(obs["robot"]["point"][0, 0])
        seen_fb.append(obs["robot"]["feedback"][0])
    assert seen_point == [0, 0, 0, 1, 0, 0, 0, 0]
    assert seen_fb == [0, 0, 1, 0, 0, 0, 0, 0]


def test_effort_counts_every_cue_given():
    env = hri.make("grid/fetch-v0", n_tutors=2, cue_delay=5)
    env.reset(seed=0)
    acts = [
        {"tutor_0": {**NONE, "point": 1}, "tutor_1": {**NONE, "feedback": 2}},
        {"tutor_0": {**NONE, "gaze": 2, "feedback": 0}, "tutor_1": NONE},
        {"tutor_0": {**NONE, "demo": 1}, "tutor_1": {**NONE, "point": 3, "gaze": 3}},
    ]
    for a in acts:
        _, _, _, _, infos = env.step({"robot": WAIT, **a})
    # delayed cues are still counted when given
    assert infos["robot"]["effort"] == {
        "demos": 1,
        "pointing": 2,
        "gaze": 2,
        "feedback_pos": 1,
        "feedback_neg": 1,
    }
    assert infos["tutor_1"]["own_effort"] == {
        "demos": 0,
        "pointing": 1,
        "gaze": 1,
        "feedback_pos": 1,
        "feedback_neg": 0,
    }


def test_tutor_observation_is_privileged_and_robot_observation_is_not():
    env = hri.make("grid/put-v0", target="green cube", destination="red bin")
    obs, _ = env.reset(seed=0)
    t = obs["tutor_0"]
    names = env.referent_names()
    assert names[t["target"] - 1] == "green cube"
    assert [names[i] for i in t["goal"][0]] == ["green cube", "red bin"]
    assert (
        "target" not in obs["robot"] and "goal" not in obs["robot"] and "phase" not in obs["robot"]
    )


def test_view_radius_hides_far_objects():
    env = hri.make("grid/fetch-v0", view_radius=2.0)
    obs, _ = env.reset(seed=0)
    vis = obs["robot"]["objects"][:, 2]
    assert vis.tolist() == [1.0, 0.0, 0.0]
    assert (obs["robot"]["objects"][1, :2] == -1).all()


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"layuot": "open"}, "layuot: unknown option; allowed: .*layout"),
        ({"n_objects": 9}, "n_objects: Input should be less than or equal to 6"),
        (
            {"target": "purple cow"},
            "target='purple cow' is not an object of this scene; objects: .*red ball",
        ),
        ({"n_tutors": 5}, "at most 4 tutors"),
        ({"task": "dance"}, "task: Input should be 'fetch', 'put', 'sort' or 'sequence'"),
    ],
)
def test_invalid_options_name_the_option_and_what_is_allowed(kwargs, match):
    with pytest.raises(hri.OptionError, match=match):
        hri.make("grid/fetch-v0", **kwargs)


def test_unknown_scene_lists_known_ids():
    with pytest.raises(hri.UnknownPluginError, match="known scenes: .*grid/fetch-v0"):
        hri.make("grid/fetchh-v0")


def test_rgb_render_draws_the_pointing_ray():
    env = hri.make("grid/fetch-v0", render_mode="rgb_array", point_noise=0.0)
    env.reset(seed=0)
    before = env.render()
    env.step({"robot": WAIT, "tutor_0": {**NONE, "point": 3, "gaze": 3}})
    after = env.render()
    assert before.shape == after.shape and after.dtype == np.uint8
    magenta = np.all(after == (200, 0, 160), axis=-1).sum()
    assert magenta > 100 and np.all(before == (200, 0, 160), axis=-1).sum() == 0


# every option that is not about where objects are; each value differs from the default
NOT_PLACEMENT = {
    "n_tutors": [0, 1, 2, 3, 4],
    "point_noise": [0.0, 0.3],
    "gaze_noise": [0.0, 0.5],
    "cue_delay": [2],
    "feedback_delay": [3],
    "max_cycles": [7],
    "reward": ["sparse"],
    "random_start": [True],
    "view_radius": [1.5],
    "render_mode": ["ansi"],
}


@pytest.mark.parametrize("layout", ["open", "two_rooms", "four_rooms"])
@pytest.mark.parametrize("task", ["fetch", "sort"])
def test_a_fixed_layout_places_objects_whatever_the_other_options(layout, task):
    """A study comparing one and two tutors (or delays, noise, ...) keeps the same map."""

    def objects(**opts):
        env = hri.make(f"grid/{task}-v0", layout=layout, **opts)
        return [env.reset(seed=s)[0]["robot"]["objects"][:, :2].tolist() for s in (1, 2)]

    base = objects()
    for key, values in NOT_PLACEMENT.items():
        for value in values:
            if key == "view_radius":  # it hides far objects: compare the scene's own cells
                env = hri.make(f"grid/{task}-v0", layout=layout, view_radius=value)
                env.reset(seed=1)
                assert env.obj_pos[:, :2].tolist() == base[0], (key, value)
                continue
            assert objects(**{key: value}) == base, (key, value)
    assert base[0] == base[1]  # fixed: the reset seed does not move them either


@pytest.mark.parametrize("scene_id", ["grid/fetch-v0", "classic/cliff-walking-v0"])
def test_spaces_are_per_instance_and_do_not_keep_a_scene_alive(scene_id):
    import gc
    import weakref

    a, b = hri.make(scene_id, n_tutors=1), hri.make(scene_id, n_tutors=1)
    # cached, as PettingZoo asks, but on the instance
    assert a.observation_space("robot") is a.observation_space("robot")
    assert a.action_space("tutor_0") is not b.action_space("tutor_0")
    ref = weakref.ref(a)
    del a
    gc.collect()
    assert ref() is None
