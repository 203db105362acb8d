"""Writing a run's results: ``episodes.csv``, ``summary.json`` and a learning-curve plot."""

from __future__ import annotations

import csv
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from hri.runner import COLUMNS

__all__ = ["CsvAppender", "summarise", "plot_learning_curve"]


class CsvAppender:
    """Appends rows to a CSV file and flushes after every run, so an interrupt loses
    nothing already computed. Extra columns (learner stats) follow the standard ones."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.fields: list[str] | None = None
        self._rows: list[dict[str, Any]] = []

    def add(self, rows: list[dict[str, Any]]) -> None:
        self._rows.extend(rows)
        extra = sorted({k for r in self._rows for k in r} - set(COLUMNS))
        fields = [*COLUMNS, *extra]
        if fields != self.fields:  # a new column: rewrite the whole file
            self.fields = fields
            self._write(self._rows, "w")
        else:
            self._write(rows, "a")

    def _write(self, rows: list[dict[str, Any]], mode: str) -> None:
        with self.path.open(mode, newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=self.fields, restval="")
            if mode == "w":
                w.writeheader()
            w.writerows(rows)


def summarise(rows: list[dict[str, Any]], run_summaries: dict[str, dict]) -> dict[str, Any]:
    """Across seeds: mean final success, median episodes to criterion, total effort."""
    finals = [s["final_success_rate"] for s in run_summaries.values()]
    etcs = [s["episodes_to_criterion"] for s in run_summaries.values()]
    reached = [e for e in etcs if e is not None]
    return {
        "runs": len(run_summaries),
        "episodes": len(rows),
        "final_success_rate_mean": float(np.mean(finals)) if finals else math.nan,
        "episodes_to_criterion_median": float(np.median(reached)) if reached else None,
        "runs_reaching_criterion": len(reached),
        "criterion": "success rate >= 0.95 over a 20-episode window (demonstration episodes count)",
        "per_run": run_summaries,
    }


def plot_learning_curve(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    """Success rate per episode (mean over seeds, 20-episode moving average)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_ep: dict[int, list[float]] = defaultdict(list)
    n_demo = 0
    for r in rows:
        by_ep[int(r["episode"])].append(float(r["success"]))
        if r["kind"] == "demo":
            n_demo = max(n_demo, int(r["episode"]) + 1)
    eps = np.array(sorted(by_ep))
    mean = np.array([np.mean(by_ep[e]) for e in eps])
    k = min(20, len(mean))
    smooth = np.convolve(mean, np.ones(k) / k, mode="valid")
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    ax.plot(eps, mean, color="0.75", lw=1, label="success (mean over seeds)")
    ax.plot(eps[k - 1 :], smooth, color="C0", lw=2, label=f"{k}-episode moving average")
    if n_demo:
        ax.axvspan(-0.5, n_demo - 0.5, color="C2", alpha=0.15, label="demonstrations")
    ax.set_xlabel("episode")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_summary(path: Path, summary: dict[str, Any]) -> None:
    path.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
