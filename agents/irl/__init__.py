"""Inverse reinforcement learning: rewards inferred from the tutor's demonstrations.

- :mod:`agents.irl.maxent` -- maximum-entropy IRL (Ziebart et al. 2008) on an exact
  model: features, the soft backward / forward passes, the fit;
- :mod:`agents.irl.learner` -- the ``maxent_irl`` learner (fit on demonstrations,
  plan by value iteration on the learned reward).
"""

from agents.irl.learner import MaxEntIRLLearner, MaxEntIRLParams
from agents.irl.maxent import MaxEntResult, feature_tensor, maxent_irl

__all__ = ["MaxEntIRLLearner", "MaxEntIRLParams", "MaxEntResult", "feature_tensor", "maxent_irl"]
