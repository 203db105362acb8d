"""The robot's skills as via-point plans computed from the world's current state.

Skill ids (the discrete robot actions, in order): ``wait``; ``reach:<object>``
(the hand goes above the object, fingers open); ``grasp`` (down, close, lift
to carrying height); ``over:<bin>`` (carry above the bin); ``release`` (lower
into the bin, open, rise). A skill acts where the hand is: a grasp away from
any object closes on nothing, a release over the table drops what is held.
"""

from __future__ import annotations

import numpy as np

from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.motion import CLOSED, PHASES, Waypoint
from hri.scenes.tabletop.world import TabletopWorld

__all__ = ["CARRY_Z", "PREGRASP_DZ", "RELEASE_Z", "SkillSet", "grasp_height"]

REACH, GRASP, TRANSPORT, RELEASE, RETREAT = range(len(PHASES))
PREGRASP_DZ = 0.10  # hand above the object's centre before a grasp (m)
CARRY_Z = 0.22  # hand height while carrying (m)
RELEASE_Z = 0.13  # hand height when letting go above a bin (m)
MIN_GRASP_Z = 0.016  # keep the fingertips off the table (m)


def grasp_height(center_z: float) -> float:
    """Hand height (m) that grasps an object whose centre is at ``center_z``."""
    return max(float(center_z), MIN_GRASP_Z)


class SkillSet:
    """The discrete skills of a scene with ``n_objects`` objects and ``n_bins`` bins."""

    def __init__(self, object_names: list[str], bin_names: list[str]) -> None:
        self.n_objects, self.n_bins = len(object_names), len(bin_names)
        self.names = (
            ["wait"]
            + [f"reach:{n}" for n in object_names]
            + ["grasp"]
            + [f"over:{n}" for n in bin_names]
            + ["release"]
        )
        self.WAIT = 0
        self.GRASP = 1 + self.n_objects
        self.RELEASE = len(self.names) - 1

    def __len__(self) -> int:
        return len(self.names)

    def reach(self, k: int) -> int:
        return 1 + k

    def over(self, j: int) -> int:
        return self.GRASP + 1 + j

    def decode(self, action: int) -> tuple[str, int]:
        """``("wait"|"reach"|"grasp"|"over"|"release", argument or -1)``."""
        if action == self.WAIT:
            return "wait", -1
        if action < self.GRASP:
            return "reach", action - 1
        if action == self.GRASP:
            return "grasp", -1
        if action < self.RELEASE:
            return "over", action - self.GRASP - 1
        return "release", -1

    def plan(self, world: TabletopWorld, action: int) -> list[Waypoint]:
        """The via-points of ``action`` from the current state (empty for wait)."""
        kind, arg = self.decode(action)
        ee = world.arm.ee_pose()[0]
        holding = world.arm.held is not None
        if kind == "wait":
            return []
        if kind == "reach":
            obj = world.object_positions()[arg]
            above = np.array([obj[0], obj[1], obj[2] + PREGRASP_DZ])
            return [Waypoint(above, None if holding else GRIPPER_OPEN, REACH)]
        if kind == "grasp":
            objs = world.object_positions()
            near = np.linalg.norm(objs[:, :2] - ee[:2], axis=1) if len(objs) else np.array([])
            z = (
                grasp_height(objs[int(np.argmin(near))][2])
                if near.size and near.min() < 0.05
                else MIN_GRASP_Z
            )
            down = np.array([ee[0], ee[1], z])
            return [
                Waypoint(down, None if holding else GRIPPER_OPEN, REACH, 0.35),
                Waypoint(down, CLOSED, GRASP, 0.25),
                Waypoint(np.array([ee[0], ee[1], CARRY_Z]), None, TRANSPORT, 0.4),
            ]
        if kind == "over":
            xy = world.bin_xy[arg]
            return [Waypoint(np.array([xy[0], xy[1], CARRY_Z]), None, TRANSPORT)]
        low = np.array([ee[0], ee[1], RELEASE_Z])
        return [
            Waypoint(low, None, TRANSPORT, 0.3),
            Waypoint(low, GRIPPER_OPEN, RELEASE, 0.3),
            Waypoint(np.array([ee[0], ee[1], CARRY_Z]), None, RETREAT, 0.4),
        ]
