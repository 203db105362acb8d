"""Finished runs know which plugin code made them: a resume after an edit to a plugin's
file is refused by ``hri run`` (``--force`` runs again) and named by ``hri eval``."""

from __future__ import annotations

import csv

from hri.cli import main
from hri.code_digest import changed_plugins, module_file, plugin_code, source_files

PLUGIN = '''
from typing import ClassVar
from hri.cues import feedback_index
from hri.tutor_api import Tutor, no_cue


class Praise(Tutor):
    """Says 'yes' to every action with probability RATE."""

    channels: ClassVar[frozenset[str]] = frozenset({"feedback"})
    description: ClassVar[str] = "praises at random"

    def act(self, observation):
        action = no_cue()
        if self.rng.random() < RATE:
            action["feedback"] = feedback_index(1)
        return action


RATE = 0.5
'''

SCENARIO = """
name = "praised"
[scene]
id = "grid/fetch-v0"
[[tutors]]
id = "praise_plugin:Praise"
[learner]
id = "tabular"
params = { feedback = "reward_shaping" }
[budget]
practice_episodes = 3
max_steps = 8
[seeds]
n = 2
"""


def _forget(monkeypatch) -> None:
    """A new process would import the plugin's file afresh: this one forgets what it loaded."""
    import sys

    from hri import registry

    monkeypatch.delitem(sys.modules, "praise_plugin", raising=False)
    monkeypatch.delitem(registry._cache, ("hri.tutors", "praise_plugin:Praise"), raising=False)


def _setup(tmp_path, monkeypatch):
    _forget(monkeypatch)
    (tmp_path / "praise_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("HRI_ALLOW_IMPORT", "1")
    sc = tmp_path / "praised.toml"
    sc.write_text(SCENARIO)
    return sc


def _feedback(out) -> list[str]:
    with (out / "episodes.csv").open(newline="") as fh:
        return [r["feedback_pos"] for r in csv.DictReader(fh)]


def _edit(tmp_path, monkeypatch) -> None:
    # another length: a .pyc of the same size and second would be taken as current
    (tmp_path / "praise_plugin.py").write_text(PLUGIN.replace("RATE = 0.5", "RATE = 0.0  # never"))
    _forget(monkeypatch)


def test_the_file_of_a_plugin_is_found_without_importing_it(tmp_path, monkeypatch):
    import sys

    _setup(tmp_path, monkeypatch)
    assert module_file("praise_plugin") == tmp_path / "praise_plugin.py"
    assert "praise_plugin" not in sys.modules
    code = plugin_code([("hri.tutors", "praise_plugin:Praise"), ("hri.learners", "tabular")])
    assert set(code) == {"tutors praise_plugin:Praise", "learners tabular"}
    assert all(len(sha) == 64 for sha in code.values())
    assert changed_plugins({"tutors praise_plugin:Praise": "0" * 64}, code) == [
        "tutors praise_plugin:Praise"
    ]
    assert changed_plugins(None, code) == []  # a record from before: nothing to compare
    # a registered plugin's id names a package __init__ that only re-exports: its whole
    # package is read (an edit to agents/skills/search.py changed the results of 'combined')
    files = {p.name for p in source_files("agents.skills")}
    assert {"learner.py", "search.py", "smdp.py"} <= files


def test_hri_run_refuses_results_of_earlier_plugin_code(tmp_path, monkeypatch, capsys):
    sc = _setup(tmp_path, monkeypatch)
    out = tmp_path / "out"
    assert main(["run", str(sc), "--out", str(out), "-q"]) == 0
    before = _feedback(out)
    assert any(int(v) > 0 for v in before)  # RATE 0.5 praised something
    _edit(tmp_path, monkeypatch)
    capsys.readouterr()
    assert main(["run", str(sc), "--out", str(out), "--seeds", "3", "-q"]) == 2
    err = capsys.readouterr().err
    assert "made by other code of tutors praise_plugin:Praise" in err and "--force" in err
    assert "Traceback" not in err
    assert _feedback(out) == before  # nothing lost
    assert main(["run", str(sc), "--out", str(out), "--force", "-q"]) == 0
    assert all(int(v) == 0 for v in _feedback(out))  # every run is of the new code
    assert main(["run", str(sc), "--out", str(out), "-q"]) == 0  # and resumes again


def test_hri_eval_names_reused_runs_of_earlier_plugin_code(tmp_path, monkeypatch, capsys):
    _setup(tmp_path, monkeypatch)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "praise_study"\nscenarios = ["praised.toml"]\n[seeds]\nn = 2\n')
    out = tmp_path / "study"
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    capsys.readouterr()
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    assert "earlier code" not in capsys.readouterr().err  # unchanged code: nothing to say
    _edit(tmp_path, monkeypatch)
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    err = capsys.readouterr().err
    assert "2 by earlier code of tutors praise_plugin:Praise" in err
    assert "another --out" in err
