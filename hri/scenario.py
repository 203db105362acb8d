"""Scenario files: one TOML file says what to run, validated strictly.

Every key is documented in ``docs/scenarios.md``. Validation happens before
anything runs: an unknown key (a typo), a wrong type, an out-of-range value,
an unknown plugin, a missing file or invalid TOML each raise a
:class:`~hri.errors.ScenarioError` whose one-line message names the file, the
key path and what was expected.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from hri import registry
from hri.errors import HRIError, ScenarioError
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

Channel = Literal["demo", "point", "gaze", "feedback"]


class _Strict(BaseModel):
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


class LearnerSpec(_Strict):
    id: str = Field("random", description="registered learner id or 'package.module:Class'")
    params: dict[str, Any] = Field(default_factory=dict, description="the learner's parameters")


class Budget(_Strict):
    demo_episodes: int = Field(0, ge=0, description="episodes in which tutors demonstrate (first)")
    practice_episodes: int = Field(
        20, ge=0, description="episodes the robot acts on its own (after)"
    )
    max_steps: int | None = Field(
        None, ge=1, description="step limit per episode (default: the scene's)"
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

    n: int = Field(1, ge=1, le=100_000, description="number of seeds (runs)")
    start: int = Field(0, ge=0, description="first seed; seeds are start, start+1, ...")
    # TOML key "list"; a field of that name would shadow the builtin in annotations
    listed: list[int] | None = Field(
        None, alias="list", description="explicit seeds (overrides n and start)"
    )

    def values(self) -> list[int]:
        return (
            list(self.listed)
            if self.listed is not None
            else list(range(self.start, self.start + self.n))
        )


class Output(_Strict):
    dir: str = Field("runs/{name}", description="output directory; '{name}' is the scenario's name")


class Scenario(_Strict):
    name: str = Field("scenario", description="name used in run ids and the output directory")
    description: str = Field("", description="free text")
    scene: SceneSpec
    tutors: list[TutorSpec] = Field(
        default_factory=list, description="tutor_0, tutor_1, ... in order"
    )
    learner: LearnerSpec = Field(default_factory=LearnerSpec)
    budget: Budget = Field(default_factory=Budget)
    seeds: Seeds = Field(default_factory=Seeds)
    output: Output = Field(default_factory=Output)
    #: where the scenario was read from (not a TOML key)
    source: str = Field("<dict>", exclude=True)

    def out_dir(self) -> Path:
        return Path(self.output.dir.format(name=self.name))

    def tutor_label(self) -> str:
        return "+".join(t.id for t in self.tutors) or "none"


def _check_params(model: type, params: dict[str, Any], source: str, key: str) -> None:
    try:
        model(**params)
    except ValidationError as exc:
        raise ScenarioError(
            f"{source}: {validation_message(exc, list(model.model_fields), prefix=key + '.')}"
        ) from None


def _check_plugins(sc: Scenario) -> None:
    """Resolve every plugin named in ``sc`` and validate its parameters."""
    src = sc.source
    try:
        factory = registry.load("hri.scenes", sc.scene.id)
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
            model(), {**factory.presets, **opts, "n_tutors": len(sc.tutors)}, src, "scene.options"
        )
    for i, t in enumerate(sc.tutors):
        try:
            cls = registry.load("hri.tutors", t.id)
        except HRIError as exc:
            raise ScenarioError(f"{src}: tutors.{i}.id: {exc}") from None
        _check_params(cls.Params, t.params, src, f"tutors.{i}.params")
        declared = set(getattr(cls, "channels", ()))
        for key in ("demo_channels", "practice_channels"):
            extra = set(getattr(t, key) or ()) - declared
            if extra:
                raise ScenarioError(
                    f"{src}: tutors.{i}.{key}: tutor {t.id!r} does not use {sorted(extra)}; it declares {sorted(declared)}"
                )
    try:
        lcls = registry.load("hri.learners", sc.learner.id)
    except HRIError as exc:
        raise ScenarioError(f"{src}: learner.id: {exc}") from None
    _check_params(lcls.Params, sc.learner.params, src, "learner.params")


def scenario_from_dict(
    data: dict[str, Any], source: str = "<dict>", *, check_plugins: bool = True
) -> Scenario:
    """Validate a parsed scenario; ``source`` names it in error messages."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: expected a table of keys, got {type(data).__name__}")
    data = dict(data)
    data.pop("source", None)
    try:
        sc = Scenario(**data, source=source)
    except ValidationError as exc:
        allowed = [k for k in Scenario.model_fields if k != "source"]
        raise ScenarioError(f"{source}: {validation_message(exc, allowed, word='key')}") from None
    if check_plugins:
        _check_plugins(sc)
    return sc


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file with errors that name it."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"{p}: no such file" + (" (it is a directory)" if p.is_dir() else ""))
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: invalid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{p}: not a UTF-8 text file (expected TOML)") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file. ``name`` defaults to the file's stem."""
    data = read_toml(path)
    data.setdefault("name", Path(path).stem)
    return scenario_from_dict(data, source=str(path))
