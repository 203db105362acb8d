"""Parts of the human-teacher model used by :class:`tutors.human.HumanTutor`.

Each part is a small object with one job, so it can be tested (and reused by a
plugin author) on its own. Randomness always comes from the generator passed in.

- :func:`label` -- consistency C and likelihood L (Griffith et al. 2013).
- :func:`attention` -- fatigue: the chance of attending falls over a session.
- :class:`DelayedLabels` -- a person's reaction delay: labels queued, emitted later.
- :func:`draw_delay` -- the delay distribution in steps.
- :class:`ImprovementTracker` -- policy-dependent feedback (COACH): praise for
  doing better than one's recent average, blame for doing worse.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Literal

import numpy as np

__all__ = ["DelayedLabels", "ImprovementTracker", "attention", "draw_delay", "label"]


def label(value: int, consistency: float, likelihood: float, rng: np.random.Generator) -> int:
    """What a teacher says about an action whose true evaluation is ``value`` (+1/-1).

    With probability ``1 - likelihood`` nothing (0); otherwise the right label
    with probability ``consistency``, else the wrong one (Griffith et al. 2013,
    Policy Shaping). A probability of exactly 1 draws nothing from ``rng``.
    """
    if likelihood < 1.0 and rng.random() >= likelihood:
        return 0
    if consistency < 1.0 and rng.random() >= consistency:
        return -value
    return value


def attention(session_steps: int, initial: float, tau: float | None, floor: float) -> float:
    """Probability of attending at a session step: ``max(floor, initial * exp(-steps / tau))``.

    ``session_steps`` counts steps over the whole run (all episodes so far);
    ``tau`` in steps, ``None`` for no fatigue (``initial`` throughout).
    """
    if tau is None:
        return initial
    return max(floor, initial * math.exp(-session_steps / tau))


def draw_delay(
    rng: np.random.Generator,
    distribution: Literal["uniform", "geometric"],
    low: int,
    high: int,
    p: float,
) -> int:
    """A reaction delay in steps, in ``[low, high]``.

    ``"uniform"``: every integer of ``[low, high]`` equally likely.
    ``"geometric"``: ``low + G - 1`` with ``G ~ Geometric(p)`` (support 1, 2, ...),
    truncated at ``high``: most labels come soon, a tail comes late.
    """
    if distribution == "uniform":
        return int(rng.integers(low, high + 1))
    return int(min(high, low + rng.geometric(p) - 1))


class DelayedLabels:
    """Labels a tutor has decided and not yet said, in order; at most one is said per step.

    ``push(value, due)`` queues a label for step ``due``; ``pop(now)`` returns the
    oldest label due by ``now`` (0 if none). Labels whose due steps collide go
    out one per step, in the order they were decided.
    """

    def __init__(self) -> None:
        self._queue: deque[tuple[int, int]] = deque()

    def clear(self) -> None:
        self._queue.clear()

    def __len__(self) -> int:
        return len(self._queue)

    def push(self, value: float, due: int) -> None:
        self._queue.append((due, value))

    def pop(self, now: int) -> float:
        for i, (due, value) in enumerate(self._queue):
            if due <= now:
                del self._queue[i]
                return value
        return 0


class ImprovementTracker:
    """Policy-dependent evaluation: is the robot doing better than it used to?

    After MacGlashan et al. (2017, COACH): people's feedback depends on the
    learner's current policy -- they praise improvement and stop praising
    behaviour that has become expected. Two exponential averages of the
    robot's optimality ``o`` in {0, 1} (1: the action was optimal): a fast one
    (its recent behaviour, including this action) and a slow one (what the
    tutor has come to expect). The label is ``sign(fast - slow)`` if
    ``|fast - slow| >= margin``, else none (0). Both start at 0.5 and persist
    across episodes (the tutor's expectation of this learner).
    """

    def __init__(self, fast_rate: float, slow_rate: float, margin: float) -> None:
        self.fast_rate = fast_rate
        self.slow_rate = slow_rate
        self.margin = margin
        self.fast = 0.5
        self.slow = 0.5

    def label(self, optimal: bool) -> int:
        """Update with one action's optimality; return the label in {-1, 0, +1}."""
        o = 1.0 if optimal else 0.0
        self.fast += self.fast_rate * (o - self.fast)
        diff = self.fast - self.slow
        self.slow += self.slow_rate * (o - self.slow)
        if abs(diff) < self.margin:
            return 0
        return 1 if diff > 0 else -1
