"""Demonstrations: record them in the grid scene, save and load them.

A *demonstration* here is what a learner records while a tutor drives it
(kinesthetic teaching): per step, the robot's own features and the action that
was executed. For scoring only, the recorder also keeps the scene's
ground-truth phase of every step and the tutor's set of optimal actions; a
learner must never fit on those.

Recording (:func:`record_grid_demos`) uses a tiny oracle demonstrator written
here, independent of the ``tutors`` package (agents never import tutors): each
step it reads the privileged tutor observation's ``optimal_actions`` mask and
drives the robot through the tutor's ``demo`` channel (``demo = a + 1``),
choosing uniformly among the optimal actions with its own generator. Two
imperfections can be switched on: random actions at a given rate, and
hesitations (extra ``wait`` steps inserted at a given rate).

Step convention: row ``t`` of a recorded demonstration is the state the robot
was in *before* action ``t`` (``features[t]``), the ground-truth phase of that
state (``phases[t]``), and the executed action (``actions[t]``). The terminal
state is not a row, so the scene's one-step ``done`` phase never appears.

Saving and loading (:func:`save_demos`, :func:`load_demos`) use an open format,
a NumPy ``.npz`` archive with no pickled objects; see ``docs/demonstrations.md``.
"""

from __future__ import annotations

import json
import math
import re
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from hri.errors import HRIError
from hri.learner_api import demo_features

__all__ = [
    "FORMAT_VERSION",
    "GRID_FEATURES",
    "DemoFileError",
    "GridDemos",
    "grid_observation_features",
    "load_demos",
    "record_grid_demos",
    "save_demos",
]

#: names of the columns of a grid demonstration's ``features``
GRID_FEATURES = ("x", "y", "holding")
#: version of the on-disk format written by :func:`save_demos`
FORMAT_VERSION = 1
_WAIT = 0
_MOVE_ACTIONS = (0, 1, 2, 3, 4)  # wait, north, south, west, east


class DemoFileError(HRIError, ValueError):
    """A demonstrations file that cannot be read: names the file and what is expected."""


@dataclass
class GridDemos:
    """Demonstrations recorded in a grid scene.

    Attributes
    ----------
    features : list of ``(n_steps_i, 3)`` float arrays
        Per step ``x``, ``y`` (cell coordinates) and ``holding`` (1.0 while the
        robot holds an object, else 0.0), see :data:`GRID_FEATURES`.
    phases : list of ``(n_steps_i,)`` int arrays
        Ground-truth task phase of each step (scoring only).
    actions : list of ``(n_steps_i,)`` int arrays
        Executed robot action of each step (0 wait .. 6 place).
    optimal : list of ``(n_steps_i, 7)`` bool arrays
        The tutor's optimal-action mask in each step's state (scoring only).
    observations : list of ``(n_steps_i, f)`` float arrays
        A fuller state vector for behavioural cloning: ``x, y, holding`` then
        the ``x, y`` of every object (``-1`` where not visible).
    success : ``(n,)`` bool array
        Whether each demonstration completed the task.
    meta : dict
        ``scene_id``, ``scene_options``, ``seed``, ``feature_names`` and the
        demonstrator settings; JSON-serialisable.
    """

    features: list[np.ndarray]
    phases: list[np.ndarray]
    actions: list[np.ndarray]
    optimal: list[np.ndarray]
    observations: list[np.ndarray]
    success: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.features)


def grid_observation_features(obs: Mapping[str, Any]) -> np.ndarray:
    """``(3 + 2 * n_objects,)`` state vector of a grid robot observation, for behavioural cloning.

    ``x, y, holding`` (1.0 while holding anything), then ``x, y`` of each
    object as the robot sees it (``-1`` where not visible). Uses only what the
    robot perceives.
    """
    return _robot_state(obs)[1]


def _robot_state(obs: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """``(features (3,), observation (3 + 2 * n_objects,))`` of one robot observation."""
    feats = demo_features(obs)
    objects = np.asarray(obs["objects"], dtype=float)[:, :2].ravel()
    return feats, np.concatenate([feats, objects])


def _choose(
    optimal: np.ndarray,
    rng: np.random.Generator,
    noise: float,
    noise_pool: np.ndarray,
) -> int:
    """The oracle demonstrator's action: random with probability ``noise``, else optimal."""
    if noise > 0 and rng.random() < noise:
        return int(rng.choice(noise_pool))
    return int(rng.choice(np.flatnonzero(optimal)))


def record_grid_demos(
    scene_id: str,
    n: int,
    seed: int,
    scene_options: Mapping[str, Any] | None = None,
    noise: float = 0.0,
    hesitation: float = 0.0,
    noise_actions: Literal["moves", "all"] = "moves",
    max_steps: int | None = None,
) -> GridDemos:
    """Record ``n`` demonstrations of an oracle demonstrator in a grid scene.

    Parameters
    ----------
    scene_id
        A grid scene id, e.g. ``"grid/sort-v0"``.
    n
        Number of demonstrations (episodes).
    seed
        Seeds everything: episode ``i`` resets the scene with a seed and drives
        it with a generator both spawned from ``numpy.random.SeedSequence(seed)``.
    scene_options
        Extra scene options (``layout``, ``n_objects``, ``max_cycles``, ...).
        One tutor is always used (``n_tutors=1``) because it drives the robot.
    noise
        Probability, per step, that the demonstrator takes a uniformly random
        action from ``noise_actions`` instead of an optimal one.
    hesitation
        Probability, per step, of an extra ``wait`` (a hesitation) before the
        demonstrator acts; a hesitation is a step of its own.
    noise_actions
        ``"moves"``: random actions are wait or one of the four moves (a
        demonstrator that wanders); ``"all"``: any of the 7 actions, so a
        random ``place`` can drop the carried object.
    max_steps
        Stop a demonstration after this many steps (default: the scene's
        ``max_cycles``).

    Returns
    -------
    GridDemos
    """
    from hri import make  # local: keep `import agents` light

    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    for name, rate in (("noise", noise), ("hesitation", hesitation)):
        if not 0.0 <= rate < 1.0:
            raise ValueError(f"{name} must be in [0, 1), got {rate}")
    if noise_actions not in ("moves", "all"):
        raise ValueError(f"noise_actions must be 'moves' or 'all', got {noise_actions!r}")
    options = {**dict(scene_options or {}), "n_tutors": 1}
    env = make(scene_id, **options)
    n_actions = env.action_space("robot").n
    pool = np.arange(n_actions) if noise_actions == "all" else np.array(_MOVE_ACTIONS)
    limit = max_steps if max_steps is not None else env.options.max_cycles
    children = np.random.SeedSequence(seed).spawn(n)

    out = GridDemos([], [], [], [], [], np.zeros(n, dtype=bool))
    for i, child in enumerate(children):
        scene_seed = int(child.generate_state(1)[0])
        rng = np.random.default_rng(child.spawn(1)[0])
        obs, infos = env.reset(seed=scene_seed)
        feats, phases, acts, opts, fulls = [], [], [], [], []
        done = False
        while not done and len(acts) < limit:
            optimal = np.asarray(obs["tutor_0"]["optimal_actions"], dtype=bool)
            if hesitation > 0 and rng.random() < hesitation:
                action = _WAIT
            else:
                action = _choose(optimal, rng, noise, pool)
            f, full = _robot_state(obs["robot"])
            feats.append(f)
            fulls.append(full)
            phases.append(int(infos["robot"]["phase"]))
            opts.append(optimal)
            tutor = {"point": 0, "gaze": 0, "feedback": 1, "demo": action + 1}
            obs, _, terms, truncs, infos = env.step({"robot": 0, "tutor_0": tutor})
            acts.append(int(infos["robot"]["executed_action"]))
            done = bool(terms["robot"] or truncs["robot"])
            out.success[i] = bool(infos["robot"]["success"])
        out.features.append(np.array(feats, dtype=float).reshape(-1, len(GRID_FEATURES)))
        out.phases.append(np.array(phases, dtype=np.int64))
        out.actions.append(np.array(acts, dtype=np.int64))
        out.optimal.append(np.array(opts, dtype=bool).reshape(-1, n_actions))
        out.observations.append(np.array(fulls, dtype=float))
    env.close()
    out.meta = {
        "scene_id": scene_id,
        "scene_options": options,
        "seed": int(seed),
        "feature_names": list(GRID_FEATURES),
        "demonstrator": {
            "kind": "oracle",
            "noise": noise,
            "hesitation": hesitation,
            "noise_actions": noise_actions,
        },
    }
    return out


# -- the file format ------------------------------------------------------------------


def save_demos(
    path: str | Path,
    demos: Sequence[np.ndarray],
    phases: Sequence[np.ndarray] | None = None,
    meta: Mapping[str, Any] | None = None,
) -> Path:
    """Write demonstrations to ``path`` (``.npz``, no pickles; see docs/demonstrations.md).

    Parameters
    ----------
    demos
        ``n`` arrays, each ``(n_steps_i, n_features)`` float; all with the same
        ``n_features``.
    phases
        Optional ``n`` arrays, each ``(n_steps_i,)`` int: ground-truth phases.
    meta
        JSON-serialisable metadata (scene id, feature names, seed, ...); for a
        :class:`GridDemos` (what ``record_grid_demos`` returns), its own ``meta`` by default.

    Returns
    -------
    The path written (NumPy adds ``.npz`` if it is missing; the returned path has it).
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    if isinstance(demos, GridDemos):  # what record_grid_demos returns: features, phases, meta
        if meta is None:
            meta = demos.meta
        demos, phases = demos.features, demos.phases if phases is None else phases
    demos = [np.asarray(d, dtype=float) for d in demos]
    if not demos:
        raise ValueError("save_demos needs at least one demonstration")
    widths = {d.shape[1] if d.ndim == 2 else -1 for d in demos}
    if len(widths) != 1 or -1 in widths:
        raise ValueError(
            f"every demonstration must be 2-D (n_steps, n_features) with one n_features; got shapes {[d.shape for d in demos]}"
        )
    arrays: dict[str, np.ndarray] = {f"features_{i}": d for i, d in enumerate(demos)}
    if phases is not None:
        if len(phases) != len(demos):
            raise ValueError(f"got {len(demos)} demonstrations but {len(phases)} phase arrays")
        for i, (d, p) in enumerate(zip(demos, phases, strict=True)):
            p = np.asarray(p, dtype=np.int64)
            if p.shape != (len(d),):
                raise ValueError(f"phases {i} has shape {p.shape}, expected ({len(d)},)")
            arrays[f"phases_{i}"] = p
    header = {
        "format": "hri-demonstrations",
        "version": FORMAT_VERSION,
        "n_demos": len(demos),
        "has_phases": phases is not None,
        "meta": dict(meta or {}),
    }
    try:
        text = json.dumps(header)
    except TypeError as exc:
        raise ValueError(f"meta must be JSON-serialisable: {exc}") from None
    arrays["meta"] = np.array(text)
    np.savez(path, **arrays)
    return path


#: limits of :func:`load_demos`, checked on each member's header before anything is decompressed
MAX_DEMOS = 100_000
MAX_DEMO_FEATURES = 1_000
MAX_DEMO_VALUES = 50_000_000  # all features_<i> together (400 MB as float64)
MAX_META_CHARS = 1_000_000
_MEMBER_RE = re.compile(r"^(meta|(features|phases)_(0|[1-9][0-9]{0,5}))\.npy$")


def _npy_header(zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> tuple[tuple[int, ...], np.dtype]:
    """The shape and dtype a member's ``.npy`` header declares (reads only the header),
    checked against the member's uncompressed size so the header cannot understate it."""
    with zf.open(info) as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):
            shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise ValueError(f"unsupported .npy version {version}")
        offset = fh.tell()
    if dtype.hasobject:
        raise ValueError("holds Python objects (pickles are never read)")
    if any(n < 0 for n in shape):
        raise ValueError(f"declares the shape {shape}")
    expected = offset + math.prod(shape) * dtype.itemsize
    if info.file_size != expected:
        raise ValueError(
            f"declares shape {shape} of {dtype} ({expected} bytes) but holds {info.file_size} bytes"
        )
    return tuple(shape), dtype


def _read_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    with zf.open(info) as fh:
        return np.lib.format.read_array(fh, allow_pickle=False)


def load_demos(
    path: str | Path,
) -> tuple[list[np.ndarray], list[np.ndarray] | None, dict[str, Any]]:
    """Read a file written by :func:`save_demos`.

    Before anything is decompressed, every member's name and its ``.npy``
    header (shape, dtype, size) are checked: only ``meta``, ``features_<i>``
    and ``phases_<i>`` for ``i < n_demos``, at most :data:`MAX_DEMOS`
    demonstrations of at most :data:`MAX_DEMO_FEATURES` features and
    :data:`MAX_DEMO_VALUES` values in all; then only those members are read.

    Returns
    -------
    demos : list of ``(n_steps_i, n_features)`` float arrays, ``n_steps_i >= 1``, all finite
    phases : list of ``(n_steps_i,)`` int arrays, or None when the file has none
    meta : dict, the metadata given to :func:`save_demos`

    Raises
    ------
    DemoFileError
        (a ``ValueError``) naming the file, the member and what was expected, for a
        missing, corrupt, foreign or oversized file, or an empty demonstration (NaN/inf values
        are kept: dropouts, which the segmenter fills).
    """
    path = Path(path)
    expected = "an .npz archive written by agents.imitation.demos.save_demos (arrays features_<i>, phases_<i>, meta)"

    def bad(why: str) -> DemoFileError:
        return DemoFileError(f"{path}: {why}; expected {expected}")

    if not path.is_file():
        raise bad("no such file")
    try:
        # open the file ourselves: a corrupt zip must not leak its handle
        with open(path, "rb") as fh:
            if fh.read(6) == b"\x93NUMPY":
                raise bad("a single .npy array, not an .npz archive")
            fh.seek(0)
            _check_entry_count(fh, bad)
            with zipfile.ZipFile(fh) as zf:
                return _load_members(zf, bad)
    except DemoFileError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, NotImplementedError) as exc:
        raise bad(f"cannot be read as .npz ({type(exc).__name__}: {exc})") from None


def _check_entry_count(fh: Any, bad: Callable[[str], DemoFileError]) -> None:
    """Refuse an archive that declares more members than a demonstrations file can have,
    from its end record, before :class:`zipfile.ZipFile` reads the whole directory."""
    end_record = getattr(zipfile, "_EndRecData", None)  # private, stable since Python 2
    if end_record is None:  # pragma: no cover
        return
    record = end_record(fh)
    fh.seek(0)
    if record is None:
        return  # not a zip: ZipFile says so
    entries = record[zipfile._ECD_ENTRIES_TOTAL]
    if entries > 2 * MAX_DEMOS + 1:
        raise bad(f"the archive declares {entries} members; at most {2 * MAX_DEMOS + 1}")


def _load_members(
    zf: zipfile.ZipFile, bad: Callable[[str], DemoFileError]
) -> tuple[list[np.ndarray], list[np.ndarray] | None, dict[str, Any]]:
    infos: dict[str, zipfile.ZipInfo] = {}
    for info in zf.infolist():
        if not _MEMBER_RE.match(info.filename):
            raise bad(f"unexpected member {info.filename[:80]!r}")
        if info.filename in infos:
            raise bad(f"member {info.filename!r} appears twice")
        infos[info.filename.removesuffix(".npy")] = info
    if "meta" not in infos:
        raise bad("no 'meta' entry")
    headers: dict[str, tuple[tuple[int, ...], np.dtype]] = {}
    for key, info in infos.items():
        try:
            headers[key] = _npy_header(zf, info)
        except ValueError as exc:
            raise bad(f"member {key!r} cannot be read: {exc}") from None
    shape, dtype = headers["meta"]
    if shape != () or dtype.kind != "U" or dtype.itemsize > 4 * MAX_META_CHARS:
        raise bad(
            f"'meta' is {dtype} of shape {shape}, expected a string of at most {MAX_META_CHARS} characters"
        )
    try:
        header = json.loads(str(_read_member(zf, infos["meta"])))
    except json.JSONDecodeError as exc:
        raise bad(f"'meta' is not JSON ({exc})") from None
    if not isinstance(header, dict) or header.get("format") != "hri-demonstrations":
        raise bad("'meta' does not declare format 'hri-demonstrations'")
    if header.get("version") != FORMAT_VERSION:
        raise bad(
            f"format version {header.get('version')!r} is not supported (this reader reads {FORMAT_VERSION})"
        )
    n = header.get("n_demos")
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= MAX_DEMOS:
        raise bad(f"'n_demos' is {n!r}, expected an integer in 1..{MAX_DEMOS}")
    with_phases = bool(header.get("has_phases"))
    wanted = {"meta"} | {f"features_{i}" for i in range(n)}
    if with_phases:
        wanted |= {f"phases_{i}" for i in range(n)}
    extra = sorted(set(infos) - wanted, key=lambda k: (len(k), k))
    if extra:
        raise bad(f"unexpected member {extra[0]!r} (n_demos is {n}, has_phases {with_phases})")
    total = 0
    for i in range(n):
        key = f"features_{i}"
        if key not in headers:
            raise bad(f"missing array {key!r} (n_demos is {n})")
        shape, dtype = headers[key]
        if len(shape) != 2 or dtype.kind not in "fiu":
            raise bad(f"{key!r} has shape {shape} and dtype {dtype}, expected a 2-D numeric array")
        if shape[0] < 1 or not 1 <= shape[1] <= MAX_DEMO_FEATURES:
            raise bad(
                f"{key!r} has shape {shape}, expected at least 1 step and 1..{MAX_DEMO_FEATURES} features"
            )
        total += shape[0] * shape[1]
        if total > MAX_DEMO_VALUES:
            raise bad(f"the demonstrations hold more than {MAX_DEMO_VALUES} values (at {key!r})")
        if with_phases:
            pkey = f"phases_{i}"
            if pkey not in headers:
                raise bad(f"missing array {pkey!r}")
            pshape, pdtype = headers[pkey]
            if pshape != (shape[0],) or pdtype.kind not in "iu":
                raise bad(
                    f"{pkey!r} has shape {pshape} and dtype {pdtype}, expected ({shape[0]},) integers"
                )
    if len({headers[f"features_{i}"][0][1] for i in range(n)}) != 1:
        raise bad("demonstrations have different numbers of features")
    demos: list[np.ndarray] = []
    phases: list[np.ndarray] | None = [] if with_phases else None
    for i in range(n):
        key = f"features_{i}"
        # NaN / inf are kept: a recorder's dropouts, which the segmenter fills (as it does
        # those of a CSV table and of arrays passed in); save_demos writes them too
        demos.append(_read_member(zf, infos[key]).astype(float, copy=False))
        if phases is not None:
            phases.append(_read_member(zf, infos[f"phases_{i}"]).astype(np.int64, copy=False))
    meta = header.get("meta", {})
    if not isinstance(meta, dict):
        raise bad(f"'meta.meta' is {type(meta).__name__}, expected a JSON object")
    names = meta.get("feature_names")
    width = demos[0].shape[1]
    if names is not None and (
        not isinstance(names, list)
        or not all(isinstance(v, str) for v in names)
        or len(names) != width
    ):  # an int was a TypeError traceback in hri segment --position-columns
        raise bad(
            f"'meta.meta.feature_names' is {str(names)[:80]}, expected a list of {width} "
            "column names (one per feature)"
        )
    return demos, phases, dict(meta)
