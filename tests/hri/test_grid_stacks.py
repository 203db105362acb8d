"""Objects that share a cell (in a bin or a named place): a pick takes the one on top, and the
shortest-path oracle gets an object out from under another instead of looping."""

from __future__ import annotations

import numpy as np

from hri.make import scene_factory
from hri.scenes.grid.scene import PICK, PLACE
from hri.tutor_api import no_cue


def sort_scene():
    scene = scene_factory("grid/sort-v0")(layout="two_rooms", max_cycles=200)
    scene.reset(seed=0)
    return scene


def step(scene, action):
    return scene.step({"robot": action, "tutor_0": no_cue()})


def put_in_bin(scene, obj, cell):
    """Carry ``obj`` to ``cell`` and put it down there, through the scene's own actions."""
    scene.robot[:] = scene.obj_pos[obj]
    step(scene, PICK)
    assert scene.held == obj
    scene.robot[:] = cell
    scene.obj_pos[obj] = cell
    step(scene, PLACE)
    assert scene.held == -1


def test_a_pick_takes_the_object_put_down_last():
    scene = sort_scene()
    red_bin = scene.place_cells[0]
    put_in_bin(scene, 0, red_bin)  # the red object, sorted
    put_in_bin(scene, 1, red_bin)  # the green one, on top of it (wrong bin)
    scene.robot[:] = red_bin
    step(scene, PICK)
    assert scene.held == 1  # before: always object 0 (the first by index), sorted or not


def test_the_oracle_takes_a_wrong_object_out_of_a_bin_in_a_few_steps():
    """The green object lies on the sorted red one; the oracle, asked for the green one, picks
    it up (it is on top) and carries it to its bin; asked for an object *under* another, it
    picks the top one, puts it down beside and comes back. Before, both looped forever."""
    for under, top in ((0, 1), (1, 0)):
        scene = sort_scene()
        bin_cell = scene.place_cells[0]
        put_in_bin(scene, under, bin_cell)
        put_in_bin(scene, top, bin_cell)
        obs, *_ = step(scene, 0)
        for _ in range(150):
            mask = np.asarray(obs["tutor_0"]["optimal_actions"]).astype(bool)
            obs, _, terms, truncs, _ = step(scene, int(np.flatnonzero(mask)[0]))
            if terms["robot"]:
                break
        assert terms["robot"], f"under={under}: the oracle did not finish in 150 steps"
