"""The first-round combined learner (`combined_cells`, keyed on cells): each part works and each can be switched off."""

from __future__ import annotations

import numpy as np
import pytest

from agents.combined import CombinedLearner
from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import scenario_from_dict

TASK = {"id": "grid/fetch-v0", "options": {"layout": "open", "target": "blue cup"}}


def scenario(learner_params, tutors, demos=3, practice=60):
    return scenario_from_dict(
        {
            "name": "c",
            "scene": TASK,
            "tutors": tutors,
            "learner": {"id": "combined_cells", "params": {"epsilon": 0.1, **learner_params}},
            "budget": {"demo_episodes": demos, "practice_episodes": practice, "max_steps": 100},
        },
        "test",
    )


def etc(rows):
    e = episodes_to_criterion([r["success"] for r in rows])
    return len(rows) + 1 if e is None else e


def test_params_are_stored_unchanged_and_validated():
    learner = CombinedLearner(feedback="tamer", demo_replays=3)
    assert learner.params.feedback == "tamer" and learner.params.demo_replays == 3
    assert learner.params.imitation is True and learner.params.use_cues is True
    with pytest.raises(ValueError, match="demo_replays"):
        CombinedLearner(demo_replays=-1)


def test_imitation_prior_makes_the_first_practice_episodes_succeed():
    demo = [{"id": "demonstrator", "when": "demo"}]
    with_im = run_scenario(
        scenario({"feedback": "none", "use_cues": False}, demo, practice=10), 0
    ).rows
    without = run_scenario(
        scenario(
            {"feedback": "none", "use_cues": False, "imitation": False, "segmentation": False},
            demo,
            practice=10,
        ),
        0,
    ).rows
    practice_with = [r["success"] for r in with_im if r["kind"] == "practice"]
    practice_without = [r["success"] for r in without if r["kind"] == "practice"]
    print("imitation on:", practice_with, "off:", practice_without)
    assert np.mean(practice_with) >= 0.8
    assert np.mean(practice_without) <= 0.3


def test_segmentation_finds_the_skills_and_its_subgoals():
    rows = run_scenario(
        scenario({}, [{"id": "demonstrator", "when": "demo"}], demos=4, practice=1), 0
    ).rows
    assert rows[-1]["n_skills"] == 3  # reach the cup, carry it home, done
    assert rows[-1]["seg_f1"] >= 0.9
    off = run_scenario(
        scenario(
            {"segmentation": False}, [{"id": "demonstrator", "when": "demo"}], demos=2, practice=1
        ),
        0,
    ).rows
    assert off[-1]["n_skills"] == 0 and "seg_f1" not in off[-1]


def test_every_channel_together_beats_feedback_alone_with_a_human_model():
    human = [
        {
            "id": "human",
            "params": {"consistency": 0.8, "likelihood": 0.5, "delay_min": 1, "delay_max": 3},
        }
    ]
    timing = {"feedback_lag": 3, "credit": "uniform", "credit_spread": 1}
    full = [etc(run_scenario(scenario(timing, human), s).rows) for s in range(3)]
    no_imitation = [
        etc(
            run_scenario(
                scenario({**timing, "imitation": False, "segmentation": False}, human, demos=0), s
            ).rows
        )
        for s in range(3)
    ]
    print("episodes to criterion, combined:", full, "without imitation:", no_imitation)
    assert np.median(full) <= 30
    assert np.median(full) < np.median(no_imitation)


def test_same_seed_same_result():
    sc = scenario({}, [{"id": "human"}], demos=2, practice=5)
    assert run_scenario(sc, 5).rows == run_scenario(sc, 5).rows
