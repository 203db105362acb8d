"""Which past step a delayed feedback signal refers to: a history and credit weights.

Timing of the scenes (:mod:`hri.scenes.base`): with ``feedback_delay = d``,
the feedback in the observation returned by step ``t`` judges the robot
action of step ``t - 1 - d``. Counting the step just executed as lag 0, the
feedback refers to lag ``1 + d`` (default 1: no perception delay). When the
learner does not know ``d`` exactly, it spreads the credit of one signal over
several past steps (Knox & Stone 2009, "Interactively shaping agents via human
reinforcement: the TAMER framework", K-CAP, section 4.2: a probability
density over the human's delay, integrated over each step's time interval).

``credit_weights`` gives that distribution over lags ``0..L-1``;
:class:`StepHistory` keeps the last ``L`` executed ``(state, action)`` pairs and
pairs them with the weights.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from typing import Literal

import numpy as np

__all__ = ["CREDIT_KINDS", "StepHistory", "credit_weights"]

CreditKind = Literal["point", "uniform", "gamma"]
CREDIT_KINDS: tuple[str, ...] = ("point", "uniform", "gamma")


def credit_weights(
    kind: CreditKind = "point", lag: int = 1, spread: int = 1, shape: float = 2.0
) -> np.ndarray:
    """Credit of one feedback signal over lags ``0..L-1``; ``(L,)``, sums to 1.

    ``point``: all credit at ``lag``. ``uniform``: equal credit on lags
    ``lag - spread .. lag + spread`` (clipped at 0). ``gamma``: a gamma density
    over the delay (in steps) with the given ``shape`` and its mode at ``lag``
    (scale ``lag / (shape - 1)``), integrated over ``[j - 0.5, j + 0.5)`` for
    each lag ``j`` and truncated at its 99th percentile (Knox & Stone 2009 use
    a gamma over seconds; one step is our time unit).
    """
    if lag < 0 or spread < 0:
        raise ValueError(f"lag and spread must be >= 0, got lag={lag}, spread={spread}")
    if kind == "point":
        w = np.zeros(lag + 1)
        w[lag] = 1.0
        return w
    if kind == "uniform":
        w = np.zeros(lag + spread + 1)
        w[max(0, lag - spread) :] = 1.0
        return w / w.sum()
    if kind == "gamma":
        if shape <= 1.0:
            raise ValueError(f"gamma credit needs shape > 1 (a mode at the lag), got {shape}")
        scale = max(lag, 0.5) / (shape - 1.0)
        from scipy import stats  # here, not at import: scipy.stats costs ~0.5 s to import

        dist = stats.gamma(a=shape, scale=scale)
        last = max(int(np.ceil(dist.ppf(0.99))), lag + 1)
        edges = np.concatenate([[0.0], np.arange(last + 1) + 0.5])
        w = np.diff(dist.cdf(edges))
        return w / w.sum()
    raise ValueError(f"credit kind must be one of {CREDIT_KINDS}, got {kind!r}")


class StepHistory:
    """The last ``maxlen`` executed ``(state, action)`` pairs, newest at lag 0."""

    def __init__(self, maxlen: int) -> None:
        if maxlen < 1:
            raise ValueError(f"maxlen must be >= 1, got {maxlen}")
        self._steps: deque[tuple[Hashable, int]] = deque(maxlen=int(maxlen))

    def __len__(self) -> int:
        return len(self._steps)

    def clear(self) -> None:
        self._steps.clear()

    def push(self, state: Hashable, action: int) -> None:
        """Record the step just executed (it becomes lag 0)."""
        self._steps.appendleft((state, int(action)))

    def at(self, lag: int) -> tuple[Hashable, int] | None:
        """The step ``lag`` steps back, or ``None`` if the history is shorter."""
        return self._steps[lag] if 0 <= lag < len(self._steps) else None

    def credited(self, weights: np.ndarray) -> list[tuple[Hashable, int, float]]:
        """``[(state, action, weight)]`` for every lag with positive weight.

        Lags older than the history are dropped and the remaining weights
        renormalised (the signal judged a step that exists); an empty list
        means the signal refers to no recorded step.
        """
        pairs = [
            (self._steps[j], float(w))
            for j, w in enumerate(weights)
            if w > 0 and j < len(self._steps)
        ]
        total = sum(w for _, w in pairs)
        if total <= 0.0:
            return []
        return [(s, a, w / total) for (s, a), w in pairs]
