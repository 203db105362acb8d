"""Compounding error of behavioural cloning on the grid, measured.

A cloned policy is trained on the states a demonstrator visits. In closed
loop, one wrong action takes it to a state it was never shown, where its
next action is less reliable, and so on: errors compound over the horizon
(Ross & Bagnell, 2010). :func:`compounding_error_study` makes this visible on
``grid/sequence-v0`` with growing sequence lengths: for each length it records
oracle demonstrations, fits a :class:`~agents.imitation.bc.BCPolicy` on them
and reports

* ``demo_accuracy``: fraction of *held-out demonstration* states in which the
  policy's action is optimal (on the demonstrator's state distribution);
* ``closed_loop_optimal``: the same fraction over the states the policy
  visits itself when it drives;
* ``success_rate``: fraction of closed-loop episodes that complete the task
  within the step limit.

The grid's optimal-action mask (from the privileged tutor observation) is
used here only to *score*; the policy never sees it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.imitation.bc import BCPolicy
from agents.imitation.demos import grid_observation_features, record_grid_demos

__all__ = ["closed_loop_rollouts", "compounding_error_study"]

_NULL_TUTOR = {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}


def closed_loop_rollouts(
    policy: BCPolicy,
    scene_id: str,
    scene_options: Mapping[str, Any],
    seed: int,
    n_episodes: int,
) -> dict[str, float]:
    """Let ``policy`` drive the robot for ``n_episodes``; one silent tutor watches.

    Returns ``success_rate``, ``closed_loop_optimal`` (fraction of steps whose
    action was optimal) and ``mean_steps``.
    """
    from hri import make

    env = make(scene_id, **{**dict(scene_options), "n_tutors": 1})
    successes, optimal, steps = 0, 0, 0
    for child in np.random.SeedSequence(seed).spawn(n_episodes):
        obs, infos = env.reset(seed=int(child.generate_state(1)[0]))
        done = False
        while not done:
            action = policy.act(grid_observation_features(obs["robot"]))
            optimal += bool(obs["tutor_0"]["optimal_actions"][action])
            steps += 1
            obs, _, terms, truncs, infos = env.step({"robot": action, "tutor_0": _NULL_TUTOR})
            done = bool(terms["robot"] or truncs["robot"])
        successes += bool(infos["robot"]["success"])
    env.close()
    return {
        "success_rate": successes / n_episodes,
        "closed_loop_optimal": optimal / max(steps, 1),
        "mean_steps": steps / n_episodes,
    }


def compounding_error_study(
    lengths: Sequence[int] = (1, 2, 3),
    n_demos: int = 50,
    n_eval: int = 40,
    seed: int = 0,
    noise: float = 0.1,
    hesitation: float = 0.0,
    layout: str = "two_rooms",
    steps_per_subgoal: int = 25,
    bc_params: Mapping[str, Any] | None = None,
) -> list[dict[str, float]]:
    """One row per sequence length: demo-state accuracy vs closed-loop success of BC.

    Parameters
    ----------
    lengths
        Sequence lengths (subgoals) of ``grid/sequence-v0``; the scene has
        ``max(3, L)`` objects placed at random by each episode's seed
        (``object_layout="random"``), so every subgoal is a new situation.
        (With the fixed object layout every episode follows nearly the same
        path and a cloned policy succeeds almost always: compounding error
        needs episodes that differ.)
    n_demos
        Training demonstrations per length (oracle demonstrator with ``noise``
        random moves and ``hesitation`` waits).
    n_eval
        Held-out demonstrations and closed-loop episodes per length.
    seed
        Seeds everything (training demos, held-out demos, rollouts, the policy).
    steps_per_subgoal
        Step limit per subgoal (``max_cycles = steps_per_subgoal * L``).
    bc_params
        Extra :class:`BCPolicy` parameters.
    """
    rows = []
    seeds = np.random.SeedSequence(seed).generate_state(4 * len(lengths))
    for j, length in enumerate(lengths):
        s_train, s_test, s_roll, s_bc = (int(v) for v in seeds[4 * j : 4 * j + 4])
        options = {
            "sequence_length": int(length),
            "n_objects": max(3, int(length)),
            "layout": layout,
            "object_layout": "random",
            "max_cycles": steps_per_subgoal * int(length),
        }
        train = record_grid_demos(
            "grid/sequence-v0", n_demos, s_train, options, noise=noise, hesitation=hesitation
        )
        test = record_grid_demos("grid/sequence-v0", n_eval, s_test, options)
        X = np.concatenate(train.observations)
        y = np.concatenate(train.actions)
        policy = BCPolicy(random_state=s_bc, n_actions=7, **dict(bc_params or {})).fit(X, y)
        Xt = np.concatenate(test.observations)
        opt = np.concatenate(test.optimal)
        pred = policy.predict(Xt)
        demo_accuracy = float(opt[np.arange(len(pred)), pred].mean())
        closed = closed_loop_rollouts(policy, "grid/sequence-v0", options, s_roll, n_eval)
        rows.append(
            {
                "task_length": int(length),
                "n_train_steps": len(X),
                "demo_accuracy": demo_accuracy,
                **closed,
            }
        )
    return rows
