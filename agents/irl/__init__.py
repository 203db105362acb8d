"""Inverse reinforcement learning: rewards inferred from the tutor's demonstrations.

- :mod:`agents.irl.maxent` -- maximum-entropy IRL (Ziebart et al. 2008) on an exact
  model: features, the soft backward / forward passes, the fit;
- :mod:`agents.irl.learner` -- the ``maxent_irl`` learner (fit on demonstrations,
  plan by value iteration on the learned reward);
- :mod:`agents.irl.grid` -- ``maxent_irl_grid``: the same on an enumerated abstraction of
  the grid, with features keyed on referents' attributes (fetch, put in any layout);
- :mod:`agents.irl.deep_grid` -- ``deep_maxent_irl_grid``: maximum-entropy deep IRL
  (Wulfmeier et al. 2015), a reward network of factored attributes on that abstraction.
"""

from agents.irl.grid import GridMaxEntIRLLearner
from agents.irl.learner import MaxEntIRLLearner, MaxEntIRLParams
from agents.irl.maxent import MaxEntResult, feature_tensor, maxent_irl

__all__ = [
    "GridMaxEntIRLLearner",
    "MaxEntIRLLearner",
    "MaxEntIRLParams",
    "MaxEntResult",
    "feature_tensor",
    "maxent_irl",
]
