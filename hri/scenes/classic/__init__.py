"""Classic scenes: textbook MDPs with their exact models, so learners can be checked
against published results.

=============================  ==============================================
``classic/cliff-walking-v0``   Sutton & Barto Example 6.6 (:mod:`.cliff`)
``classic/windy-gridworld-v0`` Sutton & Barto Example 6.5 (:mod:`.windy`)
``classic/random-walk-v0``     Sutton & Barto Example 6.2 (:mod:`.random_walk`)
``classic/gridworld-4x3-v0``   Russell & Norvig / CS188 (:mod:`.gridworld`)
``classic/short-corridor-v0``  Sutton & Barto Example 13.1 (:mod:`.short_corridor`)
=============================  ==============================================

Each module docstring is the scene's spec (states, actions, rewards, discount);
what is common to all four:

Agents
    ``robot``, and ``tutor_0`` .. ``tutor_{n-1}`` (``n_tutors``, default **0**:
    the tutor is optional). The reward is shared by every agent.

Spaces
    ============  =========================================================
    robot action  ``Discrete(A)``, the book's action set (no no-op is added;
                  a robot that gives no action takes action 0)
    tutor action  :mod:`hri.scenes.channels` over the scene's
                  referents (the goal first, then e.g. the start)
    robot obs     ``state`` ``Discrete(S)`` the tabular state index;
                  ``position`` ``(2,)`` int ``(row, col)``, row 0 at the top;
                  ``point``/``gaze`` ``(n_tutors, 5)`` ``[active, ox, oy, dx,
                  dy]`` rays in the cue frame (``x = col + 0.5`` right, ``y =
                  row + 0.5`` down); ``feedback`` ``(n_tutors,)``;
                  ``demonstrated``; ``last_action`` (0 none, a+1)
    tutor obs     privileged: ``target`` (0 + 1: the goal), ``optimal_actions``
                  from the exact optimal policy (value iteration on the model
                  with the scene's ``discount``), ``phase`` (0 task, 1 done),
                  positions in the cue frame; tutors stand just above the grid
    ============  =========================================================

The exact model
    ``scene.transition_model()`` (Gymnasium toy-text ``P[s][a] = [(prob,
    next_state, reward, done), ...]``), ``scene.model_arrays()`` (``T`` ``(S,
    A, S)``, ``R`` ``(S, A)``), ``scene.optimal_values()``, ``optimal_q()``,
    ``scene.discount``; :mod:`hri.scenes.classic.mdp` has value iteration and
    exact policy evaluation on them. Terminal states are absorbing, reward 0.

Infos
    ``success`` (reached the goal / the +1 exit / the right end), ``state``,
    and the base scene's ``phase``, ``step``, ``effort``.

Version history
    v0: initial release.
"""

from __future__ import annotations

from hri.scenes.classic._tabular import TabularOptions, TabularScene
from hri.scenes.classic.cliff import CliffWalking, cliff_walking_v0
from hri.scenes.classic.gridworld import Gridworld4x3, gridworld_4x3_v0
from hri.scenes.classic.mdp import model_arrays, policy_evaluation, value_iteration
from hri.scenes.classic.random_walk import RandomWalk, random_walk_v0, true_values
from hri.scenes.classic.short_corridor import ShortCorridor, short_corridor_v0
from hri.scenes.classic.windy import WindyGridworld, windy_gridworld_v0

__all__ = [
    "CliffWalking",
    "Gridworld4x3",
    "RandomWalk",
    "ShortCorridor",
    "TabularOptions",
    "TabularScene",
    "WindyGridworld",
    "cliff_walking_v0",
    "gridworld_4x3_v0",
    "model_arrays",
    "policy_evaluation",
    "random_walk_v0",
    "short_corridor_v0",
    "true_values",
    "value_iteration",
    "windy_gridworld_v0",
]
