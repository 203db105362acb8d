"""Segmentation results as JSON (what ``hri segment DEMOS --out FILE`` writes).

:func:`segments_json` fits a segmenter if needed, segments every
demonstration and returns a JSON-serialisable dict::

    {
      "format": "hri-segments", "version": 1,
      "n_states": 6, "topology": "left-right", "criterion": "icl",
      "scores": {"2": 7216.0, ...},                 # criterion per candidate n_states
      "transmat": [[...], ...],                      # (n_states, n_states)
      "demos": [
        {"index": 0, "n_steps": 41,
         "labels": [0, 0, 1, ...],                   # segment of every step
         "boundaries": [3, 7, ...],                  # where each new segment starts
         "segments": [{"state": 0, "start": 0, "end": 3}, ...]},   # end exclusive
        ...
      ],
      "scores_vs_phases": {"f1": ..., "ari": ..., "tol": 2, ...}   # only with phases
    }
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.imitation.columns import infer_position_dims
from agents.imitation.demo_csv import TABLE_SUFFIXES, load_csv_demos
from agents.imitation.demos import DemoFileError, load_demos
from agents.imitation.metrics import segmentation_report
from agents.imitation.segmentation import HMMSegmenter

__all__ = ["position_dims_of", "read_demonstrations", "segment_file", "segments_json"]


def read_demonstrations(
    path: str | Path,
) -> tuple[list[np.ndarray], list[np.ndarray] | None, dict[str, Any]]:
    """Demonstrations from an ``.npz`` file (:func:`~agents.imitation.demos.load_demos`),
    a text table (``.csv``, ``.tsv``, ``.txt``) or a directory of them
    (:func:`~agents.imitation.demo_csv.load_csv_demos`)."""
    path = Path(path)
    if path.is_dir() or path.suffix.lower() in TABLE_SUFFIXES:
        return load_csv_demos(path)
    if path.suffix and path.suffix.lower() != ".npz":
        raise DemoFileError(
            f"{path}: a {path.suffix!r} file is not read here; expected demonstrations as .npz "
            f"(docs/demonstrations.md), a table ({', '.join(TABLE_SUFFIXES)}) or a directory of tables"
        )
    return load_demos(path)


def position_dims_of(columns: Sequence[str], meta: dict[str, Any], n_features: int) -> list[int]:
    """Column indices of ``columns``: each an index, or a name among ``meta``'s
    ``feature_names``; a :class:`ValueError` names the one that is neither."""
    names = [str(n) for n in meta.get("feature_names") or []]
    out: list[int] = []
    for c in columns:
        if c in names:
            out.append(names.index(c))
        elif c.isdigit() and int(c) < n_features:
            out.append(int(c))
        else:
            known = f"names {names} or " if names else ""
            raise ValueError(
                f"position column {c!r}: expected one of the {known}indices 0..{n_features - 1}"
            )
    if len(set(out)) != len(out):
        raise ValueError(f"position columns {list(columns)} name a column twice")
    return out


def _meta_position_dims(demos: Any, dims: Any, features: list[np.ndarray]) -> list[int]:
    """The file's own ``position_dims``: distinct column indices, or a DemoFileError naming
    the key (a wrong index was an IndexError deep in the segmenter, -1 and 0.5 passed)."""
    n = features[0].shape[1]
    ok = (
        isinstance(dims, list)
        and all(isinstance(d, int) and not isinstance(d, bool) and 0 <= d < n for d in dims)
        and len(set(dims)) == len(dims)
    )
    if not ok:
        raise DemoFileError(
            f"{demos}: key 'meta.position_dims' is {dims!r}; expected a list of distinct "
            f"column indices 0..{n - 1} (or give --position-columns)"
        )
    return list(dims)


def _segments(labels: np.ndarray) -> list[dict[str, int]]:
    starts = np.concatenate([[0], np.flatnonzero(np.diff(labels)) + 1])
    ends = np.concatenate([starts[1:], [len(labels)]])
    return [
        {"state": int(labels[s]), "start": int(s), "end": int(e)}
        for s, e in zip(starts, ends, strict=True)
    ]


def segments_json(
    segmenter: HMMSegmenter,
    demos: Sequence[np.ndarray],
    phases: Sequence[np.ndarray] | None = None,
    tol: int = 2,
) -> dict[str, Any]:
    """Segment ``demos`` and describe the result as a JSON-serialisable dict.

    Parameters
    ----------
    segmenter
        An :class:`HMMSegmenter`; fitted on ``demos`` here if it is not fitted yet.
    demos
        Demonstrations, each ``(n_steps_i, n_features)``.
    phases
        Optional ground-truth phases ``(n_steps_i,)`` per demonstration: adds
        ``scores_vs_phases`` (boundary F1 within ``tol`` steps, ARI).
    tol
        Tolerance of the boundary F1, in steps.
    """
    demos = [np.asarray(d, dtype=float) for d in demos]
    if not hasattr(segmenter, "model_"):
        segmenter.fit(demos)
    labels = [segmenter.predict(d) for d in demos]
    out: dict[str, Any] = {
        "format": "hri-segments",
        "version": 1,
        "n_states": int(segmenter.n_states_),
        "topology": segmenter.topology,
        "criterion": segmenter.criterion if segmenter.n_states is None else None,
        # what chose n_states: "given", "events" (continuous data's movements) or "icl"/"bic"
        "count_from": getattr(segmenter, "count_from_", None),
        "scores": {str(k): float(v) for k, v in segmenter.scores_.items()},
        "transmat": np.round(segmenter.transmat_, 6).tolist(),
        "demos": [
            {
                "index": i,
                "n_steps": int(len(lab)),
                "labels": lab.tolist(),
                "boundaries": (np.flatnonzero(np.diff(lab)) + 1).tolist(),
                "segments": _segments(lab),
            }
            for i, lab in enumerate(labels)
        ],
    }
    if phases is not None:
        if len(phases) != len(demos):
            raise ValueError(f"got {len(demos)} demonstrations but {len(phases)} phase arrays")
        out["scores_vs_phases"] = {
            k: float(v) for k, v in segmentation_report(labels, list(phases), tol).items()
        }
    return out


def segment_file(
    demos: str | Path,
    out: str | Path,
    *,
    n_states: int | None = None,
    seed: int = 0,
    position_columns: Sequence[str] | None = None,
    tol: int = 2,
    time_base: bool = False,
) -> Path:
    """The ``hri.segmenters`` plugin ``hmm``: segment a demonstrations file, write JSON.

    Reads ``demos`` (:func:`read_demonstrations`: ``.npz``, a ``.csv``/``.tsv``/``.txt``
    table or a directory of tables; a bad file raises :class:`~agents.imitation.demos.DemoFileError`, an ``HRIError``),
    fits ``HMMSegmenter(n_states=n_states, random_state=seed)`` -- with
    ``position_dims`` from ``position_columns`` (indices, or names among the file's
    ``feature_names``), or else from the file's metadata when it gives them, or else
    :func:`~agents.imitation.columns.infer_position_dims` -- and writes
    :func:`segments_json` (with ``scores_vs_phases`` when the file has phases)
    to ``out``. ``time_base``: segment on a time base of the segmenter's own
    (``HMMSegmenter(time_base=True)``, for recordings at 100-500 Hz). Returns ``out``.
    """
    features, phases, meta = read_demonstrations(demos)
    params: dict[str, Any] = {"n_states": n_states, "random_state": seed, "time_base": time_base}
    if position_columns is not None:
        params["position_dims"] = position_dims_of(position_columns, meta, features[0].shape[1])
    elif "position_dims" in meta:
        params["position_dims"] = _meta_position_dims(demos, meta["position_dims"], features)
    else:  # nobody said: the convention, unless the last column moves with the others
        params["position_dims"] = infer_position_dims(features)
    result = segments_json(HMMSegmenter(**params), features, phases, tol=tol)
    result["source"] = {"file": str(demos), "meta": meta}
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    return out
