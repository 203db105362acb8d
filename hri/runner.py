"""The run loop: one scenario, one seed -> one row per episode.

Seeding: the run's seed is the root of a :class:`numpy.random.SeedSequence`
from which the scene's reset seeds, each tutor's per-episode generator and the
learner's generator are spawned, so a run is a pure function of
``(scenario, seed)`` whichever process or worker runs it.

Protocol: ``budget.demo_episodes`` demonstration episodes come first (tutors
may demonstrate, point and look; no feedback by default), then
``budget.practice_episodes`` practice episodes (the robot acts; tutors may
point, look and give feedback; no demonstrations by default). A tutor's
``when``/``from_episode``/``until_episode`` and ``*_channels`` keys change that.

The tutors, their bodies, schedules, masks and seeds are a
:class:`~hri.session.TutorSession` (the one :func:`hri.as_gymnasium` uses); this
module adds the learner and the results: one row per episode, the segmentation
score of the demonstrations, the run's summary.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from hri import registry
from hri.errors import HRIError, ScenarioError
from hri.learner_api import Learner, demo_features
from hri.scenario import Scenario
from hri.scenes.bodies import CHANNELS
from hri.scenes.spec import validation_message
from hri.session import TutorSession

__all__ = ["COLUMNS", "RunResult", "episodes_to_criterion", "run_scenario"]

#: the columns every episode row has, in order (plugin channels' effort and learner
#: stats may add more)
COLUMNS = (
    "run_id",
    "scenario",
    "scene",
    "tutor",
    "learner",
    "seed",
    "episode",
    "kind",
    "return",
    "success",
    "steps",
    *CHANNELS,
)


@dataclass
class RunResult:
    rows: list[dict[str, Any]]
    summary: dict[str, Any]
    demos: list[dict[str, np.ndarray]] = field(default_factory=list)
    #: wall seconds of the run, where its caller timed it (a curriculum's stage), else None
    seconds: float | None = None


def episodes_to_criterion(
    success: list[int] | np.ndarray, window: int = 20, rate: float = 0.95
) -> int | None:
    """Episodes needed until the success rate over the last ``window`` episodes
    first reaches ``rate`` (the count includes that window); None if never."""
    s = np.asarray(success, dtype=float)
    if s.size < window:
        return None
    rolling = np.convolve(s, np.ones(window), "valid") / window
    hits = np.flatnonzero(rolling >= rate - 1e-12)
    return int(hits[0] + window) if hits.size else None


def reached_criterion(rows: list[dict[str, Any]], window: int = 20, rate: float = 0.95) -> bool:
    """Whether the last ``window`` rows reach the success ``rate`` (see :func:`episodes_to_criterion`)."""
    if len(rows) < window:
        return False
    return sum(r["success"] for r in rows[-window:]) / window >= rate - 1e-12


def run_scenario(
    scenario: Scenario,
    seed: int,
    *,
    run_id: str | None = None,
    on_episode: Callable[[dict[str, Any]], None] | None = None,
    frame_sink: list[np.ndarray] | None = None,
    film_episode: int | None = None,
    learner: Learner | None = None,
    step_log: Any = None,
) -> RunResult:
    """Run every episode of ``scenario`` with ``seed``; deterministic in both.

    ``on_episode(row)`` is called after each episode (progress bars).
    ``frame_sink`` collects ``rgb_array`` frames of episode ``film_episode``.
    ``learner``: an already set-up learner to go on training (a curriculum's next stage,
    :mod:`hri.curriculum`); None builds and sets up the scenario's own.
    ``step_log``: a :class:`hri.steplog.StepLogPlan` -- the episodes to log and where.
    """
    run_id = run_id or f"{scenario.name}-s{seed}"
    render = {"render_mode": "rgb_array"} if frame_sink is not None else {}
    session = TutorSession.from_scenario(scenario, **render)
    learner_seed = session.seed(seed)
    if learner is None:
        learner = make_learner(scenario, session.scene, learner_seed)
    _give_model(learner, scenario, session.scene)
    budget = scenario.budget
    rows: list[dict[str, Any]] = []
    demos: list[dict[str, np.ndarray]] = []
    writer = step_log.writer(session, scenario, seed, run_id) if step_log else None
    for episode in range(budget.demo_episodes + budget.practice_episodes):
        film = frame_sink if episode == film_episode else None
        rec = writer.recorder() if writer and step_log.wants(episode) else None
        row, demo = _run_episode(session, learner, episode, film, rec)
        if rec is not None:
            writer.add(rec.finish(session), flush=False)
        rows.append(_row(scenario, run_id, seed, episode, session.kind(episode), row, learner))
        if demo is not None:
            demos.append(demo)
        if on_episode is not None:
            on_episode(rows[-1])
        # the first window to reach the criterion is the last one: checking it suffices
        if budget.stop_at_criterion and reached_criterion(rows):
            break
    session.close()
    if writer is not None:
        writer.flush()
    seg = _score_segmentation(learner, demos)
    for row in rows:
        row.update(seg)
    summary = summarise_run(rows)
    summary.update(seg)
    return RunResult(rows, summary, demos)


def make_learner(scenario: Scenario, scene: Any, seed: np.random.SeedSequence) -> Learner:
    """The scenario's learner, set up on the robot's spaces."""
    cls = registry.load("hri.learners", scenario.learner.id)
    try:  # a Scenario built in Python (model_validate) has not had its params checked
        learner = cls(**scenario.learner.params)
    except ValidationError as exc:
        allowed = list(cls.Params.model_fields)
        message = validation_message(exc, allowed, prefix="learner.params.", word="parameter")
        raise ScenarioError(f"{scenario.source}: {message}") from None
    try:
        learner.setup(
            scene.observation_space("robot"),
            scene.action_space("robot"),
            np.random.default_rng(seed),
        )
    except (ValueError, TypeError) as exc:  # a learner that cannot work on this scene
        raise ScenarioError(
            f"{scenario.source}: learner: {scenario.learner.id!r} cannot learn in scene "
            f"{scenario.scene.id!r}: {exc}"
        ) from None
    return learner


def _give_model(learner: Learner, scenario: Scenario, scene: Any) -> None:
    """Hand a planner (``requires_model``) the scene's exact model."""
    if learner.requires_model:  # planners for textbook checks, given the exact model
        if not hasattr(scene, "model_arrays"):
            raise HRIError(
                f"learner {scenario.learner.id!r} needs a scene with an exact model; "
                f"{scenario.scene.id!r} has none"
            )
        learner.set_model(*scene.model_arrays(), scene.discount)


def _run_episode(
    session: TutorSession,
    learner: Learner,
    episode: int,
    film: list[np.ndarray] | None,
    rec: Any = None,
) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """One episode: the episode's figures, and what a demonstration episode recorded;
    ``rec`` (a :class:`hri.steplog.EpisodeRecorder`) records every step."""
    obs, _ = session.start_episode(episode)
    if rec is not None:
        rec.start(session)
    learner.start_episode(obs)
    if film is not None:
        if hasattr(film, "start"):  # a hri.film.Film: may take its own frames from the physics
            film.start(session.scene)
        film.append(session.scene.render())
    # a demonstration episode records what the robot did, to score segmentations
    recording = session.kind(episode) == "demo" and "position" in obs
    feats = [demo_features(obs)] if recording else []
    phases = [session.infos["robot"]["phase"]] if recording else []
    ret, steps = 0.0, 0
    # nothing watches the steps: a learner may play a tutor-free episode at once
    model = session.episode_model() if film is None and rec is None and not recording else None
    if model is not None and learner.run_episode(model):
        session.finish_episode_model(model)
        ret, steps = model.ret, model.t
    while not session.done:
        obs, reward, terminated, truncated, info = session.step(learner.act(obs))
        ret += reward
        steps += 1
        learner.observe(obs, reward, terminated, truncated, info)
        if rec is not None:
            rec.step(session, reward, terminated, truncated)
        if film is not None:
            film.append(session.scene.render())
        if recording:
            feats.append(demo_features(obs))
            phases.append(session.infos["robot"]["phase"])
    learner.end_episode()
    session.end_episode()
    full = session.infos["robot"]
    row = {"return": round(ret, 10), "success": int(bool(full["success"])), "steps": steps}
    row.update(full["effort"])
    demo = {"features": np.array(feats), "phases": np.array(phases)} if recording else None
    return row, demo


def _row(
    scenario: Scenario,
    run_id: str,
    seed: int,
    episode: int,
    kind: str,
    figures: dict[str, Any],
    learner: Learner,
) -> dict[str, Any]:
    row = {
        "run_id": run_id,
        "scenario": scenario.name,
        "scene": scenario.scene.id,
        "tutor": scenario.tutor_label(),
        "learner": scenario.learner.id,
        "seed": seed,
        "episode": episode,
        "kind": kind,
        **figures,
    }
    for key, value in learner.stats().items():  # never let a stat overwrite a standard column
        row[key if key not in row else f"learner_{key}"] = value
    return row


def _score_segmentation(learner: Learner, demos: list[dict[str, np.ndarray]]) -> dict[str, float]:
    """Score the learner's segmentation of its demonstrations against the scene's
    ground-truth phases (the learner never sees them): boundary F1 within 2 steps
    and the adjusted Rand index, pooled over demonstrations."""
    if not demos:
        return {}
    labels = learner.demo_segmentation()
    if not labels or len(labels) != len(demos):
        return {}
    from hri.metrics import segmentation_report

    rep = segmentation_report(labels, [d["phases"] for d in demos], tol=2)
    return {"seg_f1": round(rep["f1"], 6), "seg_ari": round(rep["ari"], 6)}


def summarise_run(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Figures of one run: final success rate, episodes to criterion, tutor effort."""
    success = [r["success"] for r in rows]
    practice = [r for r in rows if r["kind"] == "practice"]
    last = practice[-20:] if practice else rows[-20:]
    etc = episodes_to_criterion(success)
    return {
        "episodes": len(rows),
        "final_success_rate": float(np.mean([r["success"] for r in last])) if last else math.nan,
        "final_return": float(np.mean([r["return"] for r in last])) if last else math.nan,
        "episodes_to_criterion": etc,
        "effort": {c: int(sum(r[c] for r in rows)) for c in CHANNELS},
    }
