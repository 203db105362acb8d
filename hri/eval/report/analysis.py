"""The numbers of a study report: per-run scores, per-cell intervals, comparisons.

Everything here is a pure function of the loaded :class:`~hri.eval.data.Results`
and the report seed; figures and text are made from these in
:mod:`hri.eval.report.figures` and :mod:`hri.eval.report.build`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hri.eval.data import EFFORT_COLUMNS, Results, RunData
from hri.eval.metrics import (
    episodes_to_criterion,
    final_mean,
    last_finite,
    merit_of,
    run_effort,
    run_rows,
)
from hri.eval.stats import (
    cliffs_delta,
    holm,
    iqm_rows,
    mann_whitney_p,
    mean_rows,
    poi_ci,
    rng_for,
    stratified_bootstrap_ci,
)
from hri.numfmt import sig

__all__ = [
    "SEG_COLUMNS",
    "CellStats",
    "Comparison",
    "RunScores",
    "cell_stats",
    "comparisons",
    "condition_stats",
    "heatmap_keys",
    "run_scores",
]

#: learner statistics columns that score segmentation against the true task phases
SEG_COLUMNS = ("seg_f1", "seg_ari")
#: the metrics compared between conditions: name -> (label, higher is better)
METRICS = {
    "final_success": ("final success rate", True),
    "etc": ("episodes to criterion", False),
    "final_return": ("final return", True),
}


@dataclass(frozen=True)
class RunScores:
    """Scores of one done run (NaN where the run has no such column)."""

    run_id: str
    cell: str
    seed: int
    n_episodes: int
    budget: int
    final_success: float
    final_return: float
    etc: int
    reached: bool
    effort: float
    seg: dict[str, float]
    #: the run's figure of merit (its scenario's ``[metric]``, :func:`hri.merit.run_figure`)
    merit: float = math.nan
    #: effort by channel (:data:`hri.run_summary.EFFORT_UNITS` keys)
    effort_by: dict[str, float] = field(default_factory=dict)


def _effort_by(run: RunData) -> dict[str, float]:
    from hri.run_summary import effort_of

    return {k: float(v) for k, v in effort_of(run_rows(run, list(EFFORT_COLUMNS))).items()}


def run_scores(results: Results) -> list[RunScores]:
    """One :class:`RunScores` per done run, in design order."""
    rep = results.report
    out = []
    for run in results.runs:
        if run.status != "done" or run.n_episodes == 0:
            continue
        success = run.numeric("success")
        n = run.n_episodes
        budget = max(n, run.budget or 0)
        etc = (
            episodes_to_criterion(success, rep.criterion_window, rep.criterion_success)
            if success is not None
            else n + 1
        )
        if etc > n:  # never reached: budget + 1, also for a run that stopped early
            etc = budget + 1
        out.append(
            RunScores(
                run_id=run.run_id,
                cell=run.cell,
                seed=run.seed,
                n_episodes=n,
                budget=budget,
                final_success=final_mean(run, "success", rep.final_window),
                final_return=final_mean(run, "return", rep.final_window),
                etc=etc,
                reached=etc <= budget,
                effort=run_effort(run),
                seg={c: last_finite(run, c) for c in SEG_COLUMNS},
                merit=merit_of(run),
                effort_by=_effort_by(run),
            )
        )
    return out


@dataclass(frozen=True)
class Interval:
    point: float
    low: float
    high: float

    def fmt(self) -> str:
        """``point [low, high]``, each to three significant digits (:func:`hri.numfmt.sig`)."""
        if not math.isfinite(self.point):
            return sig(None)
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            return sig(self.point)
        return f"{sig(self.point)} [{sig(self.low)}, {sig(self.high)}]"


@dataclass(frozen=True)
class CellStats:
    """Interval estimates of one cell (or one condition aggregated over cells)."""

    label: str
    planned: int
    done: int
    failed: int
    final_success: Interval
    final_return: Interval
    etc_iqm: Interval
    reached: int
    budget: int
    effort: Interval
    seg: dict[str, Interval] = field(default_factory=dict)
    merit: Interval = Interval(math.nan, math.nan, math.nan)
    #: mean effort per run by channel (:data:`hri.run_summary.EFFORT_UNITS` keys)
    effort_by: dict[str, float] = field(default_factory=dict)


def _finite(values: list[float]) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    return arr[np.isfinite(arr)]


def _stats(
    label: str,
    strata: list[list[RunScores]],
    runs: list[RunData],
    results: Results,
    seed: int,
    seg_columns: list[str],
) -> CellStats:
    n_boot = results.report.n_bootstrap

    def ci(attr: str, statistic: Any) -> Interval:
        samples = [_finite([getattr(s, attr) for s in stratum]) for stratum in strata]
        return Interval(
            *stratified_bootstrap_ci(samples, statistic, rng_for(seed, label, attr), n_boot=n_boot)
        )

    seg = {}
    for col in seg_columns:
        samples = [_finite([s.seg[col] for s in stratum]) for stratum in strata]
        seg[col] = Interval(
            *stratified_bootstrap_ci(samples, mean_rows, rng_for(seed, label, col), n_boot=n_boot)
        )
    flat = [s for stratum in strata for s in stratum]
    effort_by = {
        k: float(np.mean([s.effort_by.get(k, 0.0) for s in flat])) if flat else math.nan
        for k in (flat[0].effort_by if flat else {})
    }
    return CellStats(
        label=label,
        planned=len(runs),
        done=sum(r.status == "done" for r in runs),
        failed=sum(r.status == "failed" for r in runs),
        final_success=ci("final_success", mean_rows),
        final_return=ci("final_return", mean_rows),
        etc_iqm=ci("etc", iqm_rows),
        reached=sum(s.reached for s in flat),
        budget=max((s.budget for s in flat), default=0),
        effort=ci("effort", mean_rows),
        seg=seg,
        merit=ci("merit", mean_rows),
        effort_by=effort_by,
    )


def seg_columns(results: Results) -> list[str]:
    """The segmentation columns that this study's episodes actually hold."""
    return [c for c in SEG_COLUMNS if results.has_column(c)]


def cell_stats(results: Results, scores: list[RunScores], seed: int) -> list[CellStats]:
    """Per design cell: means with bootstrap CIs, IQM of episodes to criterion with its CI."""
    cols = seg_columns(results)
    out = []
    for cell in results.cells:
        label = cell["label"]
        mine = [s for s in scores if s.cell == label]
        out.append(
            _stats(label, [mine], results.runs_of(label, done_only=False), results, seed, cols)
        )
    return out


def condition_stats(results: Results, scores: list[RunScores], seed: int) -> list[CellStats] | None:
    """Per named condition, aggregated over its cells (scenarios x grid points) as strata.

    None when the study has fewer than two named conditions or one cell per
    condition (then :func:`cell_stats` says it all).
    """
    conditions: dict[str, list[str]] = {}
    for cell in results.cells:
        conditions.setdefault(cell["condition"], []).append(cell["label"])
    if len(conditions) < 2 or all(len(v) == 1 for v in conditions.values()):
        return None
    cols = seg_columns(results)
    labels_of = condition_labels(results)
    out = []
    for name, labels in conditions.items():
        strata = [[s for s in scores if s.cell == lab] for lab in labels]
        runs = [r for lab in labels for r in results.runs_of(lab, done_only=False)]
        out.append(_stats(labels_of.get(name, name), strata, runs, results, seed, cols))
    return out


def condition_labels(results: Results) -> dict[str, str]:
    """Condition name -> the label its cells are shown with (the spec's ``label``, else the
    name): one vocabulary for conditions in every table and figure."""
    import json

    spec = json.loads(results.study["spec_json"])
    return {c["name"]: c.get("label") or c["name"] for c in spec.get("conditions", [])}


def min_seeds(scores: list[RunScores], results: Results) -> int:
    """The fewest done runs (seeds) of any cell that has one."""
    counts = [sum(s.cell == c["label"] for s in scores) for c in results.cells]
    counts = [n for n in counts if n]
    return min(counts) if counts else 0


@dataclass(frozen=True)
class Comparison:
    """One metric of cell ``a`` against cell ``b`` (the baseline).

    ``poi`` is the probability that a run of ``a`` is better than a run of
    ``b`` (for episodes to criterion, better means fewer).
    """

    a: str
    b: str
    metric: str
    mean_a: float
    mean_b: float
    poi: Interval
    cliffs_delta: float
    p_value: float
    p_holm: float = math.nan


def _pairs(results: Results) -> list[tuple[str, str]]:
    cells = results.cells
    if not cells:
        return []
    names = []
    for c in cells:
        if c["condition"] not in names:
            names.append(c["condition"])
    if len(names) > 1:
        spec_baseline = results.report.baseline
        baseline = spec_baseline if spec_baseline is not None else names[0]
        pairs = []
        for c in cells:
            if c["condition"] == baseline:
                continue
            rest = {k: v for k, v in c["params"].items() if k != "condition"}
            for b in cells:
                brest = {k: v for k, v in b["params"].items() if k != "condition"}
                if b["condition"] == baseline and brest == rest:
                    pairs.append((c["label"], b["label"]))
        return pairs
    first = cells[0]["label"]
    return [(c["label"], first) for c in cells[1:]]


def compared_metrics(results: Results) -> dict[str, tuple[str, bool]]:
    """What :func:`comparisons` compares: :data:`METRICS` when a cell is judged by success,
    else the figure of merit its scenarios declare (name -> (label, higher is better))."""
    metrics = [r.metric for r in results.runs if r.metric is not None]
    if not metrics or any(m.kind == "success" for m in metrics):
        return METRICS
    m = metrics[0]
    same = all((x.kind, x.name) == (m.kind, m.name) for x in metrics)
    return {"merit": (m.name if same else "figure of merit", m.higher_is_better)}


def comparisons(results: Results, scores: list[RunScores], seed: int) -> list[Comparison]:
    """Each cell against its baseline cell, for every metric in :data:`METRICS`.

    Baseline: with several named conditions, the cell of the baseline condition
    (``report.baseline``, default the first) with the same scenario and grid
    point; otherwise the first cell. p-values are Holm-adjusted over the
    whole table.
    """
    out: list[Comparison] = []
    n_boot = results.report.n_bootstrap
    for a, b in _pairs(results):
        sa = [s for s in scores if s.cell == a]
        sb = [s for s in scores if s.cell == b]
        for metric, (_, higher) in compared_metrics(results).items():
            xa = _finite([getattr(s, metric) for s in sa])
            xb = _finite([getattr(s, metric) for s in sb])
            sign = 1.0 if higher else -1.0
            poi = Interval(
                *poi_ci(sign * xa, sign * xb, rng_for(seed, a, b, metric), n_boot=n_boot)
            )
            out.append(
                Comparison(
                    a=a,
                    b=b,
                    metric=metric,
                    mean_a=float(xa.mean()) if xa.size else math.nan,
                    mean_b=float(xb.mean()) if xb.size else math.nan,
                    poi=poi,
                    cliffs_delta=cliffs_delta(sign * xa, sign * xb)
                    if xa.size and xb.size
                    else math.nan,
                    p_value=mann_whitney_p(xa, xb),
                )
            )
    adjusted = holm([c.p_value for c in out])
    return [Comparison(**{**c.__dict__, "p_holm": p}) for c, p in zip(out, adjusted, strict=True)]


def heatmap_keys(results: Results) -> tuple[str, str] | None:
    """The two grid keys of the heat map: the spec's ``report.heatmap``, or the only two
    grid keys with at least two numeric values each; None if there is no 2-D sweep."""
    if results.report.heatmap is not None:
        k = results.report.heatmap
        return k[0], k[1]
    spec_grid = results.grid_keys
    numeric = []
    for key in spec_grid:
        values = {repr(c["params"].get(key)) for c in results.cells}
        if len(values) >= 2 and all(
            isinstance(c["params"].get(key), (int, float))
            and not isinstance(c["params"].get(key), bool)
            for c in results.cells
        ):
            numeric.append(key)
    return (numeric[0], numeric[1]) if len(numeric) == 2 else None
