"""What is on the table: the object and bin catalogue and where things go.

All lengths are metres in the world frame: ``x`` away from the robot toward the
tutors, ``y`` to the robot's left, ``z`` up; the table top is the plane ``z = 0``
and the Panda's base stands at the origin. Positions are drawn only from the
scene's :class:`numpy.random.Generator` (rejection sampling with clearances).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BINS",
    "OBJECTS",
    "BinSpec",
    "ObjectSpec",
    "TABLE_HALF",
    "TABLE_CENTRE",
    "FLOOR_Z",
    "TUTOR_SPOTS",
    "sample_layout",
    "shape_category",
]

#: table top: centre (x, y) and half extents (x, y); its surface is z = 0
TABLE_CENTRE = (0.45, 0.0)
TABLE_HALF = (0.55, 0.75)
TABLE_THICKNESS = 0.04
FLOOR_Z = -0.72
#: where tutors stand (x, y), across the table from the robot, facing -x
TUTOR_SPOTS = ((1.25, 0.0), (1.25, -0.45), (1.25, 0.45))
#: the region objects and bins are placed in (x range, y range)
PLACE_X = (0.35, 0.65)
PLACE_Y = (-0.32, 0.32)
MAX_REACH = 0.72  # horizontal distance from the base a top-down grasp reaches comfortably


@dataclass(frozen=True)
class ObjectSpec:
    """A graspable primitive. ``size``: box half extents (3,), or (radius, height)."""

    name: str
    shape: str  # "box" | "cylinder" | "sphere" | "capsule"
    size: tuple[float, ...]
    rgba: tuple[float, float, float, float]

    @property
    def half_height(self) -> float:
        """Distance from the object's centre to its lowest point (m)."""
        if self.shape == "box":
            return self.size[2]
        if self.shape == "sphere":
            return self.size[0]
        if self.shape == "cylinder":
            return self.size[1] / 2
        return self.size[1] / 2 + self.size[0]  # capsule: cylinder part + cap


@dataclass(frozen=True)
class BinSpec:
    """An open box: inner half extents (x, y), wall height and thickness (m)."""

    name: str
    rgba: tuple[float, float, float, float]
    inner_half: float = 0.075
    wall_height: float = 0.05
    wall: float = 0.01


#: distinct colours and shapes; a scene with n objects uses the first n
OBJECTS = (
    ObjectSpec("red cube", "box", (0.02, 0.02, 0.02), (0.85, 0.15, 0.15, 1.0)),
    ObjectSpec("green cylinder", "cylinder", (0.02, 0.05), (0.15, 0.7, 0.25, 1.0)),
    ObjectSpec("blue sphere", "sphere", (0.022,), (0.15, 0.3, 0.9, 1.0)),
    ObjectSpec("yellow block", "box", (0.018, 0.025, 0.022), (0.95, 0.85, 0.1, 1.0)),
    ObjectSpec("magenta capsule", "capsule", (0.017, 0.03), (0.85, 0.2, 0.8, 1.0)),
    ObjectSpec("orange disc", "cylinder", (0.026, 0.03), (0.98, 0.55, 0.1, 1.0)),
)
BINS = (
    BinSpec("grey bin", (0.45, 0.45, 0.5, 1.0)),
    BinSpec("brown bin", (0.55, 0.35, 0.2, 1.0)),
    BinSpec("white bin", (0.92, 0.92, 0.9, 1.0)),
)


def shape_category(spec: ObjectSpec, n_bins: int) -> int:
    """The bin an object belongs in when sorting by shape.

    Boxes -> bin 0; cylinders and discs -> bin 1; spheres and capsules -> bin 2
    (with two bins, everything round goes to bin 1).
    """
    category = {"box": 0, "cylinder": 1, "sphere": 2, "capsule": 2}[spec.shape]
    return min(category, n_bins - 1)


OBJECT_CLEARANCE = 0.09  # between object centres
BIN_CLEARANCE = 0.22  # between bin centres
OBJECT_BIN_CLEARANCE = 0.15  # object centre to bin centre


def _draw_xy(rng: np.random.Generator) -> np.ndarray:
    while True:
        xy = np.array([rng.uniform(*PLACE_X), rng.uniform(*PLACE_Y)])
        if np.hypot(*xy) <= MAX_REACH:
            return xy


def sample_layout(
    rng: np.random.Generator, n_objects: int, n_bins: int, max_tries: int = 10_000
) -> tuple[np.ndarray, np.ndarray]:
    """Object and bin centres on the table, drawn from ``rng``.

    Returns ``(objects (n_objects, 2), bins (n_bins, 2))`` in metres, every pair
    at least its clearance apart. Bins are placed first. Raises ``RuntimeError``
    if no layout is found in ``max_tries`` draws (cannot happen with the
    shipped sizes: at most 6 objects and 3 bins).
    """
    for _ in range(max_tries // 500):  # greedy placement, restarted when it gets stuck
        bins: list[np.ndarray] = []
        objects: list[np.ndarray] = []
        for _ in range(500):
            if len(bins) == n_bins and len(objects) == n_objects:
                return np.array(objects).reshape(n_objects, 2), np.array(bins).reshape(n_bins, 2)
            xy = _draw_xy(rng)
            if len(bins) < n_bins:
                if all(np.linalg.norm(xy - b) >= BIN_CLEARANCE for b in bins):
                    bins.append(xy)
                continue
            if all(np.linalg.norm(xy - b) >= OBJECT_BIN_CLEARANCE for b in bins) and all(
                np.linalg.norm(xy - o) >= OBJECT_CLEARANCE for o in objects
            ):
                objects.append(xy)
    raise RuntimeError(
        f"no layout with {n_objects} objects and {n_bins} bins after {max_tries} draws"
    )
