"""The target: HMM segmentation of the grid scene's own imperfect demonstrations.

Imperfect demonstrator: 10% random moves (wait or a step in a random
direction) and 10% hesitations (an extra wait). One segmenter per task, fitted
on the recorded features only (x, y, holding); ground-truth phases are used
only to score. Boundary F1 within 2 steps must reach 0.9 on every task.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import pytest

from agents.imitation.demos import record_grid_demos
from agents.imitation.metrics import segmentation_report
from agents.imitation.segmentation import HMMSegmenter

logging.getLogger("hmmlearn").setLevel(logging.ERROR)

SEED = 20261212
TASKS = [
    ("grid/fetch-v0", {}),
    ("grid/put-v0", {}),
    ("grid/sort-v0", {"n_objects": 3, "max_cycles": 300}),  # 6 phases
    ("grid/sequence-v0", {"sequence_length": 3, "max_cycles": 300}),  # 6 phases
    (
        "grid/sequence-v0",
        {"layout": "four_rooms", "n_objects": 4, "sequence_length": 4, "max_cycles": 300},
    ),  # 8
]


@pytest.mark.parametrize(
    ("scene_id", "options"), TASKS, ids=[f"{s}-{o.get('layout', 'two_rooms')}" for s, o in TASKS]
)
def test_boundary_f1_on_imperfect_grid_demonstrations(scene_id, options):
    print(f"seed {SEED}")
    demos = record_grid_demos(scene_id, 20, SEED, options, noise=0.1, hesitation=0.1)
    assert demos.success.all()
    n_phases = len(np.unique(np.concatenate(demos.phases)))
    t0 = time.perf_counter()
    seg = HMMSegmenter(random_state=SEED).fit(demos.features)  # features only: no phases
    seconds = time.perf_counter() - t0
    report = segmentation_report([seg.predict(f) for f in demos.features], demos.phases, tol=2)
    print(
        f"{scene_id} {options}: {n_phases} phases, {seg.n_states_} states, "
        f"F1={report['f1']:.3f} P={report['precision']:.3f} R={report['recall']:.3f} "
        f"ARI={report['ari']:.3f}, fit {seconds:.2f}s, steps/demo {np.mean([len(f) for f in demos.features]):.1f}"
    )
    assert report["f1"] >= 0.9
    assert report["ari"] >= 0.8  # the fit time is printed above, not asserted (machines are noisy)


def test_segments_align_across_demonstrations():
    """Left-right state k is the same skill in every demonstration: it matches the same phase."""
    print(f"seed {SEED}")
    demos = record_grid_demos(
        "grid/sort-v0", 20, SEED + 1, {"max_cycles": 300}, noise=0.1, hesitation=0.1
    )
    seg = HMMSegmenter(random_state=0).fit(demos.features)
    agree = [
        np.mean(seg.predict(f) == p) for f, p in zip(demos.features, demos.phases, strict=True)
    ]
    print("per-demo agreement of state index with phase index:", np.round(agree, 3))
    assert np.mean(agree) >= 0.95


def test_position_levels_alone_over_segment():
    """The ablation behind the default features: raw positions keep paying for more states."""
    print(f"seed {SEED}")
    demos = record_grid_demos("grid/put-v0", 20, SEED, noise=0.1, hesitation=0.1)
    seg = HMMSegmenter(features=("position", "state"), random_state=0).fit(demos.features)
    report = segmentation_report([seg.predict(f) for f in demos.features], demos.phases, tol=2)
    print(f"position levels: {seg.n_states_} states for 2 phases, F1={report['f1']:.3f}")
    assert seg.n_states_ > 2
    assert report["precision"] < 0.9


def test_random_pick_and_place_errors_cost_some_f1():
    """With random actions drawn from all 7 (a random place drops the object), phases can repeat.

    A left-right model cannot return to an earlier state, so drop-and-regrasp
    episodes cost boundaries; the figure is reported, with a lower bar.
    """
    print(f"seed {SEED}")
    demos = record_grid_demos(
        "grid/sort-v0",
        20,
        SEED,
        {"max_cycles": 300},
        noise=0.1,
        hesitation=0.1,
        noise_actions="all",
    )
    seg = HMMSegmenter(random_state=0).fit(demos.features)
    report = segmentation_report([seg.predict(f) for f in demos.features], demos.phases, tol=2)
    print(
        f"noise_actions='all': {seg.n_states_} states, F1={report['f1']:.3f} ARI={report['ari']:.3f}"
    )
    assert report["f1"] >= 0.8
