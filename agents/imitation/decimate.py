"""Working rate of the segmenter: long, high-rate recordings are averaged down before fitting.

A 500 Hz or 1 kHz recording of a few-second task has thousands of samples per
demonstration, where a phase spans hundreds: EM over them is slow (minutes for
ten demonstrations) and the sample-to-sample noise is all the features see.
The segmenter therefore works at a stride ``q`` chosen so that the median
demonstration keeps about :data:`WORKING_LENGTH` samples (``q = 1``, no change,
for anything shorter, which covers every 10-100 Hz recording of a short task),
and maps its labels back to every original sample. Continuous columns are
averaged over each block of ``q`` samples (an anti-alias filter); discrete ones
(a gripper flag) take the block's middle sample, so they stay discrete.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["WORKING_LENGTH", "decimate", "stride_for", "upsample"]

#: the median demonstration is averaged down to about this many samples
WORKING_LENGTH = 600


def stride_for(lengths: Sequence[int]) -> int:
    """Block length ``q`` >= 1 for demonstrations of these lengths."""
    return max(1, int(np.median(lengths)) // WORKING_LENGTH)


def decimate(demo: np.ndarray, q: int, discrete: np.ndarray) -> np.ndarray:
    """``(ceil(n / q), d)``: block means of the continuous columns, block middles of the
    ``discrete`` ones (bool ``(d,)``); the last block may be shorter."""
    if q == 1:
        return demo
    n = len(demo)
    starts = np.arange(0, n, q)
    counts = np.minimum(starts + q, n) - starts
    out = np.add.reduceat(demo, starts, axis=0) / counts[:, None]
    out[:, discrete] = demo[starts + counts // 2][:, discrete]
    return out


def upsample(values: np.ndarray, q: int, n: int) -> np.ndarray:
    """Per-block ``values`` back to ``n`` samples (each block's value for its ``q`` samples)."""
    return values if q == 1 else np.repeat(values, q, axis=0)[:n]
