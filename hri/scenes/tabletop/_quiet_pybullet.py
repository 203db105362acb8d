"""Import pybullet without its "pybullet build time: ..." banner.

pybullet prints the banner from C when it is imported (to stderr, buffered by C
stdio), which lands in the middle of ``hri list`` and of every run's output.
Importing it once here, with file descriptors 1 and 2 pointed at /dev/null,
leaves the module cached for every later ``import pybullet``. An import error
still raises as usual. The scene's modules use :data:`pybullet`, which imports
quietly at first use, so that listing scenes never imports pybullet.
"""

from __future__ import annotations

import ctypes
import os
import sys

from hri.lazy import lazy_module


def import_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    try:
        with open(os.devnull, "w") as devnull:
            for fd in saved:
                os.dup2(devnull.fileno(), fd)
            try:
                import pybullet  # noqa: F401
            finally:
                ctypes.CDLL(None).fflush(None)  # empty C stdio's buffers into /dev/null
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)


#: pybullet, imported (quietly) at first use
pybullet = lazy_module("pybullet", before=import_quietly)
