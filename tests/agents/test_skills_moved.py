"""A trained learner moved to another floor (``run_scenario(..., learner=)``): its wall map is
of the old floor, and it must neither crash nor stay stuck behind walls that are not there."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import numpy as np

import hri.runner as runner
from hri.runner import run_scenario
from hri.scenario import scenario_from_dict

DEFAULT = Path(__file__).parents[2] / "scenarios" / "default.toml"


def trained_on(layout: str, monkeypatch):
    data = tomllib.loads(DEFAULT.read_text())
    data["scene"]["options"]["layout"] = layout
    made = {}
    original = runner.make_learner

    def keep(*args, **kwargs):
        made["learner"] = original(*args, **kwargs)
        return made["learner"]

    monkeypatch.setattr(runner, "make_learner", keep)
    run_scenario(scenario_from_dict(data, "test"), 0)
    monkeypatch.setattr(runner, "make_learner", original)
    return made["learner"], data


def practise_on(learner, data, **options):
    moved = copy.deepcopy(data)
    moved["scene"]["options"].update(options)
    moved["budget"].update(demo_episodes=0, practice_episodes=20)
    rows = run_scenario(scenario_from_dict(moved, "test"), 1, learner=learner).rows
    return float(np.mean([r["success"] for r in rows]))


def test_moved_to_a_generated_floor_it_forgets_the_old_walls(monkeypatch):
    """Measured: success 0.70 on floor 3 before the map was forgotten on a contradiction, 1.00 after."""
    learner, data = trained_on("two_rooms", monkeypatch)
    assert practise_on(learner, data, layout="generated", floor_seed=3) >= 0.9


def test_moved_to_a_larger_floor_it_grows_its_map(monkeypatch):
    """open (9 x 9) to two_rooms (13 x 7): before, an IndexError in the wall map."""
    learner, data = trained_on("open", monkeypatch)
    assert practise_on(learner, data, layout="two_rooms") >= 0.8
