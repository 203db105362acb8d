"""Social cues as the robot perceives them: rays, directions and feedback.

A tutor *decides* to point at referent ``k``; the scene's body turns that into a
ray from the tutor's hand toward the referent, rotated by angular motor noise.
The robot never receives ``k``: it receives the ray (origin and unit direction)
and has to work out what it refers to (joint attention).

Geometry works in 2-D (grid scenes) and 3-D (tabletop). Angles are radians.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

__all__ = [
    "FEEDBACK_VALUES",
    "NO_REFERENT",
    "NormalStream",
    "angle_between",
    "cue_space",
    "feedback_index",
    "feedback_value",
    "noisy_direction",
    "noisy_ray_2d",
    "ray_to",
    "referent_angles",
]

#: feedback action index -> evaluative value (index 1 is "no feedback"); the tutor action
#: space is declared by the channels (:mod:`hri.scenes.channels`)
FEEDBACK_VALUES = (-1, 0, +1)
#: point/gaze action 0 means "at nothing"; referent k is action k + 1
NO_REFERENT = 0


def feedback_index(value: float, levels: int = 1) -> int:
    """The tutor-action index of an evaluative value in [-1, 1] (intensity ``|value|``).

    ``levels`` (the scene's ``feedback_levels``) is how many magnitudes each sign has:
    1 is binary feedback (indices 0: -1, 1: none, 2: +1; any nonzero value becomes its
    sign). With ``L`` levels the magnitude is rounded to ``k / L``, ``k = 1..L`` (at least
    ``1 / L``): ``k = L`` keeps the binary indices, ``k < L`` is index ``3 + 2 (k - 1)``
    (positive) or ``4 + 2 (k - 1)`` (negative), so a binary tutor's actions mean the same
    in every scene (see :func:`feedback_value`).
    """
    v = float(value)
    if v == 0.0:
        return 1
    if levels <= 1:
        return 2 if v > 0 else 0
    k = min(levels, max(1, round(abs(v) * levels)))
    if k == levels:
        return 2 if v > 0 else 0
    return 3 + 2 * (k - 1) + (0 if v > 0 else 1)


def feedback_value(index: int, levels: int = 1) -> float:
    """The evaluative value in [-1, 1] of a feedback action index (inverse of
    :func:`feedback_index`); the action space has ``2 * levels + 1`` indices."""
    if index < 3:
        return float(FEEDBACK_VALUES[index])
    j = index - 3
    k = j // 2 + 1
    return (k if j % 2 == 0 else -k) / levels


def cue_space(n_tutors: int, dim: int, extent: float) -> spaces.Box:
    """Perceived rays, one row per tutor: ``[active, origin (dim), direction (dim)]``."""
    low = np.concatenate([[0.0], np.full(dim, -extent), np.full(dim, -1.0)]).astype(np.float32)
    high = np.concatenate([[1.0], np.full(dim, extent), np.full(dim, 1.0)]).astype(np.float32)
    return spaces.Box(np.tile(low, (n_tutors, 1)), np.tile(high, (n_tutors, 1)), dtype=np.float32)


_NO_DIRECTION = "a cue direction needs distinct origin and target"


def _unit(v: np.ndarray) -> np.ndarray:
    # math.hypot on the few components: numpy's norm costs more than the division here
    n = math.hypot(*v) if v.ndim == 1 else float(np.linalg.norm(v))
    if n < 1e-12:
        raise ValueError(_NO_DIRECTION)
    return v / n


def ray_to(origin: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Unit direction from ``origin`` to ``target`` (both shape ``(dim,)``)."""
    return _unit(np.asarray(target, float) - np.asarray(origin, float))


def noisy_direction(direction: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Rotate a unit ``direction`` by an angle drawn from ``N(0, sigma)`` (radians).

    In 2-D the rotation is in the plane; in 3-D it is about a random axis
    perpendicular to ``direction``, so in both cases the angle between the true
    and the noisy direction is ``|N(0, sigma)|``. Always draws from ``rng`` (even
    with ``sigma == 0``) so that turning noise on or off does not shift the
    other random streams of a scene.
    """
    d = _unit(np.asarray(direction, float))
    angle = rng.normal(0.0, 1.0) * sigma
    if d.shape == (2,):
        c, s = math.cos(angle), math.sin(angle)
        dx, dy = float(d[0]), float(d[1])
        return np.array([c * dx - s * dy, s * dx + c * dy])
    if d.shape == (3,):
        helper = rng.normal(size=3)
        axis = helper - helper.dot(d) * d
        if np.linalg.norm(axis) < 1e-9:  # pragma: no cover - measure-zero draw
            axis = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
        axis = _unit(axis)
        return np.cos(angle) * d + np.sin(angle) * axis
    raise ValueError(f"directions must be 2-D or 3-D, got shape {d.shape}")


def angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Angle in radians between two vectors."""
    cos = float(np.dot(_unit(np.asarray(a, float)), _unit(np.asarray(b, float))))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


def referent_angles(origin: np.ndarray, direction: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Angle between a ray and the direction from its origin to each point.

    ``points``: ``(n, dim)``. Returns ``(n,)`` radians; a point at the origin gets ``pi``.
    """
    origin = np.asarray(origin, float)
    d = _unit(np.asarray(direction, float))
    diff = np.asarray(points, float) - origin
    norms = np.linalg.norm(diff, axis=1)
    cos = np.where(norms > 1e-12, diff @ d / np.maximum(norms, 1e-12), -1.0)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def noisy_ray_2d(
    origin: tuple[float, float], target: tuple[float, float], angle: float
) -> tuple[float, float]:
    """The unit direction from ``origin`` to ``target`` rotated by ``angle`` (radians), in 2-D.

    The scalar twin of ``noisy_direction(ray_to(origin, target), sigma, rng)``
    for scenes that step fast: plain floats in and out, and the caller draws
    the angle (``sigma * z`` with ``z`` from a :class:`NormalStream`).
    """
    dx, dy = target[0] - origin[0], target[1] - origin[1]
    n = math.hypot(dx, dy)
    if n < 1e-12:
        raise ValueError(_NO_DIRECTION)
    dx, dy = dx / n, dy / n
    c, s = math.cos(angle), math.sin(angle)
    return c * dx - s * dy, s * dx + c * dy


class NormalStream:
    """Standard normal draws from a Generator, fetched ``block`` at a time.

    One ``rng.standard_normal(block)`` call costs about as much as a handful
    of scalar ``rng.normal()`` calls, so a scene that needs one draw per cue
    takes them from here. The values are exactly those of successive scalar
    draws from ``rng``; only *when* ``rng`` advances differs (a block at a
    time), so given the same seed the results are the same. Callers draw once
    per cue whatever the noise setting (as :func:`noisy_direction` does), so
    turning noise on or off never shifts the other random streams.
    """

    def __init__(self, rng: np.random.Generator, block: int = 256) -> None:
        self.rng = rng
        self.block = block
        self._values: list[float] = []
        self._next = 0

    def __call__(self) -> float:
        """The next draw from ``N(0, 1)``."""
        if self._next >= len(self._values):
            self._values = self.rng.standard_normal(self.block).tolist()
            self._next = 0
        z = self._values[self._next]
        self._next += 1
        return z
