"""``hri run``'s figure: the scenario's figure of merit per episode, PNG at 200 dpi + SVG.

One style file (``hri/styles/hri.mplstyle``, :func:`style`) sets sizes and fonts for
every figure hri writes, this one and the study report's. Legends sit outside the
axes, and :func:`legend_overlaps` checks that no legend covers data (tests call it on
every figure). matplotlib is imported inside the functions: importing this module
costs nothing.
"""

from __future__ import annotations

import io
import math
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "STYLE",
    "bootstrap_band",
    "legend_overlaps",
    "panel_overlaps",
    "plot_learning_curve",
    "plot_metric",
    "save_figure",
    "style",
    "title_of",
]

#: the style file of every figure hri writes
STYLE = Path(__file__).with_name("styles") / "hri.mplstyle"


@contextmanager
def style() -> Iterator[None]:
    """Draw inside ``with style():`` to get hri's figure style (:data:`STYLE`)."""
    import matplotlib.style

    with matplotlib.style.context(str(STYLE)):
        yield


def new_figure(**kwargs: Any) -> Any:
    """A matplotlib Figure on the Agg canvas (no pyplot state), sized by the style."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Any, path: Path) -> None:
    """Write ``fig`` to ``path`` (PNG at the style's dpi) and beside it as SVG, atomically."""
    from hri.results import write_atomic

    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png")
    fig.savefig(svg, format="svg", metadata={"Date": None})
    path = Path(path)
    write_atomic(path, png.getvalue())
    write_atomic(path.with_suffix(".svg"), svg.getvalue())


def _covers(artist: Any, box: Any) -> bool:
    """Whether the display-space box ``box`` meets the data an artist draws: the polyline of
    a line, the filled paths of a collection (bands, markers) or of a patch (bars)."""
    from matplotlib.collections import Collection, LineCollection, PathCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.path import Path as MplPath

    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        xy = artist.get_transform().transform(xy[np.isfinite(xy).all(axis=1)])
        if len(xy) == 1:
            return bool(box.contains(*xy[0]))
        return len(xy) > 1 and MplPath(xy).intersects_bbox(box, filled=False)
    if isinstance(artist, Collection):
        if isinstance(artist, PathCollection):  # scatter markers: one per offset
            pts = artist.get_offset_transform().transform(artist.get_offsets())
            return bool(any(box.contains(*p) for p in pts))
        t, filled = artist.get_transform(), not isinstance(artist, LineCollection)
        return any(p.transformed(t).intersects_bbox(box, filled=filled) for p in artist.get_paths())
    if isinstance(artist, Patch):
        return (
            artist.get_path().transformed(artist.get_transform()).intersects_bbox(box, filled=True)
        )
    return False


def legend_overlaps(fig: Any) -> list[str]:
    """What legends of ``fig`` cover: ``"legend of axes i over <artist>"`` for every data
    artist (line point, band, bar) of any axes whose box meets a legend's box in display
    space. Empty when no legend covers data. Call after the figure is drawn or saved."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    found = []
    for leg in legends:
        box = leg.get_window_extent(renderer)
        for i, ax in enumerate(fig.axes):
            if ax.get_label() == "<colorbar>":
                continue
            artists = [*ax.lines, *ax.collections, *ax.patches]
            for art in artists:
                if not art.get_visible():
                    continue
                if _covers(art, box):
                    found.append(f"legend over {art.get_label() or type(art).__name__} (axes {i})")
    return found


def panel_overlaps(fig: Any, *, draw: bool = True) -> list[str]:
    """Panels of ``fig`` that overlap: ``"axes i overlaps axes j"`` for every pair whose
    boxes (with tick labels, axis labels and their own legends) meet. Empty when none.
    ``draw=False`` when the figure was just drawn on its canvas (by :func:`legend_overlaps`)."""
    if draw:
        fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [
        (i, ax.get_tightbbox(renderer))
        for i, ax in enumerate(fig.axes)
        if ax.get_label() != "<colorbar>" and ax.get_visible()
    ]
    return [
        f"axes {i} overlaps axes {j}"
        for k, (i, a) in enumerate(boxes)
        for j, b in boxes[k + 1 :]
        if a.overlaps(b)
    ]


def bootstrap_band(
    scores: np.ndarray,
    *,
    level: float = 0.95,
    n_boot: int = 1000,
    rng: np.random.Generator | int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mean over runs and a percentile bootstrap band across runs.

    ``scores``: ``(n_runs, n_points)``, e.g. one success curve per seed. Runs (rows)
    are resampled with replacement ``n_boot`` times from ``rng`` (a Generator, or a
    seed for one: the same seed gives the same band); the band is the central
    ``level`` interval of the resampled means. Returns ``(mean, low, high)``, each
    ``(n_points,)``. One run gives a band of width 0."""
    x = np.asarray(scores, dtype=float)
    if x.ndim != 2 or x.shape[0] == 0:
        raise ValueError(f"scores: expected shape (n_runs, n_points), got {x.shape}")
    if not 0 < level < 1:
        raise ValueError(f"level {level}: expected a fraction in (0, 1)")
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    idx = gen.integers(0, x.shape[0], size=(n_boot, x.shape[0]))
    means = x[idx].mean(axis=1)  # (n_boot, n_points)
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail], axis=0)
    return x.mean(axis=0), low, high


def _float(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def by_run(rows: list[dict[str, Any]], column: str) -> tuple[np.ndarray, np.ndarray, int]:
    """``column`` as ``(n_runs, n_episodes)`` (missing values NaN), the episode numbers
    (from 0, as the CSV's ``episode``) and the number of demonstration episodes."""
    runs: dict[str, dict[int, float]] = defaultdict(dict)
    n_demo = 0
    for r in rows:
        ep = int(r["episode"])
        runs[str(r.get("run_id", r.get("seed", "")))][ep] = _float(r.get(column))
        if r.get("kind") == "demo":
            n_demo = max(n_demo, ep + 1)
    n_eps = 1 + max((ep for eps in runs.values() for ep in eps), default=-1)
    x = np.full((len(runs), n_eps), np.nan)
    for i, eps in enumerate(runs.values()):
        for ep, v in eps.items():
            x[i, ep] = v
    return x, np.arange(n_eps), n_demo


def title_of(rows: list[dict[str, Any]]) -> str:
    """``scenario: learner, tutors a+b`` (or ``no tutor``) from the first row."""
    if not rows:
        return "learning curve"
    r = rows[0]
    tutors = r.get("tutor") or "none"
    who = "no tutor" if tutors == "none" else f"tutors {tutors}"
    return f"{r.get('scenario', '?')}: {r.get('learner', '?')}, {who}"


def _demo_marker(ax: Any, n_demo: int, n_eps: int) -> None:
    if 0 < n_demo < n_eps:
        ax.axvline(
            n_demo - 0.5,
            color="C2",
            ls=":",
            lw=1.5,
            label=f"demonstrations end, practice begins (episode {n_demo})",
        )


def _fit_y(ax: Any, lo: float, hi: float, floor: float | None, ceiling: float | None) -> None:
    pad = max(0.05 * (hi - lo), 1e-3 if hi > lo else 0.02 * max(abs(hi), 1.0))
    low, high = lo - pad, hi + pad
    if floor is not None:
        low = max(low, floor - 0.01 * (high - low))
    if ceiling is not None:
        high = min(high, ceiling + 0.01 * (high - low))
    ax.set_ylim(low, high)


def plot_learning_curve(
    rows: list[dict[str, Any]],
    path: Path,
    title: str | None = None,
    *,
    criterion: float = 0.95,
    window: int = 20,
    seed: int = 0,
) -> Any:
    """Write the success learning curve to ``path`` (PNG, 200 dpi) and beside it as SVG.

    Per run, the success rate over a trailing ``window``-episode window (the
    quantity the criterion is judged on; the curve starts once a window is
    full); the mean over runs with a 95% bootstrap band across runs
    (:func:`bootstrap_band`, seeded by ``seed``); a dashed line at ``criterion``;
    a marker where demonstrations end. The y axis is fitted to the band and the
    criterion. ``title`` (default: :func:`title_of` the rows) gets a second line with
    the number of runs. Returns the matplotlib Figure.
    """
    x, eps, n_demo = by_run(rows, "success")
    n_runs, n_eps = x.shape
    title = title or title_of(rows)
    k = max(1, min(window, n_eps))
    if n_eps:
        kernel = np.ones(k) / k
        rolling = np.array([np.convolve(run, kernel, mode="valid") for run in x])
        valid = ~np.isnan(rolling).any(axis=0)  # only episodes every run has
        rolling, xs = rolling[:, valid], eps[k - 1 :][valid]
    else:
        rolling, xs = np.zeros((max(n_runs, 1), 0)), eps
    with style():
        fig = new_figure()
        ax = fig.add_subplot()
        if xs.size:
            low, high = mean_with_band(
                ax, xs, rolling, f"mean success rate, trailing {k}-episode window", seed
            )
            lo, hi = min(low.min(), criterion), max(high.max(), criterion)
        else:
            lo, hi = criterion, criterion
        ax.axhline(criterion, color="C3", ls="--", lw=1.2, label=f"criterion {criterion:g}")
        ax.axhline(1.0, color="0.35", ls="-", lw=0.8, label="ceiling: every episode succeeds")
        _demo_marker(ax, n_demo, n_eps)
        _fit_y(ax, lo, hi, 0.0, 1.0)  # success lies in 0-1
        ax.set_xlim(-0.5, max(n_eps - 0.5, 0.5))
        ax.set_xlabel("episode (from 0)")
        ax.set_ylabel("success rate")
        ax.set_title(f"{title}\n{n_runs} seed(s) x {n_eps} episodes")
        fig.legend(loc="outside lower center", ncols=2)
        save_figure(fig, path)
    return fig


def mean_with_band(
    ax: Any, xs: np.ndarray, curves: np.ndarray, label: str, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Draw the mean of ``curves`` ``(n_runs, len(xs))`` with its 95% bootstrap band across
    runs (legend entries: the band, then ``label`` for the mean); returns the band."""
    mean, low, high = bootstrap_band(curves, rng=np.random.default_rng(seed))
    ax.fill_between(
        xs, low, high, color="C0", alpha=0.25, lw=0,
        label=f"95% bootstrap band across {len(curves)} seed(s)",
    )  # fmt: skip
    ax.plot(xs, mean, color="C0", label=label)
    return low, high


def _reference_lines(ax: Any, refs: list[Any]) -> list[float]:
    """Each reference as a horizontal line, its tolerance as a light band; their y extent."""
    ys = []
    for i, ref in enumerate(refs):
        colour = f"C{(i + 3) % 10}"
        tol = "" if ref.tolerance is None else f" ± {ref.tolerance:g}"
        ax.axhline(
            ref.value, color=colour, ls="--", lw=1.2, label=f"{ref.label}: {ref.value:g}{tol}"
        )
        ys.append(ref.value)
        if ref.tolerance is not None:
            ax.axhspan(
                ref.value - ref.tolerance, ref.value + ref.tolerance, color=colour, alpha=0.1, lw=0
            )
            ys += [ref.value - ref.tolerance, ref.value + ref.tolerance]
    return ys


def plot_metric(
    rows: list[dict[str, Any]], metric: Any, path: Path, title: str | None = None, *, seed: int = 0
) -> Any:
    """Write the figure of merit ``metric`` (:class:`hri.merit.Metric`) of ``rows`` to ``path``
    (PNG at 200 dpi) and as SVG; returns the matplotlib Figure.

    ``success``: :func:`plot_learning_curve`. ``return`` and ``rms_error``: the column per
    episode (a trailing ``metric.smooth``-episode mean per run), the mean over runs with a
    95% bootstrap band, each reference as a dashed line with its tolerance band.
    ``values``: learned against reference values, one per reference column.
    ``episodes_by_step``: episodes completed against time steps (:mod:`hri.plot_steps`)."""
    if metric.kind == "success":
        return plot_learning_curve(rows, path, title, seed=seed)
    title = title or title_of(rows)
    if metric.kind == "values":
        return _plot_values(rows, metric, path, title, seed)
    if metric.kind == "episodes_by_step":
        from hri.plot_steps import plot_episodes_by_step

        return plot_episodes_by_step(rows, metric, path, title, seed)
    x, eps, n_demo = by_run(rows, metric.col)
    n_runs, n_eps = x.shape
    with style():
        fig = new_figure()
        ax = fig.add_subplot()
        k = metric.smooth
        keep = np.isfinite(x).all(axis=0)
        ys: list[float] = []
        if keep.any():
            c = np.cumsum(np.pad(np.where(np.isfinite(x), x, 0.0), ((0, 0), (1, 0))), axis=1)
            idx = np.arange(1, n_eps + 1)
            lo_i = np.maximum(idx - k, 0)
            smooth = ((c[:, idx] - c[:, lo_i]) / (idx - lo_i))[:, keep]
            xs = eps[keep]
            what = "mean over seeds" + (f", trailing {k}-episode mean" if k > 1 else "")
            low, high = mean_with_band(ax, xs, smooth, f"{metric.name} ({what})", seed)
            ys += [float(np.nanmin(low)), float(np.nanmax(high))]
        else:
            ax.text(
                0.5, 0.5, f"no '{metric.col}' in the episodes", transform=ax.transAxes, ha="center"
            )
        ys += _reference_lines(ax, metric.reference)
        _demo_marker(ax, n_demo, n_eps)
        if metric.kind == "rms_error":  # the floor: the true values
            ax.axhline(0.0, color="0.35", ls="-", lw=0.8, label="floor: 0, the true values")
            ys.append(0.0)
        if ys:
            floor = 0.0 if metric.kind == "rms_error" else None
            _fit_y(ax, min(ys), max(ys), floor, None)
        if metric.ylim is not None:
            ax.set_ylim(*metric.ylim)
        ax.set_xlim(-0.5, max(n_eps - 0.5, 0.5))
        ax.set_xlabel(
            "episode (from 0)" + ("; value after the episode" if metric.kind == "rms_error" else "")
        )
        ax.set_ylabel(metric.name)
        ax.set_title(f"{title}\n{n_runs} seed(s) x {n_eps} episodes")
        fig.legend(loc="outside lower center", ncols=1 if metric.reference else 2)
        save_figure(fig, path)
    return fig


def _plot_values(rows: list[dict[str, Any]], metric: Any, path: Path, title: str, seed: int) -> Any:
    refs = metric.reference
    learned = []
    for ref in refs:
        x, _, _ = by_run(rows, ref.column)
        last = np.array(
            [run[np.isfinite(run)][-1] if np.isfinite(run).any() else np.nan for run in x]
        )
        learned.append(last)
    n_runs = len(learned[0]) if learned else 0
    with style():
        fig = new_figure()
        ax = fig.add_subplot()
        pos = np.arange(len(refs))
        mat = np.array(learned, dtype=float).T  # (n_runs, n_refs)
        if np.isfinite(mat).all() and mat.size:
            mean, low, high = bootstrap_band(mat, rng=np.random.default_rng(seed))
            ax.errorbar(
                pos - 0.12, mean, yerr=[mean - low, high - mean], fmt="o", color="C0", capsize=3,
                label=f"learned, mean over {n_runs} seed(s) with 95% bootstrap interval",
            )  # fmt: skip
        ref_v = np.array([r.value for r in refs])
        tol = np.array([r.tolerance or 0.0 for r in refs])
        ax.errorbar(
            pos + 0.12, ref_v, yerr=tol, fmt="x", color="C3", capsize=3, ms=7,
            label="reference ± tolerance",
        )  # fmt: skip
        ax.set_xticks(pos, [r.label for r in refs], rotation=45, ha="right")
        ax.set_ylabel(metric.name)
        ax.set_title(f"{title}\n{n_runs} seed(s), values after the last episode")
        fig.legend(loc="outside lower center", ncols=1)
        save_figure(fig, path)
    return fig
