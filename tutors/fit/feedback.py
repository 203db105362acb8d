"""Maximum-likelihood fit of the human tutor's feedback: C, L, positive bias, fatigue, delays.

EM over the queue lattice (:mod:`tutors.fit.queue`): the E-step gives each step's
posterior decision (nothing, +1, -1) and the posterior delay counts; the M-step sets the
delay pmf to those counts and the decision parameters to the maximum of the expected
complete-data log-likelihood (a small bounded optimisation). Then the delay family of
:class:`~tutors.human.HumanParams` (``uniform`` on ``[delay_min, delay_max]`` or shifted
``geometric``) that best explains the delay counts is chosen, and the decision parameters
are refitted with it. ``attention_initial`` is fixed at 1 (feedback alone identifies only
``attention * L``), ``bias_mode`` is ``"suppress"``, labels are not policy-dependent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from tutors.fit.data import FeedbackData
from tutors.fit.queue import Lattice, build_lattice

__all__ = ["DecisionParams", "FeedbackFit", "decision_probabilities", "delay_pmf", "fit_feedback"]

_EPS = 1e-9


@dataclass
class DecisionParams:
    consistency: float
    likelihood: float
    positive_bias: float
    fatigue_tau: float | None  # None: no fatigue
    attention_floor: float

    def vector(self) -> np.ndarray:
        tau = 1e7 if self.fatigue_tau is None else self.fatigue_tau
        return np.array(
            [
                self.consistency,
                self.likelihood,
                self.positive_bias,
                math.log(tau),
                self.attention_floor,
            ]
        )

    @classmethod
    def from_vector(cls, v: np.ndarray) -> DecisionParams:
        tau = float(math.exp(v[3]))
        return cls(
            float(v[0]), float(v[1]), float(v[2]), None if tau >= 9.9e6 else tau, float(v[4])
        )


_BOUNDS = [(0.0, 1.0), (0.0, 1.0), (0.0, 1.0), (math.log(50.0), math.log(1e7)), (0.0, 1.0)]


def _attention(session_step: np.ndarray, log_tau: float, floor: float) -> np.ndarray:
    return np.maximum(floor, np.exp(-session_step / math.exp(log_tau)))


def decision_probabilities(data: FeedbackData, v: np.ndarray) -> np.ndarray:
    """``(T, 3)``: per step the probability of deciding nothing, +1, -1 (vector ``v`` as
    :meth:`DecisionParams.vector`)."""
    c, lik, pb, log_tau, floor = v
    aL = _attention(data.session_step, log_tau, floor) * lik
    pos = data.judged > 0
    neg = data.judged < 0
    p_plus = np.where(pos, aL * c, np.where(neg, aL * (1 - c), 0.0))
    p_minus = np.where(pos, aL * (1 - c) * (1 - pb), np.where(neg, aL * c * (1 - pb), 0.0))
    out = np.empty((len(data.judged), 3))
    out[:, 1] = p_plus
    out[:, 2] = p_minus
    out[:, 0] = 1.0 - p_plus - p_minus
    return out


def lattice_weights(data: FeedbackData, v: np.ndarray):
    """``(w_push, w_none, w_pop)`` of :meth:`tutors.fit.queue.Lattice.run` for vector ``v``."""
    c, _, pb, _, _ = v
    probs = decision_probabilities(data, v)
    w_push = np.clip(probs[:, 1] + probs[:, 2], _EPS, 1.0)
    w_none = np.clip(probs[:, 0], _EPS, 1.0)
    neg_total = max(c * (1 - pb) + (1 - c), _EPS)
    pos_total = max(c + (1 - c) * (1 - pb), _EPS)
    w_pop = np.array(
        [
            1.0,
            c * (1 - pb) / neg_total,  # judged -1, said -1
            (1 - c) / neg_total,  # judged -1, said +1
            (1 - c) * (1 - pb) / pos_total,  # judged +1, said -1
            c / pos_total,  # judged +1, said +1
        ]
    )
    return w_push, w_none, np.clip(w_pop, _EPS, 1.0)


def delay_pmf(distribution: str, low: int, high: int, p: float, max_delay: int) -> np.ndarray:
    """The reaction-delay pmf over ``0..max_delay`` (as :func:`tutors.teacher_model.draw_delay`)."""
    pmf = np.zeros(max_delay + 1)
    high = min(high, max_delay)
    low = min(low, high)
    if distribution == "uniform":
        pmf[low : high + 1] = 1.0 / (high - low + 1)
        return pmf
    k = np.arange(high - low + 1)
    pmf[low : high + 1] = p * (1 - p) ** k
    pmf[high] += (1 - p) ** (high - low + 1)  # the tail is truncated at high
    return pmf


@dataclass
class FeedbackFit:
    params: DecisionParams
    delay: dict  # delay_distribution, delay_min, delay_max, delay_p
    free_pmf: np.ndarray  # the delay pmf before choosing a family
    loglik: float
    iterations: int

    @property
    def mean_delay(self) -> float:
        d = self.delay
        pmf = delay_pmf(d["delay_distribution"], d["delay_min"], d["delay_max"], d["delay_p"], 60)
        return float(pmf @ np.arange(len(pmf)))


def _expected_counts(lat: Lattice, posts: list[np.ndarray], n_rows: int):
    push = np.zeros(n_rows)
    none = np.zeros(n_rows)
    pops = np.zeros(5)
    delays = np.zeros(lat.max_delay + 1)
    for layer, post in zip(lat.layers, posts, strict=True):
        p = layer["push"]
        push += np.bincount(layer["row"][p], post[p], n_rows)
        none += np.bincount(layer["row"][~p], post[~p], n_rows)
        pops += np.bincount(layer["pop"], post, 5)
        delays += np.bincount(layer["delay"][p], post[p], lat.max_delay + 1)
    return push, none, pops, delays


def _m_step(data: FeedbackData, counts, v0: np.ndarray, fit_fatigue: bool) -> np.ndarray:
    push, none, pops, _ = counts
    judged = data.judged != 0
    sub = FeedbackData(
        data.judged[judged], data.said[judged], data.session_step[judged], data.episode[judged]
    )
    n_push, n_none = push[judged], none[judged]
    pops = pops.copy()
    pops[0] = 0.0
    looked = data.looked if data.looked is not None else np.zeros(0, np.int8)
    known = looked >= 0
    look_s, look_y = data.session_step[known], looked[known].astype(float)

    def neg_q(v: np.ndarray) -> float:
        w_push, w_none, w_pop = lattice_weights(sub, v)
        q = n_push @ np.log(w_push) + n_none @ np.log(w_none) + pops @ np.log(w_pop)
        if look_y.size:  # attention seen in the gaze (see FeedbackData.looked)
            a = np.clip(_attention(look_s, v[3], v[4]), _EPS, 1 - _EPS)
            q += look_y @ np.log(a) + (1 - look_y) @ np.log1p(-a)
        return -float(q)

    bounds = list(_BOUNDS)
    if not fit_fatigue:
        bounds[3] = (math.log(1e7), math.log(1e7))
        bounds[4] = (0.0, 0.0)
    lo, hi = [b[0] for b in bounds], [b[1] for b in bounds]
    res = minimize(neg_q, np.clip(v0, lo, hi), method="SLSQP", bounds=bounds)
    return np.clip(res.x, lo, hi)


def _em(data, lat, v, pmf, *, fixed_pmf: bool, fit_fatigue: bool, max_iter: int, tol: float):
    last, ll, it = -math.inf, -math.inf, 0
    for it in range(1, max_iter + 1):  # noqa: B007 - the count is reported
        ll, posts = lat.run(*lattice_weights(data, v), pmf, backward=True)
        counts = _expected_counts(lat, posts, len(data.judged))
        v = _m_step(data, counts, v, fit_fatigue)
        if not fixed_pmf and counts[3].sum() > 0:
            pmf = counts[3] / counts[3].sum()
        if ll - last < tol:
            break
        last = ll
    return v, pmf, it, ll


def _families(low: int, high: int) -> list[dict]:
    """The delay distributions of HumanParams within ``[low, high]``."""
    out = []
    for a in range(low, high + 1):
        for b in range(a, high + 1):
            out.append(
                {"delay_distribution": "uniform", "delay_min": a, "delay_max": b, "delay_p": 0.5}
            )
        if a < high:
            for p in np.linspace(0.05, 0.95, 37):
                out.append(
                    {
                        "delay_distribution": "geometric",
                        "delay_min": a,
                        "delay_max": high,
                        "delay_p": round(float(p), 4),
                    }
                )
    return out


def fit_feedback(
    data: FeedbackData,
    *,
    max_delay: int = 6,
    window: int = 2,
    fit_fatigue: bool = True,
    max_iter: int = 40,
    tol: float = 1e-3,
) -> tuple[FeedbackFit, Lattice]:
    """Fit the feedback part of the human model to ``data`` (maximum likelihood, by EM).

    Reaction delays: one-delay fits for ``0..max_delay`` locate them, then the windows
    ``[lo, lo + window]`` that hold the best one are fitted (an exact queue lattice each;
    its states grow fast with ``window``) and the most likely wins: a delay range wider
    than ``window + 1`` steps is fitted as the best range of that width."""
    v0 = DecisionParams(
        0.8, 0.5, 0.2, 5000.0 if fit_fatigue else None, 0.3 if fit_fatigue else 0.0
    ).vector()
    kw = {"fit_fatigue": fit_fatigue, "tol": tol}
    # locate the delays with one-delay lattices (cheap), then fit the window around the best
    probe: list[float] = []
    for d in range(max_delay + 1):
        one = np.zeros(d + 1)
        one[d] = 1.0
        _, _, _, ll = _em(data, lattice(data, d, d), v0, one, fixed_pmf=True, max_iter=3, **kw)
        probe.append(ll)
        best_d = int(np.argmax(probe))
        if d >= best_d + 2 and probe[-1] < probe[-2]:  # two past the best and falling: stop
            break
    probe += [-math.inf] * (max_delay + 1 - len(probe))
    d_best = int(np.argmax(probe))
    # the windows that hold the best single delay; a short EM each, then the best one on
    starts = sorted(
        {int(min(max(0, d_best - k), max(0, max_delay - window))) for k in range(window + 1)}
    )
    best = None
    for lo in starts:
        hi = min(lo + window, max_delay)
        pmf = np.zeros(hi + 1)
        pmf[lo:] = 1.0 / (hi - lo + 1)
        lat = lattice(data, hi, lo)
        v, pmf, it, ll = _em(data, lat, v0, pmf, fixed_pmf=False, max_iter=6, **kw)
        if best is None or ll > best[0]:
            best = (ll, lo, hi, lat, v, pmf, it)
    assert best is not None
    ll, lo, hi, lat, v, pmf, it = best
    v, pmf, it2, ll = _em(data, lat, v, pmf, fixed_pmf=False, max_iter=max_iter, **kw)
    best = (ll, lo, hi, lat, v, pmf, it + it2)
    assert best is not None
    _, lo, hi, lat, v, free, it = best
    _, posts = lat.run(*lattice_weights(data, v), free, backward=True)
    delays = _expected_counts(lat, posts, len(data.judged))[3]
    chosen, score = None, -math.inf
    for cand in _families(lo, hi):
        q = delay_pmf(
            cand["delay_distribution"], cand["delay_min"], cand["delay_max"], cand["delay_p"], hi
        )
        s = float((delays * np.log(np.maximum(q, 1e-300))).sum())
        if s > score:
            chosen, score = cand, s
    assert chosen is not None
    pmf = delay_pmf(
        chosen["delay_distribution"],
        chosen["delay_min"],
        chosen["delay_max"],
        chosen["delay_p"],
        hi,
    )
    v, _, it2, _ = _em(
        data, lat, v, pmf, fixed_pmf=True, fit_fatigue=fit_fatigue, max_iter=10, tol=tol
    )
    ll = lat.run(*lattice_weights(data, v), pmf)[0]
    return FeedbackFit(DecisionParams.from_vector(v), chosen, free, ll, it + it2), lat


def feedback_loglik(data: FeedbackData, params: dict, *, window: int = 3) -> float:
    """Log-likelihood of the sayings under human-tutor parameters ``params`` (a dict of
    :class:`~tutors.human.HumanParams` fields), on an exact lattice over the parameters'
    delays (a geometric tail or a range wider than ``window`` is cut at
    ``delay_min + window``: that mass is lost, which only lowers the figure)."""
    tau = params.get("fatigue_tau")
    # max(floor, init * exp(-s / tau)) * L == max(floor / init, exp(-s / tau)) * (init * L)
    init = max(float(params.get("attention_initial", 1.0)), 1e-9)
    v = np.array(
        [
            params["consistency"],
            params["likelihood"] * init,
            params["positive_bias"] if params.get("bias_mode", "suppress") == "suppress" else 0.0,
            math.log(1e7 if tau is None or not math.isfinite(tau) else min(tau, 1e7)),
            min(1.0, params["attention_floor"] / init),
        ]
    )
    lo = int(params["delay_min"])
    hi = min(int(params["delay_max"]), lo + window)
    pmf = delay_pmf(
        params["delay_distribution"],
        lo,
        int(params["delay_max"]),
        params["delay_p"],
        int(params["delay_max"]),
    )[: hi + 1]
    return lattice(data, hi, lo).run(*lattice_weights(data, v), pmf)[0]


def lattice(data: FeedbackData, hi: int, lo: int) -> Lattice:
    """:func:`build_lattice`, kept on ``data`` for the next fit or likelihood of the same window."""
    cache = data.__dict__.setdefault("_lattices", {})
    if (lo, hi) not in cache:
        cache[lo, hi] = build_lattice(data, hi, lo)
    return cache[lo, hi]
