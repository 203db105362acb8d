"""Whom to trust: each tutor's reliability, estimated online, and how much each one counts.

With several tutors the robot perceives one feedback value and one pointing/gaze ray per
tutor (the rows of ``obs["feedback"]``, ``obs["point"]``, ``obs["gaze"]``), so it can keep
an account of each.

**Feedback consistency** ``C_i`` (the probability a label of tutor ``i`` is right) from how
tutors agree on the same step, without knowing the right answer: Dawid & Skene's EM for
labeller accuracies (1979, "Maximum likelihood estimation of observer error-rates using
the EM algorithm", Applied Statistics 28; the one-coin form, as in Raykar et al. 2010,
"Learning from crowds", JMLR 11) over the patterns of signs heard on a step. Agreement alone identifies ``C_i`` poorly when right and wrong actions are about equally
common (as in a grid task: every sign is then said half the time whatever ``C_i``): the
good tutor's accuracy is read through its products with the others' (``(2 C_0 - 1)^2 =
d_01 d_02 / d_12``), and a nearly uninformative third tutor makes that ratio noisy and,
near ``C = 1``, biased low (0.87 for a true 0.95 with 1000 steps of synthetic labels,
``tests/agents/test_trust_diagnostic.py``). So the EM also hears two **hindsight
labellers**: the robot's own judgement of each move once a trip is over
(:mod:`agents.skills.hindsight`: a move that shortened the known path to where a trip that
paid ended was right, any other move of that trip wrong; the moves toward, and the act at,
the end of a trip that proved wrong were wrong). Their errors do not depend on a tutor's, so they enter the model as two more
labellers, each with its own sensitivity and specificity (Dawid & Skene's full confusion
matrix), and every step one tutor labelled and hindsight judged counts. A label heard at
step ``t`` judges the move of step ``t - lag`` (the learner's ``feedback_lag``). The
mirror image is the one in which hindsight is right more often than not (before any
hindsight, the one whose tutors agree with what paid off). With one tutor, ``C`` is its
agreement with what paid off (biased toward 0.5: a paying trip can contain wrong moves).
The estimate assumes the tutors react equally fast (labels of the same action arrive on
the same step).

A label of tutor ``i`` then counts ``logit(C_i) / logit(C)`` labels (``C`` the learner's
assumed consistency): the log-odds weight of a vote in Advise (Griffith et al. 2013) --
a tutor below 0.5 is read inverted, one at 0.5 not at all. Until a tutor has
``min_pairs`` agreements counted, its labels count 1 (naive pooling).

**Cue reliability**: every ray of a trip, per tutor; when the trip is judged, or its episode
ends before it is, how likely each tutor's rays are if aimed at each referent
(:class:`~agents.skills.cue_reliability.CueReliability`: Dawid & Skene's EM again, the
referent that was right hidden, the trip's outcome restricting it when known; the estimate
is of ``1 - wrong_referent_rate``). Rays of a tutor whose rate is below ``min_cue_trust``
(after ``min_cues`` trips with its rays) are not used.

**Pointing noise**: every pointing ray of a trip that proved right, at its angle to the
referent the robot took or left there, goes to :class:`~agents.skills.pointing_noise.PointingNoise`
(a half-normal for the tutor's motor noise beside a uniform for rays aimed elsewhere, fitted
by EM; uncensored, unlike the RMS of the rays within 0.25 rad it replaces, which read 0.13
for a true 0.3). The cue reliability reads each tutor's pointing with it;
:meth:`TutorTrust.point_noise_for_cues` is what the learner's cue posterior reads it with
when ``trust_noise`` is on (off by default: no measured gain, docs/interaction.md).
"""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np

from agents.skills.cue_reliability import CueReliability, rays_loglik
from agents.skills.hindsight import Hindsight
from agents.skills.pointing_noise import PointingNoise
from hri.cues import referent_angles

__all__ = ["TutorTrust", "referent_positions"]

C_LOW, C_HIGH = 0.05, 0.95


def referent_positions(refs) -> tuple[np.ndarray, np.ndarray]:
    """``(n, 2)`` cell centres of the referents and ``(n,)`` whether each is in view."""
    pos = np.array([(-1.0, -1.0) if r.cell is None else r.cell for r in refs]) + 0.5
    return pos, np.array([r.cell is not None for r in refs])


class TutorTrust:
    """Reliability of ``n`` tutors' feedback and cues (see the module docstring)."""

    def __init__(
        self,
        n: int,
        assumed_consistency: float,
        min_pairs: int = 30,
        min_cue_trust: float = 0.75,
        min_cues: int = 5,
        lag: int = 1,
        hindsight: Hindsight | None = None,
        point_noise: float = 0.08,
        gaze_noise: float = 0.15,
        min_noise_rays: int = 10,
        known_point_noise: tuple[float, ...] | None = None,
    ) -> None:
        self.n = n
        self.lag = lag
        self.assumed = assumed_consistency
        self.min_pairs = min_pairs
        self.min_cue_trust = min_cue_trust
        self.min_cues = min_cues
        self.pairs = np.zeros((n, n))  # labels on the same step
        self.agree = np.zeros((n, n))
        self.patterns: dict[tuple[int, ...], int] = {}  # the signs heard on a step -> steps
        self.outcome = np.ones((n, 2))  # (agreed with what paid off, disagreed), Beta(1, 1)
        self.cues = CueReliability(n)
        #: each tutor's pointing noise, from the rays of trips that proved right
        self.pointing = PointingNoise(n, point_noise, min_noise_rays)
        self.gaze_noise = gaze_noise
        #: each tutor's pointing noise when known (the learner's ``tutor_point_noise``):
        #: the cue reliability reads rays with it instead of the estimate
        self.known_point_noise = known_point_noise
        self._run_labels: list[tuple[int, float]] = []
        # trips not judged yet: (labels, rays per tutor, referents, picked)
        self._trips: list[tuple] = []
        #: the robot's moves and their judgements in hindsight (shared with the learner,
        #: which reports the moves and trips to it)
        self.hindsight = Hindsight() if hindsight is None else hindsight
        self._heard: dict[int, list[tuple[int, float]]] = {}  # this episode: step -> labels
        self._version, self._cached = 0, (-1, None)
        self._noise_cached: tuple[int, tuple[float, ...]] = (-1, ())
        self.reset_cues()

    # -- feedback -----------------------------------------------------------------
    def see_labels(self, heard: list[tuple[int, float]]) -> None:
        """The labels ``(tutor, value)`` perceived on this step (the hindsight's latest move)."""
        if heard:
            self._heard.setdefault(len(self.hindsight.moves) - 1, []).extend(heard)
        for (i, hi), (j, hj) in combinations(heard, 2):
            same = float(np.sign(hi) == np.sign(hj))
            self.pairs[i, j] += 1
            self.pairs[j, i] += 1
            self.agree[i, j] += same
            self.agree[j, i] += same
        self._run_labels.extend(heard)

    def trip_ended(self, verdicts: list[bool] | None, here: list[int], took: int | None) -> None:
        """The hand changed: the robot took object ``took`` (None: it left what it held) at a
        cell holding the referents ``here``. The labels and cues since the last change were
        about this trip. ``verdicts``: what :meth:`Hindsight.trip_ended` returned for it --
        whether each trip since the last payment was right, once one pays (else None)."""
        self._trips.append((list(self._run_labels), self._rays, list(here), took))
        self._run_labels = []
        self.reset_cues()
        if verdicts is None:
            return
        for trip, right in zip(self._trips, verdicts, strict=True):
            self._judge(trip, right)
        self._trips = []

    def episode_ended(self) -> None:
        """Trips that led nowhere known by the end of an episode are not judged. The steps
        some tutor labelled become label patterns, each label beside the hindsight judgement
        of the move it judged (``lag`` steps earlier). Call before the hindsight's own
        ``episode_ended``."""
        judged = self.hindsight.judged
        for t, heard in self._heard.items():
            key = [0] * (self.n + 2)
            for i, h in heard:
                key[i] = 1 if h > 0 else -1
            column, sign = judged.get(t - self.lag, (0, 0))
            if sign:
                key[self.n + column] = sign
            if sum(k != 0 for k in key) >= 2:  # one judge alone says nothing about who is right
                self.patterns[tuple(key)] = self.patterns.get(tuple(key), 0) + 1
                self._version += 1
        # trips never judged, and the one under way: their cues still agree or not
        for _, rays, here, _ in self._trips:
            self._add_cues(rays, here, None)
        self._add_cues(self._rays, [], None)
        self._version += 1
        self._heard = {}
        self._trips = []
        self._run_labels = []
        self.reset_cues()

    def _judge(self, trip, right: bool) -> None:
        labels, rays, here, _ = trip
        self._version += 1
        for i, h in labels:
            self.outcome[i, 0 if (h > 0) == right else 1] += 1
        if not here:
            return
        self._add_cues(rays, here, right)
        if right:  # every pointing ray of a right trip: noise, or aimed elsewhere
            for i, seen in enumerate(rays):
                for angles, pointing in seen:
                    if pointing:
                        seen_here = [angles[k] for k in here if np.isfinite(angles[k])]
                        if seen_here:
                            self.pointing.add(i, float(min(seen_here)))

    def _add_cues(self, rays, here: list[int], right: bool | None) -> None:
        """A trip's rays to the cue reliability model (``right`` None: never judged)."""
        sigmas = self.reliability_noise()
        fitted = [rays_loglik(seen, sigmas[i], self.gaze_noise) for i, seen in enumerate(rays)]
        self.cues.add(fitted, here, right)

    def consistency(self, iterations: int = 50) -> np.ndarray:
        """``(n,)`` the estimated ``C_i``: Dawid & Skene's EM over the steps' label patterns
        (a hidden right answer per step; tutor ``i`` says it with probability ``C_i``; each
        hindsight labeller says "right" with probability ``s`` when it was and "wrong" with
        probability ``s'`` when it was not), started from 0.7 everywhere, then of the two
        mirror-image solutions the one in which hindsight is right more often than not. With
        one tutor it is the agreement with what paid off."""
        if self._cached[0] == self._version:
            return self._cached[1].copy()
        c = self._estimate(iterations)
        self._cached = (self._version, c)
        return c.copy()

    def _estimate(self, iterations: int) -> np.ndarray:
        outcome = self.outcome[:, 0] / self.outcome.sum(axis=1)
        if self.n < 2 or not self.patterns:
            return outcome
        n = self.n
        signs = np.array(list(self.patterns), float)  # (n_patterns, n + 2)
        counts = np.array(list(self.patterns.values()), float)
        pos, neg = signs[:, :n] > 0, signs[:, :n] < 0
        hpos, hneg = signs[:, n:] > 0, signs[:, n:] < 0  # the hindsight labellers
        c = np.full(n, 0.7)
        sens, spec = np.full(2, 0.7), np.full(2, 0.7)
        prior = 0.5
        for _ in range(iterations):
            lc, lw = np.log(c), np.log1p(-c)
            # log P(pattern, right answer "good") and log P(pattern, right answer "bad")
            lp = np.log(prior) + pos @ lc + neg @ lw + hpos @ np.log(sens) + hneg @ np.log1p(-sens)
            ln = (
                np.log1p(-prior)
                + pos @ lw
                + neg @ lc
                + hpos @ np.log1p(-spec)
                + hneg @ np.log(spec)
            )
            r = 1.0 / (1.0 + np.exp(np.clip(ln - lp, -50, 50)))
            said_right = (counts * r) @ pos + (counts * (1 - r)) @ neg
            said = counts @ (pos | neg)
            c = np.clip((said_right + 1.0) / (said + 2.0), 1e-3, 1 - 1e-3)  # Beta(1, 1)
            good, bad = counts * r, counts * (1 - r)
            sens = np.clip((good @ hpos + 1.0) / (good @ (hpos | hneg) + 2.0), 1e-3, 1 - 1e-3)
            spec = np.clip((bad @ hneg + 1.0) / (bad @ (hpos | hneg) + 2.0), 1e-3, 1 - 1e-3)
            prior = float(np.clip((counts @ r + 1.0) / (counts.sum() + 2.0), 1e-3, 1 - 1e-3))
        hindsight = counts @ (hpos | hneg)  # (2,) steps each hindsight labeller judged
        if hindsight.sum() > 0:  # the mirror image makes hindsight worse than chance
            return 1.0 - c if float(hindsight @ (sens + spec - 1.0)) < 0 else c
        # no hindsight yet: what paid off decides, and before much of it has been seen, the
        # prior that most tutors are better than chance (worth 20 judged labels each)
        judged = self.outcome.sum(axis=1) - 2
        evidence = (2 * c - 1) @ ((2 * outcome - 1) * judged) + 20.0 * float((2 * c - 1).sum())
        return 1.0 - c if evidence < 0 else c

    def label_weight(self, tutor: int) -> float:
        """How many labels one label of ``tutor`` counts (log-odds weight; 1 before evidence)."""
        counted = self.pairs[tutor].sum() if self.n >= 2 else self.outcome[tutor].sum() - 2
        if counted < self.min_pairs:
            return 1.0
        c = float(np.clip(self.consistency()[tutor], C_LOW, C_HIGH))
        return math.log(c / (1 - c)) / math.log(self.assumed / (1 - self.assumed))

    # -- cues ----------------------------------------------------------------------
    def reset_cues(self) -> None:
        """Forget which referent each tutor's latest ray named (a new trip)."""
        #: every ray of this trip per tutor: (its angles to the referents, whether pointing)
        self._rays: list[list[tuple[np.ndarray, bool]]] = [[] for _ in range(self.n)]

    def filter_rays(self, positions: np.ndarray, known: np.ndarray, point, gaze):
        """Note each tutor's latest ray (its angle to every referent in view); return the rays
        with distrusted tutors' rows off."""
        for rays in (gaze, point):  # pointing last: it names the referent when both are shown
            if rays is None:
                continue
            for i, row in enumerate(np.asarray(rays, float)):
                if row[0] >= 0.5 and known.any() and i < self.n:
                    d = (len(row) - 1) // 2
                    angles = np.full(len(positions), np.nan)  # NaN: not in view
                    angles[known] = referent_angles(row[1 : 1 + d], row[1 + d :], positions[known])
                    self._rays[i].append((angles, rays is point))
        off = [i for i in range(self.n) if not self.cue_trusted(i)]
        if not off:
            return point, gaze
        out = []
        for rays in (point, gaze):
            if rays is not None:
                rays = np.array(rays, copy=True)
                rays[off, 0] = 0.0
            out.append(rays)
        return out[0], out[1]

    def cue_reliability(self) -> np.ndarray:
        """``(n,)`` estimated probability a tutor's cue names the right referent."""
        return self.cues.rho()

    def cue_noise(self) -> np.ndarray:
        """``(n,)`` estimated angular noise of each tutor's pointing (rad; NaN before any
        ray of a right trip)."""
        return self.pointing.noise()

    def reliability_noise(self) -> tuple[float, ...]:
        """Each tutor's pointing noise the cue reliability reads its rays with: the known
        values if given, else :meth:`point_noise_for_cues`."""
        if self.known_point_noise is not None:
            return self.known_point_noise
        return self.point_noise_for_cues()

    def point_noise_for_cues(self) -> tuple[float, ...]:
        """Each tutor's pointing noise for the cue posterior (``point_noise`` until
        ``min_noise_rays`` of its rays are judged); the same tuple while nothing changed."""
        if self._noise_cached[0] != self._version:
            self._noise_cached = (self._version, self.pointing.for_cues())
        return self._noise_cached[1]

    def cue_trusted(self, tutor: int) -> bool:
        if self.cues.judged(tutor) < self.min_cues:
            return True
        return bool(self.cues.rho()[tutor] >= self.min_cue_trust)

    def stats(self) -> dict[str, float]:
        c, r, s = self.consistency(), self.cue_reliability(), self.cue_noise()
        out: dict[str, float] = {}
        for i in range(self.n):
            out[f"trust_c_{i}"] = float(c[i])
            out[f"trust_cue_{i}"] = float(r[i])
            out[f"trust_noise_{i}"] = float(s[i])
        return out
