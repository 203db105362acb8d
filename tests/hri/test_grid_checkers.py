"""PettingZoo's own checkers and our multi-step determinism check on every grid option set."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test

import hri
from hri.checks import DeterminismError, check_determinism
from hri.scenes import grid
from hri.scenes.grid import GridScene

# Every option set the project ships or documents for the grid scene.
OPTION_SETS = {
    "fetch": ("grid/fetch-v0", {}),
    "fetch-open-3tutors": (
        "grid/fetch-v0",
        {"layout": "open", "n_tutors": 3, "cue_delay": 2, "feedback_delay": 1},
    ),
    "put-four-rooms": (
        "grid/put-v0",
        {"layout": "four_rooms", "reward": "sparse", "view_radius": 4.0},
    ),
    "sort": ("grid/sort-v0", {"n_objects": 3, "object_layout": "random", "random_start": True}),
    "sequence": ("grid/sequence-v0", {"n_objects": 4, "sequence_length": 3}),
}


@pytest.fixture(params=sorted(OPTION_SETS))
def option_set(request):
    return OPTION_SETS[request.param]


def test_parallel_api(option_set):
    scene_id, opts = option_set
    parallel_api_test(hri.make(scene_id, **opts), num_cycles=300)


def test_aec_api(option_set):
    scene_id, opts = option_set
    api_test(hri.make_aec(scene_id, **opts), num_cycles=300)


def test_render_modes(option_set):
    scene_id, opts = option_set

    def env_fn(render_mode=None):
        return hri.make_aec(scene_id, **opts, render_mode=render_mode)

    render_test(env_fn)


def test_max_cycles():
    max_cycles_test(grid)


def test_determinism_over_many_steps(option_set):
    scene_id, opts = option_set
    check_determinism(lambda: hri.make(scene_id, **opts), seed=3, n_steps=250)


class LeakyGrid(GridScene):
    """A grid scene whose pointing noise leaks to an unseeded generator on purpose."""

    _leak = np.random.default_rng()

    def _robot_act(self, action):
        if self._leak.random() < 0.5:  # a hidden extra draw: the world shifts unseeded
            action = 0
        return super()._robot_act(action)


def test_determinism_check_catches_a_nondeterministic_scene():
    with pytest.raises(DeterminismError, match="differs between two runs"):
        check_determinism(lambda: LeakyGrid(), seed=0, n_steps=250)


def test_determinism_check_catches_a_scene_that_ignores_its_seed():
    class IgnoresSeed(GridScene):
        def reset(self, seed=None, options=None):
            return super().reset(seed=0, options=options)

    with pytest.raises(DeterminismError, match="identical trajectories"):
        check_determinism(functools.partial(IgnoresSeed, point_noise=0.3), seed=0, n_steps=250)


class LateLeakyGrid(GridScene):
    """Leaks unseeded randomness into the world from the second step on."""

    _leak = np.random.default_rng()

    def _robot_act(self, action):
        if self._t >= 1 and self._leak.random() < 0.5:
            action = 0
        return super()._robot_act(action)


def test_pettingzoo_one_step_seed_test_misses_what_ours_catches():
    """Why we need our own check: PettingZoo's seed test stops after one step
    (``any(terminations)`` looks at the dict's keys), so it passes a scene whose
    randomness leaks from step two on; ours fails it."""
    from pettingzoo.test import parallel_seed_test

    parallel_seed_test(LateLeakyGrid)  # passes: it never reaches step two
    with pytest.raises(DeterminismError, match="differs between two runs"):
        check_determinism(LateLeakyGrid, seed=0, n_steps=250)
