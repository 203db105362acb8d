"""Two report parts for studies of the teacher's role: what a learner estimated about its
tutors beside the truth, and episodes to criterion against tutor effort.

- :func:`trust_table`: a learner that reports per-tutor estimates in its statistics
  (``trust_c_i``, ``trust_cue_i``, ``trust_noise_i``: the combined learner with
  ``trust = true``) gets one row per cell and tutor, each run's last value beside the value
  the run's scenario gave that tutor (``consistency``, ``1 - wrong_referent_rate``,
  ``point_noise``; the tutor's defaults for keys the scenario leaves out).
- :func:`effort_curve_figure`: the conditions named in the spec's
  ``[report] effort_curves`` (a name -> a list of conditions) drawn as lines of episodes to
  criterion against the mean tutor effort per run, one line per name and grid point.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hri.eval.data import Results, RunData
from hri.eval.metrics import last_finite
from hri.eval.report.analysis import CellStats
from hri.eval.report.figures import Figure, _render, _size
from hri.eval.report.render import Table
from hri.eval.stats import mean_rows, rng_for, stratified_bootstrap_ci
from hri.numfmt import MISSING, sig
from hri.plots import new_figure, style

__all__ = ["TRUST_COLUMNS", "effort_curve_figure", "true_tutor_value", "trust_table"]

#: learner statistic prefix -> (what it estimates, the tutor parameter behind the truth)
TRUST_COLUMNS = {
    "trust_c_": ("feedback consistency C", "consistency"),
    "trust_cue_": ("right-referent rate of cues", "wrong_referent_rate"),
    "trust_noise_": ("angular noise of right cues (rad)", "point_noise"),
}
#: an estimate within this of the truth counts as recovered (issue 15's target)
WITHIN = 0.1


def _tutor_defaults(tutor_id: Any) -> dict[str, Any]:
    """The parameter defaults of a registered tutor (empty when it cannot be loaded)."""
    from hri import registry

    try:
        params = registry.load("hri.tutors", str(tutor_id), allow_import=False).Params
        return {k: f.default for k, f in params.model_fields.items()}
    except Exception:  # a report never fails on a tutor it cannot load: the truth is '-'
        return {}


def true_tutor_value(scenario: dict[str, Any], tutor: int, prefix: str) -> float:
    """The true value behind the learner statistic ``prefix + str(tutor)`` (NaN if unknown)."""
    tutors = scenario.get("tutors") or []
    if tutor >= len(tutors) or not isinstance(tutors[tutor], dict):
        return math.nan
    spec = tutors[tutor]
    params = {**_tutor_defaults(spec.get("id")), **(spec.get("params") or {})}
    value = params.get(TRUST_COLUMNS[prefix][1])
    if not isinstance(value, (int, float)):
        return math.nan
    return 1.0 - float(value) if prefix == "trust_cue_" else float(value)


def _n_tutors(runs: list[RunData]) -> int:
    n = 0  # a study's columns are the union of its runs': another cell's are NaN here
    while any(np.isfinite(last_finite(r, f"trust_c_{n}")) for r in runs):
        n += 1
    return n


def _estimate(runs: list[RunData], column: str, seed: int, label: str, n_boot: int) -> str:
    values = np.array([last_finite(r, column) for r in runs], float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return MISSING
    point, low, high = stratified_bootstrap_ci(
        [values], mean_rows, rng_for(seed, label, column), n_boot=n_boot
    )
    return f"{sig(point)} [{sig(low)}, {sig(high)}]"


def trust_table(results: Results, seed: int) -> Table | None:
    """One row per cell and tutor of the learner's last estimates beside the truth (None when
    no run reports per-tutor estimates)."""
    rows = []
    n_boot = results.report.n_bootstrap
    for cell in results.cells:
        label = cell["label"]
        runs = [r for r in results.runs_of(label) if r.n_episodes]
        n = _n_tutors(runs)
        if not n:
            continue
        episodes = sig(float(np.mean([r.n_episodes for r in runs])))
        for i in range(n):
            row = [label, str(i), episodes]
            for prefix in TRUST_COLUMNS:
                truths = {true_tutor_value(r.scenario, i, prefix) for r in runs}
                truth = truths.pop() if len(truths) == 1 else math.nan
                row += [sig(truth), _estimate(runs, f"{prefix}{i}", seed, label, n_boot)]
                if prefix == "trust_c_":
                    est = np.array([last_finite(r, f"trust_c_{i}") for r in runs])
                    close = int(np.sum(np.abs(est - truth) <= WITHIN))
                    row.append(f"{close}/{len(runs)}" if math.isfinite(truth) else MISSING)
            rows.append(row)
    if not rows:
        return None
    header = ["condition", "tutor", "episodes (mean)"]
    for prefix, (what, _) in TRUST_COLUMNS.items():
        header += [f"{what}: true", "estimated [95% CI]"]
        if prefix == "trust_c_":
            header.append(f"runs within {WITHIN:g}")
    return Table(
        header,
        rows,
        caption="The learner's estimate of each tutor after each run's last episode (mean "
        "over runs, 95% bootstrap CI) beside the value the scenario gave the tutor: C is its "
        "consistency, the right-referent rate 1 - wrong_referent_rate (its guidance, pointing "
        "at what comes next, also counts against it), the noise its point_noise (the estimate "
        "also sees gaze rays). Runs that stop at the criterion end after fewer episodes.",
    )


def _grid_point(cell: dict[str, Any], keys: list[str]) -> str:
    return ", ".join(f"{k.split('.')[-1]} = {cell['params'].get(k)}" for k in keys) or "all"


def effort_curve_figure(results: Results, cells: list[CellStats]) -> Figure | None:
    """Episodes to criterion (IQM, 95% CI) against mean tutor effort per run for the spec's
    ``effort_curves`` (None when it names none, or none of them has a done run)."""
    curves = results.report.effort_curves or {}
    by_label = {s.label: s for s in cells}
    keys = results.grid_keys
    points: dict[tuple[str, str], list[tuple[float, CellStats]]] = {}
    for cell in results.cells:
        for name, members in curves.items():
            s = by_label.get(cell["label"])
            if cell["condition"] in members and s is not None and math.isfinite(s.etc_iqm.point):
                points.setdefault((name, _grid_point(cell, keys)), []).append((s.effort.point, s))
    if not points:
        return None
    names = list(curves)
    grid = sorted({g for _, g in points})
    window = results.report.criterion_window
    with style():
        fig = new_figure(figsize=_size(1.1, 1.15))
        ax = fig.add_subplot()
        for (name, g), pts in sorted(points.items()):
            pts.sort(key=lambda p: p[0])
            x = [p[0] for p in pts]
            y = [p[1].etc_iqm.point for p in pts]
            err = [[p[1].etc_iqm.point - p[1].etc_iqm.low for p in pts],
                   [p[1].etc_iqm.high - p[1].etc_iqm.point for p in pts]]  # fmt: skip
            ax.errorbar(
                x, y, yerr=err, color=f"C{names.index(name) % 10}",
                marker="osD^v<>"[grid.index(g) % 7], capsize=2, lw=1.2,
                label=f"{name}, {g}" if len(grid) > 1 else name,
            )  # fmt: skip
        ax.axhline(window, color="0.4", ls=":", lw=1, label=f"floor: {window} episodes")
        if max(s.effort.point for pts in points.values() for _, s in pts) > 10 * max(
            min(s.effort.point for pts in points.values() for _, s in pts), 1e-9
        ):
            ax.set_xscale("log")
            from matplotlib.ticker import NullFormatter

            ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels collide on a log axis
        ax.set_xlabel("tutor effort per run (mean, all channels)")
        ax.set_ylabel("episodes to criterion (IQM, lower is better)")
        fig.legend(loc="outside right upper", ncols=1, fontsize="small")
        return _render(
            "criterion_vs_effort",
            fig,
            "Episodes to criterion against tutor effort for the conditions the spec groups in "
            "[report] effort_curves ("
            + "; ".join(f"{k}: {', '.join(v)}" for k, v in curves.items())
            + "): one point per cell (IQM over seeds, stratified-bootstrap 95% CI), joined in "
            "order of effort. Read a condition against a curve at equal effort.",
        )
