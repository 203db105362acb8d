"""Batch evaluation: process pool and Ray give the same episodes, resume after SIGKILL,
failed runs are recorded, changed specs are refused, CSV export."""

from __future__ import annotations

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hri.errors import ScenarioError
from hri.eval import cli_eval, run_study
from hri.eval.store import DB_NAME
from hri.runner import COLUMNS

HERE = Path(__file__).resolve().parent

SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
[learner]
id = "random"
[budget]
practice_episodes = 6
max_steps = 12
"""


def make_study(tmp_path: Path, n_seeds: int = 3, extra: str = "") -> Path:
    (tmp_path / "tiny.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text(
        f"""
name = "t"
scenarios = ["tiny.toml"]
seeds = {{ n = {n_seeds} }}
[grid]
"scene.options.layout" = ["open", "two_rooms"]
{extra}
"""
    )
    return spec


def episodes(out: Path) -> list[tuple]:
    """Every stored episode, sorted, pid-free: what must not depend on how runs were scheduled."""
    conn = sqlite3.connect(out / DB_NAME)
    cols = [r[1] for r in conn.execute("PRAGMA table_info(episodes)")]
    rows = conn.execute(f"SELECT {', '.join(map(repr, cols))} FROM episodes").fetchall()
    conn.close()
    return sorted(rows)


def run_counts(out: Path) -> dict[str, int]:
    conn = sqlite3.connect(out / DB_NAME)
    counts = dict(conn.execute("SELECT status, COUNT(*) FROM runs GROUP BY status").fetchall())
    conn.close()
    return counts


def test_one_and_two_workers_give_identical_episodes(tmp_path):
    spec = make_study(tmp_path)
    one = run_study(spec, tmp_path / "one", workers=1, progress=False)
    two = run_study(spec, tmp_path / "two", workers=2, progress=False)
    assert one.done == two.done == 6 and one.failed == two.failed == 0
    rows = episodes(tmp_path / "one")
    assert len(rows) == 6 * 6
    assert rows == episodes(tmp_path / "two")
    conn = sqlite3.connect(tmp_path / "two" / DB_NAME)
    pids = {p for (p,) in conn.execute("SELECT pid FROM runs")}
    conn.close()
    assert os.getpid() not in pids  # the pool really ran them elsewhere


def test_csv_has_the_columns_of_hri_run(tmp_path):
    spec = make_study(tmp_path, n_seeds=1)
    result = run_study(spec, tmp_path / "out", progress=False)
    with result.csv_path.open() as fh:
        reader = csv.reader(fh)
        header = next(reader)
        body = list(reader)
    # hri run's columns, with the design (condition, cell, grid keys) after run_id
    design = header[1 : header.index("scenario")]
    assert design[:2] == ["condition", "cell"]
    assert [c for c in header if c not in design] == list(COLUMNS)
    assert len(body) == 2 * 6
    assert {r[header.index("scenario")] for r in body} == {"tiny"}


def test_resume_keeps_finished_runs_and_refuses_a_changed_spec(tmp_path, capsys):
    spec = make_study(tmp_path)
    out = tmp_path / "out"
    first = run_study(spec, out, progress=False)
    before = episodes(out)
    again = run_study(spec, out, progress=False)
    assert (again.reused, again.ran) == (6, 0)
    assert episodes(out) == before
    # report settings change no run: accepted, and the report uses the new ones
    spec.write_text(spec.read_text() + "[report]\nfinal_window = 3\n")
    assert run_study(spec, out, progress=False).reused == 6
    from hri.eval.data import load_results

    assert load_results(out).report.final_window == 3
    changed = make_study(tmp_path, n_seeds=4)
    with pytest.raises(ScenarioError, match=r"different spec.*2 runs new.*--force"):
        run_study(changed, out, progress=False)
    assert cli_eval(changed, out) == 2  # the CLI says so and exits 2
    assert "different spec" in capsys.readouterr().err
    forced = run_study(changed, out, force=True, progress=False)
    assert (forced.reused, forced.ran, forced.done) == (6, 2, 8)
    assert set(before) <= set(episodes(out))
    assert first.exit_code == forced.exit_code == 0


def test_a_failing_run_is_recorded_and_the_study_goes_on(tmp_path):
    spec = make_study(tmp_path)
    out = tmp_path / "out"
    result = run_study(spec, out, workers=2, progress=False, run_fn="_fake_runs:run_or_fail")
    assert (result.done, result.failed, result.exit_code) == (4, 2, 1)
    conn = sqlite3.connect(out / DB_NAME)
    failed = conn.execute(
        "SELECT seed, error, n_episodes FROM runs WHERE status = 'failed'"
    ).fetchall()
    n_eps = conn.execute(
        "SELECT COUNT(*) FROM episodes JOIN runs USING (run_id) WHERE status = 'failed'"
    ).fetchone()[0]
    conn.close()
    assert [s for s, _, _ in failed] == [1, 1]
    assert all("RuntimeError: injected failure of seed 1" in err for _, err, _ in failed)
    assert all("Traceback" in err for _, err, _ in failed)
    assert n_eps == 0
    # on the next start the failed runs are retried (here with a run function that works)
    retry = run_study(spec, out, progress=False)
    assert (retry.reused, retry.ran, retry.failed, retry.done) == (4, 2, 0, 6)


KILL_SCRIPT = """
import sys
from hri.eval import run_study
run_study(sys.argv[1], sys.argv[2], workers=2, progress=False, run_fn="_fake_runs:slow_run")
"""


def test_sigkill_loses_no_finished_run_and_doubles_none(tmp_path):
    spec = make_study(tmp_path, n_seeds=8)  # 16 runs of ~0.2 s on 2 workers
    out = tmp_path / "killed"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]),
    }
    log = (tmp_path / "stderr.txt").open("wb")
    proc = subprocess.Popen(
        [sys.executable, "-c", KILL_SCRIPT, str(spec), str(out)],
        env=env,
        start_new_session=True,  # its own process group: the kill takes the pool workers too
        stderr=log,
    )
    try:
        deadline = time.monotonic() + 60
        done = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / DB_NAME).exists():
                try:
                    done = run_counts(out).get("done", 0)
                except sqlite3.OperationalError:  # schema being created
                    done = 0
                if done >= 4:
                    break
            time.sleep(0.05)
        assert proc.poll() is None, (tmp_path / "stderr.txt").read_text()
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        log.close()
    survived = run_counts(out).get("done", 0)
    print(f"killed after {done} runs seen done; {survived} recorded")
    assert 4 <= survived < 16
    resumed = run_study(spec, out, workers=1, progress=False)
    assert resumed.reused == survived and resumed.ran == 16 - survived
    fresh = run_study(spec, tmp_path / "fresh", workers=1, progress=False)
    assert fresh.done == resumed.done == 16
    assert episodes(out) == episodes(tmp_path / "fresh")
    conn = sqlite3.connect(out / DB_NAME)
    per_run = conn.execute("SELECT COUNT(*) FROM episodes GROUP BY run_id").fetchall()
    conn.close()
    assert len(per_run) == 16 and {n for (n,) in per_run} == {6}


def import_ray():
    """Ray, or a skip only when it is not installed and HRI_SKIP_RAY=1 says that is expected."""
    try:
        import ray
    except ImportError:
        if os.environ.get("HRI_SKIP_RAY"):
            pytest.skip("ray is not installed (HRI_SKIP_RAY is set)")
        raise
    return ray


def test_ray_backend_gives_the_same_episodes_as_the_pool(tmp_path):
    ray = import_ray()
    spec = make_study(tmp_path, n_seeds=2)
    local = run_study(spec, tmp_path / "local", workers=1, progress=False)
    # One local instance for both studies (its startup is the slow part), started the
    # way run_study starts its own, so that its workers find the test's run functions.
    from hri.eval.backends import _init_local_ray

    _init_local_ray(ray, 2)
    try:
        on_ray = run_study(spec, tmp_path / "ray", workers=2, backend="ray", progress=False)
        failing = run_study(
            spec,
            tmp_path / "ray_fail",
            workers=2,
            backend="ray",
            progress=False,
            run_fn="_fake_runs:run_or_fail",
        )
        assert ray.is_initialized()  # run_study leaves an instance it did not start running
    finally:
        ray.shutdown()
    assert local.done == on_ray.done == 4
    assert episodes(tmp_path / "ray") == episodes(tmp_path / "local")
    assert (failing.done, failing.failed) == (2, 2)


def test_bad_backend_options_are_user_errors(tmp_path):
    spec = make_study(tmp_path, n_seeds=1)
    from hri.errors import OptionError

    with pytest.raises(OptionError, match="backend 'slurm'"):
        run_study(spec, tmp_path / "a", backend="slurm", progress=False)
    with pytest.raises(OptionError, match="workers must be a positive integer"):
        run_study(spec, tmp_path / "b", workers=0, progress=False)
    with pytest.raises(OptionError, match="only used with backend 'ray'"):
        run_study(spec, tmp_path / "c", address="localhost:6379", progress=False)


def test_progress_bar_and_summary_table(tmp_path, capsys):
    spec = make_study(tmp_path, n_seeds=2)
    run_study(spec, tmp_path / "out", progress=True)
    captured = capsys.readouterr()
    assert "4/4" in captured.err and "failed=0" in captured.err
    assert "layout=open" in captured.out and "success (last 20)" in captured.out
    assert "4/4 runs done (0 reused, 4 run now), 0 failed" in captured.out


def test_two_studies_cannot_run_on_one_directory(tmp_path):
    from hri.eval.store import Store

    spec = make_study(tmp_path, n_seeds=1)
    out = tmp_path / "out"
    with Store(out).lock():
        with pytest.raises(ScenarioError, match="another 'hri eval' is running"):
            run_study(spec, out, progress=False)
    assert run_study(spec, out, progress=False).done == 2  # released afterwards


def test_log_warnings_of_runs_are_stored_not_printed(tmp_path, capfd):
    spec = make_study(tmp_path, n_seeds=1)
    out = tmp_path / "out"
    run_study(spec, out, workers=2, progress=False, run_fn="_fake_runs:noisy_run")
    err = capfd.readouterr().err
    assert "degenerate solution" not in err  # workers' stderr is the terminal's
    conn = sqlite3.connect(out / DB_NAME)
    logs = sorted(log for (log,) in conn.execute("SELECT log FROM runs"))
    conn.close()
    assert logs == ["WARNING fake.library: degenerate solution for seed 0"] * 2


def test_a_wrong_run_function_fails_before_any_run(tmp_path):
    spec = make_study(tmp_path, n_seeds=1)
    with pytest.raises(ScenarioError, match="has no attribute 'nope'"):
        run_study(spec, tmp_path / "out", progress=False, run_fn="_fake_runs:nope")
    assert not (tmp_path / "out").exists()


def test_a_crashing_worker_fails_its_runs_and_the_pool_is_replaced(tmp_path):
    spec = make_study(tmp_path, n_seeds=4)  # 8 runs, seed 1 (2 runs) kills its worker
    out = tmp_path / "out"
    result = run_study(spec, out, workers=2, progress=False, run_fn="_fake_runs:run_or_crash")
    assert result.done + result.failed == 8
    conn = sqlite3.connect(out / DB_NAME)
    failed = conn.execute("SELECT seed, error FROM runs WHERE status = 'failed'").fetchall()
    conn.close()
    assert {1} <= {s for s, _ in failed} and 2 <= len(failed) <= 4  # + at most 1 bystander each
    assert all("a worker process died" in err for _, err in failed)
    retry = run_study(spec, out, workers=2, progress=False)
    assert (retry.done, retry.failed) == (8, 0)


def test_relabelling_a_condition_needs_no_force(tmp_path):
    conditions = '[[conditions]]\nname = "a"\nlabel = "first"\n[[conditions]]\nname = "b"\n'
    spec = make_study(tmp_path, n_seeds=1, extra=conditions)
    out = tmp_path / "out"
    run_study(spec, out, progress=False)
    spec.write_text(spec.read_text().replace('"first"', '"renamed"'))
    again = run_study(spec, out, progress=False)
    assert (again.reused, again.ran) == (4, 0)
    assert [c.label for c in again.cells][:2] == [
        "renamed | layout=open",
        "renamed | layout=two_rooms",
    ]


def test_cli_eval_runs_reports_and_has_a_default_directory(tmp_path, monkeypatch, capsys):
    spec = make_study(tmp_path, n_seeds=1)
    spec.write_text(spec.read_text().replace('name = "t"', 'name = "t"\noutput = "studies/t"'))
    monkeypatch.chdir(tmp_path)
    assert cli_eval(spec, None) == 0
    assert (tmp_path / "studies" / "t" / "report.html").exists()
    assert "report: studies/t/report.html" in capsys.readouterr().out
