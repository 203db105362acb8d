"""Import pybullet without its "pybullet build time: ..." banner.

pybullet prints the banner from C when it is imported (to stderr, buffered by C
stdio), which lands in the middle of ``hri list`` and of every run's output.
Importing it once here, with file descriptors 1 and 2 pointed at /dev/null,
leaves the module cached for every later ``import pybullet``. An import error
still raises as usual. The scene's modules use :data:`pybullet`, which imports
quietly at first use, so that listing scenes never imports pybullet.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator

from hri.lazy import lazy_module


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """File descriptors 1 and 2 on /dev/null for the block: what C code prints there (the
    import banner; ``argv[0]=`` when a DIRECT client connects) never reaches the terminal."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    try:
        with open(os.devnull, "w") as devnull:
            for fd in saved:
                os.dup2(devnull.fileno(), fd)
            try:
                yield
            finally:
                ctypes.CDLL(None).fflush(None)  # empty C stdio's buffers into /dev/null
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)


def import_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    with quiet_fds():
        import pybullet  # noqa: F401


#: pybullet, imported (quietly) at first use
pybullet = lazy_module("pybullet", before=import_quietly)
