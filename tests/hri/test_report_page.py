"""The study report as a reader sees it: the floor of episodes to criterion, one vocabulary,
one number format, a warning for too few seeds, legends on every panel and off the data,
the study's episodes.csv ready for pandas, and the page in a headless browser with every
figure loaded at a legible size."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from hri.eval import run_study
from hri.eval.data import load_results
from hri.eval.report import build_report
from hri.eval.report.build import MIN_SEEDS, _sections
from hri.eval.report.figures import CSS_PX_PER_INCH
from hri.numfmt import sig

ROOT = Path(__file__).resolve().parents[2]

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
name = "page"
description = "Two learning speeds at two tutor settings."
scenarios = ["synthetic.toml"]
seeds = { n = 4 }
[grid]
"tutors.0.params.pointing" = [1, 3]
[[conditions]]
name = "fast"
label = "quick learner"
set = { "learner.params.onset" = 3 }
[[conditions]]
name = "slow"
set = { "learner.params.onset" = 15 }
"""


def make_study(root: Path, spec: str = SPEC) -> Path:
    (root / "synthetic.toml").write_text(SCENARIO)
    (root / "study.toml").write_text(spec)
    out = root / "out"
    run_study(
        root / "study.toml",
        out,
        progress=False,
        run_fn="_fake_runs:synthetic_run",
        scenario_fn=None,
    )
    return out


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    out = make_study(tmp_path_factory.mktemp("page"))
    build_report(out)
    return out


def figures_of(out: Path):
    return [f for s in _sections(load_results(out), 0) for f in s.figures]


def test_every_figure_also_comes_as_svg(study):
    pngs = sorted(p.stem for p in (study / "report_files").glob("*.png"))
    svgs = sorted(p.stem for p in (study / "report_files").glob("*.svg"))
    assert pngs and pngs == svgs
    svg = (study / "report_files" / "episodes_to_criterion.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "floor: 20 episodes" in svg  # text stays text


def test_no_legend_covers_data_in_any_figure(study):
    figs = figures_of(study)
    assert {f.name for f in figs} >= {"learning_curves_1", "episodes_to_criterion", "segmentation"}
    for f in figs:
        assert f.overlaps == (), (f.name, f.overlaps)


def test_the_floor_of_episodes_to_criterion_is_stated_and_drawn(study):
    html = (study / "report.html").read_text()
    assert "the smallest possible score (the floor) is the window itself, 20 episodes" in html
    fig = next(f for f in figures_of(study) if f.name == "episodes_to_criterion")
    assert "the floor, 20 episodes" in fig.caption


def test_one_vocabulary_for_conditions(study):
    html = (study / "report.html").read_text()
    # cells and the aggregate rows both say "quick learner", never the name "fast"
    assert "<td>quick learner | pointing=1</td>" in html
    assert "<td>quick learner</td>" in html
    assert "<td>fast</td>" not in html


def test_numbers_follow_one_rule(study):
    html = (study / "report.html").read_text()
    body = html.split('<section id="ablation">')[1].split("</section>")[0]
    rows = [re.findall(r"<td>([^<]*)</td>", tr) for tr in re.findall(r"<tr>(.*?)</tr>", body)]
    cells = [c for row in rows if row for c in row[1:]]  # the first column: labels
    counts = {c for c in cells if re.fullmatch(r"\d+(/\d+)?", c)}  # runs, failed, reached
    floats = [n for c in cells if c not in counts for n in re.findall(r"-?\d+\.\d+|-?\d+", c)]
    assert len(floats) > 50
    for n in floats:
        assert sig(float(n)) == n, f"{n!r} is not written by the three-significant-digit rule"
    assert "1.00 [1.00, 1.00]" in body  # a success rate of 1 is 1.00, not '1'


def test_a_warning_when_seeds_are_too_few(study, tmp_path):
    html = (study / "report.html").read_text()
    assert '<p class="warning"><strong>Warning:</strong> Too few seeds' in html
    assert f"at least {MIN_SEEDS} seeds per cell" in html
    enough = make_study(
        tmp_path, SPEC.replace("seeds = { n = 4 }", f"seeds = {{ n = {MIN_SEEDS} }}")
    )
    assert "Too few seeds" not in build_report(enough)[0].read_text()


def test_effort_by_channel_with_units(study):
    html = (study / "report.html").read_text()
    assert "demonstration episodes (episodes with at least one demonstrated step)" in html
    assert "demonstrated steps (the episodes.csv column &#x27;demos&#x27;)" in html
    assert "tutor effort, all channels" in html


def test_episodes_csv_has_the_design_columns(study):
    with (study / "episodes.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    head = list(rows[0])
    assert head[:4] == ["run_id", "condition", "cell", "tutors.0.params.pointing"]
    cells = {(r["condition"], r["cell"], r["tutors.0.params.pointing"]) for r in rows}
    assert cells == {
        ("fast", "quick learner | pointing=1", "1"),
        ("fast", "quick learner | pointing=3", "3"),
        ("slow", "slow | pointing=1", "1"),
        ("slow", "slow | pointing=3", "3"),
    }
    # missing values are empty fields, as in hri run's CSV (never 'nan')
    assert all("nan" not in r.values() for r in rows)
    assert any(r["seg_ari"] == "" for r in rows)


def test_the_report_page_in_a_browser(study, browser, tmp_path):
    """Every figure loads, is shown at a legible size (8 pt legend text >= 10 CSS px), fits
    the page, does not overlap another; the embedded spec wraps instead of scrolling."""
    browser.get((study / "report.html").as_uri())
    shot = tmp_path / "report.png"
    height = browser.execute_script("return document.body.scrollHeight")
    browser.set_window_size(1280, min(height + 100, 12000))
    browser.save_screenshot(str(shot))
    assert shot.stat().st_size > 10_000
    images = browser.execute_script(
        "return [...document.images].map(i => {const r = i.getBoundingClientRect();"
        " return {alt: i.alt, complete: i.complete, nw: i.naturalWidth, nh: i.naturalHeight,"
        " w: r.width, h: r.height, left: r.left, right: r.right, top: r.top, bottom: r.bottom}})"
    )
    print("figure sizes in the page (natural px -> shown CSS px):")
    for im in images:
        print(f"  {im['alt']}: {im['nw']}x{im['nh']} -> {im['w']:.0f}x{im['h']:.0f}")
    assert len(images) >= 4
    viewport = browser.execute_script("return document.documentElement.clientWidth")
    for im in images:
        assert im["complete"] and im["nw"] > 0, f"{im['alt']} did not load"
        # the PNG has 200 dpi; 8 pt text is 8/72 * 200 * scale CSS px
        scale = im["w"] / im["nw"]
        assert 8 / 72 * 200 * scale >= 10, f"{im['alt']}: shown at {scale:.2f}, text too small"
        assert im["w"] == pytest.approx(im["nw"] * CSS_PX_PER_INCH / 200, abs=1)
        assert im["right"] <= viewport, f"{im['alt']} runs off the page"
    boxes = sorted(images, key=lambda i: i["top"])
    for a, b in zip(boxes, boxes[1:], strict=False):
        assert a["bottom"] <= b["top"], f"{a['alt']} overlaps {b['alt']}"
    assert browser.execute_script(
        "return document.documentElement.scrollWidth <= document.documentElement.clientWidth"
    ), "the page scrolls sideways"
    pre = browser.execute_script(
        "const p = document.querySelector('pre'); return [p.scrollWidth, p.clientWidth]"
    )
    assert pre[0] <= pre[1], "the embedded spec scrolls sideways"


def test_a_textbook_study_reports_its_figure_of_merit(tmp_path):
    """The random-walk study (Example 6.2's right panel) reports RMS error, not success."""
    spec = (ROOT / "scenarios" / "studies" / "random_walk.toml").read_text()
    spec = spec.replace('"../classic/', f'"{ROOT}/scenarios/classic/').replace("n = 100", "n = 3")
    (tmp_path / "rw.toml").write_text(spec)
    out = tmp_path / "out"
    run_study(tmp_path / "rw.toml", out, progress=False)
    html = build_report(out)[0].read_text()
    assert "RMS error of V, averaged over states [95% CI]" in html
    assert "final success" not in html and "episodes to criterion, IQM" not in html
    assert '<section id="criterion">' not in html and '<section id="effort">' not in html
    figs = figures_of(out)
    assert [f.name for f in figs] == ["learning_curves_1"] and figs[0].overlaps == ()
    with (out / "episodes.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert "V[1]" in rows[0] and "rms_error" in rows[0]
