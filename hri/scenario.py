"""Scenario files: one TOML file says what to run, validated strictly.

Every key is documented in ``docs/scenarios.md``. Validation happens before
anything runs: an unknown key (a typo), a wrong type, an out-of-range value,
an unknown plugin, a missing file or invalid TOML each raise a
:class:`~hri.errors.ScenarioError` whose one-line message names the file, the
key path and what was expected.
"""

from __future__ import annotations

import re
import string
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from hri import registry
from hri.errors import HRIError, ScenarioError, warn_once
from hri.merit import Metric
from hri.model_paths import keys_of
from hri.plain_values import PlainValues
from hri.scenes.spec import validation_message

__all__ = [
    "Budget",
    "LearnerSpec",
    "Scenario",
    "SceneSpec",
    "Seeds",
    "TutorSpec",
    "load_scenario",
    "scenario_from_dict",
]

#: a channel name, built-in or from an ``hri.channels`` plugin (hri.scenes.channels); checked
#: against the tutor's declared channels by _check_plugins
Channel = str

#: upper bounds of the schema (docs/scenarios.md, "Limits"), checked before anything is allocated
MAX_DEMO_EPISODES = 10_000
MAX_PRACTICE_EPISODES = 100_000
MAX_STEPS = 1_000_000
MAX_SEEDS = 100_000
MAX_SEED = 2**32 - 1
MAX_TUTORS = 16
MAX_FILE_BYTES = 1_000_000
MAX_DEPTH = 32  # tables and arrays inside one another
#: names (run ids, output directories): letters, digits, '_', '-', '.', not starting with '.' or '-'
NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]{0,99}$")
NAME_RULE = "letters, digits, '_', '-' or '.' (at most 100), not starting with '.' or '-'"


def _invalid(message: str) -> PydanticCustomError:
    """A validation error whose message is ``message`` (no "Value error," prefix)."""
    return PydanticCustomError("invalid", message)


class _Strict(PlainValues):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SceneSpec(_Strict):
    id: str = Field(description="registered scene id, e.g. 'grid/fetch-v0'")
    options: dict[str, Any] = Field(
        default_factory=dict, description="scene options (see `hri list scenes -v`)"
    )


class TutorSpec(_Strict):
    id: str = Field(description="registered tutor id or 'package.module:Class'")
    params: dict[str, Any] = Field(default_factory=dict, description="the tutor's parameters")
    when: Literal["always", "demo", "practice"] = Field(
        "always", description="in which episodes this tutor is present and acts"
    )
    from_episode: int = Field(
        0, ge=0, description="first episode (0-based, counting demos) it acts in"
    )
    until_episode: int | None = Field(
        None, ge=1, description="episode before which it stops (None: never)"
    )
    demo_channels: list[Channel] | None = Field(
        None,
        description="channels it may use in demonstration episodes (default: all declared but feedback)",
    )
    practice_channels: list[Channel] | None = Field(
        None,
        description="channels it may use in practice episodes (default: all declared but demo)",
    )

    @model_validator(mode="after")
    def _a_window_that_opens(self):
        if self.until_episode is not None and self.until_episode <= self.from_episode:
            raise _invalid(
                f"until_episode {self.until_episode} is not after from_episode "
                f"{self.from_episode}: the tutor would never act"
            )
        return self


class LearnerSpec(_Strict):
    id: str = Field("random", description="registered learner id or 'package.module:Class'")
    params: dict[str, Any] = Field(default_factory=dict, description="the learner's parameters")


class Budget(_Strict):
    demo_episodes: int = Field(
        0, ge=0, le=MAX_DEMO_EPISODES, description="episodes in which tutors demonstrate (first)"
    )
    practice_episodes: int = Field(
        20, ge=0, le=MAX_PRACTICE_EPISODES, description="episodes the robot acts on its own (after)"
    )
    max_steps: int | None = Field(
        None, ge=1, le=MAX_STEPS, description="step limit per episode (default: the scene's)"
    )
    stop_at_criterion: bool = Field(
        False,
        description="end a run once success >= 0.95 over 20 episodes (saves compute in studies)",
    )

    @model_validator(mode="after")
    def _some_episodes(self):
        if self.demo_episodes + self.practice_episodes == 0:
            raise ValueError("demo_episodes + practice_episodes must be at least 1")
        return self


class Seeds(_Strict):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    n: int = Field(1, ge=1, le=MAX_SEEDS, description="number of seeds (runs)")
    start: int = Field(
        0, ge=0, le=MAX_SEED, description="first seed; seeds are start, start+1, ..."
    )
    # TOML key "list"; a field of that name would shadow the builtin in annotations
    listed: list[int] | None = Field(
        None,
        alias="list",
        min_length=1,
        max_length=MAX_SEEDS,
        description="explicit seeds (overrides n and start)",
    )

    @field_validator("listed")
    @classmethod
    def _seed_values(cls, v: list[int] | None) -> list[int] | None:
        if v is not None:
            bad = [s for s in v if not 0 <= s <= MAX_SEED]
            if bad:
                raise _invalid(f"seeds must be in 0..{MAX_SEED}, got {bad[0]}")
            if len(set(v)) != len(v):
                raise _invalid("a seed is listed twice")
        return v

    @model_validator(mode="after")
    def _last_seed(self):
        if self.listed is None and self.start + self.n - 1 > MAX_SEED:
            raise _invalid(f"start + n - 1 must be at most {MAX_SEED}")
        return self

    def values(self) -> list[int]:
        return (
            list(self.listed)
            if self.listed is not None
            else list(range(self.start, self.start + self.n))
        )


class Output(_Strict):
    dir: str = Field(
        "runs/{name}",
        min_length=1,
        max_length=1000,
        description="output directory; '{name}' is the scenario's name",
    )

    @field_validator("dir")
    @classmethod
    def _template(cls, v: str) -> str:
        if "\x00" in v:
            raise _invalid("must not contain a NUL character")
        try:
            fields = list(string.Formatter().parse(v))
        except ValueError as exc:
            raise _invalid(f"{exc} (write '{{{{' and '}}}}' for literal braces)") from None
        for _, field, spec, conv in fields:
            if field is not None and (field != "name" or spec or conv):
                raise _invalid(f"unknown placeholder {{{field}}}; the only one is {{name}}")
        return v


class Scenario(_Strict):
    name: str = Field("scenario", description="name used in run ids and the output directory")
    description: str = Field("", max_length=10_000, description="free text")
    scene: SceneSpec
    tutors: list[TutorSpec] = Field(
        default_factory=list, max_length=MAX_TUTORS, description="tutor_0, tutor_1, ... in order"
    )
    learner: LearnerSpec = Field(default_factory=LearnerSpec)
    budget: Budget = Field(default_factory=Budget)
    seeds: Seeds = Field(default_factory=Seeds)
    output: Output = Field(default_factory=Output)
    metric: Metric = Field(
        default_factory=Metric, description="the figure of merit and its references (hri.merit)"
    )
    #: where the scenario was read from (not a TOML key)
    source: str = Field("<dict>", exclude=True)

    @field_validator("name")
    @classmethod
    def _safe_name(cls, v: str) -> str:
        if not NAME_RE.match(v):
            raise _invalid(f"must be {NAME_RULE}")
        return v

    def out_dir(self) -> Path:
        """``output.dir`` with ``{name}`` filled in; a directory made from the name must stay
        inside the directory the template gives (``runs/{name}`` stays in ``runs``)."""
        out = Path(self.output.dir.format(name=self.name))
        head = self.output.dir.partition("{name}")[0]
        if "{name}" in self.output.dir:
            parent = Path((head.rsplit("/", 1)[0] or "/") if "/" in head else ".")
            if not out.resolve().is_relative_to(parent.resolve()):
                raise ScenarioError(
                    f"{self.source}: output.dir: {out} does not resolve inside {parent}/"
                )
        return out

    def tutor_label(self) -> str:
        return "+".join(t.id for t in self.tutors) or "none"


def _check_params(
    model: type, params: dict[str, Any], source: str, key: str, word: str = "parameter"
) -> None:
    try:
        model(**params)
    except ValidationError as exc:
        raise ScenarioError(
            f"{source}: "
            + validation_message(exc, list(model.model_fields), prefix=key + ".", word=word)
        ) from None


def _check_plugins(sc: Scenario) -> None:
    """Resolve every plugin named in ``sc`` and validate its parameters."""
    src = sc.source
    imports = registry.imports_allowed()  # "package.module:Attr" ids only after an opt-in
    try:
        factory = registry.load("hri.scenes", sc.scene.id, allow_import=imports)
    except HRIError as exc:
        raise ScenarioError(f"{src}: scene.id: {exc}") from None
    model = getattr(factory, "options_model", None)
    if model is not None:
        opts = dict(sc.scene.options)
        for managed in ("n_tutors",):
            if managed in opts:
                raise ScenarioError(
                    f"{src}: scene.options.{managed}: set by the [[tutors]] list, do not give it"
                )
        _check_params(
            model(),
            {**factory.presets, **opts, "n_tutors": len(sc.tutors)},
            src,
            "scene.options",
            word="option",
        )
    classes = []
    for i, t in enumerate(sc.tutors):
        try:
            cls = registry.load("hri.tutors", t.id, allow_import=imports)
        except HRIError as exc:
            raise ScenarioError(f"{src}: tutors.{i}.id: {exc}") from None
        classes.append(cls)
        _check_params(cls.Params, t.params, src, f"tutors.{i}.params")
        declared = set(getattr(cls, "channels", ()))
        for key in ("demo_channels", "practice_channels"):
            extra = set(getattr(t, key) or ()) - declared
            if extra:
                raise ScenarioError(
                    f"{src}: tutors.{i}.{key}: tutor {t.id!r} does not use {sorted(extra)}; it declares {sorted(declared)}"
                )
    try:
        lcls = registry.load("hri.learners", sc.learner.id, allow_import=imports)
    except HRIError as exc:
        raise ScenarioError(f"{src}: learner.id: {exc}") from None
    _check_params(lcls.Params, sc.learner.params, src, "learner.params")
    if sc.budget.demo_episodes and not any(
        _demonstrates(t, cls, sc) for t, cls in zip(sc.tutors, classes, strict=True)
    ):
        warn_once(
            __name__,
            f"{src}: budget.demo_episodes = {sc.budget.demo_episodes}, but no tutor can "
            "demonstrate in them (a tutor with the demo channel, present in demonstration "
            "episodes): the robot acts on its own in those episodes, which are still labelled "
            "'demo'",
        )


def _demonstrates(t: TutorSpec, cls: Any, sc: Scenario) -> bool:
    """Whether tutor ``t`` (of class ``cls``) may drive the robot in a demonstration episode."""
    if "demo" not in set(getattr(cls, "channels", ())) or t.when == "practice":
        return False
    if t.demo_channels is not None and "demo" not in t.demo_channels:
        return False
    return t.from_episode < sc.budget.demo_episodes  # until_episode is at least 1


def scenario_from_dict(
    data: dict[str, Any], source: str = "<dict>", *, check_plugins: bool = True
) -> Scenario:
    """Validate a parsed scenario; ``source`` names it in error messages."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: expected a table of keys, got {type(data).__name__}")
    data = dict(data)
    data.pop("source", None)
    if "scene" not in data and "scenarios" in data:
        raise ScenarioError(
            f"{source}: a study spec (it lists 'scenarios'), not a scenario: run it with "
            "hri eval (docs/studies.md)"
        )
    try:
        sc = Scenario(**data, source=source)
    except ValidationError as exc:
        allowed = keys_of(Scenario)
        message = validation_message(exc, allowed, word="key", model=Scenario)
        raise ScenarioError(f"{source}: {message}") from None
    if check_plugins:
        _check_plugins(sc)
    return sc


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file with errors that name it."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"{p}: no such file" + (" (it is a directory)" if p.is_dir() else ""))
    size = p.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(f"{p}: {size} bytes; a TOML file may have at most {MAX_FILE_BYTES}")
    try:
        # utf-8-sig: a byte-order mark some editors write is not a TOML statement
        return check_depth(tomllib.loads(p.read_text(encoding="utf-8-sig")), str(p))
    except RecursionError:
        raise ScenarioError(f"{p}: nested more than {MAX_DEPTH} levels deep") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: invalid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{p}: not a UTF-8 text file (expected TOML)") from None


def check_depth(data: dict[str, Any], source: str) -> dict[str, Any]:
    """Refuse tables and arrays nested more than MAX_DEPTH deep (naming the key path), so
    that nothing downstream (validation, digests, JSON) recurses without bound."""
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    while stack:
        node, where, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ScenarioError(f"{source}: {where}: nested more than {MAX_DEPTH} levels deep")
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in items:
            if isinstance(value, dict | list):
                stack.append((value, f"{where}.{key}" if where else str(key), depth + 1))
    return data


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file. ``name`` defaults to the file's stem."""
    data = read_toml(path)
    if "name" not in data:
        stem = Path(path).stem
        if not NAME_RE.match(stem):
            raise ScenarioError(
                f"{path}: name: the file name {stem!r} is not a valid scenario name "
                f'({NAME_RULE}); give a name = "..." key'
            )
        data["name"] = stem
    read_params_files(data, Path(path))
    return scenario_from_dict(data, source=str(path))


def _check_params_file(target: Path, tutor_id: Any, table: dict[str, Any]) -> None:
    """The file's own parameters, checked against the tutor's model where the file is named
    (a typo in it was reported against the scenario, where the user would not find it)."""
    if not isinstance(tutor_id, str):
        return  # the scenario's own check names the id
    try:
        cls = registry.load("hri.tutors", tutor_id, allow_import=registry.imports_allowed())
    except HRIError:
        return
    try:
        cls.Params(**table)
    except ValidationError as exc:
        allowed = list(cls.Params.model_fields)
        message = validation_message(exc, allowed, prefix="params.", word="parameter")
        raise ScenarioError(f"{target}: {message}") from None


def read_params_files(data: dict[str, Any], path: Path) -> None:
    """A tutor's ``params_file = "fitted.toml"`` (relative to the scenario; written by
    ``hri fit-tutor``): its ``[params]`` table, under the tutor's own ``params``, in place.
    Every reader of scenario files calls it (``hri run``, curricula, studies), so a run's
    stored scenario holds the parameters themselves."""
    tutors = data.get("tutors")
    if not isinstance(tutors, list):
        return
    for i, t in enumerate(tutors):
        if not isinstance(t, dict) or "params_file" not in t:
            continue
        t = tutors[i] = dict(t)
        ref = t.pop("params_file")
        if not isinstance(ref, str) or not ref.strip():
            raise ScenarioError(f"{path}: tutors.{i}.params_file: expected a file name")
        target = path.parent / ref
        if not target.is_file():
            if target.is_dir():
                what = "is a directory"
            elif target.exists():  # /dev/zero, a FIFO: read forever, or never
                what = "is not a regular file"
            else:
                what = "does not exist"
            raise ScenarioError(
                f"{path}: tutors.{i}.params_file: {target} {what}; expected a table written "
                "by hri fit-tutor (relative to this file)"
            )
        table = read_toml(target).get("params")
        if not isinstance(table, dict):
            raise ScenarioError(
                f"{target}: params: expected a [params] table (hri fit-tutor writes one)"
            )
        model = read_toml(target).get("model")
        if model is not None and model != t.get("id"):
            raise ScenarioError(
                f"{path}: tutors.{i}.params_file: {ref} holds parameters of tutor {model!r}, "
                f"not {t.get('id')!r}"
            )
        _check_params_file(target, t.get("id"), table)
        own = t.get("params") or {}
        if not isinstance(own, dict):
            raise ScenarioError(
                f"{path}: tutors.{i}.params: expected a table of parameters (they override "
                f"{ref}'s), got {type(own).__name__}"
            )
        t["params"] = {**table, **own}
