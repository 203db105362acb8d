"""Grid scenes: ``grid/fetch-v0``, ``grid/put-v0``, ``grid/sort-v0``, ``grid/sequence-v0``.

A 2-D grid world with walls and rooms, objects (colour, shape), three colour
bins, two named places (``home``, where the tutor stands, and ``table``), one
robot and 1..4 tutors, each with a body (a cell the robot cannot enter), a
head that turns where it looks, and a hand that points.

Agents
    ``robot``, ``tutor_0`` .. ``tutor_{n-1}`` (``n_tutors``, default 1).

Spaces
    ============  =========================================================
    robot action  ``Discrete(7)``: wait, north, south, west, east, pick, place
    tutor action  ``Dict(point=Discrete(K+1), gaze=Discrete(K+1),
                  feedback=Discrete(3), demo=Discrete(8))`` -- see
                  :mod:`hri.scenes.channels`; K referents are the
                  objects, then the bins, then the named places
    robot obs     ``position`` (2,) int cell; ``holding`` (0 nothing, i+1
                  object i); ``objects`` (n_objects, 5) ``[x, y, visible,
                  colour, shape]`` (-1 where not visible); ``places`` (5, 3)
                  ``[x, y, id]``; ``point``/``gaze`` (n_tutors, 5) ``[active,
                  ox, oy, dx, dy]`` rays in cell units (origin and unit
                  direction); ``feedback`` (n_tutors,) in {-1, 0, +1};
                  ``demonstrated`` (1: the tutor drove this step);
                  ``last_action`` (0 none, a+1)
    tutor obs     privileged: ``target`` (current subgoal's referent + 1),
                  ``optimal_actions`` (7,), ``last_action``,
                  ``last_action_optimal`` (0 none, 1 yes, 2 no), ``phase``,
                  ``goal`` (6, 2) (what, where) referent pairs, positions
    ============  =========================================================

Rewards
    The task reward, shared by all agents. ``reward="dense"`` (default): +1 per
    subgoal completed, -0.01 per step; ``"sparse"``: 1 when the task is done.

Phases
    ``infos[agent]["phase"]`` is the ground-truth task phase of the returned
    state: with k placements done, ``2k`` reach the next object, ``2k+1`` carry it, ``2n`` done.

Version history
    v0: initial release. Changed in place by issue 11 (the id was kept):
    objects are placed where no tutor of the layout can stand, so ``n_tutors`` no
    longer moves a fixed layout: every tutor count now gets the placement 4 tutors
    had (unchanged: 4 tutors, and ``two_rooms`` with 1 or 3; e.g. ``open`` with 1
    tutor moves the blue cup from cell (5, 6) to (4, 6); ``object_layout="random"``
    draws from the same cells, so its placements changed too); tutor and robot actions
    are checked (``ActionError``) instead of cast. Changed in place again (issue 9's
    follow-up): a pick in a cell holding several objects takes the one put down there last
    (it lies on top; before, always the lowest index, so an object dropped onto a sorted one
    could never be taken back out), and the oracle (``optimal_actions``, ``target``) clears
    a bin before filling it and puts a wrong object down beside its target instead of on
    it (before, both cases looped forever). Rows of runs where objects shared a cell
    changed. New: ``layout="generated"`` with ``floor_seed`` (:mod:`hri.scenes.grid.floors`).
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import parallel_to_aec

from hri.scenes.grid.scene import ACTIONS, GridOptions, GridScene
from hri.scenes.spec import SceneFactory

__all__ = ["ACTIONS", "GridOptions", "GridScene", "env", "parallel_env", "raw_env"]


def parallel_env(**options: Any) -> GridScene:
    """The grid scene, Parallel API (task chosen by ``task=``, default fetch)."""
    return GridScene(**options)


def raw_env(**options: Any):
    """The grid scene as a bare AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env  # parallel_to_aec already applies the order-enforcing wrapper

fetch_v0 = SceneFactory(
    GridScene, {"task": "fetch"}, "Fetch an object and bring it home to the tutor."
)
put_v0 = SceneFactory(GridScene, {"task": "put"}, "Put an object into a given bin.")
sort_v0 = SceneFactory(
    GridScene, {"task": "sort", "n_objects": 3}, "Sort every object into the bin of its colour."
)
sequence_v0 = SceneFactory(
    GridScene, {"task": "sequence", "sequence_length": 2}, "An ordered sequence of placements."
)
