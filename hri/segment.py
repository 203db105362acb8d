"""``hri segment``: segment recorded demonstrations with a registered segmenter.

A segmenter plugin (entry-point group ``hri.segmenters``) is a callable
``segment_file(demos: Path, out: Path, *, n_states: int | None, seed: int) -> Path``
that reads a demonstrations file (docs/demonstrations.md), fits itself, and
writes every demonstration's segments as JSON.
"""

from __future__ import annotations

from pathlib import Path

from hri import registry
from hri.errors import HRIError

__all__ = ["segment_file"]


def segment_file(
    demos: Path, out: Path, *, method: str = "hmm", n_states: int | None = None, seed: int = 0
) -> Path:
    if not demos.is_file():
        raise HRIError(
            f"{demos}: no such file (expected demonstrations in .npz, see docs/demonstrations.md)"
        )
    fn = registry.load("hri.segmenters", method)
    return Path(fn(demos, out, n_states=n_states, seed=seed))
