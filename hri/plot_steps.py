"""The figure of kind ``episodes_by_step``: episodes completed against time steps.

Sutton & Barto draw Example 6.5 this way (Figure 6.3): time steps on the x axis,
episodes completed on the y axis, so that the slope is the learner's speed (one
episode per ~17 steps once Sarsa has found the wind's way). Each run's
staircase is sampled on a common grid of time steps; the mean over runs comes
with a 95% bootstrap band, the references are drawn as horizontal lines and the
counting point ``at_step`` as a vertical one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hri.plots import (
    _reference_lines,
    by_run,
    mean_with_band,
    new_figure,
    save_figure,
    style,
    title_of,
)

#: points on the common time-step grid
GRID_POINTS = 400


def completed_by_step(steps: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """``(n_runs, len(grid))``: episodes completed by each time step of ``grid``, from each
    run's steps per episode ``steps`` ``(n_runs, n_episodes)`` (NaN: not run)."""
    out = np.empty((len(steps), len(grid)))
    for i, run in enumerate(steps):
        ends = np.cumsum(run[np.isfinite(run)])
        out[i] = np.searchsorted(ends, grid, side="right")
    return out


def plot_episodes_by_step(
    rows: list[dict[str, Any]], metric: Any, path: Path, title: str | None, seed: int
) -> Any:
    x, _, n_demo = by_run(rows, metric.col)
    steps = x[:, n_demo:]  # practice only, as the figure of merit counts
    totals = np.nansum(steps, axis=1)
    horizon = float(totals.min()) if totals.size else 0.0  # every run reaches it
    grid = np.linspace(0.0, horizon, GRID_POINTS)
    title = title or title_of(rows)
    with style():
        fig = new_figure()
        ax = fig.add_subplot()
        if horizon > 0:
            done = completed_by_step(steps, grid)
            mean_with_band(ax, grid, done, f"{metric.name} (mean over seeds)", seed)
        _reference_lines(ax, metric.reference)
        ax.axvline(
            metric.at_step, color="0.35", ls=":", lw=1.0, label=f"counted at step {metric.at_step}"
        )
        ax.set_xlim(0.0, max(horizon, float(metric.at_step)) * 1.02)
        ax.set_ylim(bottom=0.0)
        ax.set_xlabel("time steps of practice")
        ax.set_ylabel(metric.name)
        ax.set_title(f"{title}\n{len(steps)} seed(s), at least {int(horizon)} steps each")
        fig.legend(loc="outside lower center", ncols=1 if metric.reference else 2)
        save_figure(fig, path)
    return fig
