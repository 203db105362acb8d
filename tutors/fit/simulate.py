"""Simulated step logs of the human tutor with known parameters (recovery checks), and
posterior-predictive feedback (the fitted model replayed on a log's judged actions)."""

from __future__ import annotations

from typing import Any

import numpy as np

from hri.session import TutorSession
from hri.steplog import StepLog, StepLogWriter, session_meta
from tutors.fit.data import FeedbackData
from tutors.teacher_model import DelayedLabels, attention, draw_delay, label

__all__ = ["mixed_robot_action", "predictive_feedback", "simulate_log"]

SCENE = "grid/fetch-v0"
SCENE_OPTIONS = {"layout": "two_rooms", "object_layout": "random", "random_start": True}


def mixed_robot_action(session: TutorSession, skill: float, rng: np.random.Generator) -> int:
    """A robot that takes an optimal action with probability ``skill``, else a random one
    (read from the tutor's privileged view: a data generator for checks, not a learner)."""
    optimal = np.flatnonzero(session.observations["tutor_0"]["optimal_actions"])
    if optimal.size and rng.random() < skill:
        return int(rng.choice(optimal))
    return int(rng.integers(session.scene.action_space("robot").n))


def simulate_log(
    params: dict[str, Any],
    *,
    episodes: int = 50,
    demo_episodes: int = 2,
    max_steps: int = 100,
    seed: int = 0,
    skill: tuple[float, float] = (0.3, 0.9),
    path: str | None = None,
) -> StepLog:
    """A step log of the ``human`` tutor with ``params`` teaching a robot whose skill rises
    linearly from ``skill[0]`` to ``skill[1]`` over the episodes (so both good and bad
    actions are judged); every draw from ``seed``."""
    session = TutorSession.make(
        SCENE,
        [("human", params)],
        demo_episodes=demo_episodes,
        max_steps=max_steps,
        **SCENE_OPTIONS,
    )
    robot_rng = np.random.default_rng(session.seed(seed))
    writer = StepLogWriter(path or "simulated.npz", session_meta(session, SCENE, seed=seed))
    for e in range(episodes):
        session.start_episode()
        rec = writer.recorder()
        rec.start(session)
        q = skill[0] + (skill[1] - skill[0]) * e / max(1, episodes - 1)
        while not session.done:
            _, reward, term, trunc, _ = session.step(mixed_robot_action(session, q, robot_rng))
            rec.step(session, reward, term, trunc)
        session.end_episode()
        writer.add(rec.finish(session), flush=False)
    session.close()
    if path is not None:
        writer.flush()
    return writer.log()


def predictive_feedback(
    data: FeedbackData, params: dict[str, Any], n_sims: int, rng: np.random.Generator
) -> np.ndarray:
    """``(n_sims, T)`` feedback in {-1, 0, +1} the human model with ``params`` would say on
    the log's judged actions (the same steps, judgements and session steps)."""
    p = params
    out = np.zeros((n_sims, len(data.said)), np.int8)
    starts = set(np.flatnonzero(np.diff(data.episode, prepend=-1)).tolist())
    t0 = 0
    for k in range(n_sims):
        queue = DelayedLabels()
        for row in range(len(data.said)):
            if row in starts:
                queue.clear()
                t0 = row
            t = row - t0
            a = attention(
                int(data.session_step[row]),
                p["attention_initial"],
                p["fatigue_tau"],
                p["attention_floor"],
            )
            attending = rng.random() < a
            value = int(data.judged[row])
            if value and attending:
                said = label(value, p["consistency"], p["likelihood"], rng)
                if said < 0 and rng.random() < p["positive_bias"]:
                    said = 0 if p.get("bias_mode", "suppress") == "suppress" else 1
                if said:
                    d = draw_delay(
                        rng, p["delay_distribution"], p["delay_min"], p["delay_max"], p["delay_p"]
                    )
                    queue.push(said, t + d)
            out[k, row] = queue.pop(t)
    return out
