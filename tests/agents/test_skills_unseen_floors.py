"""The combined learner on floor plans it was never developed on (``layout = "generated"``)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import scenario_from_dict

SCENARIOS = Path(__file__).parents[2] / "scenarios"


def on_floor(path: str, floor: int, practice: int):
    data = tomllib.loads((SCENARIOS / path).read_text())
    data["scene"]["options"].update(layout="generated", floor_seed=floor)
    data["budget"].update(practice_episodes=practice, stop_at_criterion=True)
    return scenario_from_dict(data, "test")


@pytest.mark.parametrize(
    ("path", "practice", "bound"),
    [("default.toml", 40, 25), ("grid/put_random.toml", 40, 30), ("grid/sort_random.toml", 60, 45)],
)
def test_fetch_put_and_sort_are_learned_on_generated_floors(path, practice, bound):
    """Floors 20-22 (never looked at while developing); 2 seeds each. Measured: every run at or
    near the 20-episode floor: fetch 20 x 5 and 39, put and sort 20 x 6 (the benchmark benchmarks/unseen_floors.py has the full study)."""
    scores = []
    for floor in (20, 21, 22):
        for seed in (0, 1):
            rows = run_scenario(on_floor(path, floor, practice), seed).rows
            etc = episodes_to_criterion([r["success"] for r in rows])
            scores.append(len(rows) + 1 if etc is None else etc)
    scores.sort()
    print(path, scores)
    assert scores[len(scores) // 2] <= bound, scores  # the median run
    assert sum(s > 3 + practice for s in scores) <= 1, scores  # at most one never reaches it
