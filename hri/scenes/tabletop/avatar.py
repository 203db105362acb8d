"""The tutor's body: a torso, a head that turns where it looks, an arm that points.

The avatar is built from visual-only primitives (no collision shapes, so it never
touches the robot) that are posed kinematically each step:

* the **head** (a sphere with a visor) faces the tutor's current heading;
* the **arm** has a 2-DoF shoulder and a 2-DoF elbow: the upper arm aims at the
  referent the tutor chose, the forearm along the ray the robot perceives (the
  motor noise lives in the elbow and wrist), and the hand sits at the ray's
  origin -- so the pointing ray the scene reports starts at the hand and runs
  along the forearm;
* two chains of thin cylinders show the rays the robot *perceives* from this
  tutor (point: yellow, gaze: cyan, after any cue delay), ending where they
  meet the table top, so they are visible in TinyRenderer images, where
  ``addUserDebugLine`` is not drawn.

Lengths in m, world frame (see :mod:`hri.scenes.tabletop.layout`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hri.scenes.tabletop.layout import FLOOR_Z

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

__all__ = ["ARM_LENGTH", "TutorAvatar"]

UPPER_ARM = 0.28
FOREARM = 0.27
ARM_LENGTH = UPPER_ARM + FOREARM
SHOULDER_HEIGHT = 0.55
HEAD_HEIGHT = 0.8
RAY_LENGTH = 1.5  # m, or less: a ray drawn down ends at the table top
RAY_RADIUS = 0.008
RAY_SEGMENT = 0.1  # a ray is drawn as a chain of short cylinders, cut where it meets the table
HIDDEN = np.array([0.0, 0.0, FLOOR_Z - 5.0])  # where an inactive ray is parked
SKIN = (0.95, 0.78, 0.65, 1.0)
SHIRT = (0.25, 0.45, 0.7, 1.0)
POINT_RGBA = (1.0, 0.85, 0.0, 1.0)
GAZE_RGBA = (0.0, 0.85, 0.9, 1.0)


def _quat_from_to(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) rotating unit vector ``a`` onto unit vector ``b``."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    c = float(np.dot(a, b))
    if c < -1 + 1e-9:  # opposite: half-turn about any perpendicular axis
        axis = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
        axis /= np.linalg.norm(axis)
        return np.array([*axis, 0.0])
    axis = np.cross(a, b)
    q = np.array([*axis, 1.0 + c])
    return q / np.linalg.norm(q)


class TutorAvatar:
    """One tutor's body standing at ``spot`` (x, y), facing ``-x`` (the robot)."""

    def __init__(self, client: BulletClient, spot: tuple[float, float]) -> None:
        self.p = p = client
        x, y = spot
        self.facing = np.array([-1.0, 0.0, 0.0])
        right = np.cross(self.facing, [0.0, 0.0, 1.0])  # the tutor's right-hand side
        self.shoulder = np.array([x, y, SHOULDER_HEIGHT]) + 0.2 * right
        self.head = np.array([x, y, HEAD_HEIGHT])
        self.rest_hand = self.shoulder + np.array([0.0, 0.0, -ARM_LENGTH])
        torso_h = (SHOULDER_HEIGHT - FLOOR_Z + 0.05) / 2
        legs = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.1, 0.18, torso_h], rgbaColor=SHIRT)
        p.createMultiBody(0, -1, legs, [x, y, SHOULDER_HEIGHT + 0.05 - torso_h])
        head_vis = p.createVisualShapeArray(
            [p.GEOM_SPHERE, p.GEOM_BOX],
            radii=[0.11, 0.0],
            halfExtents=[[0, 0, 0], [0.02, 0.07, 0.025]],
            visualFramePositions=[[0, 0, 0], [0.1, 0, 0.02]],
            rgbaColors=[SKIN, (0.1, 0.1, 0.1, 1.0)],
        )
        self.head_id = p.createMultiBody(0, -1, head_vis, self.head.tolist())
        self.upper_id = self._capsule(UPPER_ARM, 0.035, SHIRT)
        self.fore_id = self._capsule(FOREARM, 0.03, SKIN)
        hand_vis = p.createVisualShape(p.GEOM_SPHERE, radius=0.04, rgbaColor=SKIN)
        self.hand_id = p.createMultiBody(0, -1, hand_vis, self.rest_hand.tolist())
        n_seg = int(np.ceil(RAY_LENGTH / RAY_SEGMENT))
        self.point_ray = [
            self._capsule(RAY_SEGMENT, RAY_RADIUS, POINT_RGBA, p.GEOM_CYLINDER)
            for _ in range(n_seg)
        ]
        self.gaze_ray = [
            self._capsule(RAY_SEGMENT, RAY_RADIUS, GAZE_RGBA, p.GEOM_CYLINDER) for _ in range(n_seg)
        ]
        self._shown: dict[str, tuple | None] = {}  # the ray rows drawn now, by kind
        self._n_shown: dict[str, int] = {}
        self.elbow = self.shoulder + 0.5 * (self.rest_hand - self.shoulder)
        self.hand = self.rest_hand.copy()
        self.heading = self.facing.copy()
        self.pose_arm(None, None)
        self.pose_head(self.facing)
        self.show_rays(None, None)

    def _capsule(self, length: float, radius: float, rgba, kind: int | None = None) -> int:
        p = self.p
        kind = p.GEOM_CAPSULE if kind is None else kind
        vis = p.createVisualShape(kind, radius=radius, length=length, rgbaColor=rgba)
        return p.createMultiBody(0, -1, vis, HIDDEN.tolist())

    def _place_segment(self, body: int, a: np.ndarray, b: np.ndarray) -> None:
        """Centre a z-axis primitive between ``a`` and ``b``, aligned with ``b - a``."""
        q = _quat_from_to(np.array([0.0, 0.0, 1.0]), b - a)
        self.p.resetBasePositionAndOrientation(body, ((a + b) / 2).tolist(), q.tolist())

    # -- posing -----------------------------------------------------------------
    def aim_hand(self, target: np.ndarray | None) -> np.ndarray:
        """Where the hand goes to point at ``target``: along the shoulder-target line.

        ``None``: the arm hangs at rest. Returns the hand position ``(3,)``.
        """
        if target is None:
            return self.rest_hand.copy()
        u = np.asarray(target, float) - self.shoulder
        return self.shoulder + ARM_LENGTH * u / np.linalg.norm(u)

    def pose_arm(self, hand: np.ndarray | None, direction: np.ndarray | None) -> None:
        """Pose the arm with the hand at ``hand`` and the forearm along ``direction``.

        ``None``: the rest pose (arm hanging down).
        """
        if hand is None or direction is None:
            hand = self.rest_hand
            direction = np.array([0.0, 0.0, -1.0])
        d = np.asarray(direction, float) / np.linalg.norm(direction)
        self.hand = np.asarray(hand, float).copy()
        self.elbow = self.hand - FOREARM * d
        self._place_segment(self.upper_id, self.shoulder, self.elbow)
        self._place_segment(self.fore_id, self.elbow, self.hand)
        self.p.resetBasePositionAndOrientation(self.hand_id, self.hand.tolist(), [0, 0, 0, 1])

    def pose_head(self, heading: np.ndarray) -> None:
        """Turn the head (visor along local +x) to face unit vector ``heading``."""
        h = np.asarray(heading, float)
        self.heading = h / np.linalg.norm(h)
        yaw = np.arctan2(self.heading[1], self.heading[0])
        pitch = -np.arcsin(np.clip(self.heading[2], -1.0, 1.0))
        q = self.p.getQuaternionFromEuler([0.0, float(pitch), float(yaw)])
        self.p.resetBasePositionAndOrientation(self.head_id, self.head.tolist(), q)

    def show_rays(self, point: np.ndarray | None, gaze: np.ndarray | None) -> None:
        """Draw the perceived rays: rows ``[active, origin (3), direction (3)]`` or ``None``."""
        for kind, segments, row in (
            ("point", self.point_ray, point),
            ("gaze", self.gaze_ray, gaze),
        ):
            key = None if row is None or row[0] < 0.5 else tuple(np.asarray(row, float).tolist())
            if key == self._shown.get(kind, "unset"):
                continue  # nothing changed: leave the bodies where they are
            was = self._n_shown.get(kind, len(segments))
            n_shown = 0
            if key is not None:
                origin, d = np.asarray(row[1:4], float), np.asarray(row[4:7], float)
                length = RAY_LENGTH
                if d[2] < -1e-6 and origin[2] > 0:  # end where the ray meets the table top
                    length = min(RAY_LENGTH, -origin[2] / d[2])
                n_shown = int(np.ceil(length / RAY_SEGMENT))
                q = _quat_from_to(np.array([0.0, 0.0, 1.0]), d).tolist()
                for i in range(n_shown):
                    centre = origin + (i + 0.5) * RAY_SEGMENT * d
                    self.p.resetBasePositionAndOrientation(segments[i], centre.tolist(), q)
            for body in segments[n_shown:was]:
                self.p.resetBasePositionAndOrientation(body, HIDDEN.tolist(), [0, 0, 0, 1])
            self._shown[kind], self._n_shown[kind] = key, n_shown

    def joint_angles(self) -> dict[str, float]:
        """Shoulder yaw/pitch, elbow flexion and head yaw/pitch (rad) of the current pose."""
        up = self.elbow - self.shoulder
        fore = self.hand - self.elbow
        cos_e = np.dot(up, fore) / (np.linalg.norm(up) * np.linalg.norm(fore))
        return {
            "shoulder_yaw": float(np.arctan2(up[1], up[0])),
            "shoulder_pitch": float(np.arctan2(up[2], np.hypot(up[0], up[1]))),
            "elbow": float(np.arccos(np.clip(cos_e, -1.0, 1.0))),
            "head_yaw": float(np.arctan2(self.heading[1], self.heading[0])),
            "head_pitch": float(np.arcsin(np.clip(self.heading[2], -1.0, 1.0))),
        }
