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
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hri import registry
from hri.errors import HRIError
from hri.learner_api import demo_features
from hri.make import scene_factory
from hri.scenario import Scenario, TutorSpec
from hri.scenes.base import CHANNELS, tutor_id
from hri.tutor_api import NO_CUE, body_options_of

__all__ = ["COLUMNS", "RunResult", "episodes_to_criterion", "run_scenario"]

#: the columns every episode row has, in order (learner stats may add more)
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
CHANNEL_KEYS = {"demo": "demo", "point": "point", "gaze": "gaze", "feedback": "feedback"}


@dataclass
class RunResult:
    rows: list[dict[str, Any]]
    summary: dict[str, Any]
    demos: list[dict[str, np.ndarray]] = field(default_factory=list)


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


def _active(spec: TutorSpec, kind: str, episode: int) -> bool:
    if spec.when not in ("always", kind):
        return False
    if episode < spec.from_episode:
        return False
    return spec.until_episode is None or episode < spec.until_episode


def _allowed_channels(spec: TutorSpec, declared: frozenset[str], kind: str) -> set[str]:
    if kind == "demo":
        chosen = (
            spec.demo_channels
            if spec.demo_channels is not None
            else sorted(declared - {"feedback"})
        )
    else:
        chosen = (
            spec.practice_channels
            if spec.practice_channels is not None
            else sorted(declared - {"demo"})
        )
    return set(chosen) & set(declared)


def _mask(action: dict[str, Any], allowed: set[str]) -> dict[str, int]:
    out = dict(NO_CUE)
    for ch in allowed:
        out[ch] = int(action[ch])
    return out


def run_scenario(
    scenario: Scenario,
    seed: int,
    *,
    run_id: str | None = None,
    on_episode: Callable[[dict[str, Any]], None] | None = None,
    frame_sink: list[np.ndarray] | None = None,
    film_episode: int | None = None,
    learner: Any = None,
) -> RunResult:
    """Run every episode of ``scenario`` with ``seed``; deterministic in both.

    ``on_episode(row)`` is called after each episode (progress bars).
    ``frame_sink`` collects ``rgb_array`` frames of episode ``film_episode``.
    ``learner``: an already set-up learner to go on training (a curriculum's next stage,
    :mod:`hri.curriculum`); None builds and sets up the scenario's own.
    """
    run_id = run_id or f"{scenario.name}-s{seed}"
    root = np.random.SeedSequence(seed)
    scene_ss, tutor_ss, learner_ss = root.spawn(3)
    budget = scenario.budget
    n_episodes = budget.demo_episodes + budget.practice_episodes
    scene_seeds = scene_ss.generate_state(n_episodes, dtype=np.uint32)

    tutor_classes = [registry.load("hri.tutors", t.id) for t in scenario.tutors]
    tutors = [cls(**t.params) for cls, t in zip(tutor_classes, scenario.tutors, strict=True)]
    tutor_streams = tutor_ss.spawn(len(tutors))

    options = dict(scenario.scene.options)
    options["n_tutors"] = len(tutors)
    if budget.max_steps is not None:
        options["max_cycles"] = budget.max_steps
    if frame_sink is not None:
        options["render_mode"] = "rgb_array"
    factory = scene_factory(scenario.scene.id)
    if tutors:
        bodies = [
            body_options_of(t, spec.id) for t, spec in zip(tutors, scenario.tutors, strict=True)
        ]
        defaults = {**getattr(factory, "presets", {}), **options}
        for key in ("point_noise", "gaze_noise"):
            if any(key in b for b in bodies):
                base = defaults.get(key, factory.options_model().model_fields[key].default)
                per = base if isinstance(base, list) else [base] * len(tutors)
                options[key] = [float(b.get(key, per[i])) for i, b in enumerate(bodies)]
    scene = factory(**options)

    if learner is None:
        learner_cls = registry.load("hri.learners", scenario.learner.id)
        learner = learner_cls(**scenario.learner.params)
        learner.setup(
            scene.observation_space("robot"),
            scene.action_space("robot"),
            np.random.default_rng(learner_ss),
        )
    if getattr(
        learner, "requires_model", False
    ):  # planners for textbook checks, given the exact model
        if not hasattr(scene, "model_arrays"):
            raise HRIError(
                f"learner {scenario.learner.id!r} needs a scene with an exact model; {scenario.scene.id!r} has none"
            )
        learner.set_model(*scene.model_arrays(), scene.discount)

    rows: list[dict[str, Any]] = []
    demos: list[dict[str, np.ndarray]] = []
    for episode in range(n_episodes):
        kind = "demo" if episode < budget.demo_episodes else "practice"
        obs, infos = scene.reset(seed=int(scene_seeds[episode]))
        live = []
        for i, (tutor, spec, stream) in enumerate(
            zip(tutors, scenario.tutors, tutor_streams, strict=True)
        ):
            if _active(spec, kind, episode):
                tutor.reset(np.random.default_rng(stream.spawn(1)[0]))
                live.append((i, tutor, _allowed_channels(spec, frozenset(tutor.channels), kind)))
        learner.start_episode(obs["robot"])
        filming = frame_sink is not None and episode == film_episode
        if filming:
            frame_sink.append(scene.render())
        # a demonstration episode records what the robot did, to score segmentations
        recording = kind == "demo" and "position" in obs["robot"]
        feats = [demo_features(obs["robot"])] if recording else []
        phases = [infos["robot"]["phase"]] if recording else []
        ret, steps, success = 0.0, 0, False
        while scene.agents:
            actions: dict[str, Any] = {"robot": int(learner.act(obs["robot"]))}
            for i, tutor, allowed in live:
                actions[tutor_id(i)] = _mask(tutor.act(obs[tutor_id(i)]), allowed)
            for i in range(len(tutors)):
                actions.setdefault(tutor_id(i), dict(NO_CUE))
            obs, rewards, terms, truncs, infos = scene.step(actions)
            info = infos["robot"]
            ret += rewards["robot"]
            steps += 1
            success = bool(info["success"])
            learner.observe(
                obs["robot"],
                rewards["robot"],
                terms["robot"],
                truncs["robot"],
                {"executed_action": info["executed_action"], "step": info["step"]},
            )
            if filming:
                frame_sink.append(scene.render())
            if recording:
                feats.append(demo_features(obs["robot"]))
                phases.append(info["phase"])
        learner.end_episode()
        for _, tutor, _ in live:
            tutor.end_episode()
        if recording:
            demos.append({"features": np.array(feats), "phases": np.array(phases)})
        row = {
            "run_id": run_id,
            "scenario": scenario.name,
            "scene": scenario.scene.id,
            "tutor": scenario.tutor_label(),
            "learner": scenario.learner.id,
            "seed": seed,
            "episode": episode,
            "kind": kind,
            "return": round(ret, 10),
            "success": int(success),
            "steps": steps,
            **info["effort"],
        }
        for key, value in learner.stats().items():  # never let a stat overwrite a standard column
            row[key if key not in row else f"learner_{key}"] = value
        rows.append(row)
        if on_episode is not None:
            on_episode(row)
        # the first window to reach the criterion is the last one: checking it suffices
        if budget.stop_at_criterion and reached_criterion(rows):
            break
    scene.close()
    seg = _score_segmentation(learner, demos)
    for row in rows:
        row.update(seg)
    summary = summarise_run(rows)
    summary.update(seg)
    return RunResult(rows, summary, demos)


def _score_segmentation(learner: Any, demos: list[dict[str, np.ndarray]]) -> dict[str, float]:
    """Score the learner's segmentation of its demonstrations against the scene's
    ground-truth phases (the learner never sees them): boundary F1 within 2 steps
    and the adjusted Rand index, pooled over demonstrations."""
    segment = getattr(learner, "demo_segmentation", None)
    if segment is None or not demos:
        return {}
    labels = segment()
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
