"""The store's integrity is checked, not assumed (issue 14): episodes deleted behind the
study's back are noticed on resume (the run is run again) and by ``hri eval --check``."""

from __future__ import annotations

import sqlite3

from hri.cli import main
from hri.eval import run_study
from hri.eval.store import DB_NAME

SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
[learner]
id = "random"
[budget]
practice_episodes = 4
max_steps = 8
"""


def _spec(tmp_path, seeds=3, more=""):
    (tmp_path / "tiny.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text(f'name = "t"\nscenarios = ["tiny.toml"]\nseeds = {{ n = {seeds} }}\n{more}')
    return spec


def _rows(out) -> list[tuple]:
    conn = sqlite3.connect(out / DB_NAME)
    rows = conn.execute("SELECT * FROM episodes ORDER BY run_id, episode").fetchall()
    conn.close()
    return rows


def test_lost_episodes_are_reported_by_check_and_rerun_on_resume(tmp_path, capsys):
    spec = _spec(tmp_path)
    out = tmp_path / "out"
    first = run_study(spec, out, progress=False)
    assert first.done == 3
    complete = _rows(out)
    conn = sqlite3.connect(out / DB_NAME)
    victim = conn.execute("SELECT run_id FROM runs ORDER BY run_id LIMIT 1").fetchone()[0]
    conn.execute("DELETE FROM episodes WHERE run_id = ? AND episode >= 2", (victim,))
    conn.commit()
    conn.close()

    assert main(["eval", str(spec), "--out", str(out), "--check"]) == 1
    report = capsys.readouterr().out
    assert f"{victim}: 2 of 4 episodes stored" in report and "1 done run(s) with missing" in report
    assert main(["report", str(out)]) == 0  # it was built without a word
    assert f"warning: {victim}: 2 of 4 episodes stored" in capsys.readouterr().err

    again = run_study(spec, out, progress=True)
    err = capsys.readouterr().err
    assert "1 finished run(s) lost episodes" in err and f"{victim}: 2 of 4 rows" in err
    assert (again.reused, again.ran, again.done) == (2, 1, 3)
    assert _rows(out) == complete  # the rerun restored exactly what was lost

    assert main(["eval", str(spec), "--out", str(out), "--check"]) == 0
    assert "0 done run(s) with missing episodes" in capsys.readouterr().out


def test_a_study_prints_its_size_before_it_starts(tmp_path, capsys):
    spec = _spec(tmp_path)
    run_study(spec, tmp_path / "out", progress=True)
    err = capsys.readouterr().err
    assert "t: 3 runs (1 cells x seeds), at most 12 episodes and 96 steps" in err


def test_a_study_refuses_a_directory_of_results_it_did_not_write(tmp_path, capsys):
    """``hri eval --out DIR`` on an ``hri run`` directory rewrote its episodes.csv with the
    study's rows (the runs' own were lost, their run.json left describing nothing)."""
    spec = _spec(tmp_path)
    theirs = tmp_path / "theirs"
    assert main(["run", str(tmp_path / "tiny.toml"), "--out", str(theirs), "-q"]) == 0
    before = (theirs / "episodes.csv").read_bytes()
    assert main(["eval", str(spec), "--out", str(theirs)]) == 2
    err = capsys.readouterr().err
    assert "holds run.json, episodes.csv but no study.sqlite" in err and "Traceback" not in err
    assert (theirs / "episodes.csv").read_bytes() == before and not (theirs / DB_NAME).exists()
    # a user's own table, too; but what a study left beside a store moved away is its own
    own = tmp_path / "own"
    own.mkdir()
    (own / "episodes.csv").write_text("a,b\n1,2\n")
    assert main(["eval", str(spec), "--out", str(own)]) == 2
    done = tmp_path / "done"
    run_study(spec, done, progress=False)
    (done / DB_NAME).rename(tmp_path / "old.sqlite")
    assert run_study(spec, done, progress=False).done == 3


def test_a_store_with_damaged_json_is_refused_in_one_line(tmp_path, capsys):
    """A store that passes SQLite's quick_check but holds a damaged JSON column gave a
    JSONDecodeError traceback from ``hri report`` and ``hri eval``."""
    spec = _spec(tmp_path)
    out = tmp_path / "out"
    run_study(spec, out, progress=False)
    conn = sqlite3.connect(out / DB_NAME)
    conn.execute("UPDATE runs SET summary_json = '{bad' WHERE rowid = 1")
    conn.commit()
    conn.close()
    for args in (["report", str(out)], ["eval", str(spec), "--out", str(out)]):
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "runs.summary_json of run" in err and "not a usable study store" in err
        assert "Traceback" not in err


def test_a_busy_or_read_only_store_is_not_called_unusable(tmp_path, monkeypatch, capsys):
    # both said "it is not a usable study store: move it away ... to start the study over",
    # which throws a healthy study away
    import os
    import sqlite3

    from hri.eval.store import Store

    out = tmp_path / "study"
    spec = _spec(tmp_path)
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    capsys.readouterr()
    monkeypatch.setattr(Store, "busy_timeout", 0.2)
    holder = sqlite3.connect(out / "study.sqlite", isolation_level=None)
    holder.execute("PRAGMA locking_mode=EXCLUSIVE")  # in WAL mode: readers are shut out too
    holder.execute("BEGIN EXCLUSIVE")
    holder.execute("CREATE TABLE IF NOT EXISTS held (x)")
    try:
        assert main(["report", str(out)]) == 2
        err = capsys.readouterr().err
        assert "is locked by another process" in err and "start the study over" not in err
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    if os.geteuid() != 0:  # root writes anywhere: no read-only directory to test with
        out.chmod(0o500)
        try:
            assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 2
            assert "start the study over" not in capsys.readouterr().err
        finally:
            out.chmod(0o700)
    assert main(["report", str(out)]) == 0  # the study is intact


def test_what_failed_runs_died_of_is_printed(tmp_path, capsys):
    # only "failed runs keep their traceback in study.sqlite" was said: the reason (a target
    # that is not one of the scene's objects) was in the store's runs.error alone
    spec = _spec(tmp_path, 2, '[grid]\n"scene.options.target" = ["blue cup", "purple unicorn"]\n')
    assert main(["eval", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]) == 1
    out = capsys.readouterr().out
    assert "2 run(s) failed with" in out and "purple unicorn" in out


def test_an_emptied_plan_is_written_again_and_finished_runs_are_kept(tmp_path, capsys):
    # with the plan table emptied, every hri eval ran every run again, exported nothing
    # ("0/3 runs done") and exited 1, forever; --check said nothing was wrong
    spec = _spec(tmp_path)
    out = tmp_path / "out"
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    rows = _rows(out)
    conn = sqlite3.connect(out / DB_NAME)
    conn.execute("DELETE FROM plan")
    conn.commit()
    conn.close()
    capsys.readouterr()
    assert main(["eval", str(spec), "--out", str(out), "--workers", "1", "--yes"]) == 0
    assert "3/3 runs done (3 reused, 0 run now)" in capsys.readouterr().out
    assert _rows(out) == rows
