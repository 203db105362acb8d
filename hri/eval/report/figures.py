"""The report's figures, as PNG bytes (matplotlib, Agg backend, no timestamps in the files)."""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hri.eval.data import Results
from hri.eval.report.analysis import CellStats, RunScores
from hri.eval.stats import bootstrap_band, iqm, rng_for
from hri.numfmt import sig
from hri.plots import legend_overlaps, new_figure, panel_overlaps, style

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
#: CSS pixels per inch of a figure in the HTML report (the PNG itself has the style's 200 dpi)
CSS_PX_PER_INCH = 100


@dataclass(frozen=True)
class Figure:
    """A rendered figure: a file-name stem, its PNG bytes and a caption; ``css_size`` is
    the size it is shown at in the HTML report, ``(width, height)`` CSS px; ``overlaps``
    what its legends cover and which panels overlap (:func:`hri.plots.legend_overlaps`,
    :func:`hri.plots.panel_overlaps`; empty when none)."""

    name: str
    png: bytes
    caption: str
    css_size: tuple[int, int] = (640, 400)
    overlaps: tuple[str, ...] = ()
    #: the same figure as SVG (vectors, text as text), for a paper
    svg: bytes = b""


def _size(width: float = 1.0, height: float = 1.0) -> tuple[float, float]:
    """The style's figure size scaled (a two-panel figure is wider, a tall list taller)."""
    import matplotlib

    w, h = matplotlib.rcParams["figure.figsize"]
    return (w * width, h * height)


#: height of one legend line and width of one of its characters (8 pt text), and the least
#: height of a panel's axes (inches)
LEGEND_LINE_IN, LEGEND_CHAR_IN, MIN_AXES_IN = 0.2, 0.07, 2.0


def _room_for_legends(fig: Any, axes: Any) -> None:
    """Fit the legends under the panels: entries wider than their panel are wrapped, and the
    figure grows taller when the legends need it. Without this, six long condition labels and
    their references made constrained layout shrink the axes to nothing (matplotlib warned
    "axes sizes collapsed to zero") on the active-teacher study."""
    import textwrap

    w, h = fig.get_size_inches()
    chars = max(20, int((w / max(len(axes), 1) - 0.6) / LEGEND_CHAR_IN))
    lines = 0
    for ax in axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        n = 0
        for text in legend.get_texts():
            wrapped = textwrap.fill(text.get_text(), width=chars, subsequent_indent="  ")
            text.set_text(wrapped)
            n += wrapped.count("\n") + 1
        lines = max(lines, n)
    need = MIN_AXES_IN + 1.3 + LEGEND_LINE_IN * lines  # axes + title and x label + legend
    if need > h:
        fig.set_size_inches(w, need)


def _render(name: str, fig: Any, caption: str) -> Figure:
    """PNG bytes of ``fig`` at the style's dpi and SVG (inside :func:`hri.plots.style`)."""
    buf, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    fig.savefig(svg, format="svg", metadata={"Date": None})
    w, h = fig.get_size_inches()
    return Figure(
        name=name,
        png=buf.getvalue(),
        caption=caption,
        css_size=(round(w * CSS_PX_PER_INCH), round(h * CSS_PX_PER_INCH)),
        overlaps=tuple(legend_overlaps(fig) + panel_overlaps(fig, draw=False)),  # one draw
        svg=svg.getvalue(),
    )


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


def _panels(results: Results) -> list[tuple[str, str, list[Any]]]:
    """The learning-curve panels: ``(column, y label, references per cell label)``.

    Success and return when a cell is judged by success; otherwise the figures of merit
    the cells' scenarios declare (a random-walk study plots RMS error, not success)."""
    metrics: dict[str, Any] = {}
    for cell in results.cells:
        runs = results.runs_of(cell["label"])
        if runs and runs[0].metric is not None:
            metrics[cell["label"]] = runs[0].metric
    panels: list[tuple[str, str, list[Any]]] = []
    if not metrics or any(m.kind == "success" for m in metrics.values()):
        panels += [("success", "success rate", []), ("return", "return", [])]
    for label, m in metrics.items():
        if m.kind in ("success", "values"):
            continue
        # a count over time steps is drawn per episode as its column (steps), without the count
        refs = [] if m.kind == "episodes_by_step" else [(label, r) for r in m.reference]
        name = "steps per episode" if m.kind == "episodes_by_step" else m.name
        for i, (col, _, got) in enumerate(panels):
            if col == m.col:
                panels[i] = (col, name if col != "success" else panels[i][1], got + refs)
                break
        else:
            panels.append((m.col, name, refs))
    return panels


def learning_curve_figures(results: Results, seed: int) -> list[Figure]:
    """Each panel's column per episode: mean over seeds with a 95% bootstrap band, a
    legend on every panel, references of the cells' scenarios as dashed lines."""
    labels = [c["label"] for c in results.cells if results.runs_of(c["label"])]
    figures = []
    n_boot = results.report.n_bootstrap
    panels = _panels(results)
    n_parts = math.ceil(len(labels) / CELLS_PER_FIGURE)
    for start in range(0, len(labels), CELLS_PER_FIGURE):
        chunk = labels[start : start + CELLS_PER_FIGURE]
        with style():
            # at most the report's text width (10.5 in = 1050 CSS px): shown unscaled
            w = min(_size(0.85 * len(panels) + 0.3)[0], 10.5)
            fig = new_figure(figsize=(w, _size(1, 1.25)[1]))
            axes = fig.subplots(1, len(panels), squeeze=False)[0]
            n_demo_any = 0
            padded_any = False
            lengths = []
            lows: dict[str, list[float]] = {}
            for i, label in enumerate(chunk):
                colour = f"C{i % 10}"
                for ax, (column, _, _) in zip(axes, panels, strict=True):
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
                    x = np.arange(mean.size)  # episodes from 0, as in episodes.csv and hri run
                    lengths.append(mean.size)
                    lows.setdefault(column, []).append(float(np.nanmin(low)))
                    ax.plot(x, mean, color=colour, lw=1.6, label=f"{label} (n={mat.shape[0]})")
                    ax.fill_between(x, low, high, color=colour, alpha=0.18, lw=0)
            # runs that stop at the criterion can differ in length by orders of magnitude
            log_x = bool(lengths) and max(lengths) > 10 * min(lengths)
            for ax, (column, ylabel, refs) in zip(axes, panels, strict=True):
                for label, ref in refs:
                    if label in chunk:
                        colour = f"C{chunk.index(label) % 10}"
                        tol = "" if ref.tolerance is None else f" ± {ref.tolerance:g}"
                        ax.axhline(
                            ref.value, color=colour, ls="--", lw=1.0,
                            label=f"{ref.label}: {ref.value:g}{tol}",
                        )  # fmt: skip
                if n_demo_any:
                    ax.axvspan(
                        -0.5, n_demo_any - 0.5, color="0.85", zorder=0,
                        label=f"demonstration episodes (0-{n_demo_any - 1})",
                    )  # fmt: skip
                if log_x:
                    ax.set_xscale("symlog", linthresh=10)
                ax.set_xlabel(
                    "episode (from 0, demonstrations included)" + (", log" if log_x else "")
                )
                ax.set_ylabel(ylabel)
                if column == "success":
                    crit = results.report.criterion_success
                    ax.axhline(crit, color="C3", ls=":", lw=1.2, label=f"criterion {crit:g}")
                    ax.axhline(
                        1.0, color="0.45", lw=0.8, label="ceiling: 1 (every episode a success)"
                    )
                    lo = min([crit, *lows.get(column, [])])
                    ax.set_ylim(max(-0.03, lo - 0.05), 1.03)  # fitted; success cannot pass 1
                # every panel its own legend, below it (never over the curves)
                ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=1)
            _room_for_legends(fig, axes)
            part = start // CELLS_PER_FIGURE + 1
            figures.append(
                _render(
                    f"learning_curves_{part}",
                    fig,
                    f"Learning curves ({part}/{n_parts}): "
                    f"mean over seeds of each run's {CURVE_SMOOTHING}-episode trailing average, "
                    "with a 95% percentile bootstrap band across seeds; episodes numbered from 0"
                    + ("; grey: demonstration episodes" if n_demo_any else "")
                    + (
                        "; runs that stopped at the criterion are carried forward at the mean "
                        f"of their last {results.report.criterion_window} episodes."
                        if padded_any
                        else "."
                    ),
                )
            )
    return figures


def criterion_figure(stats: list[CellStats], window: int, threshold: float) -> Figure:
    """IQM of episodes to criterion per cell, with its stratified-bootstrap 95% CI; the
    floor (the window: no run can score less) and each cell's budget + 1 drawn."""
    rows = [s for s in stats if math.isfinite(s.etc_iqm.point)]
    with style():
        fig = new_figure(figsize=_size(1.1, (0.11 * max(len(rows), 2) + 0.45)))
        ax = fig.add_subplot()
        y = np.arange(len(rows))[::-1]
        for k, (yi, s) in enumerate(zip(y, rows, strict=True)):
            ax.errorbar(
                s.etc_iqm.point, yi,
                xerr=[[s.etc_iqm.point - s.etc_iqm.low], [s.etc_iqm.high - s.etc_iqm.point]],
                fmt="o", color="C0", capsize=3,
                label="IQM over seeds, 95% CI" if k == 0 else None,
            )  # fmt: skip
        budgets = sorted({s.budget + 1 for s in rows})
        for k, b in enumerate(budgets):
            ax.axvline(
                b,
                color="0.5",
                ls=":",
                lw=1.2,
                label="budget + 1 (never reached)" if k == 0 else None,
            )
        ax.axvline(
            window, color="C3", ls="--", lw=1.2, label=f"floor: {window} episodes (the window)"
        )
        ax.set_yticks(y, [s.label for s in rows])
        ax.set_ylim(-0.6, len(rows) - 0.4)
        points = [s.etc_iqm.point for s in rows]
        log_x = bool(points) and max(points) > 10 * min(points)
        if log_x:
            ax.set_xscale("log")
        hi = max([*budgets, *(s.etc_iqm.high for s in rows), window + 1])
        if log_x:  # margins by ratio: the linear ones below can reach 0 or less on a log axis
            ax.set_xlim(window / 1.15, hi * 1.15)
        else:
            ax.set_xlim(window - 0.03 * (hi - window) - 0.5, hi + 0.03 * (hi - window) + 0.5)
        ax.set_xlabel(
            "episodes to criterion (IQM, lower is better)" + (", log scale" if log_x else "")
        )
        ax.grid(axis="y", visible=False)
        fig.legend(loc="outside lower center", ncols=3)
        return _render(
            "episodes_to_criterion",
            fig,
            f"Episodes until the success rate over {window} episodes first reaches {threshold:g} "
            f"(IQM over seeds, stratified-bootstrap 95% CI). Dashed: the floor, {window} "
            "episodes, the smallest possible score (a run that succeeds from its first "
            "episode); dotted: budget + 1, the score of a run that never reaches the criterion.",
        )


def effort_figure(results: Results, scores: list[RunScores]) -> Figure:
    """The figure of merit of every run (final success for success scenarios) against the
    tutor effort it received."""
    labels = [c["label"] for c in results.cells]
    metric = next((r.metric for r in results.runs if r.metric is not None), None)
    by_success = metric is None or metric.kind == "success"
    markers = "osD^v<>"
    with style():
        fig = new_figure(figsize=_size(1.1, 1.15))
        ax = fig.add_subplot()
        for i, label in enumerate(labels):
            mine = [s for s in scores if s.cell == label]
            if not mine:
                continue
            ax.scatter(
                [s.effort for s in mine],
                [s.final_success if by_success else s.merit for s in mine],
                s=22, alpha=0.75, color=f"C{i % 10}", marker=markers[(i // 10) % len(markers)],
                label=label,
            )  # fmt: skip
        ax.set_xlabel("tutor effort per run (demonstrated steps + cues + feedback signals)")
        if by_success:
            ax.set_ylabel(f"final success rate (last {results.report.final_window} episodes)")
            ys = [s.final_success for s in scores if math.isfinite(s.final_success)]
            ax.set_ylim(max(-0.03, min(ys, default=0.0) - 0.05), 1.03)  # fitted; at most 1
        else:
            ax.set_ylabel(metric.name)
        if len(labels) <= 12:
            fig.legend(loc="outside right upper", ncols=1)
        return _render(
            "performance_vs_effort",
            fig,
            "Performance against tutor effort: one point per run. Effort adds counts of "
            "different channels (one demonstrated step, pointing gesture, gaze cue or "
            "feedback signal each counts 1); the report's effort table breaks it down.",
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
        with style():
            fig = new_figure(figsize=_size(0.55 * n + 0.2, 0.9))
            axes = fig.subplots(1, n, squeeze=False)
            for ax, name, grid in zip(axes[0], groups, grids, strict=True):
                im = ax.imshow(grid, origin="lower", cmap=cmap, aspect="auto", vmin=vmin, vmax=vmax)
                ax.grid(False)
                for i in range(len(ys)):
                    for j in range(len(xs)):
                        if math.isfinite(grid[i, j]):
                            r, g, b, _ = im.cmap(im.norm(grid[i, j]))
                            dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
                            ax.text(
                                j, i, sig(grid[i, j]), ha="center", va="center",
                                color="white" if dark else "black",
                            )  # fmt: skip
                ax.set_xticks(range(len(xs)), [_tick(v) for v in xs])
                ax.set_yticks(range(len(ys)), [_tick(v) for v in ys])
                ax.set_xlabel(kx)
                ax.set_ylabel(ky)
                ax.set_title(name or title)
            fig.colorbar(im, ax=list(axes[0]), shrink=0.85, label=title)
            figures.append(
                _render(
                    f"heatmap_{metric}",
                    fig,
                    f"Heat map of the {title} over {kx} x {ky}"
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
    with style():
        fig = new_figure(figsize=_size(1.1, 0.13 * max(len(stats), 2) + 0.45))
        ax = fig.add_subplot()
        y = np.arange(len(stats))[::-1]
        width = 0.8 / len(columns)
        for k, col in enumerate(columns):
            pts = np.array([s.seg[col].point for s in stats])
            lo = np.array([s.seg[col].low for s in stats])
            hi = np.array([s.seg[col].high for s in stats])
            err = np.nan_to_num(np.stack([pts - lo, hi - pts]), nan=0.0)
            ax.barh(
                y + (k - (len(columns) - 1) / 2) * width, np.nan_to_num(pts), height=width,
                xerr=err, capsize=2, color=f"C{k}", label=col,
            )  # fmt: skip
        ax.set_yticks(y, [s.label for s in stats])
        ax.set_xlim(0, 1.02)
        ax.set_xlabel("score (1 = segments match the true task phases)")
        ax.grid(axis="y", visible=False)
        fig.legend(loc="outside lower center", ncols=len(columns))  # below: never over a bar
        return _render(
            "segmentation",
            fig,
            "Segmentation quality of the learners' demonstration segments against the "
            "true task phases (" + ", ".join(columns) + "): mean with 95% bootstrap CI.",
        )
