"""A tutor's ``params_file`` (hri fit-tutor's output) works wherever a scenario is read:
``hri run``, a curriculum's stages and a study's scenarios, relative to the scenario."""

from __future__ import annotations

from pathlib import Path

import pytest

from hri.curriculum import load_curriculum
from hri.errors import ScenarioError
from hri.eval.expand import expand_study
from hri.scenario import load_scenario

SCENARIO = (
    'name = "s"\n[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
    'params_file = "fitted/human.toml"\nparams = { likelihood = 0.99 }\n'
    '[learner]\nid = "random"\n[budget]\npractice_episodes = 1\nmax_steps = 5\n'
)


@pytest.fixture
def scenario_dir(tmp_path: Path) -> Path:
    (tmp_path / "sc" / "fitted").mkdir(parents=True)
    (tmp_path / "sc" / "fitted" / "human.toml").write_text(
        'model = "human"\n[params]\nconsistency = 0.61\nlikelihood = 0.2\n'
    )
    return tmp_path / "sc"


def _human(params: dict) -> tuple[float, float]:
    return params["consistency"], params["likelihood"]


def test_run_reads_the_file_relative_to_the_scenario(scenario_dir):
    (scenario_dir / "s.toml").write_text(SCENARIO)
    assert _human(load_scenario(scenario_dir / "s.toml").tutors[0].params) == (0.61, 0.99)


def test_a_study_inlines_the_file_in_every_run(scenario_dir, tmp_path):
    (scenario_dir / "s.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text(
        'name = "st"\nscenarios = ["sc/s.toml"]\n[seeds]\nn = 2\n'
        '[[conditions]]\nname = "a"\n[[conditions]]\nname = "b"\n'
        'set = { "tutors.0.params.consistency" = 0.9 }\n'
    )
    study = expand_study(spec)
    by_condition = {r.cell.condition: r.scenario["tutors"][0] for r in study.runs}
    assert "params_file" not in by_condition["a"]
    assert _human(by_condition["a"]["params"]) == (0.61, 0.99)
    assert _human(by_condition["b"]["params"]) == (0.9, 0.99)  # a condition overrides the file


def test_a_curriculum_reads_it_for_every_stage(scenario_dir):
    body = SCENARIO.replace("[budget]\npractice_episodes = 1\nmax_steps = 5\n", "")
    (scenario_dir / "c.toml").write_text(
        body + '[[curriculum]]\nname = "one"\n[[curriculum]]\nname = "two"\n'
    )
    stages = load_curriculum(scenario_dir / "c.toml")
    assert [_human(s.scenario.tutors[0].params) for s in stages] == [(0.61, 0.99)] * 2


def test_a_missing_file_is_named(scenario_dir, tmp_path):
    (scenario_dir / "s.toml").write_text(SCENARIO.replace("human.toml", "nope.toml"))
    spec = tmp_path / "study.toml"
    spec.write_text('name = "st"\nscenarios = ["sc/s.toml"]\n[seeds]\nn = 1\n')
    with pytest.raises(
        ScenarioError, match=r"s\.toml: tutors\.0\.params_file: .*nope\.toml does not exist"
    ):
        expand_study(spec)


def test_a_study_sets_params_files_relative_to_itself_and_inline_params_still_win(
    scenario_dir, tmp_path
):
    """A grid over fitted tutors (one file per person): each cell reads its own file, after
    the overrides; the scenario's inline params override whichever file (it was refused
    before: the scenario's file was read before any override)."""
    (scenario_dir / "s.toml").write_text(SCENARIO)
    (tmp_path / "people").mkdir()
    for name, c in (("ann", 0.7), ("bo", 0.8)):
        (tmp_path / "people" / f"{name}.toml").write_text(
            f'model = "human"\n[params]\nconsistency = {c}\nlikelihood = 0.3\n'
        )
    spec = tmp_path / "study.toml"
    spec.write_text(
        'name = "st"\nscenarios = ["sc/s.toml"]\n[seeds]\nn = 1\n'
        '[grid]\n"tutors.0.params_file" = ["people/ann.toml", "people/bo.toml"]\n'
        '[[conditions]]\nname = "a"\n'
    )
    got = [_human(r.scenario["tutors"][0]["params"]) for r in expand_study(spec).runs]
    assert got == [(0.7, 0.99), (0.8, 0.99)]
    assert all("params_file" not in r.scenario["tutors"][0] for r in expand_study(spec).runs)


@pytest.mark.parametrize(
    ("value", "match"),
    [("5", r"grid: tutors\.0\.params_file: expected a file name"), ('"nope.toml"', "nope")],
)
def test_a_bad_study_params_file_is_named(scenario_dir, tmp_path, value, match):
    (scenario_dir / "s.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text(
        'name = "st"\nscenarios = ["sc/s.toml"]\n[seeds]\nn = 1\n'
        f'[grid]\n"tutors.0.params_file" = [{value}]\n'
    )
    with pytest.raises(ScenarioError, match=match):
        expand_study(spec)


def test_params_beside_a_params_file_must_be_a_table(scenario_dir):
    (scenario_dir / "s.toml").write_text(
        SCENARIO.replace("params = { likelihood = 0.99 }", 'params = "oops"')
    )
    with pytest.raises(ScenarioError, match=r"tutors\.0\.params: expected a table of parameters"):
        load_scenario(scenario_dir / "s.toml")


def test_a_typo_inside_the_file_is_reported_against_the_file(scenario_dir):
    """It was reported as the scenario's ``tutors.0.params.consistensy``, where the user would
    look for it in vain."""
    (scenario_dir / "fitted" / "human.toml").write_text(
        'model = "human"\n[params]\nconsistensy = 0.61\n'
    )
    (scenario_dir / "s.toml").write_text(SCENARIO)
    with pytest.raises(ScenarioError, match=r"fitted/human\.toml: params\.consistensy: unknown"):
        load_scenario(scenario_dir / "s.toml")


def test_demonstration_episodes_without_a_demonstrator_are_warned_of(tmp_path, caplog):
    # the robot acted alone in them, labelled 'demo', without a word
    import logging

    from hri import errors as errors_module
    from hri.scenario import load_scenario

    base = (
        'name = "d"\n[scene]\nid = "grid/fetch-v0"\n[budget]\ndemo_episodes = 2\n'
        "practice_episodes = 1\n"
    )
    cases = {
        "pointer": ('[[tutors]]\nid = "pointer"\n', True),
        "demonstrator": ('[[tutors]]\nid = "demonstrator"\n', False),
        "human in practice only": ('[[tutors]]\nid = "human"\nwhen = "practice"\n', True),
        "human without its demo channel": (
            '[[tutors]]\nid = "human"\ndemo_channels = ["point"]\n',
            True,
        ),
        "human": ('[[tutors]]\nid = "human"\n', False),
    }
    for name, (tutors, warned) in cases.items():
        errors_module._warned.clear()
        path = tmp_path / f"{name.replace(' ', '_')}.toml"
        path.write_text(base + tutors)
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="hri.scenario"):
            load_scenario(path)
        said = any("no tutor can demonstrate" in r.getMessage() for r in caplog.records)
        assert said == warned, name


def test_no_shipped_scenario_has_demonstration_episodes_without_a_demonstrator(caplog):
    import logging

    from hri import errors as errors_module
    from hri.scenario import load_scenario, read_toml

    errors_module._warned.clear()
    root = Path(__file__).resolve().parents[2] / "scenarios"
    with caplog.at_level(logging.WARNING, logger="hri.scenario"):
        for path in sorted(root.rglob("*.toml")):
            data = read_toml(path)
            if "scene" in data and "curriculum" not in data:
                load_scenario(path)
    assert not [r.getMessage() for r in caplog.records if "no tutor can" in r.getMessage()]
