"""Exits (issue 14): SIGTERM and SIGINT stop ``hri eval``'s pool and ``hri run`` with the
lock released and no process left behind (checked in the process table); a Ray address
that does not answer fails within its timeout."""

from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hri.cli import main

LONG = """
name = "long"
[scene]
id = "grid/fetch-v0"
[learner]
id = "random"
[budget]
practice_episodes = 100000
max_steps = 200
[seeds]
n = 1
"""


def _stat(pid: int) -> tuple[int, str] | None:
    """(parent pid, state) of a live process, None if it is gone (a zombie counts as gone)."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    fields = text.rsplit(")", 1)[1].split()
    state, ppid = fields[0], int(fields[1])
    return None if state in ("Z", "X") else (ppid, state)


def descendants(root: int) -> set[int]:
    """Every live process below ``root`` in the process table."""
    parent: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            st = _stat(int(entry.name))
            if st is not None:
                parent[int(entry.name)] = st[0]
    found: set[int] = set()
    frontier = {root}
    while frontier:
        frontier = {pid for pid, pp in parent.items() if pp in frontier} - found
        found |= frontier
    return found


def lock_is_free(path: Path) -> bool:
    with path.open("a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        fcntl.flock(fh, fcntl.LOCK_UN)
        return True


def start(args: list[str], tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    log = tmp_path / "stderr.txt"
    with log.open("wb") as fh:  # the child keeps its own descriptor
        proc = subprocess.Popen(
            [sys.executable, "-m", "hri.cli", *args],
            stdout=subprocess.DEVNULL,
            stderr=fh,
            start_new_session=True,  # its own process group, as a shell job would be
        )
    return proc, log


def wait_for(predicate, proc: subprocess.Popen, log: Path, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return
        assert proc.poll() is None, log.read_text()
        time.sleep(0.1)
    raise AssertionError(f"timed out; stderr: {log.read_text()[-2000:]}")


def all_gone(pids: set[int], seconds: float = 15) -> set[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        alive = {p for p in pids if _stat(p) is not None}
        if not alive:
            return set()
        time.sleep(0.1)
    return alive


@pytest.mark.parametrize(
    "sig, to_group, code",
    [(signal.SIGTERM, False, 143), (signal.SIGINT, True, 130)],
    ids=["SIGTERM to hri", "SIGINT to the group (Ctrl-C)"],
)
def test_a_signal_stops_the_pool_releases_the_lock_and_leaves_no_orphan(
    sig, to_group, code, tmp_path
):
    (tmp_path / "long.toml").write_text(LONG)
    spec = tmp_path / "study.toml"
    spec.write_text(
        'name = "s"\nscenarios = ["long.toml"]\nseeds = { n = 2 }\n'
        '[grid]\n"scene.options.layout" = ["open", "two_rooms"]\n'
    )
    out = tmp_path / "out"
    proc, log = start(["eval", str(spec), "--out", str(out), "--workers", "2"], tmp_path)
    try:
        # the parent, two pool workers and multiprocessing's resource tracker
        wait_for(lambda: len(descendants(proc.pid)) >= 3, proc, log)
        time.sleep(1.0)  # the workers are inside their runs
        below = descendants(proc.pid)
        print(f"signal {sig.name} with {len(below)} processes below hri: {sorted(below)}")
        if to_group:
            os.killpg(proc.pid, sig)
        else:
            os.kill(proc.pid, sig)
        rc = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    err = log.read_text()
    assert rc == code, err
    assert "Traceback" not in err and "interrupted" in err
    assert all_gone(below) == set(), "processes left running after hri exited"
    assert lock_is_free(out / "study.lock")


def test_a_sigkill_of_hri_eval_leaves_no_worker_running(tmp_path):
    # nothing can be done in the killed process itself; its forkserver and workers stayed
    # up for good (PPID 1, ~50 MB each, the cores busy): they now die with their parent
    (tmp_path / "long.toml").write_text(LONG)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "s"\nscenarios = ["long.toml"]\nseeds = { n = 2 }\n')
    proc, log = start(
        ["eval", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"], tmp_path
    )
    try:
        wait_for(lambda: len(descendants(proc.pid)) >= 3, proc, log)
        time.sleep(1.0)  # the workers are inside their runs
        below = descendants(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)  # the parent alone, as the OOM killer would
        proc.wait(timeout=30)
        left = all_gone(below)
    finally:
        for pid in descendants(proc.pid) | (below if "below" in locals() else set()):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert left == set(), f"left running: {[_cmdline(p) for p in left]}"


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def test_sigterm_stops_a_ray_study_and_shuts_ray_down(tmp_path):
    pytest.importorskip("ray")
    (tmp_path / "long.toml").write_text(LONG)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "s"\nscenarios = ["long.toml"]\nseeds = { n = 2 }\n')
    out = tmp_path / "out"
    args = ["eval", str(spec), "--out", str(out), "--workers", "2", "--backend", "ray"]
    proc, log = start(args, tmp_path)
    try:
        # a Ray worker runs one of the study's runs: ray.init has returned (it replaced
        # SIGTERM's handler; hri restored its own)
        wait_for(
            lambda: any("execute_run" in _cmdline(p) for p in descendants(proc.pid)),
            proc,
            log,
            seconds=120,
        )
        time.sleep(1.0)
        below = descendants(proc.pid)
        os.kill(proc.pid, signal.SIGTERM)
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    err = log.read_text()
    assert rc == 143, err[-2000:]
    assert "interrupted" in err and "Traceback" not in err
    left = all_gone(below, seconds=30)
    assert left == set(), [_cmdline(p)[:120] for p in left]
    assert lock_is_free(out / "study.lock")


def test_sigterm_to_hri_run_releases_its_lock_and_a_second_run_is_refused(tmp_path, capsys):
    sc = tmp_path / "long.toml"
    sc.write_text(LONG)
    out = tmp_path / "out"
    proc, log = start(["run", str(sc), "--out", str(out), "-q"], tmp_path)
    try:
        wait_for(
            lambda: (out / ".hri-run.lock").exists() and not lock_is_free(out / ".hri-run.lock"),
            proc,
            log,
        )
        # a second hri run on the same directory, while the first holds it
        assert main(["run", str(sc), "--out", str(out), "-q"]) == 2
        assert "another 'hri run' is writing" in capsys.readouterr().err
        os.kill(proc.pid, signal.SIGTERM)
        rc = proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    err = log.read_text()
    assert rc == 143 and "Traceback" not in err and "interrupted: 0 finished run(s) kept" in err
    # no run finished: the directory it made holds nothing, so it is gone with its lock
    assert not out.exists()


def test_an_address_that_does_not_answer_fails_within_the_timeout(tmp_path, capsys, monkeypatch):
    (tmp_path / "long.toml").write_text(LONG)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "s"\nscenarios = ["long.toml"]\n')
    monkeypatch.setenv("HRI_RAY_CONNECT_TIMEOUT", "1")
    t0 = time.monotonic()
    # 192.0.2.0/24 is TEST-NET-1 (RFC 5737): nothing answers there
    rc = main(
        [
            "eval",
            str(spec),
            "--out",
            str(tmp_path / "o"),
            "--backend",
            "ray",
            "--address",
            "192.0.2.1:6379",
        ]
    )
    took = time.monotonic() - t0
    err = capsys.readouterr().err
    assert rc == 2 and "no Ray cluster answers there within 1 s" in err, err
    assert took < 5
    assert not (tmp_path / "o").exists()
