"""Segmentation metrics: boundary F1 within a tolerance and the adjusted Rand index.

Both score a predicted segmentation against ground-truth phase labels per step
(e.g. the grid scene's ``infos[agent]["phase"]``). A *boundary* is the index at
which a new segment starts (index 0 is never a boundary), see
:func:`phase_boundaries`.

Boundary matching is greedy and one-to-one: all (predicted, true) pairs within
``tol`` steps are taken in order of increasing distance (ties: earlier index
first), each boundary used at most once. Over several demonstrations the
counts are pooled (micro-averaged) before precision, recall and F1 are formed,
so a long demonstration weighs more than a short one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from sklearn.metrics import adjusted_rand_score

__all__ = [
    "BoundaryScore",
    "adjusted_rand",
    "boundary_f1",
    "match_boundaries",
    "phase_boundaries",
    "segmentation_report",
]


def phase_boundaries(labels: Sequence[int] | np.ndarray) -> list[int]:
    """Indices ``t`` with ``labels[t] != labels[t - 1]``: where each new segment starts.

    >>> phase_boundaries([0, 0, 1, 1, 1, 2])
    [2, 5]
    """
    labels = np.asarray(labels)
    if labels.ndim != 1:
        raise ValueError(f"labels must be 1-D (n_steps,), got shape {labels.shape}")
    return (np.flatnonzero(labels[1:] != labels[:-1]) + 1).tolist()


def match_boundaries(
    predicted: Sequence[int], true: Sequence[int], tol: int
) -> list[tuple[int, int]]:
    """Greedy one-to-one matching of boundaries at most ``tol`` steps apart.

    Returns the matched ``(predicted, true)`` pairs, closest pairs first.
    """
    if tol < 0:
        raise ValueError(f"tol must be >= 0, got {tol}")
    pairs = sorted((abs(p - t), p, t) for p in predicted for t in true if abs(p - t) <= tol)
    used_p: set[int] = set()
    used_t: set[int] = set()
    matched = []
    for _, p, t in pairs:
        if p in used_p or t in used_t:
            continue
        used_p.add(p)
        used_t.add(t)
        matched.append((p, t))
    return matched


@dataclass(frozen=True)
class BoundaryScore:
    """Pooled boundary counts and the scores formed from them.

    An empty prediction of an empty truth scores precision = recall = F1 = 1.
    """

    true_positives: int
    n_predicted: int
    n_true: int

    @property
    def precision(self) -> float:
        return (
            self.true_positives / self.n_predicted if self.n_predicted else float(self.n_true == 0)
        )

    @property
    def recall(self) -> float:
        return self.true_positives / self.n_true if self.n_true else float(self.n_predicted == 0)

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r > 0 else 0.0

    def as_dict(self) -> dict[str, float]:
        return {**asdict(self), "precision": self.precision, "recall": self.recall, "f1": self.f1}


def _as_list_of_lists(x) -> list[list[int]]:
    """One demonstration's boundaries (ints; an empty list is one demo with none) or a list of them."""
    if len(x) == 0 or np.ndim(x[0]) == 0:
        return [list(map(int, x))]
    return [list(map(int, b)) for b in x]


def boundary_f1(predicted, true, tol: int = 2) -> BoundaryScore:
    """Boundary precision/recall/F1 within ``tol`` steps.

    Parameters
    ----------
    predicted, true
        Boundaries of one demonstration (a list of ints) or of several (a
        list of lists, paired in order); counts are pooled over demonstrations.
    tol
        Largest distance, in steps, at which a predicted boundary matches a true one.
    """
    pred_l, true_l = _as_list_of_lists(predicted), _as_list_of_lists(true)
    if len(pred_l) != len(true_l):
        raise ValueError(f"got {len(pred_l)} predicted and {len(true_l)} true boundary lists")
    tp = n_p = n_t = 0
    for p, t in zip(pred_l, true_l, strict=True):
        tp += len(match_boundaries(p, t, tol))
        n_p += len(p)
        n_t += len(t)
    return BoundaryScore(tp, n_p, n_t)


def adjusted_rand(predicted_labels, true_labels) -> float:
    """Adjusted Rand index of per-step labels (scikit-learn's), pooled over demonstrations.

    ``predicted_labels`` and ``true_labels`` are one ``(n_steps,)`` array each or
    lists of them; pooling concatenates, so with a left-right segmenter state k
    is the same skill in every demonstration, as phase k is.
    """
    pred = np.concatenate([np.atleast_1d(np.asarray(p)) for p in _seqs(predicted_labels)])
    true = np.concatenate([np.atleast_1d(np.asarray(t)) for t in _seqs(true_labels)])
    if pred.shape != true.shape:
        raise ValueError(f"predicted labels have {pred.size} steps, true labels {true.size}")
    return float(adjusted_rand_score(true, pred))


def _seqs(x) -> list:
    if isinstance(x, np.ndarray) and x.ndim == 1:
        return [x]
    if len(x) and np.ndim(x[0]) == 0:
        return [np.asarray(x)]
    return list(x)


def segmentation_report(predicted_labels, true_labels, tol: int = 2) -> dict[str, float]:
    """Boundary F1 (``tol`` steps), precision, recall, counts and ARI over demonstrations.

    ``predicted_labels`` and ``true_labels``: lists of ``(n_steps_i,)`` label arrays.
    """
    preds, trues = _seqs(predicted_labels), _seqs(true_labels)
    if len(preds) != len(trues):
        raise ValueError(f"got {len(preds)} predicted and {len(trues)} true label sequences")
    for i, (p, t) in enumerate(zip(preds, trues, strict=True)):
        if len(p) != len(t):
            raise ValueError(f"sequence {i}: {len(p)} predicted labels but {len(t)} true labels")
    score = boundary_f1(
        [phase_boundaries(p) for p in preds], [phase_boundaries(t) for t in trues], tol
    )
    return {**score.as_dict(), "ari": adjusted_rand(preds, trues), "tol": tol}
