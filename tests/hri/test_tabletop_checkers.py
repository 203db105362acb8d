"""PettingZoo's checkers and our multi-step determinism check on the tabletop scene.

Skills run 40 physics steps here (the option's minimum) instead of 240 to keep
the checkers fast; the physics and the code paths are the same.
"""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test

import hri
from hri.checks import DeterminismError, check_determinism
from hri.scenes import tabletop
from hri.scenes.tabletop import TabletopScene

SCENE = "tabletop/pick-place-v0"
FAST = {"skill_steps": 40, "max_cycles": 8}
OPTION_SETS = {
    "skills": FAST,
    "skills-3tutors-6objects-3bins": {
        **FAST,
        "n_tutors": 3,
        "n_objects": 6,
        "n_bins": 3,
        "cue_delay": 2,
        "feedback_delay": 1,
        "reward": "sparse",
        "target": "orange disc",
        "destination": "white bin",
    },
    "velocity": {**FAST, "action_mode": "velocity", "n_tutors": 2, "cue_delay": 1},
    "sort-3bins": {**FAST, "task": "sort", "n_objects": 5, "n_bins": 3},
}


@pytest.fixture(params=sorted(OPTION_SETS))
def opts(request):
    return OPTION_SETS[request.param]


def test_parallel_api(opts):
    env = hri.make(SCENE, **opts)
    parallel_api_test(env, num_cycles=20)
    env.close()


def test_aec_api():
    env = hri.make_aec(SCENE, **OPTION_SETS["skills-3tutors-6objects-3bins"])
    api_test(env, num_cycles=20)
    env.close()


def test_render_modes():
    def env_fn(render_mode=None):
        return hri.make_aec(SCENE, **FAST, render_mode=render_mode)

    render_test(env_fn)


def test_max_cycles():
    max_cycles_test(tabletop)


@pytest.mark.parametrize("name", ["skills", "velocity"])
def test_determinism_over_many_steps(name):
    opts = {**OPTION_SETS[name], "max_cycles": 6}
    check_determinism(lambda: hri.make(SCENE, **opts), seed=3, n_steps=14)


class LeakyTabletop(TabletopScene):
    """A tabletop scene whose object yaw comes from an unseeded generator on purpose."""

    _leak = np.random.default_rng()

    def _make_world(self, rng):
        super()._make_world(rng)
        body = self.world.objects[0]
        pos, _ = self.world.p.getBasePositionAndOrientation(body)
        yaw = float(self._leak.uniform(-np.pi, np.pi))
        self.world.p.resetBasePositionAndOrientation(
            body, pos, self.world.p.getQuaternionFromEuler([0, 0, yaw])
        )


def test_determinism_check_catches_a_leaky_tabletop():
    with pytest.raises(DeterminismError, match="differs between two runs"):
        check_determinism(lambda: LeakyTabletop(skill_steps=40, max_cycles=2), seed=0, n_steps=2)
