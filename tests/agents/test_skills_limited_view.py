"""The combined learner when it sees only objects near it (the grid's ``view_radius``)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from agents.skills.navigation import WallMap
from agents.skills.search import ViewSearch
from agents.skills.symbols import Referent
from hri.runner import episodes_to_criterion, run_scenario
from hri.scenario import scenario_from_dict

SCENARIOS = Path(__file__).parents[2] / "scenarios"


def with_view(radius: float | None, practice: int):
    data = tomllib.loads((SCENARIOS / "default.toml").read_text())
    if radius is not None:
        data["scene"]["options"]["view_radius"] = radius
    data["budget"]["practice_episodes"] = practice
    return scenario_from_dict(data, "test")


@pytest.mark.parametrize("radius", [3.0, 2.0])
def test_the_target_out_of_view_is_searched_for(radius):
    """Before the search option, with every skill bound to a referent in view, a robot whose
    target was out of view cycled wait / pick / place in its start cell: at radius 3, 0 of
    10 seeds reached the criterion, final success 0.60 (0.53 after 200 episodes). Measured
    with the search (3 seeds, 40 practice episodes): final success 0.95-1.00 at radius 3 and
    2, criterion after 20-36 episodes."""
    finals, etcs = [], []
    for seed in (0, 1):
        rows = run_scenario(with_view(radius, 40), seed).rows
        success = [r["success"] for r in rows]
        finals.append(np.mean(success[-20:]))
        etcs.append(episodes_to_criterion(success))
    assert min(finals) >= 0.85, finals
    assert all(e is not None and e <= 40 for e in etcs), etcs


def test_the_search_walks_to_the_nearest_cell_not_yet_in_view():
    walls, search = WallMap(6), ViewSearch()
    cup = Referent(("object", 1, 1), "object", 0, (2, 0))  # seen 2 cells away
    hidden = Referent(("object", "unseen", 1), "object", 1, None)
    search.see((0, 0), [cup, hidden])
    assert search.radius == 2.0  # the farthest an object was seen: a lower bound of the view
    assert (2, 0) in search.seen and (1, 1) in search.seen and (2, 2) not in search.seen
    goal = search.goal((0, 0), walls)
    assert goal not in search.seen and abs(goal[0]) + abs(goal[1]) == 3  # breadth-first
    a = search.step((0, 0), walls)
    assert a is not None and walls.step_toward((0, 0), goal) == a
    search.seen.update((x, y) for x in range(6) for y in range(6))
    search.start_episode()
    assert not search.seen  # objects are placed anew: every episode looks afresh
    search.see((0, 0), [cup, hidden])
    everything = {(x, y) for x in range(6) for y in range(6)}
    search.seen.update(everything)
    # every cell seen, an object still out of sight: it was left behind, so the sweep begins
    # again from what is in view now (it was no longer offered: the robot waited and placed
    # on a bin until the step limit, sort at view radius 3: 0 of 5 seeds)
    goal = search.goal((0, 0), walls)
    assert search.sweeps == 1 and goal is not None and abs(goal[0]) + abs(goal[1]) == 3
    assert search.seen & everything == {c for c in everything if c[0] ** 2 + c[1] ** 2 <= 4}
    far = Referent(("object", 1, 1), "object", 0, (5, 5))
    search.see((0, 0), [far, hidden])  # a view that covers the whole floor
    search.seen.update(everything)
    search._goal = None
    assert search.step((0, 0), walls) is None  # nothing left to look at


def test_an_object_left_behind_is_found_again_when_sorting_with_a_limited_view():
    """Sort at view radius 3 on two_rooms (the shipped sort_random with view_radius 3): once
    every cell had been seen, the search was no longer offered, and a robot that had passed
    the third object on its way to the first two waited and placed in turn on a bin until
    the step limit: 0 of 5 seeds reached the criterion (final success 0.26). With the
    sweep begun again: 5 of 5, final 0.93 (60 practice episodes)."""
    data = tomllib.loads((SCENARIOS / "grid" / "sort_random.toml").read_text())
    data["scene"]["options"]["view_radius"] = 3
    data["budget"]["practice_episodes"] = 40
    sc = scenario_from_dict(data, "test")
    finals = [np.mean([r["success"] for r in run_scenario(sc, seed).rows][-20:]) for seed in (2, 3)]
    assert min(finals) >= 0.8, finals
