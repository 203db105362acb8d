"""Study reports: every section, embedded images, the right numbers, the same bytes twice."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pytest

from hri.eval import cli_report, run_study
from hri.eval.data import load_results
from hri.eval.report import analysis as an
from hri.eval.report import build_report

SCENARIO = """
name = "synthetic"
[learner]
params = { onset = 5, ramp = 4 }
[[tutors]]
params = { pointing = 1 }
[budget]
demo_episodes = 3
practice_episodes = 40
"""

SPEC = """
name = "fixture"
description = "A synthetic study with known learning speeds."
scenarios = ["synthetic.toml"]
seeds = { n = 6 }
[grid]
"learner.params.ramp" = [2, 8]
"tutors.0.params.pointing" = [1, 3]
[[conditions]]
name = "fast"
set = { "learner.params.onset" = 3 }
[[conditions]]
name = "slow"
set = { "learner.params.onset" = 15, "learner.params.fail_seed" = 4 }
[[conditions]]
name = "never"
label = "never learns"
set = { "learner.params.onset" = 1000 }
[report]
baseline = "fast"
n_bootstrap = 400
"""

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("report")
    (root / "synthetic.toml").write_text(SCENARIO)
    (root / "study.toml").write_text(SPEC)
    out = root / "out"
    result = run_study(
        root / "study.toml",
        out,
        progress=False,
        run_fn="_fake_runs:synthetic_run",
        scenario_fn=None,
    )
    assert (result.planned, result.done, result.failed) == (72, 68, 4)
    return out


def test_report_has_every_section_and_embedded_images(study_dir):
    html_path, md_path = build_report(study_dir)
    html = html_path.read_text()
    for anchor in (
        "overview",
        "ablation",
        "curves",
        "criterion",
        "effort",
        "heatmap",
        "segmentation",
        "comparisons",
        "failed",
        "spec",
    ):
        assert f'<section id="{anchor}">' in html, anchor
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    # 2 learning-curve figures (12 cells, 6 per figure), criterion, effort, 2 heat maps, seg
    assert len(images) == 7
    assert all(base64.b64decode(i).startswith(PNG) for i in images)
    assert "<script" not in html and "http" not in html.split("<pre>")[0]  # opens offline
    assert "Study created " in html and "A synthetic study with known learning speeds." in html
    assert "budget + 1" in html  # how never-reaching runs are scored is said
    assert "synthetic failure of seed 4" in html

    md = md_path.read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(links) == 7
    for link in links:
        assert (study_dir / link).read_bytes().startswith(PNG)
    assert "## Pairwise comparisons" in md and "| condition | runs |" in md


def test_same_data_same_report_and_the_seed_moves_only_intervals(study_dir):
    html_a = build_report(study_dir, rng_seed=0)[0].read_bytes()
    md_a = (study_dir / "report.md").read_bytes()
    fig_a = (study_dir / "report_files" / "episodes_to_criterion.png").read_bytes()
    assert build_report(study_dir, rng_seed=1)[0].read_bytes() != html_a
    assert cli_report(study_dir) == 0  # the default seed, 0, again
    assert (study_dir / "report.html").read_bytes() == html_a
    assert (study_dir / "report.md").read_bytes() == md_a
    assert (study_dir / "report_files" / "episodes_to_criterion.png").read_bytes() == fig_a


def test_report_numbers(study_dir):
    results = load_results(study_dir)
    scores = an.run_scores(results)
    cells = {c.label: c for c in an.cell_stats(results, scores, seed=0)}
    fast = cells["fast | ramp=2 | pointing=1"]
    slow = cells["slow | ramp=2 | pointing=1"]
    never = cells["never learns | ramp=2 | pointing=1"]
    assert fast.etc_iqm.point < slow.etc_iqm.point < never.etc_iqm.point
    assert fast.etc_iqm.low <= fast.etc_iqm.point <= fast.etc_iqm.high
    # never reaching the criterion scores budget + 1 = 3 + 40 + 1
    assert never.etc_iqm.point == never.etc_iqm.low == never.etc_iqm.high == 44
    assert (never.reached, never.done, never.budget) == (0, 6, 43)
    assert (slow.done, slow.failed) == (5, 1)
    assert fast.final_success.point == 1.0 and never.final_success.point == 0.0
    # effort: 3 demos + pointing every episode + one feedback per episode
    assert fast.effort.point == 3 + 43 * 1 + 43
    assert set(fast.seg) == {"seg_f1"}  # seg_ari is all NaN: not reported
    assert 0.7 < fast.seg["seg_f1"].point < 0.9

    comps = an.comparisons(results, scores, seed=0)
    # every non-baseline cell against the fast cell at the same grid point, 3 metrics each
    assert len(comps) == 8 * 3
    never_etc = [c for c in comps if c.a == never.label and c.metric == "etc"][0]
    assert never_etc.b == fast.label
    assert never_etc.poi.point == 0.0 and never_etc.cliffs_delta == -1.0
    assert never_etc.p_value < 0.01 and never_etc.p_holm >= never_etc.p_value

    agg = an.condition_stats(results, scores, seed=0)
    # one vocabulary: aggregate rows carry the condition's label, as its cells do
    assert [a.label for a in agg] == ["fast", "slow", "never learns"]
    assert agg[0].planned == 24 and agg[1].failed == 4
    assert an.heatmap_keys(results) == ("learner.params.ramp", "tutors.0.params.pointing")


def test_runs_that_stop_at_the_criterion(tmp_path):
    (tmp_path / "synthetic.toml").write_text(SCENARIO)
    (tmp_path / "study.toml").write_text(
        'name = "stop"\nscenarios = ["synthetic.toml"]\nseeds = { n = 3 }\n'
        '[overrides]\n"budget.stop_at_criterion" = true\n'
        '[[conditions]]\nname = "fast"\nset = { "learner.params.onset" = 3 }\n'
        '[[conditions]]\nname = "never"\nset = { "learner.params.onset" = 1000 }\n'
    )
    out = tmp_path / "out"
    run_study(
        tmp_path / "study.toml",
        out,
        progress=False,
        run_fn="_fake_runs:synthetic_run",
        scenario_fn=None,
    )
    results = load_results(out)
    scores = {(s.cell, s.seed): s for s in an.run_scores(results)}
    for seed in range(3):
        fast, never = scores["fast", seed], scores["never", seed]
        assert fast.n_episodes < 43 and fast.etc == fast.n_episodes and fast.reached
        assert never.n_episodes == 43 and never.etc == 44 and not never.reached
    html = build_report(out)[0].read_text()
    assert "carried forward" in html


def test_no_figure_has_a_legend_over_data_or_overlapping_panels(study_dir):
    """Heat maps (several panels and a colour bar) included."""
    from hri.eval.report.build import _sections

    figs = [f for s in _sections(load_results(study_dir), 0) for f in s.figures]
    assert {"heatmap_final_success", "heatmap_etc", "learning_curves_2"} <= {f.name for f in figs}
    assert [(f.name, f.overlaps) for f in figs if f.overlaps] == []


def test_criterion_figure_on_a_log_axis_keeps_the_floor_and_budget_in_view():
    """Cells from 20 to 1001 episodes put the axis on a log scale; its limits must be
    positive (matplotlib ignores, with a warning, a limit at or below 0) and hold both the
    floor (the window) and the budget + 1."""
    from hri.eval.report.figures import criterion_figure

    def cell(label: str, point: float, budget: int = 1000) -> an.CellStats:
        iv = an.Interval(point, point * 0.9, point * 1.1)
        nan = an.Interval(float("nan"), float("nan"), float("nan"))
        return an.CellStats(label, 20, 20, 0, nan, nan, iv, 20, budget, nan)

    fig = criterion_figure([cell("fast", 21.0), cell("slow", 700.0)], 20, 0.95)
    assert fig.png.startswith(b"\x89PNG") and b"<svg" in fig.svg
    assert fig.overlaps == ()
