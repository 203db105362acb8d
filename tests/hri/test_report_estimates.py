"""The study report of the teacher's role: the learner's trust estimates beside the true
tutor values, and episodes to criterion against tutor effort (hri.eval.report.estimates)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hri.errors import ScenarioError
from hri.eval import build_report, run_study
from hri.eval.data import load_results
from hri.eval.report.estimates import trust_table
from hri.eval.spec import load_study

ROOT = Path(__file__).resolve().parents[2]
TUTOR = (
    '{ id = "human", params = { likelihood = 0.3, delay_min = 0, delay_max = 0, positive_bias = 0.0'
)
SPEC = f"""
name = "active_small"
scenarios = ["{ROOT}/scenarios/grid/active_fetch.toml"]
seeds = {{ n = 2 }}
overrides = {{ "budget.practice_episodes" = 4, "budget.max_steps" = 40, "budget.stop_at_criterion" = false }}
[[conditions]]
name = "asking"
[[conditions]]
name = "passive"
set = {{ "learner.params.ask" = "never", "scene.options.robot_signals" = false }}
[[conditions]]
name = "passive_L05"
set = {{ "learner.params.ask" = "never", "scene.options.robot_signals" = false, "tutors.0.params.likelihood" = 0.5 }}
[[conditions]]
name = "trusted"
[conditions.set]
"scene.options.robot_signals" = false
learner = {{ id = "combined", params = {{ feedback_lag = 1, credit = "point", trust = true }} }}
tutors = [
  {TUTOR}, consistency = 0.95, wrong_referent_rate = 0.0 }} }},
  {TUTOR}, consistency = 0.6, point_noise = 0.3 }} }},
  {TUTOR}, consistency = 0.2, wrong_referent_rate = 0.5 }} }},
]
[report]
n_bootstrap = 200
effort_curves = {{ "asking" = ["asking"], "not asking" = ["passive", "passive_L05"] }}
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("active_report")
    (root / "study.toml").write_text(SPEC)
    out = root / "out"
    result = run_study(root / "study.toml", out, progress=False)
    assert result.done == 8
    build_report(out)
    return out


def test_the_trust_table_sets_each_tutors_estimate_beside_its_true_value(study):
    results = load_results(study)
    table = trust_table(results, 0)
    rows = {r[1]: r for r in table.rows}
    assert [r[0] for r in table.rows] == ["trusted"] * 3  # only the cell whose learner estimates
    h = table.header
    truth = [[rows[str(i)][h.index(col)] for i in range(3)] for col in (
        "feedback consistency C: true", "right-referent rate of cues: true",
        "angular noise of right cues (rad): true")]  # fmt: skip
    assert truth == [
        ["0.950", "0.600", "0.200"],
        ["1.00", "0.950", "0.500"],
        ["0.0800", "0.300", "0.0800"],
    ]
    runs = results.runs_of("trusted")
    for i in range(3):
        mean = np.mean([r.numeric(f"trust_c_{i}")[-1] for r in runs])
        shown = rows[str(i)][h.index("feedback consistency C: true") + 1]
        print("tutor", i, "estimated C", mean, "shown", shown)
        assert float(shown.split(" [")[0]) == pytest.approx(mean, rel=5e-3)
        assert rows[str(i)][h.index("runs within 0.1")].endswith("/2")
    html = (study / "report.html").read_text()
    assert 'id="estimates"' in html and "feedback consistency C: true" in html


def test_the_report_plots_episodes_to_criterion_against_effort_for_the_named_curves(study):
    png = study / "report_files" / "criterion_vs_effort.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    md = (study / "report.md").read_text()
    assert "criterion_vs_effort.png" in md and "not asking: passive, passive_L05" in md


def test_effort_curves_must_name_conditions(tmp_path):
    (tmp_path / "s.toml").write_text(SPEC.replace('["passive", "passive_L05"]', '["passiv"]'))
    with pytest.raises(
        ScenarioError, match="effort_curves.not asking: 'passiv' is not a condition"
    ):
        load_study(tmp_path / "s.toml")
