"""What makes the grid scene fast must not change what it computes.

The scene caches its oracle by state, its referent and robot positions and
the static parts of the robot's observation, keeps a running effort total and
a done flag, draws cue noise a block at a time, and skips clipping rays that
are in bounds. Each test here compares a cached value with a fresh
computation along random rollouts, or checks a property the caches must keep
(fresh observation arrays, noise that does not shift other draws), and the
cache check is shown to catch a stale cache.
"""

from __future__ import annotations

import numpy as np
import pytest

import hri
from hri.scenes.grid import GridScene
from hri.scenes.grid.scene import WAIT

NONE = {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}

OPTION_SETS = {
    "fetch": ("grid/fetch-v0", {}),
    "open-3tutors-delays": (
        "grid/fetch-v0",
        {"layout": "open", "n_tutors": 3, "cue_delay": 2, "feedback_delay": 1},
    ),
    "put-view-radius": (
        "grid/put-v0",
        {"layout": "four_rooms", "reward": "sparse", "view_radius": 4.0},
    ),
    "sort-random": (
        "grid/sort-v0",
        {"n_objects": 3, "object_layout": "random", "random_start": True},
    ),
    "sequence": ("grid/sequence-v0", {"n_objects": 4, "sequence_length": 3}),
}


def assert_caches_fresh(env: GridScene) -> None:
    """Every cached view of the state equals the same view computed from scratch."""
    o, fresh = env._oracle(), env._compute_oracle()
    assert np.array_equal(o.optimal, fresh.optimal)
    assert (o.target, o.phase, o.phase_name) == (fresh.target, fresh.phase, fresh.phase_name)
    assert np.array_equal(o.goal, fresh.goal)
    assert o is env._oracle_now  # the base observes the oracle of the current state
    refs = np.concatenate([env.obj_pos, np.array(env.place_cells)]).astype(float) + 0.5
    assert np.array_equal(env._referent_positions(), refs)
    assert np.array_equal(env._robot_position(), env.robot.astype(float) + 0.5)
    world = env._robot_world_obs()
    assert np.array_equal(world["objects"], env._objects_obs())
    assert np.array_equal(world["places"], [(x, y, k) for k, (x, y) in enumerate(env.place_cells)])
    assert env._task_done() == bool(env.done_mask.all())
    before = env.done_mask.copy()
    env._refresh_progress()  # progress skipped on steps that move nothing: recomputing changes nothing
    assert np.array_equal(env.done_mask, before)
    by_body = {c: sum(b.effort[c] for b in env.tutor_bodies()) for c in env.effort()}
    assert env.effort() == by_body


@pytest.mark.parametrize("name", sorted(OPTION_SETS))
def test_cached_views_equal_fresh_computation_along_random_rollouts(name):
    scene_id, opts = OPTION_SETS[name]
    seed = 5
    print("seed", seed)
    env = hri.make(scene_id, **opts)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    assert_caches_fresh(env)
    for _ in range(400):
        if not env.agents:
            env.reset()
            assert_caches_fresh(env)
        actions = {}
        for agent in env.agents:
            space = env.action_space(agent)
            space.seed(int(rng.integers(2**31)))
            actions[agent] = space.sample()
        env.step(actions)
        assert_caches_fresh(env)


def test_the_cache_check_catches_a_stale_cache():
    class StaleReferents(GridScene):
        """Remembers the referent positions of the first call forever."""

        def _referent_positions(self):
            if not hasattr(self, "_first"):
                self._first = super()._referent_positions()
            return self._first

    env = StaleReferents()
    env.reset(seed=0)
    assert_caches_fresh(env)
    with pytest.raises(AssertionError):
        for a in (3, 2, 5, 4):  # west, south onto the red ball, pick, carry east
            env.step({"robot": a, "tutor_0": NONE})
            assert_caches_fresh(env)


def test_observation_arrays_are_fresh_every_step():
    """Caches hand out copies: a learner that writes into its observation changes nothing."""
    act = {"robot": WAIT, "tutor_0": {"point": 2, "gaze": 3, "feedback": 2, "demo": 0}}
    a, b = hri.make("grid/fetch-v0"), hri.make("grid/fetch-v0")
    obs_a, _ = a.reset(seed=0)
    b.reset(seed=0)
    for _ in range(3):
        for agent_obs in obs_a.values():
            for value in agent_obs.values():
                if isinstance(value, np.ndarray):
                    value[...] = 7
        obs_a, *_ = a.step(act)
        obs_b, *_ = b.step(act)
        for agent in obs_b:
            for key, value in obs_b[agent].items():
                assert np.array_equal(obs_a[agent][key], value), (agent, key)
    assert np.array_equal(a.perceived_cues()["point"], b.perceived_cues()["point"])


def test_cue_noise_setting_does_not_shift_the_scene_stream():
    """One draw per cue whatever the noise: noisy and noise-free tutors leave the scene's
    generator in the same state, so the next unseeded reset places objects alike."""
    opts = {"object_layout": "random", "random_start": True, "n_tutors": 2}
    quiet = hri.make("grid/fetch-v0", point_noise=0.0, gaze_noise=0.0, **opts)
    noisy = hri.make("grid/fetch-v0", point_noise=0.4, gaze_noise=[0.1, 0.9], **opts)
    act = {
        "robot": WAIT,
        "tutor_0": {"point": 1, "gaze": 2, "feedback": 1, "demo": 0},
        "tutor_1": {**NONE, "point": 3},
    }
    for env in (quiet, noisy):
        env.reset(seed=9)
        for _ in range(200):  # 600 draws: more than two blocks
            if not env.agents:
                env.reset()
            env.step(act)
    assert quiet.np_random.bit_generator.state == noisy.np_random.bit_generator.state
    quiet.reset()
    noisy.reset()
    assert np.array_equal(quiet.obj_pos, noisy.obj_pos) and np.array_equal(quiet.robot, noisy.robot)


def test_unseeded_resets_repeat_after_the_same_seed():
    """A reset drops the noise left in the block, so a seed fixes every later episode."""
    act = {"robot": 1, "tutor_0": {"point": 4, "gaze": 5, "feedback": 0, "demo": 0}}

    def run():
        env = hri.make("grid/sort-v0", object_layout="random", point_noise=0.3)
        env.reset(seed=21)
        rows = []
        for _ in range(350):  # several episodes, resets without a seed
            if not env.agents:
                env.reset()
            obs, *_ = env.step(act)
            rows.append(
                (obs["robot"]["point"].copy(), obs["robot"]["gaze"].copy(), env.obj_pos.copy())
            )
        return rows

    first, second = run(), run()
    assert all(
        all(np.array_equal(x, y) for x, y in zip(r, s, strict=True))
        for r, s in zip(first, second, strict=True)
    )


class FarHands(GridScene):
    """Tutors whose hands are far outside the map: their rays start out of bounds."""

    def _tutor_body(self, i):
        hand, head, heading = super()._tutor_body(i)
        return hand - 100.0, head, heading


def test_an_out_of_bounds_ray_is_clipped_in_the_observation_only():
    env = FarHands(point_noise=0.0)
    env.reset(seed=0)
    obs, *_ = env.step({"robot": WAIT, "tutor_0": {**NONE, "point": 1, "gaze": 2}})
    ext = env.extent
    assert np.all(obs["robot"]["point"][0, 1:3] == -ext)  # the origin clipped to the bounds
    assert env.observation_space("robot")["point"].contains(obs["robot"]["point"])
    assert np.all(env.perceived_cues()["point"][0, 1:3] < -50)  # what the renderer draws is not
    gaze = obs["robot"]["gaze"][0]
    assert gaze[0] == 1 and np.array_equal(
        gaze, env.perceived_cues()["gaze"][0]
    )  # the head is in bounds
    obs, *_ = env.step({"robot": WAIT, "tutor_0": {**NONE, "gaze": 2}})
    assert np.all(obs["robot"]["point"] == 0)  # nothing arrives: nothing clipped, nothing left over
