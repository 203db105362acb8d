"""CI runs exactly the test command the README gives a newcomer."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def quick_start_commands() -> list[str]:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Quick start", 1)[1]
    block = re.search(r"```[a-z]*\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_is_two_self_contained_commands():
    commands = quick_start_commands()
    assert len(commands) == 2
    for cmd in commands:  # each sets up a fresh venv and installs with the torch pin itself
        assert cmd.startswith(
            "python3 -m venv .venv && .venv/bin/pip install -c constraints.txt -e "
        )
    assert commands[0].endswith("hri run scenarios/default.toml")
    assert commands[1].endswith("python -m pytest")


def test_ci_runs_the_readme_test_command_verbatim():
    ci_lines = [ln.strip() for ln in (ROOT / ".ci" / "run").read_text().splitlines()]
    assert quick_start_commands()[1] in ci_lines
    assert "set -euo pipefail" in ci_lines  # a failing test fails CI


def test_ci_fails_when_the_setup_fails_before_any_test_runs(tmp_path):
    """A failing venv or pip step (not the chain's last command) must fail CI too."""
    import os
    import shutil
    import subprocess

    (tmp_path / ".ci").mkdir()
    shutil.copy(ROOT / ".ci" / "run", tmp_path / ".ci" / "run")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name, body in {"python3": "exit 3", "chromium": "exit 0", "chromedriver": "exit 0"}.items():
        tool = bin_dir / name
        tool.write_text(f"#!/bin/sh\n{body}\n")
        tool.chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(
        ["bash", str(tmp_path / ".ci" / "run")], env=env, capture_output=True, text=True
    )
    assert done.returncode == 3, done.stderr  # python3 -m venv failed: CI stops with its status
    assert "ruff" not in done.stderr  # the lint step never ran
