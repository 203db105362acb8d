"""Study specs: strict validation with errors naming file and key, expansion, stable run ids."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hri.errors import ScenarioError
from hri.eval.expand import apply_override, expand_study
from hri.eval.spec import load_study

ROOT = Path(__file__).resolve().parents[2]

SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
[learner]
id = "random"
[budget]
practice_episodes = 4
max_steps = 10
[seeds]
n = 2
"""


def write(tmp_path: Path, spec: str, scenario: str = SCENARIO) -> Path:
    (tmp_path / "tiny.toml").write_text(scenario)
    path = tmp_path / "study.toml"
    path.write_text(spec)
    return path


def test_expansion_is_conditions_x_grid_x_seeds(tmp_path):
    path = write(
        tmp_path,
        """
name = "s"
scenarios = ["tiny.toml"]
seeds = { n = 3, start = 5 }
overrides = { "budget.practice_episodes" = 3 }
[grid]
"budget.max_steps" = [5, 8]
"scene.options.layout" = ["open", "two_rooms", "four_rooms"]
[[conditions]]
name = "a"
[[conditions]]
name = "b"
label = "B!"
set = { "budget.demo_episodes" = 1 }
""",
    )
    study = expand_study(path)
    assert len(study.cells) == 2 * 2 * 3
    assert len(study.runs) == 2 * 2 * 3 * 3
    assert sorted({r.seed for r in study.runs}) == [5, 6, 7]
    assert len({r.run_id for r in study.runs}) == len(study.runs)
    first = study.runs[0]
    assert first.cell.label == "a | max_steps=5 | layout=open"
    assert first.cell.params == {
        "condition": "a",
        "scenario": "tiny",
        "budget.max_steps": 5,
        "scene.options.layout": "open",
    }
    assert first.scenario["budget"] == {"practice_episodes": 3, "max_steps": 5}
    b = [r for r in study.runs if r.cell.condition == "b"][0]
    assert b.cell.label.startswith("B! | ")
    assert b.scenario["budget"]["demo_episodes"] == 1
    assert study.factors["scene.options.layout"] == ["open", "two_rooms", "four_rooms"]


def test_run_ids_are_stable_and_follow_the_resolved_scenario(tmp_path):
    spec = 'name = "s"\nscenarios = ["tiny.toml"]\n[grid]\n"budget.max_steps" = [5, 8]\n'
    ids = [r.run_id for r in expand_study(write(tmp_path, spec)).runs]
    # reformatting and reordering the spec keeps the ids
    again = [r.run_id for r in expand_study(write(tmp_path, "# a comment\n" + spec)).runs]
    assert ids == again
    # a changed scenario file changes them
    changed = [
        r.run_id for r in expand_study(write(tmp_path, spec, SCENARIO.replace("= 4", "= 5"))).runs
    ]
    assert not set(ids) & set(changed)
    # the scenario's seeds table is used when the study gives none (n = 2)
    assert len(ids) == 2 * 2


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (
            'name = "s"\nscenarios = ["tiny.toml"]\nbogus = 1\n',
            r"study\.toml: bogus: unknown key; allowed: name, description, scenarios, seeds",
        ),
        ('name = "s"\nscenarios = "tiny.toml"\n', r"study\.toml: scenarios: "),
        (
            'name = "s"\nscenarios = ["tiny.toml"]\nseeds = { n = "3" }\n',
            r"study\.toml: seeds\.n: ",
        ),
        (
            'name = "s"\nscenarios = ["tiny.toml"]\n[[conditions]]\nname = "a"\nsett = {}\n',
            r"study\.toml: conditions\.0\.sett: unknown key; allowed: name, label, set$",
        ),
        (
            'name = "s"\nscenarios = ["tiny.toml"]\n[grid]\n"a..b" = [1]\n',
            r"study\.toml: grid: 'a\.\.b' is not a dotted key path",
        ),
        (
            'name = "s"\nscenarios = ["tiny.toml"]\n[grid]\n"budget.max_steps" = [1, 1]\n',
            r"lists a value twice",
        ),
        (
            'name = "s"\nscenarios = ["tiny.toml"]\n[report]\nbaseline = "x"\n',
            r"study\.toml: report\.baseline 'x' is not a condition name",  # not '<top level>:'
        ),
        (
            'name = "s"\nscenarios = ["missing.toml"]\n',
            r"study\.toml: scenarios: cannot read .*missing\.toml",
        ),
        ('name = "s"\nscenarios = [\n', r"study\.toml: not valid TOML"),
    ],
)
def test_invalid_specs_name_file_and_key(tmp_path, spec, match):
    with pytest.raises(ScenarioError, match=match):
        expand_study(write(tmp_path, spec))


def test_overrides_are_validated_as_scenarios_before_anything_runs(tmp_path):
    # a key the scenario schema does not know: the scenario validator names it
    bad = 'name = "s"\nscenarios = ["tiny.toml"]\n[grid]\n"budget.max_stepz" = [5]\n'
    with pytest.raises(ScenarioError, match=r"tiny\.toml .*cell 'max_stepz=5'.*budget\.max_stepz"):
        expand_study(write(tmp_path, bad))
    # a list index past the end
    bad = 'name = "s"\nscenarios = ["tiny.toml"]\n[overrides]\n"tutors.0.params.x" = 1\n'
    with pytest.raises(ScenarioError, match=r"overrides: tutors: no such list to index with 0"):
        expand_study(write(tmp_path, bad))
    tutor = '[[tutors]]\nid = "x"\n'
    with pytest.raises(ScenarioError, match=r"overrides: tutors\.1: index 1 out of range"):
        expand_study(
            write(tmp_path, bad.replace("tutors.0", "tutors.1"), SCENARIO + tutor), scenario_fn=None
        )


def test_apply_override_walks_tables_and_lists():
    data = {"tutors": [{"id": "a", "params": {}}], "scene": {"id": "x"}}
    apply_override(data, "tutors.0.params.consistency", 0.8)
    apply_override(data, "scene.options.layout", "open")
    assert data == {
        "tutors": [{"id": "a", "params": {"consistency": 0.8}}],
        "scene": {"id": "x", "options": {"layout": "open"}},
    }
    with pytest.raises(KeyError, match="scene.id: scene.id is a value|scene.id.x"):
        apply_override(data, "scene.id.x", 1)


def test_identical_cells_are_refused(tmp_path):
    spec = (
        'name = "s"\nscenarios = ["tiny.toml"]\n[grid]\n"budget.max_steps" = [10, 11]\n'
        '[overrides]\n"budget.practice_episodes" = 4\n'
    )
    expand_study(write(tmp_path, spec))  # distinct cells are fine
    dup = 'name = "s"\nscenarios = ["tiny.toml", "./tiny.toml"]\n'
    with pytest.raises(ScenarioError, match="resolve to the same scenario"):
        expand_study(write(tmp_path, dup))


def shipped_studies() -> list[Path]:
    return sorted((ROOT / "scenarios" / "studies").glob("*.toml"))


def test_studies_are_shipped():
    names = {p.name for p in shipped_studies()}
    assert {"small.toml", "learning_efficiency.toml"} <= names


@pytest.mark.parametrize("path", shipped_studies(), ids=lambda p: p.name)
def test_every_shipped_study_expands(path):
    study = expand_study(path)  # validates every resolved scenario, plugins included
    spec, _ = load_study(path)
    assert len(study.runs) == len(study.cells) * len(spec.seeds.values())
    if path.name == "learning_efficiency.toml":
        assert len(spec.seeds.values()) >= 20
        # learners x tutor models, each a named condition
        learners = {r.scenario["learner"]["id"] for r in study.runs}
        tutor_models = {json.dumps(r.scenario["tutors"], sort_keys=True) for r in study.runs}
        assert len(learners) >= 2 and len(tutor_models) >= 3
        assert all(r.scenario["budget"]["stop_at_criterion"] for r in study.runs)


def test_a_curriculum_named_as_a_study_scenario_is_refused_with_what_to_do(tmp_path):
    stages = '[[curriculum]]\nname = "a"\n\n[[curriculum]]\nname = "b"\n'
    spec = 'name = "s"\nscenarios = ["tiny.toml"]\n'
    with pytest.raises(
        ScenarioError, match=r"study\.toml: scenarios: .*tiny\.toml is a curriculum.*hri run"
    ):
        expand_study(write(tmp_path, spec, SCENARIO + stages))


def test_backend_ray_without_ray_touches_no_directory(tmp_path, monkeypatch, capsys):
    # it created DIR/study.sqlite with the plan and a lock, started the progress bar,
    # and only then said Ray was missing
    import importlib.util

    from hri.cli import main

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "ray" else real(name, *a)
    )
    out = tmp_path / "study"
    spec = Path(__file__).resolve().parents[2] / "scenarios" / "studies" / "small.toml"
    assert main(["eval", str(spec), "--out", str(out), "--backend", "ray"]) == 2
    err = capsys.readouterr().err
    assert "backend 'ray' needs Ray: pip install 'hri-sim[ray]'" in err and "Traceback" not in err
    assert not out.exists()


def test_a_scenario_given_to_hri_eval_says_to_use_hri_run(tmp_path, capsys):
    # it said "scenarios: required key is missing (and 4 more errors)"
    from hri.cli import main

    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "default.toml"
    assert main(["eval", str(scenario), "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert "a scenario file, not a study spec" in err and "hri run" in err
    assert not (tmp_path / "s").exists()
