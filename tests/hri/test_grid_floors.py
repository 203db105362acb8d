"""Generated floor plans (``layout="generated"``): valid, deterministic, varied, and a working scene."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from hri.make import scene_factory
from hri.scenes.grid.floors import MIN_OBJECT_CELLS, _reachable, generate_floor
from hri.scenes.grid.layout import LAYOUTS
from hri.tutor_api import no_cue


@pytest.mark.parametrize("seed", range(0, 200, 7))
def test_every_cell_place_and_start_is_reachable_with_the_tutors_in_the_way(seed):
    floor = generate_floor(seed)
    walls = floor.walls()
    open_cells = ~walls
    for x, y in floor.tutors:
        open_cells[y, x] = False
    seen = _reachable(open_cells, floor.robot)
    assert (seen == open_cells).all()
    special = [floor.robot, *floor.bins, *(c for _, c in floor.locations)]
    assert len(set(special) | set(floor.tutors)) == len(special) + len(floor.tutors) == 10
    assert all(seen[y, x] for x, y in special)
    assert int(open_cells.sum()) - len(special) >= MIN_OBJECT_CELLS
    assert walls[0].all() and walls[-1].all() and walls[:, 0].all() and walls[:, -1].all()


def test_the_same_seed_gives_the_same_floor_and_seeds_give_many_floors():
    assert generate_floor(5) == generate_floor(5)
    floors = {generate_floor(s).rows for s in range(100)}
    assert len(floors) >= 90  # distinct wall plans (places and tutors vary beyond that)
    hand_drawn = {lay.rows for lay in LAYOUTS.values()}
    assert not floors & hand_drawn
    sizes = {(len(r[0]), len(r)) for r in floors}
    assert len(sizes) >= 8
    inner = [sum(c == "#" for row in r[1:-1] for c in row[1:-1]) for r in floors]
    assert min(inner) > 0  # every floor has an inner wall


def test_a_generated_floor_is_a_valid_pettingzoo_scene_and_the_oracle_solves_it():
    make = scene_factory("grid/sort-v0")
    parallel_api_test(make(layout="generated", floor_seed=3, object_layout="random"), num_cycles=50)
    scene = make(layout="generated", floor_seed=11, object_layout="random", max_cycles=300)
    for episode in range(3):
        obs, _ = scene.reset(seed=episode)
        for _ in range(300):
            mask = np.asarray(obs["tutor_0"]["optimal_actions"]).astype(bool)
            action = int(np.flatnonzero(mask)[0]) if mask.any() else 0
            obs, _, terms, truncs, _ = scene.step({"robot": action, "tutor_0": no_cue()})
            if terms["robot"] or truncs["robot"]:
                break
        assert terms["robot"], f"the shortest-path oracle did not finish episode {episode}"
