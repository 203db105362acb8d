"""Robot learners: imitation (HMM segmentation, GMR, behavioural cloning),
interactive RL (tabular TD with feedback strategies and cues, DQN), and their
combination. Names are imported lazily so that ``import agents`` stays cheap
(torch and hmmlearn load only when a learner that needs them is used).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "HMMSegmenter": "agents.imitation.segmentation",
    "GMR": "agents.imitation.gmr",
    "BCPolicy": "agents.imitation.bc",
    "TabularLearner": "agents.rl.learner",
    "TDPredictionLearner": "agents.rl.learner",
    "DQNLearner": "agents.rl.dqn",
    "CombinedLearner": "agents.combined",
    "SkillLearner": "agents.skills",
    "RandomLearner": "agents.baselines",
    "ValueIterationLearner": "agents.model_based",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'agents' has no attribute {name!r}")
