"""The generalising combined learner (agents.skills): skills that run in layouts never seen,
bindings that follow the tutor's pointing, and a save file that restores the same robot."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.skills import SkillLearner
from agents.skills.library import segment_demo
from agents.skills.navigation import WallMap
from agents.skills.persist import LearnerFileError
from hri.curriculum import curriculum_from_dict, run_curriculum
from hri.make import scene_factory
from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import scenario_from_dict

DEMONSTRATOR = {"id": "demonstrator", "when": "demo"}
POINTER = {"id": "pointer", "when": "practice"}
CUE_SCALE = 1.0


def scenario(options, tutors, demos, practice, task="fetch"):
    return scenario_from_dict(
        {
            "name": "skills",
            "scene": {"id": f"grid/{task}-v0", "options": {"layout": "two_rooms", **options}},
            "tutors": tutors,
            "learner": {"id": "combined"},
            "budget": {"demo_episodes": demos, "practice_episodes": practice, "max_steps": 100},
        },
        "test",
    )


def set_up(sc, seed=0, **params):
    """A learner set up for ``sc``'s scene, with its own generator."""
    options = {**sc.scene.options, "n_tutors": len(sc.tutors)}
    scene = scene_factory(sc.scene.id)(**options)
    learner = SkillLearner(**params)
    learner.setup(
        scene.observation_space("robot"), scene.action_space("robot"), np.random.default_rng(seed)
    )
    return learner


def taught_fetch(target="blue cup", **params):
    """Three demonstrations of fetching ``target`` in one fixed layout."""
    sc = scenario({"target": target}, [DEMONSTRATOR], demos=3, practice=0)
    learner = set_up(sc, **params)
    run_scenario(sc, 0, learner=learner)
    return learner


def test_params_are_stored_unchanged_and_validated():
    learner = SkillLearner(feedback="reward_shaping", cue_weight=0.5)
    assert learner.params.feedback == "reward_shaping" and learner.params.cue_weight == 0.5
    with pytest.raises(ValueError, match="cue_weight"):
        SkillLearner(cue_weight=2.0)


def test_non_grid_observations_are_refused_with_the_keys_it_needs():
    from gymnasium import spaces

    with pytest.raises(ValueError, match="needs a grid observation"):
        SkillLearner().setup(
            spaces.Dict({"state": spaces.Discrete(3)}), spaces.Discrete(2), np.random.default_rng(0)
        )


def test_a_skill_learned_in_one_layout_succeeds_in_50_unseen_layouts():
    learner = taught_fetch(epsilon=0.0)
    assert sum(s.learned for s in learner.skills_) == 2  # reach an object + pick, carry + place
    unseen = scenario(
        {"target": "blue cup", "object_layout": "random", "random_start": True},
        [],
        demos=0,
        practice=50,
    )
    rows = run_scenario(unseen, 7, learner=learner).rows
    rate = np.mean([r["success"] for r in rows])
    print("success over 50 unseen layouts, no tutor:", rate)
    assert rate >= 0.9


def test_pointing_at_another_object_rebinds_the_skill():
    # the tutor now wants the red ball: the scene's target, where the pointer points; pooled
    # over three seeds (one seed's 30 episodes vary by 2x either way)
    red = {"target": "red ball", "object_layout": "random", "random_start": True}
    pointed, silent = [], []
    for seed in (3, 4, 5):
        learner = taught_fetch(cue_scale=CUE_SCALE)
        pointed += run_scenario(scenario(red, [POINTER], 0, 30), seed, learner=learner).rows
        silent += run_scenario(
            scenario(red, [], 0, 30), seed, learner=taught_fetch(cue_scale=CUE_SCALE)
        ).rows
    rate = {
        k: np.mean([r["success"] for r in rows])
        for k, rows in (("pointed", pointed), ("silent", silent))
    }
    steps = {
        k: np.mean([r["steps"] for r in rows])
        for k, rows in (("pointed", pointed), ("silent", silent))
    }
    print(f"red ball fetched: success {rate}; mean steps {steps}")
    assert rate["pointed"] >= 0.9
    # without the cue it first brings what it was shown, and finds the red ball only by trying
    # (measured: 23.9 steps pointed against 34.8 silent)
    assert steps["pointed"] <= 0.8 * steps["silent"]
    assert sum(r["rebinds"] for r in pointed) > 0


def test_save_then_load_gives_the_same_actions(tmp_path):
    learner = taught_fetch()
    path = tmp_path / "robot.json"
    learner.save(path)
    assert json.loads(path.read_text())["format"] == "hri.skill-learner"
    sc = scenario({"target": "blue cup", "object_layout": "random"}, [POINTER], 0, 8)
    restored = set_up(sc, seed=1).load(path)
    assert restored.values_.tables() == learner.values_.tables()
    assert restored.skills_ == learner.skills_
    learner.rng, restored.rng = np.random.default_rng(5), np.random.default_rng(5)
    a = run_scenario(sc, 2, learner=learner).rows
    b = run_scenario(sc, 2, learner=restored).rows
    assert [r["steps"] for r in a] == [r["steps"] for r in b]
    assert a == b


@pytest.mark.parametrize(
    "content, message",
    [
        (b"\x00\x01 not json", "not a learner file"),
        (json.dumps({"format": "something-else"}).encode(), "format is 'something-else'"),
        (json.dumps({"format": "hri.skill-learner", "version": 9}).encode(), "version 9"),
        (
            json.dumps({"format": "hri.skill-learner", "version": 1, "params": {}}).encode(),
            "key 'skills' must be a list",
        ),
    ],
)
def test_a_corrupt_or_foreign_file_gets_a_clear_error(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_bytes(content)
    sc = scenario({}, [], 0, 1)
    with pytest.raises(LearnerFileError, match=message) as err:
        set_up(sc).load(path)
    assert str(path) in str(err.value)


def test_a_malformed_table_entry_names_the_entry(tmp_path):
    learner = taught_fetch()
    path = tmp_path / "robot.json"
    learner.save(path)
    doc = json.loads(path.read_text())
    doc["q"][0] = ["state", "option"]
    path.write_text(json.dumps(doc))
    with pytest.raises(LearnerFileError, match=r"q\[0\] must be \[state, option, number\]"):
        set_up(scenario({}, [], 0, 1)).load(path)


@pytest.mark.parametrize(
    "damage",
    [
        lambda doc: doc.update(cue_agreement=["x", 1.0]),
        lambda doc: doc["walls"]["blocked"].append([-1, 0, 1]),
        # a dict loaded, then failed on use as unhashable; a string was taken as a task
        lambda doc: doc.update(task={"a": [1, 2]}),
        lambda doc: doc.update(task="zzz"),
    ],
)
def test_a_bad_entry_leaves_the_learner_as_it_was(tmp_path, damage):
    """A non-numeric cue_agreement was a bare ValueError after the skills and values had been
    replaced (half loaded); a negative wall index wrapped round to the other edge."""
    learner = taught_fetch()
    path = tmp_path / "robot.json"
    learner.save(path)
    doc = json.loads(path.read_text())
    damage(doc)
    path.write_text(json.dumps(doc))
    fresh = set_up(scenario({}, [], 0, 1))
    skills, values = list(fresh.skills_), fresh.values_.tables()
    with pytest.raises(LearnerFileError, match="a malformed entry"):
        fresh.load(path)
    assert fresh.skills_ == skills and fresh.values_.tables() == values


def test_wall_map_learns_a_wall_and_plans_around_it():
    walls = WallMap(5)
    assert walls.step_toward((1, 2), (3, 2)) == 4  # east, nothing known yet
    walls.observe((1, 2), 4, (1, 2))  # east was blocked
    assert walls.blocked[2, 1, 4] and walls.n_walls() == 1
    assert walls.distances((3, 2))[2, 1] == 4  # around the wall: 2 + 2 detour steps
    assert walls.step_toward((1, 2), (3, 2)) in (1, 2)


def test_hmm_boundaries_are_snapped_to_hand_events_and_missed_events_added():
    from agents.skills.library import DemoStep
    from agents.skills.symbols import Referent

    cup, home = ("object", 1, 0), ("place", 3)
    refs = [Referent(cup, "object", 0, (2, 0)), Referent(home, "place", 1, (4, 0))]
    held = [None, None, None, cup, cup, None]  # picked after step 2, placed after step 4
    cells = [(0, 0), (1, 0), (2, 0), (3, 0), (4, 0)]
    steps = [
        DemoStep(cells[t], (held[t], (), ()), refs, 5 if t == 2 else 6 if t == 4 else 4, 0.0,
                 (held[t + 1], (), ()), t == 4, refs, cells[min(t + 1, 4)])
        for t in range(5)
    ]  # fmt: skip
    labels = np.array([0, 0, 0, 0, 0, 1])  # an HMM that found only the last change, 1 step late
    segments, counts = segment_demo(steps, labels)
    assert counts == {"hmm": 1, "snapped": 1, "dropped": 0, "added": 1}
    assert [(s.referent, s.end_action, s.needs) for s in segments] == [
        (cup, 5, "empty"),
        (home, 6, "holding"),
    ]


def test_a_curriculum_carries_the_learner_from_stage_to_stage():
    data = {
        "name": "cur",
        "scene": {"id": "grid/fetch-v0", "options": {"layout": "two_rooms", "object_layout": "random"}},
        "tutors": [{"id": "human", "params": {"consistency": 0.8, "likelihood": 0.5}}],
        "learner": {"id": "combined"},
        "budget": {"demo_episodes": 2, "practice_episodes": 6, "max_steps": 100},
        "curriculum": [
            {"name": "fetch"},
            {"name": "put", "scene": {"id": "grid/put-v0"}, "budget": {"demo_episodes": 0}},
        ],
    }  # fmt: skip
    stages = curriculum_from_dict(data, "cur.toml")
    assert [s.name for s in stages] == ["fetch", "put"]
    results = run_curriculum(stages, 0)
    assert [len(r.rows) for r in results] == [8, 6]
    assert results[1].rows[0]["n_skills"] == 2  # the put stage starts with fetch's skills
    again = run_curriculum(stages, 0)
    assert [r.rows for r in again] == [r.rows for r in results]


def test_a_malformed_curriculum_names_the_stage_and_key():
    from hri.errors import ScenarioError

    base = {"name": "c", "scene": {"id": "grid/fetch-v0"}, "learner": {"id": "combined"}}
    with pytest.raises(ScenarioError, match=r"cur.toml: curriculum\[1\]: unknown key"):
        curriculum_from_dict({**base, "curriculum": [{}, {"epsiodes": 3}]}, "cur.toml")
    with pytest.raises(ScenarioError, match="non-empty array"):
        curriculum_from_dict({**base, "curriculum": []}, "cur.toml")


def test_values_back_off_to_what_the_option_is_about_then_to_any_task():
    from agents.skills.values import OptionValues

    cup, home, ball = ("object", 2, 2), ("place", 3), ("object", 0, 0)
    fetch, put = ((cup, home),), ((cup, ("place", 1)),)
    values = OptionValues(q_init=0.0, transfer=True)
    pick_cup = ("object:a5:empty", cup)
    values.update((None, (), (), fetch), pick_cup, target=1.0, alpha=0.5)
    assert values.value((None, (), (), fetch), pick_cup) == 0.5
    # a state never met, the same about the cup (nothing lies anywhere relevant): local value
    unseen = (None, (), ((ball, home),), fetch)
    assert values.value(unseen, pick_cup) == 0.5
    # another task reads the task-free level (transfer), and writing it leaves fetch's alone
    assert values.value((None, (), (), put), pick_cup) == 0.5
    values.update((None, (), (), put), pick_cup, target=-1.0, alpha=1.0)
    assert values.value((None, (), (), put), pick_cup) == -1.0
    assert values.value((None, (), (), fetch), pick_cup) == 0.5
    # without transfer a task never met starts from q_init
    closed = OptionValues(q_init=0.0)
    closed.update((None, (), (), fetch), pick_cup, target=1.0, alpha=0.5)
    assert closed.value((None, (), (), put), pick_cup) == 0.0


def test_cue_trust_grows_when_the_cued_referent_pays_off_and_sets_the_strength():
    from agents.skills.grounding import Grounding

    g = Grounding(8, cues=None, reliability=0.8, scale=1.0)
    assert g.trust() == pytest.approx(2 / 3) and g.strength() == pytest.approx(1 / 3)
    for _ in range(8):
        g.record(cued=2, referent=2, ret=1.0)  # pointed at what paid off
    assert g.trust() == pytest.approx(10 / 11) and g.strength() > 0.8
    for _ in range(20):
        g.record(cued=1, referent=2, ret=1.0)  # pointed elsewhere, the other paid off
    assert g.trust() < 0.5 and g.strength() == 0.0


def test_cues_rank_bindings_within_a_skill_never_the_skills():
    from agents.rl.cues import ReferentPosterior
    from agents.skills.grounding import Grounding
    from agents.skills.library import Skill
    from agents.skills.symbols import Referent
    from agents.skills.values import Option

    refs = [
        Referent(("object", 0, 0), "object", 0, (1, 1)),
        Referent(("object", 1, 1), "object", 1, (5, 1)),
    ]
    g = Grounding(2, ReferentPosterior(2, 0.05, 0.15, 0.9), reliability=0.8, scale=1.0)
    ray = np.array([[1.0, 3.5, 5.5, 0.0, -1.0]])  # from (3.5, 5.5) straight up: toward neither
    ray[0, 3:] = (np.array([1.5, 1.5]) - ray[0, 1:3]) / np.linalg.norm(
        np.array([1.5, 1.5]) - ray[0, 1:3]
    )
    for _ in range(3):
        g.perceive(refs, ray, None)
    assert g.belief()[0] > 0.99
    pick = Skill("object:a5:empty", "object", 5, "empty", learned=True)
    wait = Skill("act:a0", None, 0)
    options = [Option(pick, refs[0]), Option(pick, refs[1]), Option(wait, None)]
    bias = g.bias(options)
    assert bias[0] == 0.0 and bias[2] == 0.0  # the cued binding and the primitive: untouched
    assert bias[1] < -2.0  # the other binding of the same skill is pushed down
    g.reset()
    assert g.belief() == pytest.approx([0.5, 0.5])


def test_a_reminder_demonstration_brings_a_task_back():
    sort = scenario({"object_layout": "random"}, [DEMONSTRATOR], demos=1, practice=0, task="sort")
    learner = taught_fetch()
    fetch_task = learner.task_
    assert fetch_task == ((("object", 2, 2), ("place", 3)),)  # the blue cup at home
    run_scenario(sort, 1, learner=learner)
    assert learner.task_ != fetch_task and len(learner.task_) == 3  # every object in its bin
    reminder = scenario({"target": "blue cup", "object_layout": "random"}, [DEMONSTRATOR], 1, 0)
    run_scenario(reminder, 2, learner=learner)
    assert learner.task_ == fetch_task


def test_sloppy_demonstrations_of_sort_do_not_lead_to_undoing_finished_parts():
    """Slips, detours and hesitations (0.1 each per step) in the demonstrations of sorting three
    objects: the learner keeps what is already sorted. Without ``keep_goals`` these seeds fail
    15, 42 and 9 of 60 practice episodes (seed 2 never reaches the criterion), picking a sorted
    object up and dropping it again; with it 0, 0 and 2 (measured; the bound leaves room)."""
    import tomllib
    from pathlib import Path

    data = tomllib.loads(
        (Path(__file__).parents[2] / "scenarios" / "grid" / "sort_random.toml").read_text()
    )
    data["tutors"][0]["params"].update(
        demo_random_action_rate=0.1, demo_detour_rate=0.1, demo_hesitation_rate=0.1
    )
    data["budget"]["practice_episodes"] = 60
    sc = scenario_from_dict(data, "test")
    failures = 0
    for seed in (1, 2, 4):
        rows = run_scenario(sc, seed).rows
        assert episodes_to_criterion([r["success"] for r in rows]) is not None
        failures += sum(1 for r in rows if r["kind"] == "practice" and not r["success"])
    assert failures <= 6


def test_wall_map_keeps_only_the_distances_a_new_wall_leaves_unchanged():
    """Learned walls invalidate cached paths selectively; every answer equals a fresh search."""
    from agents.skills.navigation import MOVES, WallMap

    rng = np.random.default_rng(3)
    walls = WallMap(7)
    goals = [(int(rng.integers(7)), int(rng.integers(7))) for _ in range(6)]
    kept = 0
    for _ in range(60):
        for g in goals:
            walls.step_toward((3, 3), g)  # fills the cache
        x, y, a = int(rng.integers(7)), int(rng.integers(7)), int(rng.integers(1, 5))
        before = len(walls._dist)
        walls.observe((x, y), a, (x, y))
        kept += len(walls._dist) if len(walls._dist) == before else 0
        fresh = WallMap(7)
        fresh.restore(walls.blocked.copy())
        for g in goals:
            assert np.array_equal(walls.distances(g), fresh.distances(g)), (x, y, a, g)
    assert kept > 0  # some walls left every cached goal as it was
    assert set(MOVES) == {1, 2, 3, 4}


def test_cues_are_judged_without_demonstrations_and_a_noisy_pointer_stops_misleading():
    """With no demonstration there is no learned skill, and the cues were judged only when a
    skill bound by them paid off: never. The robot kept its prior trust in a pointer whose
    rays are 0.5 rad off (read as 0.08), followed them, and did worse than with no tutor
    at all (final success 0.40 and 0.40 on these seeds; silence: 1.00). A bare pick or
    place that pays off now judges the cues against what it acted on: 1.00 and 1.00
    (reaching the criterion at 54 and 43 episodes)."""
    from hri.runner import run_scenario
    from hri.scenario import scenario_from_dict

    sc = scenario_from_dict(
        {
            "name": "noisy_pointer",
            "scene": {
                "id": "grid/fetch-v0",
                "options": {
                    "layout": "two_rooms",
                    "object_layout": "random",
                    "random_start": True,
                    "target": "blue cup",
                    "point_noise": 0.5,
                },
            },
            "tutors": [{"id": "pointer"}],
            "learner": {
                "id": "combined",
                "params": {"feedback_lag": 3, "credit": "uniform", "epsilon_decay": 0.97},
            },
            "budget": {"demo_episodes": 0, "practice_episodes": 60, "max_steps": 100},
        },
        "test",
    )
    finals = []
    for seed in (0, 1):
        success = [r["success"] for r in run_scenario(sc, seed).rows]
        finals.append(float(np.mean(success[-20:])))
    assert min(finals) >= 0.9, finals
