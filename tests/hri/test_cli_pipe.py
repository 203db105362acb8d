"""A reader that closes the pipe early (``hri list -v | head -2``) ends the command
quietly: no traceback, status 141 (128 + SIGPIPE), results still written."""

from __future__ import annotations

import os
import subprocess
import sys

from hri.cli import EXIT_BROKEN_PIPE

SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
options = { layout = "open" }
[learner]
id = "random"
[budget]
practice_episodes = 2
max_steps = 5
[seeds]
n = 1
"""


def hri_into_closed_pipe(*args: str, cwd=None) -> subprocess.CompletedProcess:
    """Run ``hri ARGS`` with stdout a real pipe whose reading end is already closed,
    so the first write to stdout fails (as after ``| head`` has exited), every time."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    env = {k: v for k, v in os.environ.items() if k != "HRI_ALLOW_IMPORT"}
    try:
        return subprocess.run(
            [sys.executable, "-m", "hri.cli", *args],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
            env=env,
            timeout=60,
        )
    finally:
        os.close(write_end)


def test_list_into_a_closed_pipe():
    r = hri_into_closed_pipe("list", "-v")
    assert "Traceback" not in r.stderr and "BrokenPipeError" not in r.stderr, r.stderr
    assert r.stderr == ""
    assert r.returncode == EXIT_BROKEN_PIPE == 141


def test_run_into_a_closed_pipe_keeps_its_results(tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text(SCENARIO)
    out = tmp_path / "out"
    r = hri_into_closed_pipe("run", str(sc), "--out", str(out), "-q")
    assert "Traceback" not in r.stderr and "BrokenPipeError" not in r.stderr, r.stderr
    assert r.returncode == EXIT_BROKEN_PIPE
    for name in ["episodes.csv", "summary.json", "learning_curve.png", "learning_curve.svg"]:
        assert (out / name).exists(), name


def test_head_reads_what_it_asked_for():
    # the real thing, through a shell: head's lines arrive and nothing else is said
    r = subprocess.run(
        f"{sys.executable} -m hri.cli list -v | head -2",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.stdout.splitlines()[0] == "scenes:" and len(r.stdout.splitlines()) == 2
    assert r.stderr == "", r.stderr
