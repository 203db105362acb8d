"""Step logs: every step of chosen episodes, in columns, without pickle.

A step log is one ``.npz`` file (numpy's zip of ``.npy`` arrays, read with
``allow_pickle=False``: it never runs code) holding three tables and a header:

``meta``
    UTF-8 JSON (a ``uint8`` array): ``format`` (``"hri-steplog"``), ``version``,
    the scene id and options, the scenario (name, source text), the seed, the tutors
    (id and parameters), the learner id, ``referents`` (names, in the scene's order),
    ``phase_names``, ``kinds``, ``agents`` and ``channels`` (name, delay option, delay).
``steps/*`` -- one row per step (``N`` rows)
    ``episode``, ``t`` (step within the episode, 0-based), ``reward``, ``terminated``,
    ``truncated``, ``act/robot`` (the robot's action as given: an index, or a row of a
    ``Box`` command), ``act/<tutor>/<channel>`` (the tutor's action as given: feedback
    as its index into ``FEEDBACK_VALUES``), ``executed`` (the robot action executed:
    a demonstration replaces the robot's own).
``obs/*`` -- one row per observation (``N + E`` rows: an episode of ``n`` steps has
    ``n + 1`` observations, the first after the reset)
    ``episode``, ``t``, ``phase``, ``phase_name`` (index into ``meta.phase_names``) and
    ``<agent>/<key>`` for every key of every agent's observation: the robot's own state and
    the cues as it perceives them (``robot/point``, ``robot/gaze`` rays, ``robot/feedback``),
    each tutor's privileged view (``tutor_0/target``, ``tutor_0/last_action_optimal``, ...).
    Step row ``i`` of episode ``e`` acted on observation row ``i + e`` and led to
    observation row ``i + e + 1``.
``episodes/*`` -- one row per episode (``E`` rows)
    ``episode``, ``kind`` (index into ``meta.kinds``: demo, practice), ``scene_seed``,
    ``steps``, ``return``, ``success``, ``live`` ``(E, n_tutors)`` (which tutors acted)
    and the effort columns (``effort/pointing``, ...).

Feedback is there twice: as given (``steps/act/tutor_i/feedback``, at the step the tutor
gave it) and as perceived (``obs/robot/feedback``, after the scene's ``feedback_delay``).
:func:`read_step_log` refuses a corrupt or foreign file with one line naming the file and
the key (:class:`StepLogError`). :class:`StepLogWriter` rewrites the file atomically after
each episode, so an interrupted session keeps every finished episode.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hri.errors import HRIError

__all__ = [
    "FORMAT",
    "VERSION",
    "EpisodeRecorder",
    "StepLog",
    "StepLogError",
    "StepLogPlan",
    "feedback_given",
    "parse_episodes",
    "read_step_logs",
    "StepLogWriter",
    "read_step_log",
    "session_meta",
]

FORMAT = "hri-steplog"
VERSION = 1
KINDS = ("demo", "practice")
_TABLES = ("steps", "obs", "episodes")
_REQUIRED = {
    "steps": ("episode", "t", "reward", "terminated", "truncated", "executed"),
    "obs": ("episode", "t", "phase", "phase_name"),
    "episodes": ("episode", "kind", "scene_seed", "steps", "return", "success", "live"),
}


class StepLogError(HRIError, ValueError):
    """A step log that cannot be read: missing, corrupt, foreign or inconsistent."""


def _flat(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f"{prefix}/{k}", v, out)
    else:
        out[prefix] = value


class EpisodeRecorder:
    """Collects one episode's rows from a :class:`~hri.session.TutorSession`.

    Call :meth:`start` after ``session.start_episode`` and :meth:`step` after each
    ``session.step`` (it reads ``session.actions``, ``session.observations`` and
    ``session.infos``); :meth:`finish` returns the episode's columns.
    """

    def __init__(self, phase_names: list[str]) -> None:
        self.phase_names = phase_names  # shared with the writer: grows as names appear

    def _phase(self, info: dict[str, Any]) -> tuple[int, int]:
        name = str(info.get("phase_name", ""))
        if name not in self.phase_names:
            self.phase_names.append(name)
        return int(info.get("phase", -1)), self.phase_names.index(name)

    def _obs_row(self, session: Any) -> dict[str, Any]:
        row: dict[str, Any] = {}
        for agent, obs in session.observations.items():
            _flat(agent, obs, row)
        row["phase"], row["phase_name"] = self._phase(session.infos["robot"])
        return row

    def start(self, session: Any) -> None:
        self.episode = int(session.episode)
        self.kind = session.kind(self.episode)
        self.scene_seed = int(session.scene.np_random_seed or 0)
        self.live = [False] * len(session.scene.possible_agents[1:])
        for agent, _, _ in session._live:
            self.live[int(agent.split("_")[1])] = True
        self.obs_rows = [self._obs_row(session)]
        self.step_rows: list[dict[str, Any]] = []
        self.ret = 0.0

    def step(self, session: Any, reward: float, terminated: bool, truncated: bool) -> None:
        row: dict[str, Any] = {"reward": float(reward)}
        row["terminated"], row["truncated"] = bool(terminated), bool(truncated)
        for agent, act in session.actions.items():
            _flat(f"act/{agent}", 0 if act is None else act, row)
        row["executed"] = int(session.infos["robot"].get("executed_action", -1))
        self.step_rows.append(row)
        self.obs_rows.append(self._obs_row(session))
        self.ret += float(reward)

    def finish(self, session: Any) -> dict[str, dict[str, np.ndarray]]:
        """The episode's three tables (``steps``, ``obs``, ``episodes``) as arrays."""
        n = len(self.step_rows)
        steps = _stack(self.step_rows)
        steps["episode"] = np.full(n, self.episode, np.int32)
        steps["t"] = np.arange(n, dtype=np.int32)
        obs = _stack(self.obs_rows)
        obs["episode"] = np.full(n + 1, self.episode, np.int32)
        obs["t"] = np.arange(n + 1, dtype=np.int32)
        info = session.infos["robot"]
        ep = {
            "episode": np.array([self.episode], np.int32),
            "kind": np.array([KINDS.index(self.kind)], np.int8),
            "scene_seed": np.array([self.scene_seed], np.int64),
            "steps": np.array([n], np.int32),
            "return": np.array([round(self.ret, 10)]),
            "success": np.array([bool(info.get("success", False))]),
            "live": np.array([self.live], bool).reshape(1, len(self.live)),
        }
        for col, value in info.get("effort", {}).items():
            ep[f"effort/{col}"] = np.array([int(value)], np.int64)
        return {"steps": steps, "obs": obs, "episodes": ep}


def _stack(rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    if not rows:
        return {}
    return {k: np.asarray([r[k] for r in rows]) for k in rows[0]}


def session_meta(session: Any, scene_id: str, **extra: Any) -> dict[str, Any]:
    """The header of a step log of ``session`` (a scene ``scene_id``): scene, tutors,
    referents, channels; ``extra`` keys (scenario, seed, learner) are added as given."""
    scene = session.scene
    options = scene.options.model_dump(mode="json")
    channels = [
        {"name": c.name, "delay_option": getattr(c, "delay_option", None)} for c in scene.channels
    ]
    for c in channels:
        c["delay"] = int(options.get(c["delay_option"], 0)) if c["delay_option"] else 0
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "scene": scene_id,
        "scene_options": options,
        "agents": list(scene.possible_agents),
        "tutors": [
            {"agent": f"tutor_{i}", "id": s.name, "params": s.tutor.params.model_dump(mode="json")}
            for i, s in enumerate(session.seats)
        ],
        "referents": list(scene.referent_names()),
        "channels": channels,
        "kinds": list(KINDS),
        "demo_episodes": session.demo_episodes,
    }
    meta.update(extra)
    return meta


@dataclass
class StepLog:
    """A step log in memory: its header and its three tables (see the module docstring)."""

    meta: dict[str, Any]
    steps: dict[str, np.ndarray] = field(default_factory=dict)
    obs: dict[str, np.ndarray] = field(default_factory=dict)
    episodes: dict[str, np.ndarray] = field(default_factory=dict)
    path: Path | None = None

    @property
    def n_episodes(self) -> int:
        return len(self.episodes.get("episode", ()))

    def episode_slices(self) -> list[tuple[slice, slice]]:
        """Per episode, its rows in ``steps`` and in ``obs``."""
        out, start = [], 0
        for e, n in enumerate(self.episodes["steps"].tolist()):
            out.append((slice(start, start + n), slice(start + e, start + e + n + 1)))
            start += n
        return out

    def tutors(self) -> list[dict[str, Any]]:
        return list(self.meta.get("tutors", []))

    def save(self, path: str | Path) -> Path:
        """Write atomically: a reader never sees a half-written file."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {"meta": np.frombuffer(json.dumps(self.meta).encode(), np.uint8)}
        for table in _TABLES:
            for key, value in getattr(self, table).items():
                arrays[f"{table}/{key}"] = value
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        return path


def _concat(parts: list[dict[str, np.ndarray]], table: str, where: str) -> dict[str, np.ndarray]:
    keys = list(parts[0]) if parts else []
    for p in parts[1:]:
        if set(p) != set(keys):  # a tutor that appears in one episode only
            raise StepLogError(f"{where}: {table} columns differ between episodes")
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}


class StepLogWriter:
    """Appends finished episodes to a step log on disk, rewriting it atomically each time."""

    def __init__(self, path: str | Path, meta: dict[str, Any]) -> None:
        self.path = Path(path)
        self.meta = dict(meta)
        self.meta.setdefault("phase_names", [])
        self.parts: list[dict[str, dict[str, np.ndarray]]] = []

    def recorder(self) -> EpisodeRecorder:
        return EpisodeRecorder(self.meta["phase_names"])

    def add(self, tables: dict[str, dict[str, np.ndarray]], *, flush: bool = True) -> None:
        self.parts.append(tables)
        if flush:
            self.flush()

    def log(self) -> StepLog:
        where = str(self.path)
        tables = {t: _concat([p[t] for p in self.parts], t, where) for t in _TABLES}
        return StepLog(self.meta, **tables, path=self.path)

    def flush(self) -> Path:
        return self.log().save(self.path)


def _table_lengths(log: StepLog, where: str) -> None:
    n_eps = log.n_episodes
    n_steps = int(log.episodes["steps"].sum()) if n_eps else 0
    expected = {"steps": n_steps, "obs": n_steps + n_eps, "episodes": n_eps}
    for table, n in expected.items():
        for key, value in getattr(log, table).items():
            if value.ndim == 0 or len(value) != n:
                raise StepLogError(
                    f"{where}: key '{table}/{key}' has {0 if value.ndim == 0 else len(value)} "
                    f"rows, expected {n} (the episodes table counts {n_steps} steps)"
                )


def read_step_log(path: str | Path) -> StepLog:
    """Read a step log; a missing, corrupt or foreign file raises :class:`StepLogError`."""
    path = Path(path)
    where = str(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise StepLogError(f"{where}: no such step log") from None
    except OSError as exc:
        raise StepLogError(f"{where}: cannot read: {exc.strerror or exc}") from None
    if not data.startswith((b"PK\x03\x04", b"PK\x05\x06")):
        # numpy would try it as a pickle and advise allow_pickle=True: never for a log
        raise StepLogError(
            f"{where}: not a step log: not an .npz (zip) archive at all (expected a file "
            "written by hri run --log-steps or hri teach)"
        )
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            files = list(npz.files)
            if "meta" not in files:
                raise StepLogError(
                    f"{where}: not an hri step log (no 'meta' entry; expected a file written by "
                    "hri run --log-steps or hri teach)"
                )
            arrays = {k: npz[k] for k in files}
    except StepLogError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise StepLogError(
            f"{where}: not a readable step log (expected an .npz written by hri run --log-steps "
            f"or hri teach): {type(exc).__name__}: {exc}"
        ) from None
    raw_meta = arrays.pop("meta")
    if raw_meta.dtype.kind == "U" and "hri-demonstrations" in str(raw_meta):
        raise StepLogError(  # the other .npz of this project: its meta is a unicode string
            f"{where}: a demonstrations file (hri segment reads it), not a step log (expected "
            "an .npz written by hri run --log-steps or hri teach)"
        )
    try:
        meta = json.loads(raw_meta.tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError, ValueError) as exc:
        raise StepLogError(f"{where}: key 'meta' is not UTF-8 JSON ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise StepLogError(f"{where}: key 'meta.format' is {found!r}, expected {FORMAT!r}")
    version = meta.get("version")
    if not isinstance(version, int) or not 1 <= version <= VERSION:
        raise StepLogError(
            f"{where}: key 'meta.version' is {version!r}, expected 1..{VERSION} "
            "(a newer hri wrote it?)"
        )
    tables: dict[str, dict[str, np.ndarray]] = {t: {} for t in _TABLES}
    for key, value in arrays.items():
        table, _, column = key.partition("/")
        if table not in tables or not column:
            raise StepLogError(
                f"{where}: unexpected key {key!r} (expected steps/, obs/, episodes/)"
            )
        tables[table][column] = value
    for table, keys in _REQUIRED.items():
        for key in keys:
            if key not in tables[table]:
                raise StepLogError(f"{where}: key '{table}/{key}' is missing")
    log = StepLog(meta, **tables, path=path)
    _table_lengths(log, where)
    return log


def feedback_given(log: StepLog, agent: str) -> np.ndarray:
    """``(N,)`` the feedback values in [-1, 1] tutor ``agent`` gave at each step (its action
    indices decoded with the scene's ``feedback_levels``)."""
    from hri.cues import feedback_value

    levels = int(log.meta.get("scene_options", {}).get("feedback_levels", 1))
    index = log.steps[f"act/{agent}/feedback"].astype(int)
    table = np.array([feedback_value(i, levels) for i in range(2 * levels + 1)])
    if index.size and (index.min() < 0 or index.max() >= len(table)):
        raise StepLogError(
            f"{log.path}: key 'steps/act/{agent}/feedback' has indices outside 0..{len(table) - 1}"
        )
    return table[index]


def read_step_logs(paths: Iterable[str | Path]) -> list[StepLog]:
    """Several logs (files, or directories holding ``*.npz`` step logs)."""
    out = []
    for p in paths:
        p = Path(p)
        files = sorted(p.glob("*.npz")) if p.is_dir() else [p]
        if p.is_dir() and not files:
            raise StepLogError(f"{p}: a directory without step logs (*.npz)")
        out.extend(read_step_log(f) for f in files)
    return out


def parse_episodes(spec: str, where: str = "--log-steps") -> frozenset[int] | None:
    """``"all"`` (None: every episode) or a comma list of episodes and ranges, ``"0-4,60"``."""
    spec = spec.strip()
    if spec == "all":
        return None
    out: set[int] = set()
    try:
        for part in spec.split(","):
            lo, _, hi = part.strip().partition("-")
            first, last = int(lo), int(hi) if hi else int(lo)
            if first < 0 or last < first:
                raise ValueError(part)
            out.update(range(first, last + 1))
    except ValueError:
        raise StepLogError(
            f"{where} {spec!r}: expected 'all' or episodes such as '0-4,60' (0-based, ranges inclusive)"
        ) from None
    return frozenset(out)


@dataclass
class StepLogPlan:
    """Which episodes of a run to log (None: all) and the directory the logs go to
    (one file per run: ``DIR/<run_id>.npz``)."""

    directory: Path
    episodes: frozenset[int] | None = None

    def wants(self, episode: int) -> bool:
        return self.episodes is None or episode in self.episodes

    def path(self, run_id: str) -> Path:
        return Path(self.directory) / f"{run_id}.npz"

    def writer(self, session: Any, scenario: Any, seed: int, run_id: str) -> StepLogWriter:
        source = getattr(scenario, "source", None)
        text = None
        if source is not None and Path(str(source)).is_file():
            text = Path(str(source)).read_text(encoding="utf-8", errors="replace")
        meta = session_meta(
            session,
            scenario.scene.id,
            scenario={"name": scenario.name, "source": str(source), "text": text},
            seed=seed,
            run_id=run_id,
            learner={"id": scenario.learner.id, "params": dict(scenario.learner.params)},
        )
        return StepLogWriter(self.path(run_id), meta)


def run_scenario_logged(
    scenario: Any, seed: int, *, step_log_dir: str, step_log_episodes: str = "all", **kwargs: Any
) -> Any:
    """:func:`hri.runner.run_scenario` writing a step log to ``step_log_dir/RUN.npz``
    (episodes ``step_log_episodes``): the run function of ``hri eval --log-steps``."""
    from hri.runner import run_scenario

    plan = StepLogPlan(Path(step_log_dir), parse_episodes(step_log_episodes))
    return run_scenario(scenario, seed, step_log=plan, **kwargs)
