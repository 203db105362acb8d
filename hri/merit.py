"""A scenario's figure of merit: what its results are judged by, and its reference values.

A scenario file names the figure it is about in its ``[metric]`` table
(``docs/scenarios.md``); ``hri run`` prints it, ``summary.json`` records it, the
plot draws it and the study report tabulates it. Kinds:

``success``    success rate over the last ``window`` practice episodes, and episodes to
               the criterion (success >= 0.95 over 20 episodes); the default
``return``     return per episode; the figure is its mean over the last ``window``
               practice episodes (cliff walking's online return, Sutton & Barto Fig. 6.4)
``rms_error``  a learner's RMS error against the true values, per episode (the random
               walk's ``rms_error``, Example 6.2); the figure is its value after the last
               episode (mean over the last ``window``, default 1)
``values``     learned values against a reference table: one ``[[metric.reference]]`` per
               value, each naming its ``column`` (``V[3]``); the figure is the largest
               absolute difference
``episodes_by_step``  episodes completed within the first ``at_step`` time steps of
               practice, counted from the ``steps`` column (the windy gridworld's "about
               170 episodes in 8000 steps", Sutton & Barto Fig. 6.3); NaN if a run stopped
               short of ``at_step``

A ``[[metric.reference]]`` is a published value (``label``, ``value``, optional
``tolerance``): the run's figure (mean over seeds) is judged within it or not, and the
plot draws it. A reference without a tolerance is drawn, not judged (a bound, such as the
optimal return an exploring learner stays below).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from hri.plain_values import PlainValues

__all__ = ["KINDS", "Metric", "Reference", "episodes_by_step", "evaluate", "run_figure"]

#: kind -> (default column, default label, higher is better, default final window)
KINDS: dict[str, tuple[str | None, str, bool, int]] = {
    "success": ("success", "success rate", True, 20),
    "return": ("return", "return per episode", True, 20),
    "rms_error": ("rms_error", "RMS error against the true values", False, 1),
    "values": (None, "learned values against the reference table", False, 1),
    "episodes_by_step": ("steps", "episodes completed", True, 1),
}


class _Strict(PlainValues):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Reference(_Strict):
    label: str = Field(min_length=1, max_length=200, description="where the value comes from")
    value: float = Field(description="the published value")
    tolerance: float | None = Field(
        None, ge=0.0, description="how far the run's figure may be from it (None: drawn only)"
    )
    column: str | None = Field(
        None, max_length=100, description="kind 'values': the episode column, e.g. 'V[3]'"
    )

    def within(self, figure: float) -> bool | None:
        """Whether ``figure`` lies within the tolerance (None: no tolerance or no figure)."""
        if self.tolerance is None or not math.isfinite(figure):
            return None
        return abs(figure - self.value) <= self.tolerance + 1e-12


class Metric(_Strict):
    kind: Literal["success", "return", "rms_error", "values", "episodes_by_step"] = Field(
        "success", description="what the scenario is judged by"
    )
    at_step: int | None = Field(
        None, ge=1, le=10**9, description="kind 'episodes_by_step': the time step counted up to"
    )
    column: str | None = Field(
        None, max_length=100, description="the episode column (default: the kind's)"
    )
    label: str | None = Field(None, max_length=200, description="axis and printout label")
    window: int | None = Field(
        None, ge=1, le=100_000, description="final figure over the last N practice episodes"
    )
    smooth: int = Field(1, ge=1, le=10_000, description="plot: trailing moving average, episodes")
    reference: list[Reference] = Field(default_factory=list, max_length=100)
    ylim: tuple[float, float] | None = Field(
        None, description="plot: the y range, e.g. a book figure's (default: fitted to the data)"
    )

    @model_validator(mode="after")
    def _columns(self):
        if self.ylim is not None and not self.ylim[0] < self.ylim[1]:
            raise ValueError(f"ylim {list(self.ylim)}: expected [low, high] with low < high")
        if self.kind == "values":
            if not self.reference or any(r.column is None for r in self.reference):
                raise ValueError("kind 'values' needs [[metric.reference]] entries with a column")
        elif any(r.column is not None for r in self.reference):
            raise ValueError("a reference's column is only for kind 'values'")
        if (self.kind == "episodes_by_step") != (self.at_step is not None):
            raise ValueError("at_step: expected it with kind 'episodes_by_step', and only then")
        return self

    @property
    def col(self) -> str | None:
        return self.column or KINDS[self.kind][0]

    @property
    def name(self) -> str:
        return self.label or KINDS[self.kind][1]

    @property
    def higher_is_better(self) -> bool:
        return KINDS[self.kind][2]

    @property
    def final_window(self) -> int:
        return self.window or KINDS[self.kind][3]

    def describe(self) -> str:
        """How the final figure is taken, in words."""
        w = self.final_window
        if self.kind == "values":
            return "largest |learned - reference| over the table, after the last episode"
        if self.kind == "episodes_by_step":
            return f"{self.name} within the first {self.at_step} time steps of practice"
        where = "after the last episode" if w == 1 else f"mean over the last {w} practice episodes"
        return f"{self.name}, {where}"


def _practice(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    practice = [r for r in rows if r.get("kind") == "practice"]
    return practice or rows


def _num(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def run_figure(metric: Metric, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One run's figure of merit from its episode rows (in episode order).

    Returns ``{"figure": float}`` plus, for kind ``values``, ``"values": {column: learned}``.
    NaN when the rows lack the column (a learner that does not report it)."""
    tail = _practice(rows)[-metric.final_window :]
    if metric.kind == "values":
        last = rows[-1] if rows else {}
        learned = {r.column: _num(last.get(r.column)) for r in metric.reference}
        diffs = [abs(learned[r.column] - r.value) for r in metric.reference]
        return {"figure": max(diffs) if diffs else math.nan, "values": learned}
    if metric.kind == "episodes_by_step":
        return {"figure": episodes_by_step(_practice(rows), metric.col, metric.at_step)}
    vals = np.array([_num(r.get(metric.col)) for r in tail], dtype=float)
    vals = vals[np.isfinite(vals)]
    return {"figure": float(vals.mean()) if vals.size else math.nan}


def episodes_by_step(rows: list[dict[str, Any]], column: str, at_step: int) -> float:
    """Episodes whose last step falls within the first ``at_step`` steps (``column`` holds each
    episode's steps); NaN when the rows end before ``at_step`` or lack the column."""
    steps = np.array([_num(r.get(column)) for r in rows], dtype=float)
    if not steps.size or not np.isfinite(steps).all():
        return math.nan
    ends = np.cumsum(steps)
    if ends[-1] < at_step:
        return math.nan  # too few steps were run to count up to at_step
    return float(np.sum(ends <= at_step))


def _interval(x: np.ndarray, seed: int = 0) -> tuple[float, float, float]:
    from hri.results import bootstrap_band

    x = x[np.isfinite(x)]
    if not x.size:
        return math.nan, math.nan, math.nan
    mean, low, high = bootstrap_band(x[:, None], rng=seed)
    return float(mean[0]), float(low[0]), float(high[0])


def evaluate(metric: Metric, per_run: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """The figure across runs, for ``summary.json``: ``per_run`` maps a run id to its rows.

    ``mean`` with a 95% bootstrap interval across runs (``low``, ``high``), and each
    reference with the figure it is judged against and whether it is within tolerance."""
    figures = {rid: run_figure(metric, rows) for rid, rows in per_run.items()}
    x = np.array([f["figure"] for f in figures.values()], dtype=float)
    mean, low, high = _interval(x)
    refs = []
    for ref in metric.reference:
        if metric.kind == "values":
            learned = np.array([f["values"][ref.column] for f in figures.values()], dtype=float)
            got = _interval(learned)[0]
        else:
            got = mean
        refs.append({**ref.model_dump(), "figure": got, "within": ref.within(got)})
    judged = [r["within"] for r in refs if r["within"] is not None]
    present = {k for rows in per_run.values() for r in rows for k in r}
    wanted = [r.column for r in metric.reference] if metric.kind == "values" else [metric.col]
    missing = [c for c in wanted if c is not None and present and c not in present]
    return _no_nan(
        {
            "kind": metric.kind,
            "column": metric.col,
            "label": metric.name,
            "how": metric.describe(),
            "higher_is_better": metric.higher_is_better,
            "runs": len(figures),
            "mean": mean,
            "low": low,
            "high": high,
            "per_run": {rid: f["figure"] for rid, f in figures.items()},
            "reference": refs,
            "references_met": None if not judged else all(judged),
            # a column no episode has (a typo, or a learner that does not report it)
            "missing_columns": missing,
        }
    )


def _no_nan(value: Any) -> Any:
    """NaN as None, so that summary.json is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _no_nan(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_no_nan(v) for v in value]
    return value
