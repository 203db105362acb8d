"""MaxEnt IRL on the grid with attribute-keyed features (agents.irl.grid): a reward
learned from 3 demonstrations reproduces the tutor in layouts they never showed."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from agents.irl.grid import GridAbstraction, GridMaxEntIRLLearner
from hri import registry
from hri.runner import run_scenario
from hri.scenario import Scenario
from hri.testing import check_learner


class Recording(GridMaxEntIRLLearner):
    """Keeps the layout (object cells) each episode starts in."""

    def start_episode(self, observation):
        super().start_episode(observation)
        self.layouts = [*getattr(self, "layouts", []), self._layout(observation)[0]]


def scenario(learner: str, scene: str = "grid/fetch-v0", **options) -> Scenario:
    return Scenario.model_validate(
        {
            "name": "irl-grid",
            "scene": {"id": scene, "options": {"object_layout": "random", **options}},
            "tutors": [{"id": "demonstrator"}],
            "learner": {"id": learner},
            "budget": {"demo_episodes": 3, "practice_episodes": 20},
        }
    )


def practice_success(rows) -> float:
    return float(np.mean([r["success"] for r in rows if r["kind"] == "practice"]))


@pytest.mark.parametrize("seed", [0, 1])
def test_three_demonstrations_reproduce_the_fetch_in_20_unseen_layouts(seed):
    env = hri.make("grid/fetch-v0", object_layout="random")
    learner = Recording()
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(seed)
    )
    rows = run_scenario(scenario("maxent_irl_grid"), seed, learner=learner).rows
    unseen = [lay for lay in learner.layouts[3:] if lay not in learner.layouts[:3]]
    success = practice_success(rows)
    random_success = practice_success(run_scenario(scenario("random"), seed).rows)
    print(f"seed {seed}: success {success:.2f} in {len(unseen)} unseen layouts (random learner "
          f"{random_success:.2f}); feature error {rows[-1]['feature_error']:.4f}")  # fmt: skip
    assert len(unseen) >= 18
    assert success >= 0.95 and random_success <= 0.2
    assert rows[-1]["feature_error"] < 0.05  # feature counts matched within 5 %


def test_the_learned_reward_is_about_the_demonstrated_referents():
    """The demonstrations fetch the red ball (colour 0, shape 0) home (place 3): those
    pick and place features get the largest weights of their kind."""
    env = hri.make("grid/fetch-v0", object_layout="random")
    learner = GridMaxEntIRLLearner()
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(0)
    )
    run_scenario(scenario("maxent_irl_grid"), 0, learner=learner)
    table = learner.reward_table()
    picks = {k: v for k, v in table.items() if k[0] == "pick"}
    places = {k: v for k, v in table.items() if k[0] == "place"}
    print("picks", picks, "best place", max(places, key=places.get))
    assert max(picks, key=picks.get) == ("pick", 0, 0)
    assert max(places, key=places.get) == ("place", 0, 0, 3)
    assert table[("step",)] <= 0.0


def test_put_and_four_rooms():
    assert (
        practice_success(run_scenario(scenario("maxent_irl_grid", "grid/put-v0"), 2).rows) >= 0.95
    )
    rows = run_scenario(scenario("maxent_irl_grid", layout="four_rooms"), 2).rows
    assert practice_success(rows) >= 0.95


def test_the_abstraction():
    ab = GridAbstraction([((1, 0), (0, 0)), (None, (1, 1))], [((0, 0), 3)], {((0, 0), 4)}, (2, 1))
    EAST, WEST, PICK, PLACE = 4, 3, 5, 6
    s0 = ab.index((0, 0), 0)
    assert ab.next_[s0, EAST] == s0  # seen blocked
    s1 = ab.index((1, 0), 0)
    assert ab.next_[s1, WEST] == s0 and ab.next_[s1, PICK] == ab.index((1, 0), 1)
    assert ab.keys_[s1][PICK] == ("pick", 0, 0) and ab.keys_[s0][PICK] == ("step",)
    held = ab.index((0, 0), 1)
    assert ab.next_[held, PLACE] == ab.done and ab.keys_[held][PLACE] == ("place", 0, 0, 3)
    assert ab.keys_[ab.index((1, 0), 1)][PLACE] == ("place", 0, 0, None)


def test_the_protocol_and_a_clear_error():
    check_learner(registry.load("hri.learners", "maxent_irl_grid"), "grid/fetch-v0", n_steps=30)
    cliff = hri.make("classic/cliff-walking-v0")
    with pytest.raises(ValueError, match="needs a grid observation"):
        GridMaxEntIRLLearner().setup(
            cliff.observation_space("robot"), cliff.action_space("robot"), np.random.default_rng(0)
        )
