"""Each scenario's figure of merit (``[metric]``): what ``hri run`` prints, ``summary.json``
records and the plot draws, next to the book's reference values for the textbook files."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import pytest

from hri.cli import main
from hri.errors import ScenarioError
from hri.merit import Metric, Reference, evaluate, run_figure
from hri.plots import legend_overlaps, plot_metric
from hri.scenario import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[2]
CLASSIC = ROOT / "scenarios" / "classic"


def rows_of(run_id: str, column: str, values: list[float], kind: str = "practice") -> list[dict]:
    return [
        {"run_id": run_id, "episode": i, "kind": kind, column: v, "success": 0}
        for i, v in enumerate(values)
    ]


def test_run_figure_by_kind():
    rms = Metric(kind="rms_error")
    assert run_figure(rms, rows_of("a", "rms_error", [0.3, 0.2, 0.1]))["figure"] == 0.1
    ret = Metric(kind="return", window=2)
    assert run_figure(ret, rows_of("a", "return", [-100, -30, -20]))["figure"] == -25
    # demonstration episodes do not count towards the final figure
    demo = rows_of("a", "return", [-5, -5], kind="demo")
    practice = [{**r, "episode": r["episode"] + 2} for r in rows_of("a", "return", [-40, -60])]
    assert run_figure(ret, demo + practice)["figure"] == -50
    # rows read back from episodes.csv are strings; a missing column is NaN, not an error
    assert (
        run_figure(rms, [{"episode": "0", "kind": "practice", "rms_error": "0.25"}])["figure"]
        == 0.25
    )
    assert math.isnan(run_figure(rms, [{"episode": 0, "kind": "practice"}])["figure"])


def test_episodes_by_step_counts_the_episodes_done_within_the_first_steps():
    metric = Metric(kind="episodes_by_step", at_step=200)
    rows = rows_of("a", "steps", [100, 50, 50, 30])  # episodes end at steps 100, 150, 200, 230
    assert run_figure(metric, rows)["figure"] == 3
    assert run_figure(Metric(kind="episodes_by_step", at_step=199), rows)["figure"] == 2
    # a run that stopped before at_step cannot be counted up to it
    assert math.isnan(run_figure(Metric(kind="episodes_by_step", at_step=231), rows)["figure"])
    # demonstration episodes are not practice
    demo = rows_of("a", "steps", [500], kind="demo")
    practice = [{**r, "episode": r["episode"] + 1} for r in rows]
    assert run_figure(metric, demo + practice)["figure"] == 3


def test_values_kind_is_the_largest_difference_to_the_table():
    metric = Metric(
        kind="values",
        reference=[
            Reference(label="a", column="V[0]", value=0.64, tolerance=0.005),
            Reference(label="b", column="V[1]", value=0.74, tolerance=0.005),
        ],
    )
    rows = [{"run_id": "r", "episode": 0, "kind": "practice", "V[0]": 0.645, "V[1]": 0.73}]
    got = evaluate(metric, {"r": rows})
    assert got["mean"] == pytest.approx(0.01)
    assert [r["within"] for r in got["reference"]] == [True, False]
    assert got["references_met"] is False


def test_evaluate_judges_references_on_the_mean_over_runs():
    metric = Metric(
        kind="return",
        window=1,
        reference=[
            Reference(label="Sarsa", value=-25, tolerance=5),
            Reference(label="Q-learning", value=-50),  # drawn, not judged
        ],
    )
    per_run = {f"s{i}": rows_of(f"s{i}", "return", [v]) for i, v in enumerate([-20, -24, -28])}
    got = evaluate(metric, per_run)
    assert got["mean"] == pytest.approx(-24)
    assert got["low"] <= -24 <= got["high"]
    assert [r["within"] for r in got["reference"]] == [True, None]
    assert got["references_met"] is True
    json.dumps(got, allow_nan=False)  # strict JSON: no NaN


@pytest.mark.parametrize(
    ("metric", "match"),
    [
        ({"kind": "speed"}, r"metric\.kind"),
        ({"kind": "values"}, "kind 'values' needs"),
        (
            {"kind": "return", "reference": [{"label": "x", "value": 1, "column": "V[0]"}]},
            "only for kind",
        ),
        (
            {"kind": "return", "reference": [{"label": "x", "value": 1, "tolerance": -1}]},
            "tolerance",
        ),
        ({"kind": "return", "ylim": [0, -1]}, "low < high"),
        ({"kind": "episodes_by_step"}, "at_step: expected it with kind 'episodes_by_step'"),
        ({"kind": "return", "at_step": 100}, "at_step: expected it with kind"),
        ({"kind": "episodes_by_step", "at_step": 0}, "at_step"),
        ({"kind": "return", "windw": 3}, "windw"),
    ],
)
def test_a_bad_metric_table_names_the_file_and_key(metric, match):
    data = {"scene": {"id": "classic/cliff-walking-v0"}, "metric": metric}
    with pytest.raises(ScenarioError, match=match) as err:
        scenario_from_dict(data, "bad.toml")
    assert str(err.value).startswith("bad.toml: ") and "metric" in str(err.value)
    assert "\n" not in str(err.value)


def test_every_classic_file_declares_its_figure_and_a_reference():
    kinds = {}
    for path in sorted(CLASSIC.glob("*.toml")):
        sc = load_scenario(path)
        assert sc.metric.kind != "success", f"{path.name}: a textbook file is about another figure"
        assert sc.metric.reference, f"{path.name}: no reference value"
        kinds[path.stem] = sc.metric.kind
    assert kinds["random_walk_td0_alpha0.1"] == "rms_error"
    assert kinds["cliff_walking_sarsa"] == kinds["cliff_walking_q_learning"] == "return"
    assert kinds["gridworld_4x3_value_iteration"] == "values"


def test_the_metric_does_not_change_what_a_run_is():
    """A run directory made before a [metric] table was added (or changed) resumes."""
    from hri.results import scenario_digest

    data = tomllib.loads((CLASSIC / "cliff_walking_sarsa.toml").read_text())
    with_metric = scenario_from_dict(data, "a.toml")
    data.pop("metric")
    assert scenario_digest(with_metric) == scenario_digest(scenario_from_dict(data, "a.toml"))


def run_cli(capsys, *args) -> str:
    assert main(["run", *args, "-q"]) == 0
    return capsys.readouterr().out


def test_random_walk_prints_and_plots_the_rms_error_next_to_the_book(tmp_path, capsys):
    out = tmp_path / "rw"
    text = run_cli(
        capsys, str(CLASSIC / "random_walk_td0_alpha0.1.toml"), "--seeds", "30", "--out", str(out)
    )
    assert "figure of merit: RMS error of V, averaged over states, after the last episode" in text
    assert "final success" not in text and "episodes to criterion" not in text
    summary = json.loads((out / "summary.json").read_text())
    m = summary["metric"]
    assert m["kind"] == "rms_error" and m["runs"] == 30
    # Example 6.2: TD(0) with alpha 0.1 ends near 0.055 after 100 episodes (the start is 0.236)
    assert 0.04 < m["mean"] < 0.075, m["mean"]
    ref = m["reference"][0]
    assert ref["value"] == 0.055 and ref["within"] is True
    assert "S&B Fig. 6.2 (right), TD(0), alpha = 0.1, after 100 episodes: 0.0550 ± 0.0150" in text
    assert "-> within" in text
    svg = (out / "learning_curve.svg").read_text()
    assert "RMS error of V" in svg and "S&amp;B Fig. 6.2" in svg and "0.055 ± 0.015" in svg


@pytest.mark.parametrize(
    ("name", "judged", "low", "high"),
    [("cliff_walking_sarsa", 0, -30, -20), ("cliff_walking_q_learning", 1, -56, -40)],
)
def test_cliff_walking_online_return_matches_figure_6_4(tmp_path, capsys, name, judged, low, high):
    out = tmp_path / name
    text = run_cli(capsys, str(CLASSIC / f"{name}.toml"), "--seeds", "5", "--out", str(out))
    m = json.loads((out / "summary.json").read_text())["metric"]
    assert m["kind"] == "return" and low < m["mean"] < high, m["mean"]
    assert [r["value"] for r in m["reference"]] == [-25, -50]
    assert m["reference"][judged]["within"] is True
    assert m["reference"][1 - judged]["within"] is None  # the other algorithm's: drawn only
    assert "online return per episode (sum of rewards)" in text
    svg = (out / "learning_curve.svg").read_text()
    assert (
        "S&amp;B Fig. 6.4: Sarsa, about: -25" in svg
        and "S&amp;B Fig. 6.4: Q-learning, about: -50" in svg
    )


def test_windy_gridworld_counts_episodes_by_step_8000_as_figure_6_3(tmp_path, capsys):
    out = tmp_path / "windy"
    text = run_cli(capsys, str(CLASSIC / "windy_gridworld_sarsa.toml"), "--out", str(out))
    m = json.loads((out / "summary.json").read_text())["metric"]
    assert m["kind"] == "episodes_by_step" and 150 <= m["mean"] <= 170, m["mean"]  # 160 today
    assert m["reference"][0]["value"] == 170 and m["reference"][0]["within"] is True
    assert "episodes completed within the first 8000 time steps of practice" in m["how"]
    assert "about 170 episodes in 8000 steps: 170 ± 20" in text and "-> within" in text
    svg = (out / "learning_curve.svg").read_text()
    assert "time steps of practice" in svg and "counted at step 8000" in svg


def test_gridworld_values_against_the_cs188_table(tmp_path, capsys):
    out = tmp_path / "gw"
    text = run_cli(capsys, str(CLASSIC / "gridworld_4x3_value_iteration.toml"), "--out", str(out))
    m = json.loads((out / "summary.json").read_text())["metric"]
    assert m["kind"] == "values" and len(m["reference"]) == 11
    assert m["references_met"] is True and m["mean"] <= 0.005
    assert text.count("-> within") == 11


def test_metric_plots_keep_legends_off_the_data(tmp_path):
    metric = Metric(
        kind="return", smooth=2, reference=[Reference(label="book", value=-25, tolerance=5)]
    )
    rows = [
        r for s in range(3) for r in rows_of(f"s{s}", "return", [-100 + 5 * i for i in range(20)])
    ]
    fig = plot_metric(rows, metric, tmp_path / "lc.png")
    assert legend_overlaps(fig) == []
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert "book: -25 ± 5" in labels
    assert (tmp_path / "lc.svg").exists()


def test_legend_overlap_check_finds_a_legend_on_the_data(tmp_path):
    """The check can fail: a legend drawn inside the axes over the line is found."""
    from hri.plots import new_figure, style

    with style():
        fig = new_figure()
        ax = fig.add_subplot()
        ax.plot([0, 1, 2, 3], [1, 1, 1, 1], label="flat")
        ax.set_ylim(0, 2)
        ax.legend(loc="center")
    assert legend_overlaps(fig) == ["legend over flat (axes 0)"]


def test_legend_overlap_check_sees_bands_bars_and_points():
    from hri.plots import new_figure, style

    for draw in (
        lambda ax: ax.fill_between([0, 3], [0.5, 0.5], [1.5, 1.5], label="band"),
        lambda ax: ax.barh([1], [3], height=1.0, label="bar"),
        lambda ax: ax.scatter([1.5], [1.0], label="point"),
    ):
        with style():
            fig = new_figure()
            ax = fig.add_subplot()
            draw(ax)
            ax.set_xlim(0, 3)
            ax.set_ylim(0, 2)
            ax.legend(loc="center")
            assert len(legend_overlaps(fig)) == 1
            ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1))  # outside the axes
            assert legend_overlaps(fig) == []


def test_panel_overlap_check_finds_overlapping_panels():
    from hri.plots import new_figure, panel_overlaps, style

    with style():
        fig = new_figure(layout="none")  # positions set by hand here
        a = fig.add_axes((0.1, 0.1, 0.5, 0.5))
        b = fig.add_axes((0.4, 0.4, 0.5, 0.5))  # on top of a
        a.plot([0, 1], [0, 1])
        b.plot([0, 1], [1, 0])
        assert panel_overlaps(fig) == ["axes 0 overlaps axes 1"]
        assert panel_overlaps(fig, draw=False) == ["axes 0 overlaps axes 1"]  # just drawn
        b.set_position((0.75, 0.75, 0.2, 0.2))
        a.set_position((0.1, 0.1, 0.3, 0.3))
        assert panel_overlaps(fig) == []


SHIPPED = sorted(
    p for p in (ROOT / "scenarios").rglob("*.toml") if p.parent.name not in ("studies", "curricula")
)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_every_shipped_scenario_reports_its_figure(path, tmp_path):
    """Each shipped file, on a tiny budget: its figure of merit is computed from what its
    learner reports (not NaN), and plotted with every reference it declares."""
    from hri.results import summarise
    from hri.runner import run_scenario

    data = tomllib.loads(path.read_text())
    budget = data.get("budget", {})
    data["budget"] = {
        **budget,
        "demo_episodes": min(budget.get("demo_episodes", 0), 1),
        "practice_episodes": 2,
    }
    data.setdefault("name", path.stem)
    if data.get("metric", {}).get("kind") == "episodes_by_step":
        data["metric"]["at_step"] = 1  # two episodes do not reach the file's count
    sc = scenario_from_dict(data, str(path))
    result = run_scenario(sc, 0)
    summary = summarise(result.rows, {"r": result.summary}, sc.metric)
    m = summary["metric"]
    assert m["kind"] == sc.metric.kind and m["mean"] is not None, m
    fig = plot_metric(result.rows, sc.metric, tmp_path / "lc.png")
    labels = {t.get_text() for leg in fig.legends for t in leg.get_texts()}
    for ref in sc.metric.reference if sc.metric.kind != "values" else []:
        assert any(t.startswith(ref.label) for t in labels), ref.label
    assert legend_overlaps(fig) == []


def test_a_metric_column_no_episode_has_is_named():
    """``column = "nonexistent"`` ran to a figure of '-' and said nothing about why."""
    rows = {"a": rows_of("a", "return", [1.0, 2.0])}
    out = evaluate(Metric(kind="return", column="retrun"), rows)
    assert out["missing_columns"] == ["retrun"] and out["mean"] is None
    assert evaluate(Metric(kind="return"), rows)["missing_columns"] == []
    values = Metric(kind="values", reference=[Reference(label="t", value=1.0, column="V[9]")])
    assert evaluate(values, rows)["missing_columns"] == ["V[9]"]
