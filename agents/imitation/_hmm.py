"""A GaussianHMM that keeps a transition mask and a variance floor through EM (internal)."""

from __future__ import annotations

import logging

import numpy as np
from hmmlearn.hmm import GaussianHMM


class _NumericalNoiseFilter(logging.Filter):
    """Drop hmmlearn's "Model is not converging" when the log-likelihood fell by
    less than 1e-4: floating-point noise at convergence, not a diverging fit."""

    def filter(self, record: logging.LogRecord) -> bool:
        msg = record.getMessage()
        if msg.startswith("Model is not converging") and "Delta is" in msg:
            try:
                return abs(float(msg.rsplit("Delta is", 1)[1].strip().rstrip("."))) >= 1e-4
            except ValueError:
                return True
        return True


logging.getLogger("hmmlearn.base").addFilter(_NumericalNoiseFilter())

__all__ = ["MaskedGaussianHMM", "expected_durations", "project_transitions"]


class MaskedGaussianHMM(GaussianHMM):
    """GaussianHMM whose transitions stay in a fixed mask and variances above a floor.

    hmmlearn keeps zeros of ``transmat_`` only as long as nothing renormalises
    them away, and a state that receives no posterior mass leaves a zero row.
    Here every M-step projects onto the mask and gives an empty row a self-loop,
    so the topology holds by construction. hmmlearn 0.3 applies ``min_covar``
    only when it initialises covariances itself, never in the M-step, so a
    state over a constant (e.g. binary) feature collapses to a spike; the floor
    is applied here after every M-step.
    """

    #: ``(n, n)`` bool: allowed transitions (None: any); set after construction so that
    #: hmmlearn's scikit-learn style ``get_params`` keeps seeing GaussianHMM's own parameters
    mask: np.ndarray | None = None
    #: ``(d,)`` variance floor (None: hmmlearn's behaviour)
    floor: np.ndarray | None = None

    def _do_mstep(self, stats):
        super()._do_mstep(stats)
        if self.mask is not None:
            self.transmat_ = project_transitions(self.transmat_, self.mask)
        if "c" in self.params and self.floor is not None:
            self._covars_ = _floor_covars(self._covars_, self.floor, self.covariance_type)


def _floor_covars(covars: np.ndarray, floor: np.ndarray, covariance_type: str) -> np.ndarray:
    """Variances at least ``floor`` ``(d,)``: diag ``(n, d)`` clipped; full ``(n, d, d)`` by
    flooring the eigenvalues at 1 in the space whitened by ``floor``."""
    if covariance_type == "diag":
        return np.maximum(covars, floor)
    root = np.sqrt(floor)
    white = covars / root[None, :, None] / root[None, None, :]
    vals, vecs = np.linalg.eigh(white)
    white = np.einsum("kij,kj,klj->kil", vecs, np.maximum(vals, 1.0), vecs)
    return white * root[None, :, None] * root[None, None, :]


def project_transitions(transmat: np.ndarray, mask: np.ndarray) -> np.ndarray:
    t = np.where(mask, transmat, 0.0)
    sums = t.sum(axis=1)
    empty = sums <= 0
    t[empty] = 0.0
    t[empty, np.flatnonzero(empty)] = 1.0
    sums[empty] = 1.0
    return t / sums[:, None]


def expected_durations(transmat: np.ndarray) -> np.ndarray:
    """``(n,)`` expected number of steps spent in each state, ``1 / (1 - a_kk)`` (inf if absorbing)."""
    stay = np.clip(np.diag(transmat), 0.0, 1.0)
    with np.errstate(divide="ignore"):
        return np.where(stay < 1.0, 1.0 / (1.0 - stay), np.inf)
