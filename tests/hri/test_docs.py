"""The docs show what the program does: every error line in docs/scenarios.md is what the CLI
prints for such a file, and every command of the README's "What you can do" parses and names
files that exist."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from hri.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]

#: a file that makes each error the scenario guide shows
BAD_FILES = {
    "scene.options.layuot": '[scene]\nid = "grid/fetch-v0"\noptions = { layuot = "open" }\n',
    "tutors.0.params.consistency": '[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
    "params = { consistency = 1.5 }\n",
    "learner.id": '[scene]\nid = "grid/fetch-v0"\n[learner]\nid = "qlearning"\n',
    "invalid TOML": '[scene\nid = "grid/fetch-v0"\n',
}


def shown_errors() -> list[str]:
    text = (ROOT / "docs" / "scenarios.md").read_text()
    block = re.search(r"```\n(error: .*?)```", text, flags=re.S)
    assert block, "docs/scenarios.md shows example errors at the top"
    return block.group(1).strip().splitlines()


@pytest.mark.parametrize("line", shown_errors())
def test_every_error_the_scenario_guide_shows_is_real(line, tmp_path, monkeypatch, capsys):
    key = next(k for k in BAD_FILES if f"mine.toml: {k}" in line)
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "mine.toml").write_text(BAD_FILES[key])
    monkeypatch.chdir(tmp_path)
    assert main(["run", "scenarios/mine.toml"]) == 2
    printed = capsys.readouterr().err.strip()
    shown = line.removesuffix("...").rstrip()  # '...' stands for the rest of the list
    assert printed.startswith(shown) if line.endswith("...") else printed == shown, printed


def readme_commands() -> list[list[str]]:
    text = (ROOT / "README.md").read_text()
    block = text.split("## What you can do", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    cmds = []
    for line in block.strip().splitlines():
        argv = shlex.split(line.split("#", 1)[0])
        assert argv[0] == ".venv/bin/hri", line
        cmds.append(argv[1:])
    return cmds


@pytest.mark.parametrize("argv", readme_commands(), ids=lambda a: " ".join(a))
def test_readme_commands_parse_and_name_real_files(argv):
    args = build_parser().parse_args(argv)
    for key in ("scenario", "spec"):
        if getattr(args, key, None):
            assert (ROOT / getattr(args, key)).is_file(), getattr(args, key)


def test_the_small_study_and_the_readme_agree_on_its_folder():
    spec = (ROOT / "scenarios" / "studies" / "small.toml").read_text()
    readme = (ROOT / "README.md").read_text()
    shown = set(re.findall(r"--out (runs/\S*small)", spec))
    assert shown and shown == set(
        re.findall(r"eval scenarios/studies/small.toml --out (\S+)", readme)
    )
    assert set(re.findall(r"hri report (runs/\S*small)", readme)) == shown


def shown_error(doc: str, start: str) -> str:
    """The error a doc shows in a plain code block starting with ``start`` (wrapped lines
    joined), without the '...' that stands for the rest of a list."""
    text = (ROOT / "docs" / doc).read_text()
    block = re.search(rf"^```\n({re.escape(start)}.*?)^```", text, flags=re.S | re.M).group(1)
    return " ".join(block.split("\n")).strip().removesuffix("...").rstrip()


def test_the_security_guide_shows_the_real_error(tmp_path, monkeypatch, capsys):
    (tmp_path / "s.toml").write_text('[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "this:s"\n')
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("HRI_ALLOW_IMPORT", raising=False)
    assert main(["run", "s.toml"]) == 2
    assert capsys.readouterr().err.startswith(shown_error("security.md", "error: s.toml"))


def test_the_study_guide_shows_the_real_error(tmp_path, monkeypatch, capsys):
    (tmp_path / "scenarios" / "studies").mkdir(parents=True)
    (tmp_path / "s.toml").write_text('[scene]\nid = "grid/fetch-v0"\n')
    (tmp_path / "scenarios" / "studies" / "x.toml").write_text(
        'name = "x"\nscenarios = ["../../s.toml"]\n[[conditions]]\nname = "a"\nsett = {}\n'
    )
    monkeypatch.chdir(tmp_path)
    assert main(["eval", "scenarios/studies/x.toml"]) == 2
    assert capsys.readouterr().err.strip() == shown_error("studies.md", "hri eval: error:")


def test_the_study_guides_spec_example_is_a_valid_study(tmp_path):
    # it named a heatmap key that its own [grid] does not have, so it failed as copied
    from hri.eval.expand import expand_study

    text = (ROOT / "docs" / "studies.md").read_text()
    block = text.split("## The spec file", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    studies = tmp_path / "scenarios" / "studies"
    studies.mkdir(parents=True)
    (tmp_path / "scenarios" / "default.toml").write_text(
        (ROOT / "scenarios" / "default.toml").read_text()
    )
    (studies / "example.toml").write_text(block)
    study = expand_study(studies / "example.toml")
    assert len(study.cells) == 8 and len(study.runs) == 24  # 2 x 2 grid x 2 conditions x 3 seeds


def test_the_learner_plugin_guide_runs_as_written(tmp_path, monkeypatch, capsys):
    # there was no guide: a plugin author had to read hri/learner_api.py
    text = (ROOT / "docs" / "learner-plugins.md").read_text()
    blocks = text.split("```")
    python = [b.removeprefix("python\n") for b in blocks if b.startswith("python\n")]
    scenario = next(b.removeprefix("toml\n") for b in blocks if b.startswith("toml\n# praise"))
    package = tmp_path / "my_learners"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "praise.py").write_text(python[0])
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("HRI_ALLOW_IMPORT", raising=False)  # --allow-import sets it: undone after
    exec(compile(python[1], "check", "exec"), {})  # check_learner passes
    (tmp_path / "praise.toml").write_text(scenario)
    out = tmp_path / "out"
    assert (
        main(["run", str(tmp_path / "praise.toml"), "--allow-import", "--out", str(out), "-q"]) == 0
    )
    assert "cells_seen" in (out / "episodes.csv").read_text().splitlines()[0]
    (tmp_path / "bad.toml").write_text(scenario.replace("epsilon = 0.1", "epsilon = 2"))
    assert main(["run", str(tmp_path / "bad.toml"), "--allow-import", "--out", str(out)]) == 2
    assert "learner.params.epsilon" in capsys.readouterr().err
