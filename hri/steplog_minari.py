"""Step logs as a Minari dataset (the robot's view), for offline-RL and imitation tools.

Each logged episode becomes one Minari episode: the robot's observations (``n + 1``, the
scene's robot observation space), the actions *executed* (a demonstration's action where
the tutor drove the robot, so demonstrations are imitation data), rewards,
terminations, truncations, and infos ``demonstrated`` (0/1 per observation), ``phase``
and ``feedback_given`` (the tutors' feedback values in {-1, 0, +1} at each observation,
0 at the reset). Needs ``pip install "hri-sim[minari]"``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from hri.errors import HRIError
from hri.steplog import KINDS, StepLog, feedback_given

__all__ = ["export_minari"]


def _need_minari() -> Any:
    try:
        import minari
        from minari.data_collector import EpisodeBuffer
    except ImportError:
        raise HRIError(
            'exporting to Minari needs the optional extra: pip install "hri-sim[minari]"'
        ) from None
    return minari, EpisodeBuffer


def _robot_spaces(log: StepLog) -> tuple[Any, Any]:
    from hri.make import scene_factory

    options = dict(log.meta["scene_options"])
    options.pop("render_mode", None)
    scene = scene_factory(log.meta["scene"])(**options)
    try:
        return scene.observation_space("robot"), scene.action_space("robot")
    finally:
        scene.close()


def _feedback_given(log: StepLog) -> np.ndarray:
    """``(N,)`` every tutor's feedback summed per step, decoded once per log (per episode,
    it decoded the whole log again: quadratic in the episodes)."""
    total = np.zeros(len(log.steps["reward"]), np.float32)
    for t in log.tutors():
        if f"act/{t['agent']}/feedback" in log.steps:
            total += feedback_given(log, t["agent"])
    return total


def check_dataset_id(dataset_id: str) -> None:
    """A well-formed Minari id that no local dataset has yet, or an :class:`HRIError` saying
    which (checked before any step log is read: Minari refuses to override a dataset)."""
    _need_minari()
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.storage.datasets_root_dir import get_dataset_path

    try:
        parse_dataset_id(dataset_id)
    except ValueError:
        raise HRIError(
            f"--id {dataset_id!r}: not a Minari dataset id; expected "
            "(namespace/)name-v(version), e.g. 'hri/fetch/teach-v0'"
        ) from None
    where = get_dataset_path(dataset_id)
    if where.exists():
        raise HRIError(
            f"--id {dataset_id!r}: a Minari dataset of that id exists already ({where}); "
            "choose another name or version (Minari does not override one)"
        )


def export_minari(
    logs: Sequence[StepLog], dataset_id: str, *, kinds: Sequence[str] = KINDS, **metadata: Any
) -> Any:
    """Create the Minari dataset ``dataset_id`` from the episodes of ``kinds`` in ``logs``
    (every log of one scene); returns the :class:`minari.MinariDataset`. ``metadata``:
    extra arguments of :func:`minari.create_dataset_from_buffers` (author, description...)."""
    minari, EpisodeBuffer = _need_minari()
    check_dataset_id(dataset_id)
    if not logs:
        raise HRIError("no step logs to export")
    scenes = {log.meta["scene"] for log in logs}
    if len(scenes) > 1:
        raise HRIError(f"step logs of several scenes {sorted(scenes)}: export one scene at a time")
    obs_space, act_space = _robot_spaces(logs[0])
    wanted = {KINDS.index(k) for k in kinds}
    buffers, eid = [], 0
    for log in logs:
        robot_keys = [k for k in log.obs if k.startswith("robot/")]
        feedback = _feedback_given(log)
        for e, (steps, obs) in enumerate(log.episode_slices()):
            if int(log.episodes["kind"][e]) not in wanted or steps.stop == steps.start:
                continue
            observations = {k.split("/", 1)[1]: log.obs[k][obs] for k in robot_keys}
            buffers.append(
                EpisodeBuffer(
                    id=eid,
                    seed=int(log.episodes["scene_seed"][e]),
                    observations=observations,
                    actions=log.steps["executed"][steps].astype(np.int64),
                    rewards=log.steps["reward"][steps].tolist(),
                    terminations=log.steps["terminated"][steps].tolist(),
                    truncations=log.steps["truncated"][steps].tolist(),
                    infos={
                        "demonstrated": log.obs["robot/demonstrated"][obs].astype(np.int64),
                        "phase": log.obs["phase"][obs].astype(np.int64),
                        # one row per observation: none before the first step
                        "feedback_given": np.concatenate([[0.0], feedback[steps]]).astype(
                            np.float32
                        ),
                    },
                )
            )
            eid += 1
    if not buffers:
        raise HRIError(f"no episodes of kind {list(kinds)} in the step logs")
    metadata.setdefault("algorithm_name", "hri step log")
    metadata.setdefault(
        "description", f"hri {next(iter(scenes))}: the robot's view, executed actions"
    )
    with warnings.catch_warnings():  # advice about metadata we leave to the user's metadata
        for text in (
            "`code_permalink` is set to None",
            "`author",
            "env_spec is None",
            "`eval_env` is set to None",
        ):
            warnings.filterwarnings("ignore", message=text, category=UserWarning)
        return minari.create_dataset_from_buffers(
            dataset_id,
            buffers,
            observation_space=obs_space,
            action_space=act_space,
            **metadata,
        )
