"""``hri run`` keeps what it made (issue 14): resume, refuse a changed scenario, --force,
integrity of run.json against episodes.csv, atomic files, nothing written on a bad flag."""

from __future__ import annotations

import csv
import json

from hri.cli import main

TINY = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
[learner]
id = "random"
[budget]
practice_episodes = 3
max_steps = 6
[seeds]
n = 2
"""


def _run(*args: str) -> int:
    return main(["run", *args, "-q"])


def _csv(out) -> list[dict[str, str]]:
    with (out / "episodes.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_running_again_resumes_and_keeps_every_finished_run(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out)) == 0
    first = (out / "episodes.csv").read_text()
    assert _run(str(sc), "--out", str(out), "--seeds", "3") == 0
    err = capsys.readouterr().err
    assert "resuming: 2 finished run(s) kept" in err and "1 seed(s) x 3 episodes" in err
    assert (out / "episodes.csv").read_text().startswith(first)  # old rows untouched
    rows = _csv(out)
    assert [r["run_id"] for r in rows] == ["tiny-s0"] * 3 + ["tiny-s1"] * 3 + ["tiny-s2"] * 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 3 and summary["episodes"] == 9
    manifest = json.loads((out / "run.json").read_text())
    assert sorted(manifest["runs"]) == ["tiny-s0", "tiny-s1", "tiny-s2"]
    assert not [p.name for p in out.iterdir() if ".tmp" in p.name]  # no temporary file left

    # the same command once more runs nothing and changes no row
    assert _run(str(sc), "--out", str(out), "--seeds", "3") == 0
    assert _csv(out) == rows


def test_a_bad_flag_on_an_existing_directory_changes_nothing(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out)) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert _run(str(sc), "--out", str(out), "--seeds", "0") == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_force_replaces_the_results_of_another_scenario(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out)) == 0
    sc.write_text(TINY.replace("practice_episodes = 3", "practice_episodes = 2"))
    assert _run(str(sc), "--out", str(out)) == 2
    assert len(_csv(out)) == 6  # refused: the old results are intact
    assert _run(str(sc), "--out", str(out), "--force") == 0
    assert "--force: replacing the results" in capsys.readouterr().err
    assert len(_csv(out)) == 4


def test_a_run_whose_rows_are_missing_is_run_again(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out)) == 0
    complete = _csv(out)
    lines = (out / "episodes.csv").read_text().splitlines(keepends=True)
    (out / "episodes.csv").write_text("".join(lines[:-1]))  # tiny-s1 lost its last episode
    assert _run(str(sc), "--out", str(out)) == 0
    err = capsys.readouterr().err
    assert "tiny-s1: episodes.csv holds 2 of its 3 episodes; running it again" in err
    assert _csv(out) == complete


def test_rows_an_interrupt_left_beyond_run_json_are_dropped(tmp_path, capsys):
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out), "--seeds", "1") == 0
    recorded = (out / "episodes.csv").read_text()
    # an append whose run.json was never written (killed in between)
    with (out / "episodes.csv").open("a") as fh:
        fh.write("tiny-s1,tiny,grid/fetch-v0,none,random,1,0,practice,0.0,0,6,0,0,0,0,0\n")
    assert _run(str(sc), "--out", str(out)) == 0
    rows = _csv(out)
    assert [r["run_id"] for r in rows] == ["tiny-s0"] * 3 + ["tiny-s1"] * 3
    assert (out / "episodes.csv").read_text().startswith(recorded)
    manifest = json.loads((out / "run.json").read_text())
    assert manifest["csv_bytes"] == (out / "episodes.csv").stat().st_size


def test_a_run_that_raises_is_one_line_and_the_other_seeds_still_run(tmp_path, capsys, monkeypatch):
    from hri import registry
    from hri.learner_api import Learner

    class Broken(Learner):
        """Fails on seed 1 only (a plugin's bug that one seed's draws reach)."""

        def setup(self, observation_space, action_space, rng):
            super().setup(observation_space, action_space, rng)
            self.space = action_space
            self.bad = seed_of[0] == 1

        def act(self, observation):
            if self.bad:
                raise RuntimeError("broken learner")
            return self.space.sample()

    seed_of = [0]
    registry.register("hri.learners", "test_broken", Broken)
    import hri.runner

    real = hri.runner.run_scenario

    def run_scenario(sc, seed, **kw):
        seed_of[0] = seed
        return real(sc, seed, **kw)

    monkeypatch.setattr(hri.runner, "run_scenario", run_scenario)
    try:
        sc = tmp_path / "b.toml"
        sc.write_text(TINY.replace('id = "random"', 'id = "test_broken"').replace("n = 2", "n = 3"))
        out = tmp_path / "a" / "b" / "out"
        assert _run(str(sc), "--out", str(out)) == 1
        err = capsys.readouterr().err
        assert "Traceback" not in err
        assert "seed 1 failed: RuntimeError: broken learner (at " in err and ", in act)" in err
        assert "1 of 3 run(s) failed (seed(s) 1)" in err and "errors.log" in err
        log = (out / "errors.log").read_text()
        assert "--- seed 1 ---" in log and "Traceback" in log and "broken learner" in log
        assert sorted({r["run_id"] for r in _csv(out)}) == ["tiny-s0", "tiny-s2"]  # kept
        # running again runs only the failed seed (and fails it again, saying so)
        assert _run(str(sc), "--out", str(out)) == 1
        err = capsys.readouterr().err
        assert "resuming: 2 finished run(s) kept" in err and "1 seed(s) x 3 episodes" in err
        assert (out / "errors.log").read_text().count("--- seed 1 ---") == 1  # this attempt's
    finally:
        registry.unregister("hri.learners", "test_broken")


def test_when_every_run_raises_nothing_is_summarised(tmp_path, capsys):
    from hri import registry
    from hri.learner_api import Learner

    class Broken(Learner):
        def act(self, observation):
            raise RuntimeError("broken learner")

    registry.register("hri.learners", "test_broken", Broken)
    try:
        sc = tmp_path / "b.toml"
        sc.write_text(TINY.replace('id = "random"', 'id = "test_broken"'))
        out = tmp_path / "out"
        assert _run(str(sc), "--out", str(out)) == 1
        err = capsys.readouterr().err
        assert "Traceback" not in err and "all 2 run(s) failed" in err
        assert not (out / "summary.json").exists() and not (out / "run.json").exists()
        assert (out / "errors.log").read_text().count("broken learner") >= 2
    finally:
        registry.unregister("hri.learners", "test_broken")


def test_a_learner_that_needs_a_model_is_refused_before_anything_runs(tmp_path, capsys):
    sc = tmp_path / "vi.toml"
    sc.write_text(TINY.replace('id = "random"', 'id = "value_iteration"'))
    assert _run(str(sc), "--out", str(tmp_path / "out")) == 2
    assert (
        "learner.id: learner 'value_iteration' plans on an exact model" in capsys.readouterr().err
    )
    assert not (tmp_path / "out").exists()


def test_the_same_rows_give_the_same_summary_and_plot_when_read_back(tmp_path, capsys):
    # 12 seeds: run.json sorts its run ids as strings (s0, s1, s10, s11, s2, ...), so a
    # directory read back gave the runs in another order than the fresh run, and the
    # bootstrap interval and the float mean across runs moved although no row did
    sc = tmp_path / "walk.toml"
    sc.write_text(
        'name = "walk"\n[scene]\nid = "classic/random-walk-v0"\n[learner]\nid = "td_prediction"\n'
        'params = { algorithm = "td0", alpha = 0.1, gamma = 1.0, v_init = 0.5, '
        "report_states = [1, 2, 3, 4, 5], true_values = [0.1667, 0.3333, 0.5, 0.6667, 0.8333] }\n"
        '[budget]\npractice_episodes = 5\n[seeds]\nn = 12\n[metric]\nkind = "rms_error"\n'
    )
    out = tmp_path / "out"
    assert _run(str(sc), "--out", str(out)) == 0
    fresh = json.loads((out / "summary.json").read_text())
    png = (out / "learning_curve.png").read_bytes()
    low_high = (fresh["metric"]["low"], fresh["metric"]["high"])
    assert low_high[0] < low_high[1]  # the runs differ: an order change would show
    assert _run(str(sc), "--out", str(out)) == 0  # nothing to run: read back, summarised again
    again = json.loads((out / "summary.json").read_text())
    fresh.pop("seconds"), again.pop("seconds")
    assert again == fresh
    assert (out / "learning_curve.png").read_bytes() == png


def test_a_budget_shorter_than_the_criterion_window_is_warned_of(tmp_path, capsys):
    # "not reached ... the smallest possible is 20" and nothing else, for 3-episode runs
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    assert _run(str(sc), "--out", str(tmp_path / "out")) == 0
    assert "a run has 3 episodes, fewer than the criterion's window of 20" in (
        capsys.readouterr().out
    )
    sc.write_text(TINY.replace("practice_episodes = 3", "practice_episodes = 20"))
    assert _run(str(sc), "--out", str(tmp_path / "out20")) == 0
    assert "fewer than the criterion's window" not in capsys.readouterr().out


def test_hri_run_never_writes_into_a_study_directory(tmp_path, capsys):
    # with --force it replaced the study's episodes.csv
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "s"\nscenarios = ["tiny.toml"]\nseeds = { n = 1 }\n')
    study = tmp_path / "study"
    assert main(["eval", str(spec), "--out", str(study), "--workers", "1", "--yes"]) == 0
    before = (study / "episodes.csv").read_bytes()
    for extra in ([], ["--force"]):
        assert _run(str(sc), "--out", str(study), *extra) == 2
        assert "holds a study" in capsys.readouterr().err
    assert (study / "episodes.csv").read_bytes() == before


def test_a_plugin_module_that_exits_on_import_is_named(tmp_path, monkeypatch, capsys):
    # sys.exit(3) in the module ended hri run with status 3 and no message
    (tmp_path / "exits_plugin.py").write_text("import sys\nsys.exit(3)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("HRI_ALLOW_IMPORT", raising=False)
    sc = tmp_path / "s.toml"
    sc.write_text(TINY.replace('id = "random"', 'id = "exits_plugin:Nope"'))
    assert main(["run", str(sc), "--out", str(tmp_path / "o"), "--allow-import"]) == 2
    assert "importing module 'exits_plugin' called sys.exit(3)" in capsys.readouterr().err


def test_a_full_disk_stops_hri_run_at_once(tmp_path, capsys, monkeypatch):
    # caught as a plugin's bug per seed, every later seed ran and failed the same way, and
    # the full-disk advice was never shown
    import errno

    import hri.runner

    calls = []

    def full(sc, seed, **kw):
        calls.append(seed)
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(hri.runner, "run_scenario", full)
    sc = tmp_path / "tiny.toml"
    sc.write_text(TINY)
    assert _run(str(sc), "--out", str(tmp_path / "out")) == 2
    err = capsys.readouterr().err
    assert calls == [0] and "No space left on device" in err and "run the same command" in err
