"""Velocity mode: the robot commands its hand's velocity and its gripper.

Action ``Box(-1, 1, (4,))``: ``[vx, vy, vz]`` times ``max_speed`` (m/s) and a
gripper command (``> 0`` close, ``<= 0`` open). One action lasts
``velocity_steps`` physics steps; the hand's Cartesian target moves along the
velocity (clipped to the workspace) and IK turns it into joint targets at the
control rate. The fingers grasp when a close command ends with an object
between them and let go when an open command starts.
"""

from __future__ import annotations

import numpy as np

from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.motion import CLOSED, CONTROL_EVERY, TRACK_ITERATIONS
from hri.scenes.tabletop.skills import CARRY_Z, PREGRASP_DZ, SkillSet
from hri.scenes.tabletop.world import SIM_HZ, TabletopWorld

__all__ = ["WORKSPACE", "VelocityController", "recognise_skill"]

#: the box the hand's target is kept in: (low (3,), high (3,)) m
WORKSPACE = (np.array([0.2, -0.45, 0.015]), np.array([0.8, 0.45, 0.45]))


class VelocityController:
    """Integrates velocity commands into a Cartesian target for the hand."""

    def __init__(self, max_speed: float, steps: int) -> None:
        self.max_speed, self.steps = max_speed, steps
        self.target = np.zeros(3)

    def reset(self, world: TabletopWorld) -> None:
        self.target = world.arm.ee_pose()[0].copy()

    def apply(self, world: TabletopWorld, cmd: np.ndarray) -> None:
        arm = world.arm
        close = bool(cmd[3] > 0)
        if not close and arm.held is not None:
            arm.release()
        start = self.target.copy()
        dt = self.steps / SIM_HZ
        goal = np.clip(start + np.asarray(cmd[:3], float) * self.max_speed * dt, *WORKSPACE)
        grip: float | None = CLOSED if close else GRIPPER_OPEN
        for k in range(0, self.steps, CONTROL_EVERY):
            s = min(1.0, (k + CONTROL_EVERY) / self.steps)
            arm.command(arm.ik(start + s * (goal - start), iterations=TRACK_ITERATIONS), grip)
            grip = None
            world.step(min(CONTROL_EVERY, self.steps - k))
        self.target = goal
        if close:
            arm.try_grasp(world.objects)


def recognise_skill(world: TabletopWorld, skills: SkillSet, cmd: np.ndarray) -> int:
    """The discrete skill a velocity command most looks like (for the tutors' eyes).

    Closing the open gripper is a grasp, opening it on a held object a
    release, a near-zero velocity a wait; otherwise the reach (empty hand) or
    move-over-bin (holding) whose goal the velocity points at most directly.
    """
    arm = world.arm
    holding = arm.held is not None
    if cmd[3] > 0 and not holding and arm.gripper_target > 0.5 * GRIPPER_OPEN:
        return skills.GRASP
    if cmd[3] <= 0 and holding:
        return skills.RELEASE
    v = np.asarray(cmd[:3], float)
    if np.linalg.norm(v) < 0.05:
        return skills.WAIT
    ee = arm.ee_pose()[0]
    if holding:
        goals = np.column_stack([world.bin_xy, np.full(len(world.bin_xy), CARRY_Z)])
        actions = [skills.over(j) for j in range(len(goals))]
    else:
        goals = world.object_positions() + [0.0, 0.0, PREGRASP_DZ]
        actions = [skills.reach(k) for k in range(len(goals))]
    d = goals - ee
    cos = d @ v / np.maximum(np.linalg.norm(d, axis=1) * np.linalg.norm(v), 1e-9)
    return actions[int(np.argmax(cos))]
