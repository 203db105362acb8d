"""A study's results read back from its store, as numpy arrays per run.

:func:`load_results` is what the summary table and the report work from, so
both see exactly the same data.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hri.errors import ScenarioError
from hri.eval.spec import ReportSpec
from hri.eval.store import Store

__all__ = ["EFFORT_COLUMNS", "Results", "RunData", "load_results"]

#: per-episode counts of what tutors showed or said (summed into a run's effort)
EFFORT_COLUMNS = ("demos", "pointing", "gaze", "feedback_pos", "feedback_neg")


@dataclass
class RunData:
    """One planned run. ``columns`` maps an episode column to its values, shape ``(n_episodes,)``.

    Numeric columns are float arrays (missing values NaN); other columns are
    object arrays. A run that has not finished has ``status`` None and no columns.
    """

    run_id: str
    cell: str
    seed: int
    status: str | None
    error: str | None
    summary: dict[str, Any]
    #: episodes the scenario allows (demonstrations + practice); a run may stop
    #: earlier (``budget.stop_at_criterion``)
    budget: int | None = None
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    #: the scenario's figure of merit (:class:`hri.merit.Metric`; success if it names none)
    metric: Any = None
    #: the run's resolved scenario (a dict as stored; the truth behind learners' estimates)
    scenario: dict[str, Any] = field(default_factory=dict)

    @property
    def n_episodes(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def numeric(self, name: str) -> np.ndarray | None:
        """Column ``name`` as floats, shape ``(n_episodes,)``, or None if absent/non-numeric."""
        col = self.columns.get(name)
        if col is None or col.dtype == object:
            return None
        return col


@dataclass
class Results:
    """Everything a study directory holds, in design order."""

    out_dir: Path
    study: dict[str, Any]
    report: ReportSpec
    cells: list[dict[str, Any]]
    runs: list[RunData]
    episode_columns: list[str]

    def runs_of(self, cell: str, *, done_only: bool = True) -> list[RunData]:
        return [r for r in self.runs if r.cell == cell and (r.status == "done" or not done_only)]

    @property
    def grid_keys(self) -> list[str]:
        """The swept scenario keys (the spec's ``grid`` table), in order."""
        return list(json.loads(self.study["spec_json"]).get("grid", {}))

    def has_column(self, name: str) -> bool:
        """Whether any done run has a numeric, not-all-NaN column ``name``."""
        for run in self.runs:
            col = run.numeric(name)
            if col is not None and np.isfinite(col).any():
                return True
        return False


def _as_array(values: list[Any]) -> np.ndarray:
    if all(isinstance(v, (int, float, bool)) for v in values):
        return np.asarray(values, dtype=float)
    return np.asarray(values, dtype=object)


def _budget(scenario: dict[str, Any]) -> int | None:
    """Demonstration + practice episodes of a resolved scenario dict (None if unreadable)."""
    from hri.scenario import Budget  # its defaults apply to keys the file leaves out

    try:
        budget = Budget.model_validate(scenario.get("budget", {}))
    except ValueError:  # not a scenario of hri.scenario's schema (a custom run function)
        return None
    return budget.demo_episodes + budget.practice_episodes


def _metric(scenario: dict[str, Any]) -> Any:
    """The figure of merit of a resolved scenario dict (success if it has none or it is
    unreadable: the report never fails on it)."""
    from hri.merit import Metric

    try:
        return Metric.model_validate(scenario.get("metric", {}))
    except ValueError:
        return Metric()


def load_results(out_dir: str | Path) -> Results:
    """Read a study directory's store (raises :class:`ScenarioError` if there is none)."""
    store = Store(out_dir)
    if not store.exists():
        raise ScenarioError(f"{out_dir}: no study store ({store.path} does not exist)")
    conn = store.connect()
    try:
        study = store.study_row(conn)
        cells = store.cells(conn)
        runs = store.runs(conn)
        columns, rows = store.episodes(conn)
    finally:
        conn.close()
    spec = json.loads(study["spec_json"])
    report = ReportSpec.model_validate(spec.get("report", {}))
    by_run: dict[str, list[tuple[Any, ...]]] = {}
    for row in rows:
        by_run.setdefault(row[0], []).append(row)
    out: list[RunData] = []
    for run in runs:
        data = RunData(
            run_id=run["run_id"],
            cell=run["cell"],
            seed=int(run["seed"]),
            status=run["status"],
            error=run["error"],
            summary=run["summary"],
            budget=_budget(run["scenario"]),
            metric=_metric(run["scenario"]),
            scenario=run["scenario"],
        )
        mine = by_run.get(run["run_id"], [])
        if mine:
            for j, name in enumerate(columns):
                data.columns[name] = _as_array([r[j] for r in mine])
        out.append(data)
    return Results(
        out_dir=Path(out_dir),
        study=study,
        report=report,
        cells=cells,
        runs=out,
        episode_columns=columns,
    )
