"""The Franka Panda: loading, inverse kinematics, joint and gripper commands, grasping.

The end effector is link 11 (``panda_grasptarget``), the point between the
fingertips. Grasping is top-down (the hand's z axis points at the table). When
the fingers close on an object that lies between them, the arm holds it with a
fixed constraint as well as by friction: friction grasps of small primitives are
not reliable at Bullet's default 240 Hz, and a learner should fail a grasp
because it reached the wrong place, not because of contact chatter.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from hri.scenes.tabletop._quiet_pybullet import pybullet as pb
from hri.scenes.tabletop.errors import ModelFileError

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

__all__ = ["ARM_JOINTS", "EE_LINK", "FINGER_JOINTS", "GRIPPER_OPEN", "HOME", "PandaArm"]

PANDA_URDF = os.path.join("franka_panda", "panda.urdf")
ARM_JOINTS = tuple(range(7))
FINGER_JOINTS = (9, 10)
EE_LINK = 11
#: joint angles (rad) of the rest pose: end effector above the table near (0.43, 0, 0.44)
HOME = (0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.785)
GRIPPER_OPEN = 0.08  # finger opening (m), both fingers together
ARM_FORCE = 200.0  # N m per joint motor
FINGER_FORCE = 40.0  # N per finger
_ARM_FORCES = [ARM_FORCE] * 7
_FINGER_FORCES = [FINGER_FORCE] * 2
#: a grasp holds an object whose centre is this close to the grasp target (m)
GRASP_RADIUS = 0.035


class PandaArm:
    """A Panda in one pybullet client. Angles in rad, lengths in m."""

    def __init__(self, client: BulletClient, model_root: str, base=(0.0, 0.0, 0.0)) -> None:
        path = os.path.join(model_root, PANDA_URDF)
        if not os.path.isfile(path):
            raise ModelFileError(
                f"Panda model not found: {path!r} does not exist; set the scene option "
                f"model_root to a folder holding {PANDA_URDF!r} (default: pybullet_data's)"
            )
        self.p = client
        try:
            self.id = client.loadURDF(
                path, base, useFixedBase=True, flags=client.URDF_ENABLE_CACHED_GRAPHICS_SHAPES
            )
        except Exception as exc:  # pybullet raises a bare error: say which file
            raise ModelFileError(
                f"pybullet could not load the Panda model {path!r}: {exc}"
            ) from exc
        info = [client.getJointInfo(self.id, j) for j in ARM_JOINTS]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.held: int | None = None
        self._constraint: int | None = None
        self.q_target = np.array(HOME)
        self.gripper_target = GRIPPER_OPEN
        self._fingers_set = False
        self.down = np.array(client.getQuaternionFromEuler([np.pi, 0.0, 0.0]))

    # -- state ---------------------------------------------------------------
    def reset(self) -> None:
        """Home pose, fingers open, nothing held, motors holding the pose."""
        self.release()
        for j, q in zip(ARM_JOINTS, HOME, strict=True):
            self.p.resetJointState(self.id, j, q)
        for j in FINGER_JOINTS:
            self.p.resetJointState(self.id, j, GRIPPER_OPEN / 2)
        self.command(np.array(HOME), GRIPPER_OPEN)

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """End-effector position ``(3,)`` m and orientation quaternion ``(4,)`` (x, y, z, w)."""
        s = self.p.getLinkState(self.id, EE_LINK, computeForwardKinematics=True)
        return np.array(s[4]), np.array(s[5])

    def joint_positions(self) -> np.ndarray:
        """``(7,)`` arm joint angles (rad)."""
        return np.array([s[0] for s in self.p.getJointStates(self.id, ARM_JOINTS)])

    def gripper_width(self) -> float:
        """Finger opening (m): 0 closed, 0.08 open."""
        return float(sum(s[0] for s in self.p.getJointStates(self.id, FINGER_JOINTS)))

    # -- commands ------------------------------------------------------------
    def ik(
        self, position: np.ndarray, orientation: np.ndarray | None = None, iterations: int = 100
    ) -> np.ndarray:
        """``(7,)`` joint angles putting the end effector at ``position`` (m), pointing down.

        pybullet's damped least squares from the current joint state, with the
        rest pose as null-space target so solutions stay near :data:`HOME`.
        ``iterations``: solver iterations (fewer suffice when tracking a target
        that moves a few mm per call).
        """
        orn = self.down if orientation is None else orientation
        ranges = list(self.upper - self.lower) + [0.04, 0.04]
        q = self.p.calculateInverseKinematics(
            self.id,
            EE_LINK,
            list(map(float, position)),
            list(map(float, orn)),
            lowerLimits=list(self.lower) + [0.0, 0.0],
            upperLimits=list(self.upper) + [0.04, 0.04],
            jointRanges=ranges,
            restPoses=list(HOME) + [0.04, 0.04],
            maxNumIterations=iterations,
            residualThreshold=1e-5,
        )
        return np.clip(np.array(q[:7]), self.lower, self.upper)

    def command(self, q: np.ndarray, gripper: float | None = None) -> None:
        """Position-control targets: arm joints ``q (7,)`` rad and finger opening (m)."""
        self.q_target = np.asarray(q, float)
        cid = self.p._client  # direct calls: this runs at the control rate
        pb.setJointMotorControlArray(
            self.id,
            ARM_JOINTS,
            pb.POSITION_CONTROL,
            targetPositions=self.q_target.tolist(),
            forces=_ARM_FORCES,
            physicsClientId=cid,
        )
        if gripper is not None:
            g = float(min(max(gripper, 0.0), GRIPPER_OPEN))
            if g != self.gripper_target or not self._fingers_set:
                self.gripper_target = g
                self._fingers_set = True
                pb.setJointMotorControlArray(
                    self.id,
                    FINGER_JOINTS,
                    pb.POSITION_CONTROL,
                    targetPositions=[g / 2, g / 2],
                    forces=_FINGER_FORCES,
                    physicsClientId=cid,
                )

    # -- grasping ------------------------------------------------------------
    def try_grasp(self, candidates: list[int]) -> int | None:
        """Hold the candidate body nearest the grasp target if it lies between the fingers."""
        if self.held is not None:
            return self.held
        ee, orn = self.ee_pose()
        best, best_d = None, GRASP_RADIUS
        for body in candidates:
            pos = np.array(self.p.getBasePositionAndOrientation(body)[0])
            d = float(np.linalg.norm(pos - ee))
            if d < best_d:
                best, best_d = body, d
        if best is None:
            return None
        pos, b_orn = self.p.getBasePositionAndOrientation(best)
        inv_pos, inv_orn = self.p.invertTransform(ee.tolist(), orn.tolist())
        rel_pos, rel_orn = self.p.multiplyTransforms(inv_pos, inv_orn, pos, b_orn)
        self._constraint = self.p.createConstraint(
            self.id, EE_LINK, best, -1, self.p.JOINT_FIXED, [0, 0, 0], rel_pos, [0, 0, 0], rel_orn
        )
        self.p.changeConstraint(self._constraint, maxForce=200.0)
        self.held = best
        return best

    def release(self) -> None:
        """Let go of the held body (if any)."""
        if self._constraint is not None:
            self.p.removeConstraint(self._constraint)
        self._constraint = None
        self.held = None
