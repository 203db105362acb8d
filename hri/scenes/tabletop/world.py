"""The physical world of one tabletop scene: its own pybullet client and bodies.

Every scene owns a :class:`~pybullet_utils.bullet_client.BulletClient` in
DIRECT mode, so several scenes in one process never share simulation state.
:meth:`TabletopWorld.build` resets the simulation and rebuilds everything from a
layout drawn from the scene's Generator, so a reset with a seed always starts
from the same physical state (Bullet keeps contact caches across a bare
``resetBasePositionAndOrientation``; rebuilding does not).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pybullet_data  # a data folder: importing it does not import pybullet

from hri.lazy import lazy_module
from hri.scenes.tabletop._quiet_pybullet import import_quietly
from hri.scenes.tabletop._quiet_pybullet import pybullet as pb
from hri.scenes.tabletop.arm import PandaArm
from hri.scenes.tabletop.errors import PhysicsError
from hri.scenes.tabletop.layout import (
    BINS,
    FLOOR_Z,
    OBJECTS,
    TABLE_CENTRE,
    TABLE_HALF,
    TABLE_THICKNESS,
    BinSpec,
    ObjectSpec,
)

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

__all__ = ["DEFAULT_MODEL_ROOT", "SIM_HZ", "TabletopWorld"]

# imports pybullet (quietly) at first use, so that listing scenes never does
bullet_client = lazy_module("pybullet_utils.bullet_client", before=import_quietly)

DEFAULT_MODEL_ROOT = pybullet_data.getDataPath()
SIM_HZ = 240  # physics steps per simulated second


def connect() -> BulletClient:
    """A new DIRECT-mode client, or :class:`PhysicsError` saying why not."""
    from hri.scenes.tabletop._quiet_pybullet import quiet_fds

    try:
        with quiet_fds():  # pybullet prints "argv[0]=" from C when a client connects
            client = bullet_client.BulletClient(connection_mode=pb.DIRECT)
    except Exception as exc:
        raise PhysicsError(f"pybullet could not start a DIRECT physics server: {exc}") from exc
    if not client.isConnected():
        raise PhysicsError("pybullet could not start a DIRECT physics server")
    return client


class TabletopWorld:
    """Floor, table, Panda, objects and bins in one client. Lengths in m.

    ``on_tick`` callbacks run after every physics step (the demonstration
    recorder uses one).
    """

    def __init__(self, model_root: str = DEFAULT_MODEL_ROOT) -> None:
        self.model_root = model_root
        self.p = connect()
        self.on_tick: list[Callable[[], None]] = []
        self.n_steps = 0
        self.objects: list[int] = []
        self.bins: list[int] = []
        self.object_specs: list[ObjectSpec] = []
        self.bin_specs: list[BinSpec] = []
        self.bin_xy = np.zeros((0, 2))

    # -- building --------------------------------------------------------------
    def build(self, object_xy: np.ndarray, object_yaw: np.ndarray, bin_xy: np.ndarray) -> None:
        """Reset the simulation and build the scene.

        ``object_xy``: ``(n_objects, 2)`` centres; ``object_yaw``: ``(n_objects,)``
        rad; ``bin_xy``: ``(n_bins, 2)`` centres. Objects rest on the table.
        """
        p = self.p
        try:
            p.resetSimulation()
        except pb.error as exc:
            raise PhysicsError(
                f"pybullet resetSimulation failed (client disconnected?): {exc}"
            ) from exc
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(1.0 / SIM_HZ)
        self.n_steps = 0
        self._build_static()
        self.arm = PandaArm(p, self.model_root)
        self.arm.reset()
        self.bin_specs = list(BINS[: len(bin_xy)])
        self.bin_xy = np.asarray(bin_xy, float).copy()
        self.bins = [
            self._make_bin(spec, xy) for spec, xy in zip(self.bin_specs, bin_xy, strict=True)
        ]
        self.object_specs = list(OBJECTS[: len(object_xy)])
        self.objects = [
            self._make_object(spec, xy, yaw)
            for spec, xy, yaw in zip(self.object_specs, object_xy, object_yaw, strict=True)
        ]

    def _build_static(self) -> None:
        p = self.p
        floor = p.createCollisionShape(p.GEOM_PLANE)
        floor_vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[3, 3, 0.001], rgbaColor=[0.8, 0.8, 0.78, 1]
        )
        p.createMultiBody(0, floor, floor_vis, [0, 0, FLOOR_Z])
        hx, hy = TABLE_HALF
        ht = TABLE_THICKNESS / 2
        leg_h = (-FLOOR_Z - TABLE_THICKNESS) / 2
        wood = [0.72, 0.6, 0.45, 1]
        shapes = [p.GEOM_BOX] * 5
        halves = [[hx, hy, ht]] + [[0.03, 0.03, leg_h]] * 4
        offsets = [[0, 0, 0]] + [
            [sx * (hx - 0.05), sy * (hy - 0.05), -ht - leg_h] for sx in (-1, 1) for sy in (-1, 1)
        ]
        vis = p.createVisualShapeArray(
            shapes, halfExtents=halves, visualFramePositions=offsets, rgbaColors=[wood] * 5
        )
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[hx, hy, ht])
        self.table = p.createMultiBody(0, col, vis, [TABLE_CENTRE[0], TABLE_CENTRE[1], -ht])

    def _make_bin(self, spec: BinSpec, xy: np.ndarray) -> int:
        p = self.p
        a, h, w = spec.inner_half, spec.wall_height / 2, spec.wall / 2
        halves = [[a + 2 * w, a + 2 * w, w]] + [[w, a + 2 * w, h]] * 2 + [[a, w, h]] * 2
        offsets = [[0, 0, w], [a + w, 0, h], [-a - w, 0, h], [0, a + w, h], [0, -a - w, h]]
        col = p.createCollisionShapeArray(
            [p.GEOM_BOX] * 5, halfExtents=halves, collisionFramePositions=offsets
        )
        vis = p.createVisualShapeArray(
            [p.GEOM_BOX] * 5,
            halfExtents=halves,
            visualFramePositions=offsets,
            rgbaColors=[spec.rgba] * 5,
        )
        return p.createMultiBody(0, col, vis, [float(xy[0]), float(xy[1]), 0.0])

    def _make_object(self, spec: ObjectSpec, xy: np.ndarray, yaw: float) -> int:
        p = self.p
        if spec.shape == "box":
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=spec.size)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=spec.size, rgbaColor=spec.rgba)
        elif spec.shape == "sphere":
            col = p.createCollisionShape(p.GEOM_SPHERE, radius=spec.size[0])
            vis = p.createVisualShape(p.GEOM_SPHERE, radius=spec.size[0], rgbaColor=spec.rgba)
        else:
            kind = p.GEOM_CYLINDER if spec.shape == "cylinder" else p.GEOM_CAPSULE
            r, h = spec.size
            col = p.createCollisionShape(kind, radius=r, height=h)
            vis = p.createVisualShape(kind, radius=r, length=h, rgbaColor=spec.rgba)
        orn = p.getQuaternionFromEuler([0, 0, float(yaw)])
        body = p.createMultiBody(
            0.1, col, vis, [float(xy[0]), float(xy[1]), spec.half_height + 1e-4], orn
        )
        p.changeDynamics(
            body,
            -1,
            lateralFriction=1.0,
            rollingFriction=0.001,
            spinningFriction=0.001,
            activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,  # objects at rest cost no solver time
        )
        return body

    # -- running ---------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance physics ``n`` steps of 1/240 s, running the ``on_tick`` callbacks."""
        cid = self.p._client  # a direct call: this is the innermost loop
        try:
            if not self.on_tick:
                for _ in range(n):
                    pb.stepSimulation(physicsClientId=cid)
                self.n_steps += n
                return
            for _ in range(n):
                pb.stepSimulation(physicsClientId=cid)
                self.n_steps += 1
                for cb in self.on_tick:
                    cb()
        except pb.error as exc:
            raise PhysicsError(
                f"pybullet stepSimulation failed (client disconnected?): {exc}"
            ) from exc

    def close(self) -> None:
        """Disconnect this world's client (idempotent)."""
        try:
            if self.p.isConnected():
                self.p.disconnect()
        except pb.error:  # already gone
            pass

    # -- queries ---------------------------------------------------------------
    def object_positions(self) -> np.ndarray:
        """``(n_objects, 3)`` object centres (m)."""
        return np.array([self.p.getBasePositionAndOrientation(b)[0] for b in self.objects]).reshape(
            -1, 3
        )

    def bin_positions(self) -> np.ndarray:
        """``(n_bins, 3)`` bin centres on the table top (m)."""
        return np.column_stack([self.bin_xy, np.zeros(len(self.bin_xy))])

    def in_bin(self, obj: int, b: int) -> bool:
        """Whether object ``obj`` rests inside bin ``b`` and is not held."""
        if self.arm.held == self.objects[obj]:
            return False
        pos = self.object_positions()[obj]
        spec = self.bin_specs[b]
        dx, dy = np.abs(pos[:2] - self.bin_xy[b])
        return bool(
            dx < spec.inner_half and dy < spec.inner_half and pos[2] < spec.wall_height + 0.03
        )
