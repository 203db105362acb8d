"""PettingZoo's own checkers and our multi-step determinism check on every classic scene."""

from __future__ import annotations

import functools
import types

import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test

import hri
from hri.checks import check_determinism
from hri.scenes.classic import cliff, gridworld, random_walk, windy

# Every classic scene x every option set it ships or documents.
OPTION_SETS = {
    "cliff": ("classic/cliff-walking-v0", {}),
    "windy": ("classic/windy-gridworld-v0", {}),
    "windy-king-stochastic": (
        "classic/windy-gridworld-v0",
        {"moves": "king_stay", "stochastic_wind": True},
    ),
    "random-walk": ("classic/random-walk-v0", {}),
    "random-walk-19": ("classic/random-walk-v0", {"size": 19, "left_reward": -1.0, "n_actions": 2}),
    "gridworld-4x3": ("classic/gridworld-4x3-v0", {}),
    "gridworld-4x3-living": (
        "classic/gridworld-4x3-v0",
        {"living_reward": -0.04, "action_noise": 0.0},
    ),
}
MODULES = {"cliff": cliff, "windy": windy, "random-walk": random_walk, "gridworld-4x3": gridworld}


@pytest.fixture(
    params=[(name, n) for name in sorted(OPTION_SETS) for n in (0, 1)],
    ids=lambda p: f"{p[0]}-tutors{p[1]}",
)
def scene(request):
    name, n_tutors = request.param
    scene_id, opts = OPTION_SETS[name]
    return scene_id, {**opts, "n_tutors": n_tutors}


def test_parallel_api(scene):
    scene_id, opts = scene
    parallel_api_test(hri.make(scene_id, **opts), num_cycles=300)


def test_aec_api(scene):
    scene_id, opts = scene
    api_test(hri.make_aec(scene_id, **opts), num_cycles=300)


def test_render_modes(scene):
    scene_id, opts = scene

    def env_fn(render_mode=None):
        return hri.make_aec(scene_id, **opts, render_mode=render_mode)

    render_test(env_fn)


# PettingZoo's max_cycles_test assumes no episode ends before its 4 steps. The
# 5-state walk can end after 2 (probability 1/2), so the walk is checked with
# the 19-state variant, whose shortest episode is 10 steps; every other scene
# needs at least 5 steps (the 4x3 gridworld's -1 exit) to end.
MAX_CYCLES_OPTIONS = {"random-walk": {"size": 19}}


@pytest.mark.parametrize("name", sorted(MODULES))
@pytest.mark.parametrize("n_tutors", [0, 1])
def test_max_cycles(name, n_tutors):
    mod = MODULES[name]
    opts = {**MAX_CYCLES_OPTIONS.get(name, {}), "n_tutors": n_tutors}
    if opts == {"n_tutors": 0}:
        max_cycles_test(mod)  # the module itself, as PettingZoo's checker expects
    else:
        max_cycles_test(
            types.SimpleNamespace(
                parallel_env=functools.partial(mod.parallel_env, **opts),
                env=functools.partial(mod.env, **opts),
            )
        )


@pytest.mark.parametrize(
    "name", ["windy-king-stochastic", "random-walk", "random-walk-19", "gridworld-4x3"]
)  # the scenes whose dynamics draw from the generator (the others are deterministic without tutors)
def test_determinism_over_many_steps(name):
    scene_id, opts = OPTION_SETS[name]
    check_determinism(lambda: hri.make(scene_id, **opts), seed=3, n_steps=250)


@pytest.mark.parametrize("name", ["cliff", "windy"])
def test_determinism_with_a_noisy_tutor(name):
    scene_id, opts = OPTION_SETS[name]
    check_determinism(
        lambda: hri.make(scene_id, **opts, n_tutors=1, point_noise=0.3), seed=3, n_steps=250
    )
