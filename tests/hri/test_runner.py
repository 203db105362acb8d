"""The run loop: one seed determines a run; protocol masks channels; shipped scenarios validate and run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hri import registry
from hri.learner_api import Learner
from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import load_scenario, scenario_from_dict
from hri.session import TutorSession

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(
    p for p in (ROOT / "scenarios").rglob("*.toml") if not {"studies", "curricula"} & set(p.parts)
)


def tiny(**over):
    data = {
        "name": "tiny",
        "scene": {"id": "grid/fetch-v0", "options": {"layout": "open"}},
        "tutors": [{"id": "human", "params": {"consistency": 0.8, "likelihood": 0.5}}],
        "learner": {"id": "combined"},
        "budget": {"demo_episodes": 2, "practice_episodes": 4, "max_steps": 40},
    }
    data.update(over)
    return scenario_from_dict(data, "tiny")


def test_same_seed_same_rows_different_seed_different_rows():
    sc = tiny()
    a, b, c = run_scenario(sc, 3).rows, run_scenario(sc, 3).rows, run_scenario(sc, 4).rows
    assert a == b
    assert a != c


def test_demo_episodes_come_first_and_practice_has_no_demonstrations():
    rows = run_scenario(tiny(), 0).rows
    assert [r["kind"] for r in rows] == ["demo"] * 2 + ["practice"] * 4
    assert all(r["demos"] > 0 and r["feedback_pos"] + r["feedback_neg"] == 0 for r in rows[:2])
    assert all(r["demos"] == 0 for r in rows[2:])
    assert all(
        r["success"] == 1 for r in rows[:2]
    )  # the human's demonstrations reach the goal here


def test_tutor_schedule_by_phase_and_episode():
    sc = tiny(
        tutors=[
            {"id": "demonstrator", "when": "demo"},
            {"id": "feedback", "when": "practice", "until_episode": 4},
            {"id": "pointer", "when": "practice", "from_episode": 4},
        ],
        budget={"demo_episodes": 2, "practice_episodes": 4, "max_steps": 30},
    )
    rows = run_scenario(sc, 0).rows
    fb = [r["feedback_pos"] + r["feedback_neg"] for r in rows]
    assert fb[:2] == [0, 0] and all(f > 0 for f in fb[2:4]) and fb[4:] == [0, 0]
    assert [r["pointing"] > 0 for r in rows] == [False] * 4 + [True] * 2


def test_segmentation_is_scored_against_ground_truth():
    sc = tiny(
        tutors=[{"id": "demonstrator"}],
        budget={"demo_episodes": 4, "practice_episodes": 1, "max_steps": 60},
    )
    res = run_scenario(sc, 0)
    assert res.summary["seg_f1"] >= 0.9
    assert 0.5 <= res.summary["seg_ari"] <= 1.0


def test_episodes_to_criterion():
    assert episodes_to_criterion([0] * 5 + [1] * 20) == 24  # window 4..23 holds 19 of 20
    assert episodes_to_criterion([0] * 5 + [1] * 20, rate=1.0) == 25
    assert episodes_to_criterion([1] * 19 + [0] + [1] * 19) == 20  # 19/20 = 0.95 counts
    assert episodes_to_criterion([1, 0] * 30) is None
    assert episodes_to_criterion([1] * 10) is None


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(ROOT)) for p in SHIPPED])
def test_every_shipped_scenario_validates_and_runs_a_tiny_budget(path):
    sc = load_scenario(path)
    small = sc.budget.model_copy(
        update={
            "demo_episodes": min(sc.budget.demo_episodes, 1),
            "practice_episodes": min(sc.budget.practice_episodes, 2),
            "max_steps": 30,
        }
    )
    rows = run_scenario(sc.model_copy(update={"budget": small}), sc.seeds.values()[0]).rows
    assert len(rows) == small.demo_episodes + small.practice_episodes
    assert all(0 < r["steps"] <= 30 for r in rows)


@pytest.mark.parametrize("tutor", registry.names("hri.tutors"))
def test_every_builtin_tutor_runs_through_the_run_loop(tutor):
    sc = tiny(
        tutors=[{"id": tutor}], budget={"demo_episodes": 1, "practice_episodes": 2, "max_steps": 30}
    )
    rows = run_scenario(sc, 0).rows
    effort = sum(
        r["demos"] + r["pointing"] + r["gaze"] + r["feedback_pos"] + r["feedback_neg"] for r in rows
    )
    assert (effort == 0) == (tutor == "silent")


def test_tutor_body_noise_reaches_the_scene():
    sc = tiny(
        tutors=[
            {"id": "human", "params": {"point_noise": 0.0, "gaze_noise": 0.0}},
            {"id": "pointer"},
        ]
    )
    # the run loop's scene comes from the session, so this is the scene `hri run` steps
    options = TutorSession.from_scenario(sc).scene.options
    assert options.point_noise == [0.0, 0.05] and options.gaze_noise == [0.0, 0.15]
    assert options.n_tutors == 2


class _Drift(Learner):
    """Pushes the hand forward with the gripper open: a Box(4) velocity command."""

    description = "constant velocity command"

    def act(self, observation):
        return np.array([0.5, 0.0, 0.0, -1.0], np.float32)


def test_a_box_action_reaches_the_tabletop_velocity_mode_through_the_run_loop():
    registry.register("hri.learners", "test_drift", _Drift)
    try:
        sc = scenario_from_dict(
            {
                "name": "drift",
                "scene": {"id": "tabletop/pick-place-v0", "options": {"action_mode": "velocity"}},
                "learner": {"id": "test_drift"},
                "budget": {"practice_episodes": 1, "max_steps": 3},
            },
            "drift",
        )
        rows = run_scenario(sc, 0).rows
    finally:
        registry.unregister("hri.learners", "test_drift")
    assert rows[0]["steps"] == 3
