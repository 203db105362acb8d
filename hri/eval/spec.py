"""Study specs: which scenarios, overrides, conditions and seeds a batch evaluation runs.

A study spec is a TOML file (documented in ``docs/studies.md``)::

    name = "small"
    description = "..."
    scenarios = ["../default.toml"]          # paths relative to this file

    [seeds]                                  # n + start, or list = [0, 1, 2]
    n = 3
    start = 0

    [overrides]                              # applied to every run
    "budget.practice_episodes" = 30

    [grid]                                   # cartesian product of values
    "tutors.0.params.consistency" = [0.6, 1.0]

    [[conditions]]                           # named override sets (ablations)
    name = "full"
    [[conditions]]
    name = "no_feedback"
    label = "without feedback"
    set = { "learner.params.feedback" = "none" }

    [report]
    baseline = "full"

Keys of ``overrides``, ``grid`` and ``conditions.set`` are dotted paths into a
scenario dict; an integer component indexes a list (``tutors.0.params.x``).
The model here validates the *shape* of the spec strictly; whether a path
makes sense for a scenario is checked when the study is expanded
(:mod:`hri.eval.expand`), by applying it and validating the resulting scenario.
"""

from __future__ import annotations

import builtins
import hashlib
import json
import re
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from hri.errors import ScenarioError
from hri.model_paths import fields_at, keys_of

__all__ = [
    "ConditionSpec",
    "ReportSpec",
    "SeedSpec",
    "StudySpec",
    "load_study",
    "study_from_dict",
    "validation_message",
]

_PATH_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*(\.([A-Za-z_][A-Za-z0-9_\-]*|[0-9]+))*$")
_NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]{0,99}$")

#: upper bounds of the schema (docs/studies.md, "Limits"), checked before anything is expanded
MAX_SCENARIOS = 100
MAX_CONDITIONS = 1_000
MAX_GRID_KEYS = 16
MAX_GRID_VALUES = 1_000
MAX_CELLS = 10_000
MAX_RUNS = 100_000
#: a study of more runs than this runs only with ``--yes`` (``run_study(..., yes=True)``)
CONFIRM_RUNS = 5_000
#: episodes of a whole study (the store and the report hold them all)
MAX_EPISODES = 10_000_000
CONFIRM_EPISODES = 1_000_000
MAX_SEEDS = 100_000
MAX_SEED = 2**32 - 1
MAX_BOOTSTRAP = 100_000
MAX_WINDOW = 100_000
MAX_SPEC_BYTES = 1_000_000


def _check_paths(values: dict[str, Any]) -> dict[str, Any]:
    for key in values:
        if not _PATH_RE.match(key):
            raise ValueError(
                f"{key!r} is not a dotted key path (expected e.g. 'tutors.0.params.consistency')"
            )
    return values


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=True)


class SeedSpec(_Strict):
    """Seeds of every grid cell: ``n`` consecutive seeds from ``start``, or an explicit ``list``."""

    n: int | None = Field(default=None, ge=1, le=MAX_SEEDS)
    start: int = Field(default=0, ge=0, le=MAX_SEED)
    seed_list: builtins.list[int] | None = Field(default=None, alias="list", max_length=MAX_SEEDS)

    @model_validator(mode="after")
    def _one_form(self) -> SeedSpec:
        if (self.n is None) == (self.seed_list is None):
            raise ValueError("give either n (with an optional start) or list, not both or neither")
        if self.n is not None and self.start + self.n - 1 > MAX_SEED:
            raise ValueError(f"start + n - 1 must be at most {MAX_SEED}")
        if self.seed_list is not None:
            if not self.seed_list:
                raise ValueError("list must hold at least one seed")
            if any(not 0 <= s <= MAX_SEED for s in self.seed_list):
                raise ValueError(f"seeds must be in 0..{MAX_SEED}")
            if len(set(self.seed_list)) != len(self.seed_list):
                raise ValueError("list holds a seed twice")
        return self

    def values(self) -> builtins.list[int]:
        """The seeds, in order."""
        if self.seed_list is not None:
            return builtins.list(self.seed_list)
        assert self.n is not None
        return builtins.list(range(self.start, self.start + self.n))


class ConditionSpec(_Strict):
    """A named set of overrides (one arm of an ablation)."""

    name: str
    label: str | None = None
    set: dict[str, Any] = Field(default_factory=dict)

    @field_validator("name")
    @classmethod
    def _name(cls, v: str) -> str:
        if not _NAME_RE.match(v):
            raise ValueError(
                "must be letters, digits, '_', '-' or '.', not starting with '-' or '.'"
            )
        return v

    @field_validator("set")
    @classmethod
    def _paths(cls, v: dict[str, Any]) -> dict[str, Any]:
        return _check_paths(v)

    @property
    def display(self) -> str:
        """The label shown in tables and plots."""
        return self.label if self.label is not None else self.name


class ReportSpec(_Strict):
    """How the report aggregates the runs of the study."""

    #: the condition name that pairwise comparisons are made against (default: the first)
    baseline: str | None = None
    #: success rate over ``criterion_window`` episodes that counts as "learned"
    criterion_success: float = Field(default=0.95, gt=0.0, le=1.0)
    criterion_window: int = Field(default=20, ge=1, le=MAX_WINDOW)
    #: episodes at the end of a run whose success rate/return is the run's final score
    final_window: int = Field(default=20, ge=1, le=MAX_WINDOW)
    #: the two grid keys of the heat map (default: the two grid keys when there are exactly two)
    heatmap: list[str] | None = Field(default=None, min_length=2, max_length=2)
    #: bootstrap resamples of every interval
    n_bootstrap: int = Field(default=2000, ge=100, le=MAX_BOOTSTRAP)
    #: lines of episodes to criterion against tutor effort: a name -> the conditions on it
    #: (e.g. a learner that asks beside the same learner with tutors who give more)
    effort_curves: dict[str, list[str]] | None = Field(default=None, max_length=10)


class StudySpec(_Strict):
    """A parsed, shape-validated study spec (not yet expanded)."""

    name: str
    description: str = Field(default="", max_length=10_000)
    scenarios: list[str] = Field(min_length=1, max_length=MAX_SCENARIOS)
    seeds: SeedSpec | None = None
    overrides: dict[str, Any] = Field(default_factory=dict)
    grid: dict[str, list[Any]] = Field(default_factory=dict, max_length=MAX_GRID_KEYS)
    conditions: list[ConditionSpec] = Field(default_factory=list, max_length=MAX_CONDITIONS)
    report: ReportSpec = Field(default_factory=ReportSpec)
    #: the study directory when none is given (relative to the current directory;
    #: default ``runs/studies/<name>``)
    output: str | None = Field(default=None, min_length=1, max_length=1000)

    @field_validator("output", "scenarios")
    @classmethod
    def _no_nul(cls, v: Any) -> Any:
        if any("\x00" in x for x in ([v] if isinstance(v, str) else v or [])):
            raise ValueError("a path must not contain a NUL character")
        return v

    def default_out_dir(self) -> Path:
        """Where ``hri eval`` writes when no ``--out`` is given."""
        return Path(self.output if self.output is not None else f"runs/studies/{self.name}")

    @field_validator("name")
    @classmethod
    def _name(cls, v: str) -> str:
        if not _NAME_RE.match(v):
            raise ValueError(
                "must be letters, digits, '_', '-' or '.', not starting with '-' or '.'"
            )
        return v

    @field_validator("overrides")
    @classmethod
    def _override_paths(cls, v: dict[str, Any]) -> dict[str, Any]:
        return _check_paths(v)

    @field_validator("grid")
    @classmethod
    def _grid(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        _check_paths(v)
        for key, values in v.items():
            if not values:
                raise ValueError(f"{key!r} has no values")
            if len(values) > MAX_GRID_VALUES:
                raise ValueError(f"{key!r} has {len(values)} values; at most {MAX_GRID_VALUES}")
            canon = [_canonical(x) for x in values]
            if len(set(canon)) != len(canon):
                raise ValueError(f"{key!r} lists a value twice")
        return v

    def n_cells(self) -> int:
        """Cells of the design (conditions x scenarios x grid points), computed without expanding."""
        points = 1
        for values in self.grid.values():
            points *= len(values)
        return max(1, len(self.conditions)) * len(self.scenarios) * points

    @field_validator("scenarios")
    @classmethod
    def _unique_scenarios(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError("a scenario is listed twice")
        return v

    @model_validator(mode="after")
    def _conditions(self) -> StudySpec:
        names = [c.name for c in self.conditions]
        if len(set(names)) != len(names):
            raise ValueError("two conditions have the same name")
        clash = sorted({k for c in self.conditions for k in c.set} & set(self.grid))
        if clash:
            raise ValueError(f"{clash[0]!r} is both a grid key and set by a condition")
        if self.report.baseline is not None and self.report.baseline not in names:
            raise ValueError(
                f"report.baseline {self.report.baseline!r} is not a condition name "
                f"(conditions: {names or 'none'})"
            )
        for curve, members in (self.report.effort_curves or {}).items():
            unknown = [m for m in members if m not in names]
            if unknown or not members:
                raise ValueError(
                    f"report.effort_curves.{curve}: {unknown[0] if unknown else 'nothing'!r} "
                    f"is not a condition name (conditions: {names or 'none'})"
                )
        if self.report.heatmap is not None:
            if self.report.heatmap[0] == self.report.heatmap[1]:
                raise ValueError("report.heatmap names the same grid key twice")
            for key in self.report.heatmap:
                if key not in self.grid:
                    raise ValueError(f"report.heatmap key {key!r} is not a grid key")
        return self

    def canonical_hash(self) -> str:
        """A hex digest of what the spec runs.

        Comments, key order and the keys that change no run (``description``,
        ``report``, ``output``) leave it unchanged.
        """
        runs = self.model_dump(mode="json", exclude={"description", "report", "output"})
        return hashlib.sha256(_canonical(runs).encode()).hexdigest()


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def validation_message(err: ValidationError, source: str) -> str:
    """One line naming ``source`` and the key path of the first validation error."""
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"])  # empty: a check across keys names them
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        path = tuple(first["loc"][:-1])
        keys = fields_at(StudySpec, path) if path else keys_of(StudySpec)
        msg = "unknown key" + (f"; allowed: {', '.join(keys)}" if keys else "")
    elif first["type"] == "missing":
        msg = "required key is missing"
    more = len(err.errors()) - 1
    tail = f" (and {more} more error{'s' if more > 1 else ''})" if more else ""
    return f"{source}: {loc + ': ' if loc else ''}{msg}{tail}"


def study_from_dict(data: dict[str, Any], source: str) -> StudySpec:
    """Validate a parsed study spec; raise :class:`ScenarioError` naming ``source`` and the key."""
    try:
        return StudySpec.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(validation_message(err, source)) from None


def load_study(path: str | Path) -> tuple[StudySpec, str]:
    """Read and validate a study spec file; return the spec and its text.

    Raises :class:`ScenarioError` when the file is missing, is not TOML, or
    does not validate (the message names the file and the key path).
    """
    path = Path(path)
    text = read_text(path, "study spec")
    data = parse_toml(text, path)
    if "scenarios" not in data and ("scene" in data or "curriculum" in data):
        raise ScenarioError(  # it listed the study's missing keys, four of them
            f"{path}: a scenario file, not a study spec (it has [scene] and no scenarios "
            f"list): run it with 'hri run {path}', or list it in a study's "
            'scenarios = ["..."] (docs/studies.md)'
        )
    spec = study_from_dict(data, str(path))
    if spec.n_cells() > MAX_CELLS:
        raise ScenarioError(
            f"{path}: grid: the study has {spec.n_cells()} cells (conditions x scenarios x grid "
            f"points); at most {MAX_CELLS}"
        )
    return spec, text


def parse_toml(text: str, path: Path) -> dict[str, Any]:
    """Parse TOML text with errors that name ``path`` (depth bounded, see hri.scenario)."""
    from hri.scenario import MAX_DEPTH, check_depth

    try:
        return check_depth(tomllib.loads(text), str(path))
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML ({err})") from None
    except RecursionError:
        raise ScenarioError(f"{path}: nested more than {MAX_DEPTH} levels deep") from None


def read_text(path: Path, what: str) -> str:
    """The text of a small UTF-8 file (a BOM is dropped); errors name the file."""
    try:
        size = path.stat().st_size
        if size > MAX_SPEC_BYTES:
            raise ScenarioError(f"{path}: {size} bytes; a {what} may have at most {MAX_SPEC_BYTES}")
        return path.read_text(encoding="utf-8-sig")
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read {what} ({err.strerror})") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{path}: not a UTF-8 text file (expected TOML)") from None
