"""Errors of the tabletop scene, all :class:`hri.errors.HRIError` subclasses.

``ModelFileError``: a URDF the scene needs is not where the scene looks for it
(the message names the file and the ``model_root`` option). ``PhysicsError``:
pybullet refused a call or could not connect (the message names the call).
"""

from __future__ import annotations

from hri.errors import HRIError

__all__ = ["ModelFileError", "PhysicsError", "TabletopError"]


class TabletopError(HRIError):
    """Base class of the tabletop scene's errors."""


class ModelFileError(TabletopError, FileNotFoundError):
    """A robot model file (URDF) that does not exist or cannot be loaded."""


class PhysicsError(TabletopError, RuntimeError):
    """pybullet failed: no connection, or a call it rejected."""
