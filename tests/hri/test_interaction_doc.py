"""docs/interaction.md stays true: its worked episode runs and gives the effort it states."""

from __future__ import annotations

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "interaction.md"


def test_the_worked_episode_runs_and_gives_the_stated_effort():
    text = DOC.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    episode = next(b for b in blocks if "make_learner" in b)
    scope: dict = {}
    exec(compile(episode.replace("print(", "(lambda *a: None)("), str(DOC), "exec"), scope)
    info = scope["session"].infos["robot"]
    effort = info["effort"]
    assert info["success"]
    assert (effort["demos"], effort["pointing"], effort["gaze"]) == (0, 2, 2)
    assert (effort["feedback_pos"], effort["feedback_neg"]) == (2, 1)
    assert (effort["robot_looks"], effort["robot_asks"]) == (4, 3)
    assert "4 looks and 3 requests" in text


def test_the_signals_example_runs():
    text = DOC.read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "robot_signals" in b)
    scope: dict = {}
    exec(compile(block, str(DOC), "exec"), scope)
    obs = scope["obs"]
    assert (obs["tutor_0"]["robot_look"], obs["tutor_0"]["robot_ask"]) == (3, 2)
