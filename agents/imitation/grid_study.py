"""Segmentation of the grid scene's own demonstrations, measured (the figures in docs/demonstrations.md).

:func:`grid_segmentation_study` records imperfect oracle demonstrations of
several grid tasks, fits one :class:`~agents.imitation.segmentation.HMMSegmenter`
per task on the features only, and scores it against the ground-truth phases.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.imitation.demos import record_grid_demos
from agents.imitation.metrics import segmentation_report
from agents.imitation.segmentation import HMMSegmenter

__all__ = ["GRID_TASKS", "grid_segmentation_study"]

#: (scene id, scene options) of the tasks the segmentation target is measured on
GRID_TASKS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("grid/fetch-v0", {}),
    ("grid/put-v0", {}),
    ("grid/sort-v0", {"n_objects": 3, "max_cycles": 300}),
    ("grid/sequence-v0", {"sequence_length": 3, "max_cycles": 300}),
    (
        "grid/sequence-v0",
        {"layout": "four_rooms", "n_objects": 4, "sequence_length": 4, "max_cycles": 300},
    ),
)


def grid_segmentation_study(
    seeds: Sequence[int] = (0, 1, 2),
    tasks: Sequence[tuple[str, Mapping[str, Any]]] = GRID_TASKS,
    n_demos: int = 20,
    noise: float = 0.1,
    hesitation: float = 0.1,
    noise_actions: str = "moves",
    tol: int = 2,
    segmenter_params: Mapping[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """One row per (task, seed): true and found number of states, F1, precision, recall, ARI, fit seconds."""
    rows = []
    for scene_id, options in tasks:
        for seed in seeds:
            demos = record_grid_demos(
                scene_id,
                n_demos,
                seed,
                options,
                noise=noise,
                hesitation=hesitation,
                noise_actions=noise_actions,
            )
            start = time.perf_counter()
            seg = HMMSegmenter(random_state=seed, **dict(segmenter_params or {})).fit(
                demos.features
            )
            seconds = time.perf_counter() - start
            report = segmentation_report(
                [seg.predict(f) for f in demos.features], demos.phases, tol
            )
            rows.append(
                {
                    "scene_id": scene_id,
                    "options": dict(options),
                    "seed": seed,
                    "n_phases": len(np.unique(np.concatenate(demos.phases))),
                    "n_states": seg.n_states_,
                    "f1": report["f1"],
                    "precision": report["precision"],
                    "recall": report["recall"],
                    "ari": report["ari"],
                    "fit_seconds": seconds,
                }
            )
    return rows
