"""Expand a study spec into runs: conditions x scenarios x grid points x seeds.

Each run gets a resolved scenario dict (the scenario file with the study's
overrides, the condition's overrides and the grid point applied, in that
order), a seed, and a stable ``run_id``: a digest of the condition name, the
resolved scenario (without its ``seeds`` and ``output`` tables, which do not
change an episode) and the seed. The same spec and scenario files give the
same run ids in any process, which is what makes resuming safe.
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from hri.errors import ScenarioError
from hri.eval.spec import (
    CONFIRM_EPISODES,
    MAX_EPISODES,
    MAX_RUNS,
    SeedSpec,
    StudySpec,
    load_study,
    parse_toml,
    read_text,
    validation_message,
)

__all__ = [
    "DEFAULT_SCENARIO_FN",
    "Cell",
    "RunSpec",
    "Study",
    "apply_override",
    "expand_study",
    "resolve_target",
]

#: what turns a resolved scenario dict into the object the run function takes
DEFAULT_SCENARIO_FN = "hri.scenario:scenario_from_dict"
#: tables of a scenario that do not change its episodes (left out of run ids)
_NOT_HASHED = ("seeds", "output", "metric")  # none of them changes what a run does


def resolve_target(target: str) -> Callable[..., Any]:
    """Import ``"package.module:function"`` and return the function."""
    module_name, sep, attr = target.partition(":")
    if not sep or not module_name or not attr:
        raise ScenarioError(f"{target!r} is not a 'module:function' reference")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise ScenarioError(f"cannot import {module_name!r} for {target!r}: {err}") from None
    obj: Any = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ScenarioError(f"{module_name!r} has no attribute {attr!r}") from None
    if not callable(obj):
        raise ScenarioError(f"{target!r} is not callable")
    return obj


def _digest(value: Any, n: int = 16) -> str:
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:n]


def apply_override(data: dict[str, Any], path: str, value: Any) -> None:
    """Set ``data[path]`` in place, ``path`` dotted; integer parts index lists.

    Missing tables on the way are created; a list index out of range or a path
    that runs into a scalar raises ``KeyError`` with a message naming the path.
    """
    parts = path.split(".")
    node: Any = data
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        here = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.isdigit():
                raise KeyError(f"{here}: {'.'.join(parts[:depth])} is a list; expected an index")
            index = int(part)
            if index >= len(node):
                raise KeyError(
                    f"{here}: index {index} out of range ({'.'.join(parts[:depth])} has "
                    f"{len(node)} item{'s' if len(node) != 1 else ''})"
                )
            if last:
                node[index] = copy.deepcopy(value)
            else:
                node = node[index]
        elif isinstance(node, dict):
            if last:
                node[part] = copy.deepcopy(value)
            elif part not in node and parts[depth + 1].isdigit():
                raise KeyError(f"{here}: no such list to index with {parts[depth + 1]}")
            else:
                node = node.setdefault(part, {})
        else:
            raise KeyError(f"{here}: {'.'.join(parts[:depth])} is a value, not a table or list")


@dataclass(frozen=True)
class Cell:
    """One point of the study design: a condition on a scenario at a grid point.

    ``params`` holds the factor values in order: ``condition``, ``scenario``,
    then every grid key (dotted path -> value).
    """

    label: str
    condition: str
    scenario: str
    params: dict[str, Any]


@dataclass(frozen=True)
class RunSpec:
    """One run: a cell of the design at one seed."""

    run_id: str
    index: int
    cell: Cell
    seed: int
    scenario: dict[str, Any] = field(repr=False)
    source: str = ""


@dataclass(frozen=True)
class Study:
    """An expanded study: the validated spec and every run it asks for, in order."""

    spec: StudySpec
    path: Path
    text: str
    cells: list[Cell]
    runs: list[RunSpec]

    @property
    def factors(self) -> dict[str, list[Any]]:
        """Factor name -> its values in design order (only factors with values, see Cell)."""
        out: dict[str, list[Any]] = {}
        for cell in self.cells:
            for key, value in cell.params.items():
                values = out.setdefault(key, [])
                if value not in values:
                    values.append(value)
        return out

    @property
    def plan_hash(self) -> str:
        """A digest of the spec and of every resolved run: changes when either changes."""
        return _digest([self.spec.canonical_hash(), [r.run_id for r in self.runs]], n=64)


def _read_scenario(path: Path, study_path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ScenarioError(f"{study_path}: scenarios: cannot read {path} (no such file)")
    # a tutor's params_file is read per cell, after the study's overrides (which may set one)
    return parse_toml(read_text(path, "scenario file"), path)


def _study_params_file(spec_path: Path, table: str, key: str, value: Any) -> str:
    """A params_file a study sets: relative to the study file (a scenario's own are relative
    to the scenario), so held as an absolute path until the cell's files are read."""
    if not isinstance(value, str):
        raise ScenarioError(
            f"{spec_path}: {table}: {key}: expected a file name (relative to the study), "
            f"got {value!r}"
        )
    return str((spec_path.parent / value).absolute())


def _short_names(keys: list[str]) -> dict[str, str]:
    """The last path component of every key (``learner.id`` -> ``learner``), or the whole
    key where that is ambiguous."""
    last = [k.removesuffix(".id") if k.endswith(".id") else k.rsplit(".", 1)[-1] for k in keys]
    return {k: (s if last.count(s) == 1 else k) for k, s in zip(keys, last, strict=True)}


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True, separators=(",", ":"))
    return str(value)


def _scenario_names(paths: list[Path], raws: list[dict[str, Any]], base: Path) -> list[str]:
    names = [str(raw.get("name") or p.stem) for p, raw in zip(paths, raws, strict=True)]
    if len(set(names)) == len(names):
        return names
    rel = []
    for p in paths:
        try:
            rel.append(str(p.resolve().relative_to(base.resolve())).removesuffix(".toml"))
        except ValueError:
            rel.append(str(p).removesuffix(".toml"))
    return rel


def expand_study(
    spec_path: str | Path,
    *,
    scenario_fn: str | None = DEFAULT_SCENARIO_FN,
    confirm_above: int | None = None,
) -> Study:
    """Read, validate and expand a study spec file.

    Every resolved scenario dict is validated with ``scenario_fn`` (a
    ``"module:function"`` taking ``(data, source)``; ``None`` skips that), so a
    wrong override path fails here, before any run starts, with a
    :class:`ScenarioError` that names the study file, the cell and the key.

    The study's size is computed before anything is expanded: more than
    :data:`~hri.eval.spec.MAX_RUNS` runs is refused, and so is more than
    ``confirm_above`` runs (``hri eval`` passes its ``--yes`` threshold).
    """
    from hri.scenario import read_params_files  # here: hri.eval's import stays light

    spec_path = Path(spec_path)
    spec, text = load_study(spec_path)
    validate = resolve_target(scenario_fn) if scenario_fn else None
    base = spec_path.parent
    paths = [base / s for s in spec.scenarios]
    raws = [_read_scenario(p, spec_path) for p in paths]
    names = _scenario_names(paths, raws, base)
    for path, raw in zip(paths, raws, strict=True):
        if "curriculum" in raw:
            raise ScenarioError(
                f"{spec_path}: scenarios: {path} is a curriculum (it has [[curriculum]] "
                f"stages); a study runs single scenarios: run it with `hri run {path}`, or "
                "list the scenarios of its stages"
            )
    _check_size(spec, spec_path, paths, raws, confirm_above)

    conditions = spec.conditions or []
    grid_keys = list(spec.grid)
    short = _short_names(grid_keys)
    grid_points = list(itertools.product(*(spec.grid[k] for k in grid_keys)))
    seeds_study = spec.seeds.values() if spec.seeds is not None else None

    cells: list[Cell] = []
    runs: list[RunSpec] = []
    seen: dict[str, str] = {}
    cond_iter: list[Any] = list(conditions) if conditions else [None]
    for cond in cond_iter:
        for path, raw, scen_name in zip(paths, raws, names, strict=True):
            seeds = seeds_study if seeds_study is not None else _scenario_seeds(raw, path)
            for point in grid_points:
                cond_name = cond.name if cond is not None else "base"
                params: dict[str, Any] = {"condition": cond_name, "scenario": scen_name}
                params.update(zip(grid_keys, point, strict=True))
                parts = []
                if cond is not None and len(conditions) > 1:
                    parts.append(cond.display)
                if len(paths) > 1:
                    parts.append(scen_name)
                parts += [f"{short[k]}={_fmt(v)}" for k, v in zip(grid_keys, point, strict=True)]
                if not parts:
                    parts.append(cond.display if cond is not None else scen_name)
                label = " | ".join(parts)
                where = f"{spec_path}: cell '{label}'"
                data = copy.deepcopy(raw)
                layers = [("overrides", spec.overrides)]
                if cond is not None:
                    layers.append((f"conditions.{conditions.index(cond)}.set", cond.set))
                layers.append(("grid", dict(zip(grid_keys, point, strict=True))))
                for table, overrides in layers:
                    for key, value in overrides.items():
                        if key.rsplit(".", 1)[-1] == "params_file":
                            value = _study_params_file(spec_path, table, key, value)
                        try:
                            apply_override(data, key, value)
                        except KeyError as err:
                            raise ScenarioError(
                                f"{spec_path}: {table}: {err.args[0]} in scenario {path}"
                            ) from None
                try:  # the scenario's files, or the study's instead
                    read_params_files(data, path)
                except ScenarioError as err:
                    raise ScenarioError(f"{where}: {err}") from None
                source = f"{path} (as resolved by {where})"
                if validate is not None:
                    try:
                        validate(copy.deepcopy(data), source)
                    except ScenarioError:
                        raise
                    except Exception as err:  # a validator that fails any other way
                        raise ScenarioError(f"{source}: {type(err).__name__}: {err}") from None
                hashed = {k: v for k, v in data.items() if k not in _NOT_HASHED}
                key = _digest([cond_name, hashed])
                if key in seen:
                    raise ScenarioError(
                        f"{spec_path}: cells '{seen[key]}' and '{label}' resolve to the same "
                        "scenario; remove one of them"
                    )
                seen[key] = label
                cell = Cell(label=label, condition=cond_name, scenario=scen_name, params=params)
                cells.append(cell)
                for seed in seeds:
                    run_id = _digest([cond_name, hashed, int(seed)])
                    runs.append(
                        RunSpec(
                            run_id=run_id,
                            index=len(runs),
                            cell=cell,
                            seed=int(seed),
                            scenario=data,
                            source=source,
                        )
                    )
    _check_episodes(spec_path, runs, confirm_above is not None)
    labels = [c.label for c in cells]
    if len(set(labels)) != len(labels):  # e.g. two conditions with the same label
        dup = next(lab for lab in labels if labels.count(lab) > 1)
        raise ScenarioError(f"{spec_path}: two cells share the label '{dup}'; give distinct labels")
    return Study(spec=spec, path=spec_path, text=text, cells=cells, runs=runs)


def _check_size(
    spec: StudySpec,
    spec_path: Path,
    paths: list[Path],
    raws: list[dict[str, Any]],
    confirm_above: int | None,
) -> None:
    """Refuse a study of more than MAX_RUNS runs (or ``confirm_above``) before expanding it."""
    per_scenario = spec.n_cells() // len(paths)
    if spec.seeds is not None:
        n_seeds = [len(spec.seeds.values())] * len(paths)
    else:
        n_seeds = [len(_scenario_seeds(raw, p)) for raw, p in zip(raws, paths, strict=True)]
    n_runs = per_scenario * sum(n_seeds)
    if n_runs > MAX_RUNS:
        raise ScenarioError(
            f"{spec_path}: the study has {n_runs} runs ({spec.n_cells()} cells x seeds); "
            f"at most {MAX_RUNS}"
        )
    if confirm_above is not None and n_runs > confirm_above:
        raise ScenarioError(
            f"{spec_path}: the study has {n_runs} runs ({spec.n_cells()} cells x seeds), more "
            f"than {confirm_above}: give --yes to run it"
        )


def _check_episodes(spec_path: Path, runs: list[RunSpec], confirm: bool) -> None:
    """Refuse a study whose runs together allow more than MAX_EPISODES episodes."""
    total = 0
    for run in runs:
        budget = run.scenario.get("budget", {})
        if isinstance(budget, dict):
            try:
                total += int(budget.get("demo_episodes", 0)) + int(
                    budget.get("practice_episodes", 20)
                )
            except (TypeError, ValueError):  # not hri's schema (a custom scenario function)
                pass
    if total > MAX_EPISODES:
        raise ScenarioError(
            f"{spec_path}: the study's {len(runs)} runs allow {total} episodes; at most "
            f"{MAX_EPISODES} (the store and the report hold every episode)"
        )
    if confirm and total > CONFIRM_EPISODES:
        raise ScenarioError(
            f"{spec_path}: the study's {len(runs)} runs allow {total} episodes, more than "
            f"{CONFIRM_EPISODES}: give --yes to run it"
        )


def _scenario_seeds(raw: dict[str, Any], path: Path) -> list[int]:
    seeds = raw.get("seeds")
    if seeds is None:
        raise ScenarioError(f"{path}: no [seeds] table, and the study gives none either")
    if not isinstance(seeds, dict):
        raise ScenarioError(f"{path}: seeds: expected a table")
    try:
        return SeedSpec.model_validate(seeds).values()
    except ValidationError as err:
        raise ScenarioError(validation_message(err, f"{path}: seeds")) from None
