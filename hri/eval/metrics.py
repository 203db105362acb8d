"""Scores of one run, and the per-cell summary table printed after a study.

All scores are computed from the stored episodes (not from the run
function's own summary), so a study's numbers depend only on its store.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hri.eval.data import EFFORT_COLUMNS, Results, RunData
from hri.numfmt import sig

__all__ = [
    "CellSummary",
    "episodes_to_criterion",
    "final_mean",
    "run_effort",
    "summarise_cells",
    "format_table",
]


def episodes_to_criterion(success: np.ndarray, window: int, threshold: float) -> int:
    """Episodes until the success rate over the last ``window`` episodes first reaches ``threshold``.

    ``success``: shape ``(n_episodes,)`` of 0/1, demonstration episodes
    included (they count as episodes). The count includes the window, so the
    smallest possible value is ``window``. A run that never reaches the
    criterion (or is shorter than the window) scores ``n_episodes + 1``.
    """
    s = np.asarray(success, dtype=float)
    n = s.size
    if n < window:
        return n + 1
    rolling = np.convolve(s, np.ones(window), "valid") / window
    hits = np.flatnonzero(rolling >= threshold - 1e-12)
    return int(hits[0] + window) if hits.size else n + 1


def _practice_mask(run: RunData) -> np.ndarray:
    kind = run.columns.get("kind")
    if kind is None:
        return np.ones(run.n_episodes, dtype=bool)
    mask = np.asarray(kind == "practice", dtype=bool)
    return mask if mask.any() else np.ones(run.n_episodes, dtype=bool)


def final_mean(run: RunData, column: str, window: int) -> float:
    """Mean of ``column`` over the last ``window`` practice episodes (all episodes if none)."""
    values = run.numeric(column)
    if values is None:
        return math.nan
    tail = values[_practice_mask(run)][-window:]
    tail = tail[np.isfinite(tail)]
    return float(tail.mean()) if tail.size else math.nan


def last_finite(run: RunData, column: str) -> float:
    """The last non-NaN value of ``column`` (e.g. a learner's segmentation score), or NaN."""
    values = run.numeric(column)
    if values is None:
        return math.nan
    finite = values[np.isfinite(values)]
    return float(finite[-1]) if finite.size else math.nan


def run_effort(run: RunData) -> float:
    """Everything the tutors showed or said in the run: the sum of the effort columns."""
    total = 0.0
    for name in EFFORT_COLUMNS:
        values = run.numeric(name)
        if values is not None:
            total += float(np.nansum(values))
    return total


def run_rows(run: RunData, columns: list[str]) -> list[dict[str, Any]]:
    """The run's episodes as row dicts of ``columns`` (and ``kind``), for :mod:`hri.merit`."""
    cols = {c: run.columns[c] for c in [*columns, "kind"] if c in run.columns}
    return [{"episode": i, **{c: v[i] for c, v in cols.items()}} for i in range(run.n_episodes)]


def merit_of(run: RunData) -> float:
    """The run's figure of merit (NaN if the run lacks its column)."""
    from hri.merit import Metric, run_figure

    metric = run.metric or Metric()
    cols = [r.column for r in metric.reference if r.column] or [metric.col]
    return float(run_figure(metric, run_rows(run, cols))["figure"])


@dataclass(frozen=True)
class CellSummary:
    """One row of the summary table (means over the cell's done runs)."""

    label: str
    planned: int
    done: int
    failed: int
    final_success: float
    final_return: float
    effort: float
    #: the mean figure of merit of the cell's scenario ([metric]; NaN if not reported)
    merit: float = math.nan
    #: its label, when the cell is judged by another figure than success (else None)
    merit_label: str | None = None


def summarise_cells(results: Results) -> list[CellSummary]:
    """Per cell: run counts, success rate and return over the last episodes, tutor effort."""
    window = results.report.final_window
    out = []
    for cell in results.cells:
        runs = results.runs_of(cell["label"], done_only=False)
        done = [r for r in runs if r.status == "done"]

        def mean(values: list[float]) -> float:
            arr = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
            return float(arr.mean()) if arr.size else math.nan

        out.append(
            CellSummary(
                label=cell["label"],
                planned=len(runs),
                done=len(done),
                failed=sum(r.status == "failed" for r in runs),
                final_success=mean([final_mean(r, "success", window) for r in done]),
                final_return=mean([final_mean(r, "return", window) for r in done]),
                effort=mean([run_effort(r) for r in done]),
                merit=mean([merit_of(r) for r in done]),
                merit_label=next(
                    (r.metric.name for r in done if r.metric and r.metric.kind != "success"), None
                ),
            )
        )
    return out


def format_table(rows: list[CellSummary], final_window: int) -> str:
    """A plain-text table of :func:`summarise_cells` (for the terminal)."""
    head = ["condition", "runs", "failed", f"success (last {final_window})", "return", "effort"]
    merit = next((r.merit_label for r in rows if r.merit_label), None)
    if merit is not None:  # the figure the scenarios are about comes first
        head.insert(3, merit)
    body = [
        [
            r.label,
            f"{r.done}/{r.planned}",
            str(r.failed),
            *([sig(r.merit)] if merit is not None else []),
            sig(r.final_success),
            sig(r.final_return),
            sig(r.effort),
        ]
        for r in rows
    ]
    widths = [max(len(x) for x in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    for row in body:
        cells = [row[0].ljust(widths[0])] + [
            x.rjust(w) for x, w in zip(row[1:], widths[1:], strict=True)
        ]
        lines.append("  ".join(cells))
    return "\n".join(lines)
