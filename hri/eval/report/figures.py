"""The report's figures, as PNG bytes (matplotlib, Agg backend, no timestamps in the files)."""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after selecting the backend)
import numpy as np  # noqa: E402

from hri.eval.data import Results  # noqa: E402
from hri.eval.report.analysis import CellStats, RunScores  # noqa: E402
from hri.eval.stats import bootstrap_band, iqm, rng_for  # noqa: E402

__all__ = [
    "CURVE_SMOOTHING",
    "Figure",
    "criterion_figure",
    "effort_figure",
    "heatmap_figures",
    "learning_curve_figures",
    "segmentation_figure",
]

#: trailing moving-average window (episodes) applied to each run's curve before averaging
CURVE_SMOOTHING = 5
#: at most this many cells share one learning-curve figure
CELLS_PER_FIGURE = 6
DPI = 100


@dataclass(frozen=True)
class Figure:
    """A rendered figure: a file-name stem, its PNG bytes and a caption."""

    name: str
    png: bytes
    caption: str


def _png(fig: plt.Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def _trailing_mean(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average of each row of ``x: (n_runs, n)`` (partial windows at the start)."""
    c = np.cumsum(np.pad(x, ((0, 0), (1, 0))), axis=1)
    n = x.shape[1]
    idx = np.arange(1, n + 1)
    lo = np.maximum(idx - window, 0)
    return (c[:, idx] - c[:, lo]) / (idx - lo)


def _curves(results: Results, label: str, column: str) -> tuple[np.ndarray, int, bool] | None:
    """``(curves (n_runs, n_episodes), n_demo, padded)`` of a cell's done runs.

    Runs that stopped early (at the criterion, ``budget.stop_at_criterion``)
    are carried forward to the longest run at the mean of their last
    ``criterion_window`` episodes; ``padded`` says whether any was.
    """
    runs = [r for r in results.runs_of(label) if r.numeric(column) is not None]
    if not runs:
        return None
    n = max(r.n_episodes for r in runs)
    window = results.report.criterion_window
    rows = []
    for r in runs:
        values = np.nan_to_num(r.numeric(column), nan=0.0)
        if values.size < n:
            values = np.concatenate([values, np.full(n - values.size, values[-window:].mean())])
        rows.append(values)
    longest = max(runs, key=lambda r: r.n_episodes)
    kind = longest.columns.get("kind")
    n_demo = int(np.sum(kind == "demo")) if kind is not None else 0
    return np.stack(rows), n_demo, any(r.n_episodes < n for r in runs)


def learning_curve_figures(results: Results, seed: int) -> list[Figure]:
    """Success rate and return per episode: mean over seeds with a 95% bootstrap band."""
    labels = [c["label"] for c in results.cells if results.runs_of(c["label"])]
    figures = []
    n_boot = results.report.n_bootstrap
    for start in range(0, len(labels), CELLS_PER_FIGURE):
        chunk = labels[start : start + CELLS_PER_FIGURE]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        n_demo_any = 0
        padded_any = False
        lengths = []
        for i, label in enumerate(chunk):
            colour = f"C{i % 10}"
            for ax, column in zip(axes, ("success", "return"), strict=True):
                got = _curves(results, label, column)
                if got is None:
                    continue
                mat, n_demo, padded = got
                n_demo_any = max(n_demo_any, n_demo)
                padded_any = padded_any or padded
                smooth = _trailing_mean(mat, CURVE_SMOOTHING)
                mean, low, high = bootstrap_band(
                    smooth, rng_for(seed, label, "curve", column), n_boot=n_boot
                )
                x = np.arange(1, mean.size + 1)
                lengths.append(mean.size)
                ax.plot(x, mean, color=colour, lw=1.6, label=f"{label} (n={mat.shape[0]})")
                ax.fill_between(x, low, high, color=colour, alpha=0.18, lw=0)
        # runs that stop at the criterion can differ in length by orders of magnitude
        log_x = bool(lengths) and max(lengths) > 10 * min(lengths)
        for ax, ylabel in zip(axes, ("success rate", "return"), strict=True):
            if n_demo_any:
                ax.axvspan(0.5, n_demo_any + 0.5, color="0.85", zorder=0)
            if log_x:
                ax.set_xscale("log")
            ax.set_xlabel("episode (demonstrations included)" + (", log scale" if log_x else ""))
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
        axes[0].set_ylim(-0.03, 1.03)
        axes[0].legend(fontsize=7, loc="best")
        fig.tight_layout()
        part = start // CELLS_PER_FIGURE + 1
        figures.append(
            Figure(
                name=f"learning_curves_{part}",
                png=_png(fig),
                caption=(
                    f"Learning curves ({part}/{math.ceil(len(labels) / CELLS_PER_FIGURE)}): "
                    f"mean over seeds of each run's {CURVE_SMOOTHING}-episode trailing average, "
                    "with a 95% percentile bootstrap band across seeds"
                    + ("; grey: demonstration episodes" if n_demo_any else "")
                    + (
                        "; runs that stopped at the criterion are carried forward at the mean "
                        f"of their last {results.report.criterion_window} episodes."
                        if padded_any
                        else "."
                    )
                ),
            )
        )
    return figures


def criterion_figure(stats: list[CellStats], window: int, threshold: float) -> Figure:
    """IQM of episodes to criterion per cell, with its stratified-bootstrap 95% CI."""
    rows = [s for s in stats if math.isfinite(s.etc_iqm.point)]
    fig, ax = plt.subplots(figsize=(7, 0.45 * max(len(rows), 2) + 1.2))
    y = np.arange(len(rows))[::-1]
    for yi, s in zip(y, rows, strict=True):
        ax.errorbar(
            s.etc_iqm.point,
            yi,
            xerr=[[s.etc_iqm.point - s.etc_iqm.low], [s.etc_iqm.high - s.etc_iqm.point]],
            fmt="o",
            color="C0",
            capsize=3,
        )
        ax.axvline(s.budget + 1, color="0.7", ls=":", lw=1)
    ax.set_yticks(y, [s.label for s in rows], fontsize=8)
    points = [s.etc_iqm.point for s in rows]
    log_x = bool(points) and max(points) > 10 * min(points)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel("episodes to criterion (IQM, lower is better)" + (", log scale" if log_x else ""))
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    return Figure(
        name="episodes_to_criterion",
        png=_png(fig),
        caption=(
            f"Episodes until the success rate over {window} episodes first reaches {threshold:g} "
            "(IQM over seeds, stratified-bootstrap 95% CI); dotted: budget + 1, the score of a "
            "run that never reaches the criterion."
        ),
    )


def effort_figure(results: Results, scores: list[RunScores]) -> Figure:
    """Final success rate of every run against the tutor effort it received."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    labels = [c["label"] for c in results.cells]
    markers = "osD^v<>"
    for i, label in enumerate(labels):
        mine = [s for s in scores if s.cell == label]
        if not mine:
            continue
        ax.scatter(
            [s.effort for s in mine],
            [s.final_success for s in mine],
            s=22,
            alpha=0.75,
            color=f"C{i % 10}",
            marker=markers[(i // 10) % len(markers)],
            label=label,
        )
    ax.set_xlabel("tutor effort per run (demonstrations + points + gazes + feedback)")
    ax.set_ylabel(f"final success rate (last {results.report.final_window} episodes)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    if len(labels) <= 12:
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return Figure(
        name="performance_vs_effort",
        png=_png(fig),
        caption="Performance against tutor effort: one point per run.",
    )


def heatmap_figures(
    results: Results, scores: list[RunScores], keys: tuple[str, str]
) -> list[Figure]:
    """Mean final success and IQM of episodes to criterion over the 2-D sweep ``keys``.

    One panel per combination of the other factors (condition, scenario, other grid keys).
    """
    kx, ky = keys
    groups: dict[str, list[dict]] = {}
    for cell in results.cells:
        rest = {k: v for k, v in cell["params"].items() if k not in keys}
        name = ", ".join(f"{k}={v}" for k, v in rest.items() if _varies(results, k))
        groups.setdefault(name, []).append(cell)
    xs = _values(results, kx)
    ys = _values(results, ky)
    figures = []
    for metric, title, cmap in (
        ("final_success", "mean final success rate", "viridis"),
        ("etc", "IQM of episodes to criterion", "viridis_r"),
    ):
        grids = []
        for cells in groups.values():
            grid = np.full((len(ys), len(xs)), np.nan)
            for cell in cells:
                vals = np.asarray([getattr(s, metric) for s in scores if s.cell == cell["label"]])
                vals = vals[np.isfinite(vals)]
                if vals.size:
                    i = ys.index(cell["params"][ky])
                    j = xs.index(cell["params"][kx])
                    grid[i, j] = vals.mean() if metric == "final_success" else iqm(vals)
            grids.append(grid)
        finite = np.concatenate([g[np.isfinite(g)] for g in grids])
        vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if vmin == vmax:
            vmin, vmax = vmin - 0.5, vmax + 0.5
        n = len(groups)
        fig, axes = plt.subplots(
            1, n, figsize=(3.6 * n + 1.2, 3.6), squeeze=False, layout="constrained"
        )
        for ax, name, grid in zip(axes[0], groups, grids, strict=True):
            im = ax.imshow(grid, origin="lower", cmap=cmap, aspect="auto", vmin=vmin, vmax=vmax)
            for i in range(len(ys)):
                for j in range(len(xs)):
                    if math.isfinite(grid[i, j]):
                        r, g, b, _ = im.cmap(im.norm(grid[i, j]))
                        dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
                        ax.text(
                            j,
                            i,
                            f"{grid[i, j]:.3g}",
                            ha="center",
                            va="center",
                            fontsize=8,
                            color="white" if dark else "black",
                        )
            ax.set_xticks(range(len(xs)), [_tick(v) for v in xs])
            ax.set_yticks(range(len(ys)), [_tick(v) for v in ys])
            ax.set_xlabel(kx)
            ax.set_ylabel(ky)
            ax.set_title(name or title, fontsize=9)
        fig.colorbar(im, ax=list(axes[0]), shrink=0.85, label=title)
        figures.append(
            Figure(
                name=f"heatmap_{metric}",
                png=_png(fig),
                caption=f"Heat map of the {title} over {kx} x {ky}"
                + (
                    ", one panel per combination of the other factors (one colour scale)."
                    if n > 1
                    else "."
                ),
            )
        )
    return figures


def _varies(results: Results, key: str) -> bool:
    return len({repr(c["params"].get(key)) for c in results.cells}) > 1


def _values(results: Results, key: str) -> list:
    out: list = []
    for cell in results.cells:
        v = cell["params"][key]
        if v not in out:
            out.append(v)
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in out)
    return sorted(out) if numeric else out


def _tick(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def segmentation_figure(stats: list[CellStats], columns: list[str]) -> Figure:
    """Segmentation scores per cell (mean over seeds of each run's last score, 95% CI)."""
    fig, ax = plt.subplots(figsize=(7, 0.5 * max(len(stats), 2) + 1.2))
    y = np.arange(len(stats))[::-1]
    width = 0.8 / len(columns)
    for k, col in enumerate(columns):
        pts = np.array([s.seg[col].point for s in stats])
        lo = np.array([s.seg[col].low for s in stats])
        hi = np.array([s.seg[col].high for s in stats])
        err = np.nan_to_num(np.stack([pts - lo, hi - pts]), nan=0.0)
        ax.barh(
            y + (k - (len(columns) - 1) / 2) * width,
            np.nan_to_num(pts),
            height=width,
            xerr=err,
            capsize=2,
            color=f"C{k}",
            label=col,
        )
    ax.set_yticks(y, [s.label for s in stats], fontsize=8)
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("score (1 = segments match the true task phases)")
    ax.legend(fontsize=8)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    return Figure(
        name="segmentation",
        png=_png(fig),
        caption="Segmentation quality of the learners' demonstration segments against the "
        "true task phases (" + ", ".join(columns) + "): mean with 95% bootstrap CI.",
    )
