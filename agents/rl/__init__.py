"""Interactive reinforcement learning: tabular TD, feedback strategies, cues, DQN.

Building blocks (each module has its sources and array shapes):

- :mod:`agents.rl.tables` -- growing Q / V tables keyed by hashable states;
- :mod:`agents.rl.exploration` -- epsilon-greedy, softmax, decay schedules;
- :mod:`agents.rl.td` -- Q-learning, Sarsa, expected Sarsa, TD(0), constant-alpha MC;
- :mod:`agents.rl.planning` -- policy evaluation and value iteration on a model;
- :mod:`agents.rl.credit` -- which past step a delayed feedback judges;
- :mod:`agents.rl.feedback` -- reward shaping, Advise, TAMER and TAMER+RL;
- :mod:`agents.rl.cues` -- pointing/gaze posterior over referents, approach bias;
- :mod:`agents.rl.dqn` -- DQN on the flattened raw observation (torch);
- :mod:`agents.rl.learner` -- :class:`TabularLearner`, :class:`TDPredictionLearner`.

``DQNLearner`` is imported lazily (``agents.rl.DQNLearner``) so that the
tabular learners do not pay for importing torch.
"""

from __future__ import annotations

from agents.rl.credit import StepHistory, credit_weights
from agents.rl.cues import (
    ReferentPosterior,
    approach_distribution,
    grid_referents,
    kappa_from_sigma,
    referents,
    tabletop_referents,
)
from agents.rl.exploration import (
    DecaySchedule,
    argmax_random,
    epsilon_greedy_probs,
    sample,
    softmax_probs,
)
from agents.rl.feedback import STRATEGIES, FeedbackStrategy, make_strategy
from agents.rl.learner import TabularLearner, TDPredictionLearner, executed_action
from agents.rl.planning import from_toy_text, policy_evaluation, q_from_v, value_iteration
from agents.rl.state_keys import state_key
from agents.rl.tables import ActionValueTable, StateValueTable
from agents.rl.td import ConstantAlphaMC, TD0Prediction, TDControl

__all__ = [
    "STRATEGIES",
    "DQNLearner",
    "ActionValueTable",
    "ConstantAlphaMC",
    "DecaySchedule",
    "FeedbackStrategy",
    "ReferentPosterior",
    "StateValueTable",
    "StepHistory",
    "TD0Prediction",
    "TDControl",
    "TDPredictionLearner",
    "TabularLearner",
    "approach_distribution",
    "argmax_random",
    "credit_weights",
    "epsilon_greedy_probs",
    "executed_action",
    "from_toy_text",
    "grid_referents",
    "kappa_from_sigma",
    "make_strategy",
    "policy_evaluation",
    "q_from_v",
    "referents",
    "sample",
    "softmax_probs",
    "state_key",
    "tabletop_referents",
    "value_iteration",
]


def __getattr__(name: str):
    if name == "DQNLearner":
        from agents.rl.dqn import DQNLearner

        return DQNLearner
    raise AttributeError(f"module 'agents.rl' has no attribute {name!r}")
