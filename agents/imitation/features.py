"""Features an HMM segmenter models, derived from recorded demonstrations.

A demonstration is recorded as ``(n_steps, n_features)``: positions (the
columns in ``position_dims``, by default all but the last) and state such as
holding or a gripper opening (the other columns). :func:`derive_features`
turns it into the modelled features: position levels, their velocities
(forward differences ``v[t] = p[t + 1] - p[t]``, last row 0, optionally
smoothed) and state levels. :func:`change_point_order` ranks candidate
segment boundaries for initialising a left-right HMM.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

__all__ = ["FeatureKind", "change_point_order", "derive_features", "feature_kinds", "initial_cuts"]

FeatureKind = Literal["position", "velocity", "state"]
_KINDS = ("position", "velocity", "state")


def _position_dims(n_features: int, position_dims: Sequence[int] | None) -> np.ndarray:
    if position_dims is None:  # convention: positions first, one state column last
        return np.arange(max(n_features - 1, 1))
    dims = np.asarray(list(position_dims), dtype=int)
    if dims.size and (dims.min() < 0 or dims.max() >= n_features):
        raise ValueError(f"position_dims {dims.tolist()} outside 0..{n_features - 1}")
    return dims


def derive_features(
    demo: np.ndarray,
    position_dims: Sequence[int] | None = None,
    features: Sequence[FeatureKind] = ("velocity", "state"),
    velocity_window: int = 1,
) -> np.ndarray:
    """The features the HMM models for one demonstration (not standardised).

    Parameters
    ----------
    demo
        ``(n_steps, n_features)``: positions in ``position_dims`` (default: all
        columns but the last), state in the others.
    position_dims
        Columns that are positions.
    features
        Which parts to use, concatenated in this order: ``"position"`` (the
        position columns), ``"velocity"`` (their forward differences, per step,
        the last row 0), ``"state"`` (the other columns).

    Returns
    -------
    ``(n_steps, n_derived)`` float array.
    """
    demo = np.asarray(demo, dtype=float)
    if demo.ndim != 2 or len(demo) == 0:
        raise ValueError(
            f"a demonstration must be a non-empty 2-D array (n_steps, n_features), got shape {demo.shape}"
        )
    unknown = set(features) - set(_KINDS)
    if unknown or not features:
        raise ValueError(f"features must be a non-empty subset of {_KINDS}, got {tuple(features)}")
    pos = _position_dims(demo.shape[1], position_dims)
    state = np.setdiff1d(np.arange(demo.shape[1]), pos)
    parts = []
    for kind in _KINDS:
        if kind not in features:
            continue
        if kind == "position":
            parts.append(demo[:, pos])
        elif kind == "velocity":
            vel = np.zeros((len(demo), len(pos)))
            vel[:-1] = np.diff(demo[:, pos], axis=0)
            if velocity_window > 1:
                vel = _moving_average(vel, velocity_window)
            parts.append(vel)
        else:
            parts.append(demo[:, state])
    out = np.concatenate(parts, axis=1)
    if out.shape[1] == 0:
        raise ValueError(
            f"features {tuple(features)} select no column of a demonstration with {demo.shape[1]} features"
        )
    return out


def feature_kinds(
    n_features: int,
    position_dims: Sequence[int] | None = None,
    features: Sequence[FeatureKind] = ("velocity", "state"),
) -> list[str]:
    """The kind (``"position"``, ``"velocity"``, ``"state"``) of every column :func:`derive_features` returns."""
    pos = _position_dims(n_features, position_dims)
    n_state = n_features - len(pos)
    sizes = {"position": len(pos), "velocity": len(pos), "state": n_state}
    return [kind for kind in _KINDS if kind in features for _ in range(sizes[kind])]


def _moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over ``window`` steps along axis 0, shrinking at the ends."""
    kernel = np.ones(window)
    pad = window // 2
    out = np.empty_like(x)
    counts = np.convolve(np.ones(len(x)), kernel, mode="full")[pad : pad + len(x)]
    for j in range(x.shape[1]):
        out[:, j] = np.convolve(x[:, j], kernel, mode="full")[pad : pad + len(x)] / counts
    return out


def change_point_order(z: np.ndarray, floor: np.ndarray, half: int = 2) -> np.ndarray:
    """Candidate change points of ``z`` ``(n_steps, d)``, strongest first.

    The score of index ``t`` is ``sum_j (mean(z[t-half:t, j]) - mean(z[t:t+half, j]))**2 / floor[j]``:
    a jump counts in units of the noise floor of its feature, as the model
    will count it. Points are taken greedily, best first, at least ``half``
    steps apart; indices with no change are left out.
    """
    length = len(z)
    csum = np.concatenate([np.zeros((1, z.shape[1])), np.cumsum(z, axis=0)])
    t = np.arange(1, length)
    lo, hi = np.maximum(0, t - half), np.minimum(length, t + half)
    before = (csum[t] - csum[lo]) / (t - lo)[:, None]
    after = (csum[hi] - csum[t]) / (hi - t)[:, None]
    score = np.concatenate([[0.0], np.sum((after - before) ** 2 / floor, axis=1)])
    chosen: list[int] = []
    for i in np.argsort(-score, kind="stable"):
        if score[i] <= 1e-9:
            break
        if all(abs(int(i) - c) >= half for c in chosen):
            chosen.append(int(i))
    return np.array(chosen, dtype=int)


def initial_cuts(order: np.ndarray, length: int, k: int) -> np.ndarray:
    """``k`` sorted cut indices: the ``k`` strongest change points, or equal slices if too few."""
    if k <= 0:
        return np.zeros(0, dtype=int)
    if len(order) < k:
        return np.round(np.linspace(0, length, k + 2)[1:-1]).astype(int)
    return np.sort(order[:k])
