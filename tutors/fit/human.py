"""``hri fit-tutor --model human``: the human-teacher model's parameters from step logs.

Feedback (C, L, positive bias, fatigue, the delay distribution): maximum likelihood by
EM over the tutor's label queue (:mod:`tutors.fit.feedback`). Pointing and gaze noise: the
maximum-likelihood standard deviation of the angle between each perceived ray and the
direction to the referent the tutor cued (the angle is ``N(0, sigma)``:
``sigma = sqrt(mean(angle^2))``), with a 95% interval from the chi-square distribution.
Wrong-referent rate: the share of target stretches whose most cued referent is not the
target (guidance cues at the next referent set aside). Guidance rate: the share of cued
steps that showed the next referent.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy import stats

from hri.steplog import StepLog
from tutors.fit.data import cue_data, feedback_data, seat_of
from tutors.fit.feedback import feedback_loglik, fit_feedback
from tutors.fit.simulate import predictive_feedback
from tutors.human import HumanParams

__all__ = ["fit_human"]


def _noise(angles: np.ndarray, default: float) -> dict[str, Any]:
    n = len(angles)
    if n == 0:
        return {"value": default, "n": 0, "interval": None, "note": "no rays: default kept"}
    ss = float((angles**2).sum())
    sigma = math.sqrt(ss / n)
    lo = math.sqrt(ss / stats.chi2.ppf(0.975, n))
    hi = math.sqrt(ss / stats.chi2.ppf(0.025, n))
    return {"value": sigma, "n": n, "interval": [lo, hi]}


def _gauss_loglik(angles: np.ndarray, sigma: float) -> float:
    if len(angles) == 0:
        return 0.0
    sigma = max(sigma, 1e-6)
    return float(stats.norm.logpdf(angles, 0.0, sigma).sum())


def _rate(k: int, n: int, default: float) -> dict[str, Any]:
    if n == 0:
        return {"value": default, "n": 0, "interval": None, "note": "no data: default kept"}
    lo, hi = stats.beta.ppf([0.025, 0.975], k + 0.5, n - k + 0.5)  # Jeffreys interval
    return {"value": k / n, "n": n, "interval": [float(lo), float(hi)]}


def _binom_loglik(k: int, n: int, p: float) -> float:
    p = min(max(p, 1e-9), 1 - 1e-9)
    return k * math.log(p) + (n - k) * math.log(1 - p)


#: what the feedback fit cannot say without a single label
NO_LABEL_KEYS = (
    "consistency", "positive_bias", "delay_distribution", "delay_min", "delay_max", "delay_p",
    "fatigue_tau", "attention_floor",
)  # fmt: skip


def fit_human(
    logs: list[StepLog], *, tutor: str | None = None, max_delay: int = 6, fatigue: bool = True
) -> dict[str, Any]:
    """Fit :class:`~tutors.human.HumanParams` to the tutor ``tutor`` (id or agent; None: the
    only tutor) of ``logs``. Returns ``params`` (every HumanParams field, usable as is),
    ``estimates`` (fitted values with intervals and counts) and ``loglik`` (fitted vs
    the HumanParams defaults, per part)."""
    t0 = time.perf_counter()
    seats = [seat_of(log, tutor) for log in logs]
    fb = feedback_data(logs, seats)
    cues = cue_data(logs, seats)
    fit, _ = fit_feedback(fb, max_delay=max_delay, fit_fatigue=fatigue)

    base = _logged_params(logs[0], seats[0])
    defaults = HumanParams().model_dump()
    p = fit.params
    params = dict(base)
    params.update(
        consistency=p.consistency,
        likelihood=p.likelihood,
        positive_bias=p.positive_bias,
        bias_mode="suppress",
        policy_dependent=False,
        guidance_feedback=False,
        attention_initial=1.0,
        fatigue_tau=p.fatigue_tau,
        attention_floor=p.attention_floor
        if p.fatigue_tau is not None
        else defaults["attention_floor"],
        **fit.delay,
    )
    point = _noise(cues.angles["point"], defaults["point_noise"])
    gaze = _noise(cues.angles["gaze"], defaults["gaze_noise"])
    segs = cues.segments
    wrong = _rate(int((segs[:, 0] != segs[:, 1]).sum()), len(segs), defaults["wrong_referent_rate"])
    guidance = _rate(cues.guidance_steps, cues.attending_cue_steps, defaults["guidance_rate"])
    # no label says how right, how biased or how late the labels are: those stay as logged
    # (or the defaults) instead of what EM finds on nothing (C 0.012 was written)
    not_estimated = NO_LABEL_KEYS if fb.n_labels == 0 else ()
    params.update({k: base[k] for k in not_estimated})
    params.update(
        point_noise=min(point["value"], 3.2),
        gaze_noise=min(gaze["value"], 3.2),
        wrong_referent_rate=wrong["value"],
        guidance_rate=guidance["value"],
    )
    params = HumanParams(**_rounded(params)).model_dump(mode="json")

    def parts(q: dict[str, Any]) -> dict[str, float]:
        n_wrong = int((segs[:, 0] != segs[:, 1]).sum())
        return {
            "feedback": feedback_loglik(fb, q),
            "pointing": _gauss_loglik(cues.angles["point"], q["point_noise"]),
            "gaze": _gauss_loglik(cues.angles["gaze"], q["gaze_noise"]),
            "wrong_referent": _binom_loglik(n_wrong, len(segs), q["wrong_referent_rate"]),
        }

    fitted_ll, default_ll = parts(params), parts(defaults)
    return {
        "params": params,
        "estimates": {
            "consistency": p.consistency,
            "likelihood": p.likelihood,
            "positive_bias": p.positive_bias,
            "fatigue_tau": p.fatigue_tau,
            "attention_floor": p.attention_floor,
            "delay": {
                **fit.delay,
                "mean": fit.mean_delay,
                "free_pmf": fit.free_pmf.round(4).tolist(),
            },
            "point_noise": point,
            "gaze_noise": gaze,
            "wrong_referent_rate": wrong,
            "guidance_rate": guidance,
        },
        "loglik": {
            "fitted": fitted_ll,
            "defaults": default_ll,
            "fitted_total": sum(fitted_ll.values()),
            "defaults_total": sum(default_ll.values()),
        },
        "data": {
            "episodes": int(fb.episode.max()) + 1,
            "steps": len(fb.said),
            "judged": int(np.count_nonzero(fb.judged)),
            "labels": fb.n_labels,
            "rays": {k: len(v) for k, v in cues.angles.items()},
            "target_stretches": len(segs),
        },
        "not_estimated": list(not_estimated),
        "em_iterations": fit.iterations,
        "seconds": time.perf_counter() - t0,
        "feedback_data": fb,
        "predict": predictive_feedback,
    }


def _logged_params(log: StepLog, agent: str) -> dict[str, Any]:
    """The logged tutor's own parameters if it was a human-model tutor, else the defaults
    (schedules and demonstration habits are not fitted: they are kept)."""
    defaults = HumanParams().model_dump()
    for t in log.tutors():
        if t["agent"] == agent and t.get("id") == "human":
            return {**defaults, **{k: v for k, v in t["params"].items() if k in defaults}}
    return defaults


def _rounded(params: dict[str, Any]) -> dict[str, Any]:
    return {k: round(v, 4) if isinstance(v, float) else v for k, v in params.items()}
