"""The grid robot's actions: their names, indices and the moves' displacements."""

from __future__ import annotations

__all__ = ["ACTIONS", "EAST", "MOVES", "NORTH", "PICK", "PLACE", "SOUTH", "WAIT", "WEST"]

#: robot actions; 0 must be the no-op (a robot that gives no action waits)
ACTIONS = ("wait", "north", "south", "west", "east", "pick", "place")
WAIT, NORTH, SOUTH, WEST, EAST, PICK, PLACE = range(7)
#: move action -> (dx, dy), y growing downward
MOVES = {NORTH: (0, -1), SOUTH: (0, 1), WEST: (-1, 0), EAST: (1, 0)}
