"""Imitation learning: segment demonstrations into skills and reproduce them.

- :class:`HMMSegmenter` -- left-right Gaussian HMM segmentation (hmmlearn); features, floors and
  the number of phases estimated from the demonstrations (continuous data) or by ICL/BIC (grid)
- :class:`TPGMR` -- task-parameterised GMR (frames found from the data), :func:`imitation_cost`,
  :func:`lqr_track` (a controller that minimises it)
- :func:`make_set` -- outside-style demonstration sets with true phases (:mod:`~agents.imitation.synthetic`)
- :mod:`~agents.imitation.metrics` -- boundary F1 within a tolerance, adjusted Rand index
- :class:`GMR` -- Gaussian mixture regression (scikit-learn GMM on the joint, Gaussian conditioning)
- :class:`BCPolicy` -- behavioural cloning, a torch MLP
- :mod:`~agents.imitation.demos` -- record grid demonstrations, save/load them (.npz)

Names are imported lazily, so ``import agents.imitation`` does not import torch.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "BCPolicy": "agents.imitation.bc",
    "DemoFileError": "agents.imitation.demos",
    "GMR": "agents.imitation.gmr",
    "GridDemos": "agents.imitation.demos",
    "HMMSegmenter": "agents.imitation.segmentation",
    "TPGMR": "agents.imitation.tpgmm",
    "imitation_cost": "agents.imitation.tpgmm",
    "lqr_track": "agents.imitation.lqr",
    "make_set": "agents.imitation.synthetic",
    "adjusted_rand": "agents.imitation.metrics",
    "boundary_f1": "agents.imitation.metrics",
    "compounding_error_study": "agents.imitation.compounding",
    "load_demos": "agents.imitation.demos",
    "phase_boundaries": "agents.imitation.metrics",
    "record_grid_demos": "agents.imitation.demos",
    "save_demos": "agents.imitation.demos",
    "segmentation_report": "agents.imitation.metrics",
    "segments_json": "agents.imitation.segments",
    "time_normalise": "agents.imitation.gmr",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'agents.imitation' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
