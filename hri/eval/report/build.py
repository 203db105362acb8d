"""Assemble a study's report from its store: ``DIR/report.html`` and ``DIR/report.md``.

The report is a pure function of the store and ``rng_seed``: the only date in
it is the study's creation time, read from the store, so rebuilding it from
the same data gives the same bytes.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from hri.eval.data import Results, load_results
from hri.eval.report import analysis as an
from hri.eval.report import estimates as es
from hri.eval.report import figures as fg
from hri.eval.report.render import Section, Table, write_html, write_markdown
from hri.numfmt import MISSING, sig
from hri.run_summary import EFFORT_UNITS

__all__ = ["build_report"]

FIGURE_DIR = "report_files"


#: fewer seeds per cell than this and the report warns that its intervals are unreliable
MIN_SEEDS = 10


def _num(value: float) -> str:
    return sig(value)


def _p(value: float) -> str:
    if not math.isfinite(value):
        return MISSING
    return "<0.001" if value < 0.001 else sig(value)


def _merit_label(results: Results) -> str | None:
    """The column header of the figure of merit, when a cell's scenario declares one
    other than success (None: success is the figure, already in the table)."""
    metrics = {(r.metric.kind, r.metric.name) for r in results.runs if r.metric is not None}
    others = {m for m in metrics if m[0] != "success"}
    if not others:
        return None
    return next(iter(others))[1] if len(metrics) == 1 else "figure of merit (its scenario's)"


def _stats_table(
    stats: list[an.CellStats],
    seg_cols: list[str],
    first: str,
    merit: str | None,
    success: bool,
    tutored: bool = True,
) -> Table:
    header = [first, "runs", "failed"]
    if merit is not None:
        header.append(f"{merit} [95% CI]")
    if success:
        header += ["final success [95% CI]", "final return [95% CI]"]
        header += ["episodes to criterion, IQM [95% CI]", "reached"]
    header += ["tutor effort, all channels [95% CI]"] if tutored else []
    header += [f"{c} [95% CI]" for c in seg_cols]
    rows = []
    for s in stats:
        row = [s.label, f"{s.done}/{s.planned}", str(s.failed)]
        if merit is not None:
            row.append(s.merit.fmt())
        if success:
            row += [s.final_success.fmt(), s.final_return.fmt()]
            row += [s.etc_iqm.fmt(), f"{s.reached}/{s.done}"]
        row += [s.effort.fmt()] if tutored else []
        row += [s.seg[c].fmt() for c in seg_cols]
        rows.append(row)
    return Table(header, rows)


def _effort_table(stats: list[an.CellStats]) -> Table:
    """Mean tutor effort per run by channel, each with its unit."""
    keys = list(EFFORT_UNITS)
    return Table(
        ["condition", *(EFFORT_UNITS[k] for k in keys)],
        [[s.label, *(sig(s.effort_by.get(k)) for k in keys)] for s in stats],
        caption="Tutor effort per run by channel (mean over the cell's runs); the summed "
        "effort in the table above adds these counts, so its unit is one demonstrated step, "
        "cue or feedback signal.",
    )


def _sections(results: Results, seed: int) -> list[Section]:
    rep = results.report
    scores = an.run_scores(results)
    cells = an.cell_stats(results, scores, seed)
    seg_cols = an.seg_columns(results)
    merit = _merit_label(results)
    success = any(r.metric is None or r.metric.kind == "success" for r in results.runs)
    criterion = (
        f"Criterion: a success rate of at least {rep.criterion_success:g} over a window of "
        f"{rep.criterion_window} consecutive episodes; demonstration episodes count as episodes. "
        "A run scores the number of episodes up to the end of the first such window, so the "
        f"smallest possible score (the floor) is the window itself, {rep.criterion_window} "
        f"episodes: a cell at {rep.criterion_window} learned as fast as this measure can show. "
        "A run that never reaches the criterion scores its budget + 1 (so the IQM stays defined "
        "and penalises it)."
    )
    final = (
        f"Final success and return: the mean over the last {rep.final_window} practice episodes "
        "of each run, then the mean over seeds with a 95% percentile bootstrap CI."
    )
    sections: list[Section] = []

    done = sum(r.status == "done" for r in results.runs)
    failed = [r for r in results.runs if r.status == "failed"]
    pending = sum(r.status is None for r in results.runs)
    overview = Section("Overview", "overview")
    desc = json.loads(results.study["spec_json"]).get("description") or ""
    if desc:
        overview.paragraphs.append(desc)
    overview.paragraphs.append(
        f"{len(results.runs)} planned runs in {len(results.cells)} cells: {done} done, "
        f"{len(failed)} failed, {pending} not run yet."
        + ("" if not pending else " The figures use the runs that are done.")
    )
    overview.paragraphs += [criterion, final] if success else []
    if merit is not None:
        overview.paragraphs.append(
            f"Figure of merit ({merit}): each cell's scenario declares it ([metric], "
            "docs/scenarios.md); a run's figure is taken as its scenario says, then the mean "
            "over seeds with a 95% percentile bootstrap CI."
        )
    fewest = an.min_seeds(scores, results)
    if 0 < fewest < MIN_SEEDS:
        overview.warnings.append(
            f"Too few seeds: some cells have only {fewest} done run(s). Bootstrap intervals "
            f"from fewer than {MIN_SEEDS} runs per cell are too narrow (the resampled runs "
            "cannot show the spread they do not contain) and comparisons have little power; "
            f"run at least {MIN_SEEDS} seeds per cell before claiming a difference."
        )
    sections.append(overview)

    table = Section("Conditions vs metrics", "ablation")
    table.paragraphs.append(
        "One row per cell of the design (condition x scenario x grid point). Numbers have "
        "three significant digits; '-' marks a missing value. Tutor effort, all channels: "
        "demonstrated steps + pointing gestures + gaze cues + feedback signals per run (by "
        "channel in the next table)."
    )
    tutored = any(s.effort > 0 for s in scores)
    table.tables.append(_stats_table(cells, seg_cols, "condition", merit, success, tutored))
    if tutored:
        table.tables.append(_effort_table(cells))
    agg = an.condition_stats(results, scores, seed)
    if agg is not None:
        aggregated = _stats_table(agg, seg_cols, "condition (all cells)", merit, success, tutored)
        aggregated.caption = (
            "Aggregated per named condition over its cells (scenarios and grid points), "
            "with a stratified bootstrap that resamples seeds within each cell."
        )
        table.tables.append(aggregated)
    sections.append(table)

    if scores:
        curves = Section("Learning curves", "curves")
        curves.figures += fg.learning_curve_figures(results, seed)
        sections.append(curves)

        if success:
            etc = Section("Episodes to criterion", "criterion")
            etc.paragraphs.append(criterion)
            etc.figures.append(
                fg.criterion_figure(cells, rep.criterion_window, rep.criterion_success)
            )
            sections.append(etc)

        if tutored:
            effort = Section("Performance against tutor effort", "effort")
            effort.figures.append(fg.effort_figure(results, scores))
            curve = es.effort_curve_figure(results, cells) if success else None
            effort.figures += [curve] if curve is not None else []
            sections.append(effort)

        trust = es.trust_table(results, seed)
        if trust is not None:
            known = Section("What the learner estimated about its tutors", "estimates")
            known.tables.append(trust)
            sections.append(known)

        keys = an.heatmap_keys(results)
        if keys is not None:
            heat = Section(f"Sweep: {keys[0]} x {keys[1]}", "heatmap")
            heat.figures += fg.heatmap_figures(results, scores, keys)
            sections.append(heat)

        if seg_cols:
            seg = Section("Segmentation quality", "segmentation")
            seg.paragraphs.append(
                "Each run's last reported score ("
                + ", ".join(seg_cols)
                + ") of its demonstration segmentation against the true task phases."
            )
            seg.figures.append(fg.segmentation_figure(cells, seg_cols))
            sections.append(seg)

        comps = an.comparisons(results, scores, seed)
        if comps:
            pair = Section("Pairwise comparisons", "comparisons")
            pair.paragraphs.append(
                "Each cell against its baseline. P(better): the probability that a run of the "
                "first beats a run of the baseline (fewer episodes to criterion, a lower error are better; 0.5 = "
                "no difference), with a 95% bootstrap CI; Cliff's delta = 2 P(better) - 1; "
                "p: two-sided Mann-Whitney U (scipy), Holm-adjusted over the table."
            )
            pair.tables.append(
                Table(
                    [
                        "condition",
                        "baseline",
                        "metric",
                        "mean",
                        "baseline mean",
                        "P(better) [95% CI]",
                        "Cliff's delta",
                        "p",
                        "p (Holm)",
                    ],
                    [
                        [
                            c.a,
                            c.b,
                            an.compared_metrics(results)[c.metric][0],
                            _num(c.mean_a),
                            _num(c.mean_b),
                            c.poi.fmt(),
                            _num(c.cliffs_delta),
                            _p(c.p_value),
                            _p(c.p_holm),
                        ]
                        for c in comps
                    ],
                )
            )
            sections.append(pair)

    if failed:
        fail = Section("Failed runs", "failed")
        fail.paragraphs.append(
            "These runs raised; their full tracebacks are in the store (table runs, column "
            "error). They are retried when 'hri eval' is started again."
        )
        fail.tables.append(
            Table(
                ["run", "condition", "seed", "error"],
                [
                    [r.run_id, r.cell, str(r.seed), (r.error or "").strip().splitlines()[-1][:200]]
                    for r in failed
                ],
            )
        )
        sections.append(fail)

    spec_sec = Section("Study spec", "spec")
    spec_sec.paragraphs.append(
        f"{results.study['spec_path']}, spec hash {results.study['spec_hash'][:16]}."
    )
    spec_sec.code = results.study["spec_text"]
    sections.append(spec_sec)
    return sections


def build_report(out_dir: str | Path, rng_seed: int = 0) -> tuple[Path, Path]:
    """Write ``DIR/report.html`` (self-contained) and ``DIR/report.md`` (+ ``DIR/report_files/``).

    ``rng_seed`` seeds every bootstrap (each interval draws from its own
    generator derived from it). Returns the two paths.
    """
    out = Path(out_dir)
    results = load_results(out)
    sections = _sections(results, rng_seed)
    title = f"Study report: {results.study['name']}"
    meta = (
        f"Study created {results.study['created']} (UTC); "
        f"bootstrap seed {rng_seed}, {results.report.n_bootstrap} resamples."
    )
    html_path = out / "report.html"
    md_path = out / "report.md"
    write_html(html_path, title, meta, sections)
    write_markdown(md_path, out / FIGURE_DIR, title, meta, sections)
    return html_path, md_path
