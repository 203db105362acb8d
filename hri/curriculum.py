"""Curricula: the stages of a scenario, run one after another by the same learner.

A scenario file with a ``[[curriculum]]`` array is a curriculum. Each stage names
itself and overrides the scene options and the budget of the base scenario; the
learner (and everything it has learned) carries from stage to stage::

    [scene]
    id = "grid/fetch-v0"
    options = { layout = "two_rooms", object_layout = "random" }
    ...
    [[curriculum]]
    name = "fetch"
    budget = { demo_episodes = 3, practice_episodes = 40 }
    [[curriculum]]
    name = "put"
    scene = { id = "grid/put-v0", options = { target = "blue cup" } }
    budget = { demo_episodes = 1, practice_episodes = 60 }

Stage ``k`` of seed ``s`` runs with the scene seed ``s + STAGE_SEED_STRIDE * k``, so
stages see fresh layouts, and the whole curriculum is a pure function of the seed. Rows
carry ``seed = s``, ``stage`` and ``stage_seed``. ``hri run`` runs a curriculum file and
writes each stage's results to ``OUT/STAGE/``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hri.errors import ScenarioError
from hri.runner import RunResult, make_learner, run_scenario
from hri.scenario import Scenario, read_params_files, read_toml, scenario_from_dict
from hri.session import TutorSession

__all__ = [
    "STAGE_SEED_STRIDE",
    "Stage",
    "curriculum_from_dict",
    "load_curriculum",
    "run_curriculum",
]

STAGE_SEED_STRIDE = 1_000_003
_STAGE_KEYS = {"name", "scene", "budget"}


@dataclass(frozen=True)
class Stage:
    name: str
    scenario: Scenario


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        out[key] = (
            _merge(out[key], value)
            if isinstance(value, dict) and isinstance(out.get(key), dict)
            else value
        )
    return out


def curriculum_from_dict(data: dict[str, Any], source: str = "<dict>") -> list[Stage]:
    """The validated stages of a parsed scenario with a ``curriculum`` array."""
    data = dict(data)
    stages = data.pop("curriculum", None)
    if not isinstance(stages, list) or not stages:
        raise ScenarioError(f"{source}: key 'curriculum' must be a non-empty array of stage tables")
    out = []
    for k, stage in enumerate(stages):
        where = f"{source}: curriculum[{k}]"
        if not isinstance(stage, dict):
            raise ScenarioError(f"{where} must be a table, got {type(stage).__name__}")
        unknown = set(stage) - _STAGE_KEYS
        if unknown:
            raise ScenarioError(
                f"{where}: unknown key(s) {sorted(unknown)}; allowed {sorted(_STAGE_KEYS)}"
            )
        name = stage.get("name", f"stage{k}")
        if str(name) in {st.name for st in out}:  # stages share the run directory by name
            raise ScenarioError(f"{where}.name: {name!r} is used by an earlier stage already")
        merged = _merge(data, {key: stage[key] for key in ("scene", "budget") if key in stage})
        merged["name"] = f"{data.get('name', 'curriculum')}-{name}"
        out.append(Stage(str(name), scenario_from_dict(merged, where)))
    return out


def load_curriculum(path: str | Path) -> list[Stage]:
    """The stages of a curriculum scenario file."""
    data = read_toml(path)
    read_params_files(data, Path(path))
    return curriculum_from_dict(data, str(path))


def run_curriculum(stages: list[Stage], seed: int) -> list[RunResult]:
    """Run every stage in order with one learner; one :class:`RunResult` per stage.

    The learner is set up as ``run_scenario`` sets up the first stage's own (the same seed
    stream), so a one-stage curriculum is that stage's ``hri run``."""
    session = TutorSession.from_scenario(stages[0].scenario)
    learner = make_learner(stages[0].scenario, session.scene, session.seed(seed))
    session.close()
    results = []
    for k, stage in enumerate(stages):
        probe = TutorSession.from_scenario(stage.scenario)
        space = probe.scene.observation_space("robot")
        probe.close()
        if space != learner.observation_space:
            raise ScenarioError(
                f"curriculum stage {stage.name!r}: the robot's observation space differs from the "
                "first stage's (keep the layout, n_objects and n_tutors the same across stages)"
            )
        stage_seed = seed + STAGE_SEED_STRIDE * k
        t0 = time.perf_counter()
        res = run_scenario(
            stage.scenario, stage_seed, run_id=f"{stage.scenario.name}-s{seed}", learner=learner
        )
        res.seconds = time.perf_counter() - t0  # this stage's own time, for hri run's summary
        for (
            row
        ) in res.rows:  # rows name the curriculum's seed; the stage's own scene seed beside it
            row.update(seed=seed, stage=stage.name, stage_seed=stage_seed)
        results.append(res)
    return results
