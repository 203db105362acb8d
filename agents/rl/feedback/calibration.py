"""What a graded label is worth: the intensity as the teacher's confidence, calibrated.

Graded feedback carries its sign and how strongly it was said. Counting a label of
intensity ``|h|`` as ``|h|`` labels (``feedback_intensity = "magnitude"``) only scales the
evidence; it cannot say that a weak "good" is more often a mistake than a right label.
People say right labels with more conviction than mistaken ones (Brennan & Williams 1995,
"The feeling of another's knowing", J. Memory and Language 34; the human model,
:mod:`tutors.intensity`), but by how much is the teacher's own.

``"calibrated"`` learns it without knowing what was right, per tutor, by EM (Dempster,
Laird & Rubin 1977) on a model in the manner of Dawid & Skene (1979): every labelled step
(a state and action, when the label's credit falls on one) has a hidden true evaluation
``z`` (good with probability ``q``); a label says it with probability ``C_z`` (else the
opposite), and its intensity is drawn from a Gaussian per sign whose mean is higher for
the right labels than for the mistaken ones (the assumption above), with a shared spread.
Labels on the same step must agree where they are right, so repeated labels tell the
tutor's consistency apart from how its intensities spread; a step labelled once says only
through its intensity (for such labels the model is a two-component mixture). The order
of the means is an assumption the data cannot check (every fit has a mirror image of equal
likelihood); where agreement on repeated steps reads the tutor as clearly worse than
chance, the mirror is taken: a teacher better than chance who says its mistakes loudly.

A label of sign ``s`` and intensity ``m`` is then right with probability ``c(s, m)``, the
posterior that ``z = s`` given that label alone on a step at even odds, and counts
``logit(c) / logit(C)`` labels -- Advise's log-odds weight of a vote (Griffith et al.
2013), ``C`` the learner's assumed consistency; a label more likely mistaken than right
counts negatively. Until ``min_labels`` labels of a sign are heard, and for a sign heard at
one intensity only (binary feedback), a label counts 1.

Why the steps: the intensity mixture alone always finds two components, because the
human model's intensities are clipped at 1 and quantised, so a tutor who is always right
had 12-37% of its labels counted against what they said (its consistency read 0.63-0.82,
6 seeds); calibrated Advise then needed 56.5 episodes where binary labels needed 34
(open map, 20 seeds), and needs 27.5 with the steps. See docs/interaction.md.
"""

from __future__ import annotations

import math
from collections.abc import Hashable

import numpy as np

__all__ = ["IntensityCalibration"]

C_LOW, C_HIGH = 0.02, 0.98
#: EM stops when an iteration gains less than ``TOL`` log-likelihood per label (the test
#: of scikit-learn's mixtures; a parameter test crawls along the flat ridge of a tutor with
#: few mistakes), or after ``ITERATIONS``
TOL, ITERATIONS = 1e-6, 200
VAR_FLOOR = 1e-4
#: labels at the sign's mean intensity in each component's mean (see ``_Fit``)
PSEUDO = 2.0
#: the share of labels on steps judged more than once from which a fit that reads the tutor
#: as worse than chance (by ``MIRROR_SE`` standard errors) is taken as the mirror image of
#: one with loud mistakes
REPEATED_SHARE, MIRROR_SE = 0.3, 3.0


def level_of(h: float) -> float:
    """The intensity level of a label (its magnitude, rounded away from float noise)."""
    return round(abs(float(h)), 3)


class _TutorLabels:
    """One tutor's labels, counted by the step they judged: ``(step, sign, level) -> n``
    for labels whose credit fell on one step, ``(sign, level) -> n`` for the others (each
    its own step)."""

    def __init__(self) -> None:
        self.on_steps: dict[tuple[Hashable, int, float], int] = {}
        self.alone: dict[tuple[int, float], int] = {}

    def add(self, sign: int, level: float, step: Hashable | None) -> None:
        if step is None:
            self.alone[(sign, level)] = self.alone.get((sign, level), 0) + 1
        else:
            key = (step, sign, level)
            self.on_steps[key] = self.on_steps.get(key, 0) + 1


def _log_gauss(x: np.ndarray, mu: float, var: float) -> np.ndarray:
    return -((x - mu) ** 2) / (2.0 * var) - 0.5 * math.log(2.0 * math.pi * var)


class _Patterns:
    """One tutor's labels as EM reads them: each distinct label pattern of a step once."""

    def __init__(self, labels: _TutorLabels) -> None:
        groups: dict[Hashable, list[tuple[int, float, int]]] = {}
        for (step, sign, level), n in labels.on_steps.items():
            groups.setdefault(step, []).append((sign, level, n))
        # steps judged by the same labels are exchangeable: EM runs on each label pattern
        # once, weighted by how many steps had it (a lone label is a pattern of one), so a
        # refit costs what the distinct patterns cost, not what the steps do
        patterns: dict[tuple[tuple[int, float, int], ...], int] = {}
        for items in groups.values():
            key = tuple(sorted(items))
            patterns[key] = patterns.get(key, 0) + 1
        for (s, lv), n in labels.alone.items():
            patterns[((s, lv, 1),)] = patterns.get(((s, lv, 1),), 0) + n
        sizes = {key: sum(n for _, _, n in key) for key in patterns}  # labels per step
        labelled = sum(m * sizes[key] for key, m in patterns.items())
        repeated = sum(m * sizes[key] for key, m in patterns.items() if sizes[key] > 1)
        #: the share of labels on steps judged more than once (where agreement says something)
        self.repeated_share = repeated / max(labelled, 1)
        # the few distinct labels (sign, level): likelihoods and sums are per label value
        values = sorted({(s, lv) for key in patterns for s, lv, _ in key})
        index = {v: k for k, v in enumerate(values)}
        rows = [(g, index[(s, lv)], n) for g, key in enumerate(patterns) for s, lv, n in key]
        self.mult = np.array(list(patterns.values()), float)  # steps with each pattern
        self.group = np.array([r[0] for r in rows])
        self.value = np.array([r[1] for r in rows])
        self.within = np.array([r[2] for r in rows], float)  # the label's count on its step
        self.sign = np.array([s for s, _ in values])
        self.level = np.array([lv for _, lv in values], float)
        self.count = self.within * self.mult[self.group]
        self.total = np.bincount(self.value, self.count, len(values))  # labels of each value


class _Fit:
    """The EM fit of one tutor's labels (see the module docstring), with the right labels'
    mean intensity kept at or above the mistaken ones' (``order = 1``, the assumption) or at
    or below it (``order = -1``: a teacher who says its mistakes loudly)."""

    def __init__(self, data: _Patterns, order: int = 1) -> None:
        self.data, self.order = data, order
        self._init()
        self._run()

    def _init(self) -> None:
        # P(z = good); P(a label says z | z), started above chance (of EM's two mirror-image
        # solutions, the one of a tutor better than chance), the right labels at the end of
        # the intensity range the order puts them
        d = self.data
        self.q, self.c = 0.5, {1: 0.8, -1: 0.8}
        self.mu_right, self.mu_wrong, self.var = {}, {}, {}
        for s in (1, -1):
            of = d.sign == s
            xs, ns = d.level[of], d.total[of]
            if ns.sum() > 0:
                mean = float(ns @ xs / ns.sum())
                loud, soft = float(xs.max()), float(xs.min())
                self.mu_right[s], self.mu_wrong[s] = (
                    (loud, soft) if self.order > 0 else (soft, loud)
                )
                self.var[s] = max(float(ns @ (xs - mean) ** 2 / ns.sum()), VAR_FLOOR)
            else:
                self.mu_right[s] = self.mu_wrong[s] = 0.5
                self.var[s] = 1.0

    def _log_likelihoods(self) -> tuple[np.ndarray, np.ndarray]:
        """log P(sign, level | z) of each label value, for z = good and z = bad."""
        pos, x = self.data.sign > 0, self.data.level
        good, bad = np.empty(len(x)), np.empty(len(x))
        for s, rows in ((1, pos), (-1, ~pos)):
            right = _log_gauss(x[rows], self.mu_right[s], self.var[s])
            mistaken = _log_gauss(x[rows], self.mu_wrong[s], self.var[s])
            said_good = s > 0
            # a label of sign s is right when z = s, else mistaken
            (good if said_good else bad)[rows] = math.log(self.c[s]) + right
            (bad if said_good else good)[rows] = math.log(1.0 - self.c[-s]) + mistaken
        return good, bad

    def _run(self) -> None:
        d = self.data
        pos, x, total = d.sign > 0, d.level, d.total
        last = -math.inf
        for _ in range(ITERATIONS):
            ll_good, ll_bad = self._log_likelihoods()
            # each step's posterior that it was good: its labels' likelihoods multiply
            lg = np.bincount(d.group, d.within * ll_good[d.value], len(d.mult))
            lb = np.bincount(d.group, d.within * ll_bad[d.value], len(d.mult))
            lg += math.log(self.q)
            lb += math.log(1.0 - self.q)
            good = 1.0 / (1.0 + np.exp(np.clip(lb - lg, -50.0, 50.0)))  # per pattern
            #: the log-likelihood of the labels per label, at the parameters before this update
            self.per_label = float(d.mult @ np.logaddexp(lg, lb)) / float(total.sum())
            said_of_good = np.bincount(d.value, d.count * good[d.group], len(x))
            said_of_bad = total - said_of_good
            self.q = float(np.clip((d.mult @ good + 1.0) / (d.mult.sum() + 2.0), 1e-3, 1 - 1e-3))
            # Beta(1, 1): of the labels on good steps, the share that said good
            self.c[1] = float((said_of_good[pos].sum() + 1.0) / (said_of_good.sum() + 2.0))
            self.c[-1] = float((said_of_bad[~pos].sum() + 1.0) / (said_of_bad.sum() + 2.0))
            right = np.where(pos, said_of_good, said_of_bad)  # labels of each value said right
            self.right_share = {}
            for s, rows in ((1, pos), (-1, ~pos)):
                n, a, xs = total[rows], right[rows], x[rows]
                if n.sum() <= 0:
                    self.right_share[s] = math.nan
                    continue
                b = n - a
                # each mean also holds PSEUDO labels at the sign's mean intensity: a component
                # with almost no labels (the mistakes of a tutor who makes none) would
                # otherwise sit on the few softest labels and claim them
                centre = float(n @ xs / n.sum())
                self.mu_right[s] = float((a @ xs + PSEUDO * centre) / (a.sum() + PSEUDO))
                self.mu_wrong[s] = float((b @ xs + PSEUDO * centre) / (b.sum() + PSEUDO))
                if self.order * (self.mu_wrong[s] - self.mu_right[s]) > 0:
                    # the order is a constraint: the constrained fit pools the two means
                    wa, wb = a.sum() + PSEUDO, b.sum() + PSEUDO
                    pooled = (wa * self.mu_right[s] + wb * self.mu_wrong[s]) / (wa + wb)
                    self.mu_right[s] = self.mu_wrong[s] = float(pooled)
                spread = a @ (xs - self.mu_right[s]) ** 2 + b @ (xs - self.mu_wrong[s]) ** 2
                self.var[s] = max(float(spread / n.sum()), VAR_FLOOR)
                self.right_share[s] = float(a.sum() / n.sum())
            #: the share of all labels read as right
            self.consistency = float(right.sum() / total.sum())
            if self.per_label - last < TOL:
                break
            last = self.per_label

    def right_chance(self, sign: int, levels: np.ndarray) -> np.ndarray:
        """``c(sign, m)`` for each level ``m``: the chance such a label is right on a step as
        likely good as bad. Advise sums votes from even odds, so a vote must carry the label's
        own evidence only: with the base rate ``q`` in it, every label would add it again."""
        hi = math.log(self.c[sign]) + _log_gauss(levels, self.mu_right[sign], self.var[sign])
        lo = math.log(1.0 - self.c[-sign]) + _log_gauss(levels, self.mu_wrong[sign], self.var[sign])
        return 1.0 / (1.0 + np.exp(np.clip(lo - hi, -50.0, 50.0)))


def _fit_labels(labels: _TutorLabels) -> _Fit:
    """The fit that says louder labels are the right ones, unless it reads the tutor as
    wrong more often than right where enough steps were judged more than once.

    Every fit has a mirror image of equal likelihood (every step's truth flipped, ``C`` read
    as ``1 - C``, the right and mistaken intensities swapped), so the data never choose
    between "the loud labels are right" and "the tutor is right more often than not"; the
    order of the means is the only assumption the intensities alone can use. Agreement on
    steps judged several times pins ``C`` down up to that mirror, and there a tutor better
    than chance (Dawid & Skene's assumption) is the likelier reading: a teacher who says
    its mistakes loudly."""
    data = _Patterns(labels)
    fit = _Fit(data, 1)
    repeated = data.repeated_share * float(data.total.sum())
    # worse than chance by more than MIRROR_SE standard errors of a share of the labels on
    # repeated steps: early fits of a C = 0.6 tutor wobble to 0.39-0.48 on 30-170 labels
    below = 0.5 - MIRROR_SE * math.sqrt(0.25 / max(repeated, 1.0))
    if data.repeated_share >= REPEATED_SHARE and fit.consistency < below:
        mirror = _Fit(data, -1)
        if mirror.consistency > 0.5:
            return mirror
    return fit


class IntensityCalibration:
    """Per tutor: how many labels one label of each sign and intensity counts."""

    def __init__(self, assumed_consistency: float, min_labels: int = 20) -> None:
        self.log_odds_assumed = math.log(assumed_consistency / (1.0 - assumed_consistency))
        self.min_labels = min_labels
        self._labels: dict[int, _TutorLabels] = {}
        #: (tutor, sign) -> {level: labels heard}
        self.heard: dict[tuple[int, int], dict[float, int]] = {}
        self._table: dict[tuple[int, int, float], float] = {}  # (tutor, sign, level) -> logit(c)
        self._fits: dict[int, _Fit] = {}
        self._stale: set[int] = set()

    def see_labels(
        self, heard: list[tuple[int, float]], steps: list[Hashable | None] | None = None
    ) -> None:
        """The labels ``(tutor, value)`` perceived on one step; ``steps[k]``: what label ``k``
        judged (a hashable state-action key) when its credit falls on one step, else None."""
        for k, (tutor, h) in enumerate(heard):
            sign, level = (1 if h > 0 else -1), level_of(h)
            step = None if steps is None else steps[k]
            self._labels.setdefault(tutor, _TutorLabels()).add(sign, level, step)
            levels = self.heard.setdefault((tutor, sign), {})
            levels[level] = levels.get(level, 0) + 1
            self._stale.add(tutor)

    def _calibrated_signs(self, tutor: int) -> list[int]:
        """The signs of ``tutor`` heard at several intensities and at least ``min_labels``
        times (the others: each label counts 1)."""
        return [
            s
            for s in (1, -1)
            if len(levels := self.heard.get((tutor, s), {})) >= 2
            and sum(levels.values()) >= self.min_labels
        ]

    def episode_ended(self) -> None:
        """Refit the tutors heard this episode."""
        for tutor in self._stale:
            for s in (1, -1):
                for lv in self.heard.get((tutor, s), {}):
                    self._table.pop((tutor, s, lv), None)
            signs = self._calibrated_signs(tutor)
            if not signs:
                continue
            fit = self._fits[tutor] = _fit_labels(self._labels[tutor])
            for s in signs:
                x = np.array(sorted(self.heard[(tutor, s)]))
                c = np.clip(fit.right_chance(s, x), C_LOW, C_HIGH)
                for lv, ci in zip(x, c, strict=True):
                    self._table[(tutor, s, float(lv))] = math.log(ci / (1 - ci))
        self._stale = set()

    def consistency(self, tutor: int, sign: int) -> float:
        """The estimated share of right labels among ``tutor``'s labels of ``sign`` (NaN if
        not fitted: too few labels, or one intensity only)."""
        if sign not in self._calibrated_signs(tutor):
            return math.nan
        fit = self._fits.get(tutor)
        if fit is None or tutor in self._stale:
            fit = self._fits[tutor] = _fit_labels(self._labels[tutor])
        return fit.right_share[sign]

    def log_odds(self, tutor: int, h: float) -> float | None:
        """``logit(c)``, ``c`` the chance a label ``h`` of ``tutor`` is right (None until
        calibrated: too few labels, or one intensity only)."""
        return self._table.get((tutor, 1 if h > 0 else -1, level_of(h)))

    def weight(self, tutor: int, h: float) -> float:
        """How many labels one label ``h`` of ``tutor`` counts (1 until calibrated)."""
        lo = self.log_odds(tutor, h)
        return 1.0 if lo is None else lo / self.log_odds_assumed
