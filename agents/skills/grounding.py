"""What the tutor means: this episode's belief over referents from cues and feedback, and how
far the cues have earned the robot's trust.

The belief multiplies the pointing/gaze posterior (:class:`agents.rl.cues.ReferentPosterior`)
by the episode's feedback evidence on the referents the robot went for (a "no" while it heads
for the red ball is evidence against the red ball). Cues act only on *which referent a skill
binds to* (:meth:`Grounding.bias`), with a strength learned from experience: each time a
subgoal is done (or undone) the robot checks whether the cues had pointed at the referent
that paid off (:meth:`Grounding.record`), a Beta(2, 1) count whose mean is the trust.
"""

from __future__ import annotations

import numpy as np

from agents.rl.cues import ReferentPosterior
from agents.rl.exact import np_max, np_sum
from agents.skills.symbols import Referent
from agents.skills.values import Option

__all__ = ["Grounding"]


class Grounding:
    """Belief over ``n_referents`` (objects, then places) for one robot.

    ``cues`` None: the robot does not read cues (feedback evidence still counts).
    ``reliability``: the assumed reliability of a confident cue (``cue_weight``);
    ``scale``: Q units per nat of cue evidence at full trust (``cue_scale``).
    """

    def __init__(
        self, n_referents: int, cues: ReferentPosterior | None, reliability: float, scale: float
    ) -> None:
        self.n = int(n_referents)
        self.cues = cues
        self.reliability = reliability
        self.scale = scale
        self.agreement = [2.0, 1.0]  # (agreed, disagreed): the Beta(2, 1) prior
        self._log_n = np.log(max(self.n, 2))
        self.reset()

    def reset(self) -> None:
        """Forget this episode's evidence (a new episode, or the hand changed)."""
        self.evidence = np.zeros(self.n)
        self._belief = None  # (cue evidence it was computed from, belief, factor parts)
        if self.cues is not None:
            self.cues.reset()

    def perceive(self, refs: list[Referent], point, gaze) -> None:
        """Add this step's rays, aimed at the referents' current cell centres."""
        if self.cues is None:
            return
        cached = self.__dict__.get("_where")
        # the learner hands the same list while nothing moves
        if cached is None or cached[0] is not refs:
            pos = np.array([(-1.0, -1.0) if r.cell is None else r.cell for r in refs]) + 0.5
            known = np.array([r.cell is not None for r in refs])
            cached = self._where = (refs, pos, known)
        self.cues.update(cached[1], point, gaze, cached[2])

    def add_feedback(self, index: int, log_odds: float) -> None:
        self.evidence[index] += log_odds
        self._belief = None

    @property
    def active(self) -> bool:
        return self.cues is not None or bool(self.evidence.any())

    def _current(self) -> tuple[np.ndarray, float, np.ndarray]:
        """The belief, ``rho`` and ``n * belief`` as floats, recomputed only when the cue
        evidence or the feedback evidence changed (a step reads them several times)."""
        source = None if self.cues is None else self.cues.evidence_
        cached = self._belief
        if cached is not None and cached[0] is source:
            return cached[1], cached[2], cached[3]
        z = self.evidence.copy()
        if self.cues is not None:
            z += np.log(np.maximum(self.cues.posterior(), 1e-300))
        # numpy's exp and log; its reductions of these few floats on lists (agents.rl.exact)
        z -= np_max(z.tolist())
        g = np.exp(z)
        g = g / np_sum(g.tolist())
        g.flags.writeable = False
        nz = g if all(v > 0.0 for v in g.tolist()) else g[g > 0]
        confidence = 1.0 + float(np_sum((nz * np.log(nz)).tolist())) / self._log_n
        rho = self.reliability * confidence  # a vague belief says little
        scaled = (g * self.n).tolist()
        self._belief = (source, g, rho, scaled)
        return g, rho, scaled

    def belief(self) -> np.ndarray:
        """``(n,)`` what the tutor means, by cues and this episode's feedback (read-only)."""
        return self._current()[0]

    def factor(self, options: list[Option]) -> np.ndarray:
        """How much the belief favours each option: ``(1 - rho) + rho * n * g_k`` for an option
        about referent ``k`` with ``rho = reliability * confidence(g)`` (1 under a uniform
        belief), 1 for a primitive."""
        _, rho, g = self._current()
        return np.array(
            [
                1.0 if o.referent is None else (1.0 - rho) + rho * g[o.referent.index]
                for o in options
            ]
        )

    def bias(self, options: list[Option]) -> np.ndarray:
        """``(len(options),)`` log factor relative to the best-cued binding of the same skill
        (<= 0): cues choose *which* referent a skill is about, never *which* skill to run, so
        a ray toward a bin cannot make the robot pick up what lies in it."""
        logf = np.log(self.factor(options))
        best: dict[str, float] = {}
        for o, v in zip(options, logf, strict=True):
            best[o.skill.name] = max(best.get(o.skill.name, -np.inf), v)
        return np.array([v - best[o.skill.name] for o, v in zip(options, logf, strict=True)])

    def trust(self) -> float:
        """How often the referent the cues pointed to was the one that paid off (Beta mean)."""
        agreed, disagreed = self.agreement
        return agreed / (agreed + disagreed)

    def strength(self) -> float:
        """Q units per nat: ``scale * (2 * trust - 1)``, 0 for cues no better than chance."""
        return self.scale * max(0.0, 2.0 * self.trust() - 1.0)

    def cued(self) -> int | None:
        """The referent the cues point to with confidence > 0.5, if any."""
        if self.cues is None or self.cues.confidence() <= 0.5:
            return None
        return int(np.argmax(self.cues.posterior()))

    def record(self, cued: int, referent: int, ret: float) -> None:
        """A subgoal done (``ret > 0``) or undone: did the cues point at what paid off?"""
        agreed = (ret > 0) == (cued == referent)
        self.agreement[0 if agreed else 1] += 1.0
