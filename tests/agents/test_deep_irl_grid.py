"""Deep MaxEnt IRL on the grid (agents.irl.deep_grid): a reward network of factored
attributes learns the demonstrated pick and place and reproduces the fetch in new layouts."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import hri
from agents.irl.deep_grid import DeepGridMaxEntIRLLearner, key_inputs
from hri import registry
from hri.runner import run_scenario
from hri.scenario import Scenario
from hri.testing import check_learner


@pytest.fixture(autouse=True)
def restore_torch_threads():
    before = torch.get_num_threads()
    yield
    torch.set_num_threads(before)


def scenario(learner: str) -> Scenario:
    return Scenario.model_validate(
        {
            "name": "deep-irl",
            "scene": {"id": "grid/fetch-v0", "options": {"object_layout": "random"}},
            "tutors": [{"id": "demonstrator"}],
            "learner": {"id": learner},
            "budget": {"demo_episodes": 3, "practice_episodes": 20},
        }
    )


def test_key_inputs_are_factored():
    pick = key_inputs(("pick", 0, 2))
    assert pick.shape == (18,) and pick[:3].tolist() == [0, 1, 0]
    assert pick[3 + 0] == 1 and pick[7 + 2] == 1 and pick[11:].sum() == 0
    floor = key_inputs(("place", 1, 1, None))
    assert floor[:3].tolist() == [0, 0, 1] and floor[-1] == 1
    assert key_inputs(("step",))[:3].tolist() == [1, 0, 0]


@pytest.mark.parametrize("seed", [0, 1])
def test_it_reproduces_the_fetch_in_unseen_layouts(seed):
    env = hri.make("grid/fetch-v0", object_layout="random")
    learner = DeepGridMaxEntIRLLearner()
    learner.setup(
        env.observation_space("robot"), env.action_space("robot"), np.random.default_rng(seed)
    )
    rows = run_scenario(scenario("deep_maxent_irl_grid"), seed, learner=learner).rows
    success = np.mean([r["success"] for r in rows if r["kind"] == "practice"])
    table = learner.reward_table()
    picks = {k: v for k, v in table.items() if k[0] == "pick"}
    places = {k: v for k, v in table.items() if k[0] == "place"}
    print(
        f"seed {seed}: success {success:.2f}, feature error {rows[-1]['feature_error']:.4f}, picks {picks}"
    )
    assert (
        success >= 0.95
    )  # the random learner: 0.05 and 0.00 on these seeds (test_maxent_irl_grid)
    assert rows[-1]["feature_error"] < 0.05
    assert max(picks, key=picks.get) == ("pick", 0, 0)
    assert max(places, key=places.get) == ("place", 0, 0, 3)


def test_the_protocol():
    check_learner(
        registry.load("hri.learners", "deep_maxent_irl_grid"), "grid/fetch-v0", n_steps=30
    )
