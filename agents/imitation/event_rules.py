"""Oscillations are one phase: a rule for recordings unlike the ones the first rules were built on.

Added after scoring the segmenter on demonstrations from generators written
apart from it (``benchmarks/heldout_demos/``): wiping, a wrist shaken while
pouring, a screw turned back and forth. The speed-dip rule of
:mod:`~agents.imitation.events` makes every stroke of such a motion a movement
of its own, where a person names the whole motion once.

:func:`merge_oscillations`: three or more movements in a row, each going back
roughly the way the one before came (displacements at more than
``REVERSAL_ANGLE`` to each other, lengths and durations within a factor
``OSCILLATION_RATIO``), are one movement, with a shorter stroke at either end
(the motion begun or ended mid-stroke). Two (reach and come back) stay two.

Two more rules were tried and measured on the same data, and left out because
they cost more on our own generators than they gained elsewhere: cutting a
movement at sharp turns of its heading (a square drawn at constant speed; it
split ``assembly``'s carry, F1 0.80 -> 0.68) and turning short movements
between rests into rest (noise bursts; F1 on the held-out set 0.40 -> 0.29 when
choosing the count).
"""

from __future__ import annotations

import numpy as np

__all__ = ["merge_oscillations"]

#: consecutive displacements of an oscillation point back at least this far apart (radians)
REVERSAL_ANGLE = float(np.deg2rad(135.0))

#: the strokes of an oscillation have lengths and durations within this factor of each other
OSCILLATION_RATIO = 2.0


def _angle_cos(pos: np.ndarray, u: list, v: list) -> float | None:
    du, dv = pos[u[1] - 1] - pos[u[0]], pos[v[1] - 1] - pos[v[0]]
    lu, lv = float(np.linalg.norm(du)), float(np.linalg.norm(dv))
    if lu == 0.0 or lv == 0.0:
        return None
    return float(np.dot(du, dv)) / (lu * lv)


def _length(pos: np.ndarray, u: list) -> float:
    return float(np.linalg.norm(pos[u[1] - 1] - pos[u[0]]))


def _reverses(pos: np.ndarray, u: list, v: list) -> bool:
    """``v`` goes back the way ``u`` came, with a similar length and duration."""
    cos = _angle_cos(pos, u, v)
    if cos is None or cos > np.cos(REVERSAL_ANGLE):
        return False
    r = OSCILLATION_RATIO
    return bool(
        1 / r <= _length(pos, u) / _length(pos, v) <= r
        and 1 / r <= (u[1] - u[0]) / (v[1] - v[0]) <= r
    )


def _partial(pos: np.ndarray, edge: list, stroke: list) -> bool:
    """``edge`` is the oscillation's first or last stroke, begun or ended half-way: it
    reverses ``stroke`` and is no longer (in time or in length) than it."""
    cos = _angle_cos(pos, edge, stroke)
    return bool(
        cos is not None
        and cos <= np.cos(REVERSAL_ANGLE)
        and edge[1] - edge[0] <= stroke[1] - stroke[0]
        and _length(pos, edge) <= _length(pos, stroke)
    )


def _adjacent_moves(u: list, v: list) -> bool:
    return u[2] == v[2] == "move" and u[1] == v[0]


def merge_oscillations(units: list[list], pos: np.ndarray) -> list[list]:
    """Runs of three or more back-and-forth movements (adjacent, no rest between) become one,
    with a shorter first or last stroke (the motion begun or ended mid-stroke)."""
    out: list[list] = []
    i = 0
    while i < len(units):
        j = i
        while j + 1 < len(units) and _adjacent_moves(units[j], units[j + 1]):
            if not _reverses(pos, units[j], units[j + 1]):
                break
            j += 1
        if j - i < 2:
            out.append(list(units[i]))
            i += 1
            continue
        start = units[i][0]
        if out and _adjacent_moves(out[-1], units[i]) and _partial(pos, out[-1], units[i]):
            start = out.pop()[0]
        end = units[j][1]
        if (
            j + 1 < len(units)
            and _adjacent_moves(units[j], units[j + 1])
            and _partial(pos, units[j + 1], units[j])
        ):
            j += 1
            end = units[j][1]
        out.append([start, end, "move"])
        i = j + 1
    return out
