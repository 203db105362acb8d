"""The grid scene's ground truth for privileged tutors: the subgoal to work on now, the
optimal moves toward it and the task phase (:class:`GridOracle`, a part of
:class:`~hri.scenes.grid.scene.GridScene`).

The oracle is a pure function of the state (the robot's cell, what it holds, the objects'
cells, the subgoals done, what lies on top), so it is remembered per state, and the
shortest-path distances per destination cell.
"""

from __future__ import annotations

import numpy as np

from hri.scenes.base import Oracle
from hri.scenes.grid.layout import bfs_distances
from hri.scenes.grid.moves import MOVES, PICK, PLACE, WAIT

__all__ = ["ORACLE_CACHE_SIZE", "GridOracle"]

#: oracles remembered per scene (a few hundred states per task in practice); cleared when full
ORACLE_CACHE_SIZE = 4096


class GridOracle:
    """The oracle of :class:`~hri.scenes.grid.scene.GridScene` (which holds the state)."""

    def _current_subgoal(self) -> int:
        """Index of the subgoal the robot should work on now (-1: all done)."""
        if self.task.ordered:  # the first not done (a list search: the common case, fast)
            done = self.done_mask.tolist()
            return done.index(False) if False in done else -1
        todo = np.flatnonzero(~self.done_mask)
        if todo.size == 0:
            return -1
        # sort: a subgoal whose destination holds an object still to move waits (putting its
        # object there would bury that one), unless every subgoal waits on another
        free = [j for j in todo if not self._destination_blocked(int(j), todo)]
        if self.held >= 0:  # finish the one in hand if it is still to do and its bin is clear
            for j in todo:
                if self.task.subgoals[j][0] == self.held:
                    if j in free:
                        return int(j)
                    todo = todo[todo != j]  # put it down beside first: clear its bin
                    break
        todo = np.array([j for j in todo if j in free]) if set(free) & set(todo) else todo
        rx, ry = int(self.robot[0]), int(self.robot[1])
        dists = [self._dist_to(tuple(self.obj_pos[self.task.subgoals[j][0]]))[ry, rx] for j in todo]
        return int(todo[int(np.argmin(dists))])

    def _destination_blocked(self, j: int, todo: np.ndarray) -> bool:
        dest = self.place_cells[self.task.subgoals[j][1]]
        return any(
            k != j
            and self.task.subgoals[k][0] != self.held
            and tuple(self.obj_pos[self.task.subgoals[k][0]]) == dest
            for k in todo
        )

    def _dist_to(self, cell: tuple[int, int]) -> np.ndarray:
        cell = (int(cell[0]), int(cell[1]))
        d = self._dist_cache.get(cell)
        if d is None:
            d = self._dist_cache[cell] = bfs_distances(self.walkable, cell)
        return d

    def _moves_to_drop(self) -> np.ndarray:
        """Moves to a neighbouring cell where the object in hand can be put down."""
        optimal = np.zeros(self.n_robot_actions, dtype=bool)
        x, y = int(self.robot[0]), int(self.robot[1])
        for a, (dx, dy) in MOVES.items():
            if self.walkable[y + dy, x + dx] and self._can_drop((x + dx, y + dy)):
                optimal[a] = True
        return optimal

    def _moves_toward(self, cell: tuple[int, int]) -> np.ndarray:
        optimal = np.zeros(self.n_robot_actions, dtype=bool)
        # the same ints as the arrays, read from lists: numpy's scalar indexing costs more
        key = (int(cell[0]), int(cell[1]))
        dist = self._dist_rows.get(key)
        if dist is None:
            dist = self._dist_rows[key] = self._dist_to(key).tolist()
        walk = self._walk_rows
        x, y = self.robot.tolist()
        here = dist[y][x]
        for a, (dx, dy) in MOVES.items():
            d = dist[y + dy][x + dx]
            if walk[y + dy][x + dx] and 0 <= d < here:
                optimal[a] = True
        return optimal

    def _goal_array(self) -> np.ndarray:
        """``(max_subgoals, 2)`` the task as (what, where) referent pairs, ``-1``-padded (read-only)."""
        goal = np.full((self.max_subgoals, 2), -1, dtype=np.int64)
        n_obj = self.options.n_objects
        for j, (what, where) in enumerate(self.task.subgoals):
            goal[j] = (what, n_obj + where)
        goal.flags.writeable = False
        return goal

    def _oracle(self) -> Oracle:
        """The ground truth of the current state, remembered by state (the oracle is a pure
        function of the robot's cell, what it holds, the objects' cells and the subgoals done).

        Oracles are shared between steps with the same state, so their arrays are read-only.
        """
        key = (
            self.robot.tobytes(),
            self.held,
            self.obj_pos.tobytes(),
            self.done_mask.tobytes(),
            self._stack_key,
        )
        oracle = self._oracle_cache.get(key)
        if oracle is None:
            if len(self._oracle_cache) >= ORACLE_CACHE_SIZE:
                self._oracle_cache.clear()
            oracle = self._oracle_cache[key] = self._compute_oracle()
            oracle.optimal.flags.writeable = False
        return oracle

    def _compute_oracle(self) -> Oracle:
        goal = self._goal
        n_obj = self.options.n_objects
        j = self._current_subgoal()
        optimal = np.zeros(self.n_robot_actions, dtype=bool)
        if j < 0:
            optimal[WAIT] = True
            return Oracle(optimal, -1, 2 * len(self.task.subgoals), "done", goal)
        what, where = self.task.subgoals[j]
        rcell = (int(self.robot[0]), int(self.robot[1]))
        k = sum(
            self.done_mask.tolist()
        )  # phases count placements done, whatever their order (sort)
        if self.held == what:
            target, phase, name = (
                n_obj + where,
                2 * k + 1,
                f"carry:{self.object_names[what]}->{self.place_names[where]}",
            )
            dest = self.place_cells[where]
            if rcell == dest:
                optimal[PLACE] = True
            else:
                optimal = self._moves_toward(dest)
        else:
            target, phase, name = what, 2 * k, f"reach:{self.object_names[what]}"
            target_cell = tuple(self.obj_pos[what])
            if self.held >= 0:  # holding the wrong object: put it down first, not onto the target
                if self._can_drop(rcell) and rcell != target_cell:
                    optimal[PLACE] = True
                elif rcell == target_cell:
                    optimal = self._moves_to_drop()
                else:
                    optimal = self._moves_toward(target_cell)
            elif rcell == target_cell:
                optimal[PICK] = True  # the target, or what lies on it (then put that elsewhere)
            else:
                optimal = self._moves_toward(tuple(self.obj_pos[what]))
        if not optimal.any():  # unreachable target (cannot happen on shipped layouts)
            optimal[WAIT] = True
        return Oracle(optimal, target, phase, name, goal)
