"""The hri command: help everywhere, clear one-line errors, nothing run on bad input."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hri.cli import main

COMMANDS = ["list", "run", "render", "segment", "eval", "report"]


def hri(*args, cwd=None):
    env = {k: v for k, v in os.environ.items() if k != "HRI_ALLOW_IMPORT"}  # the default
    return subprocess.run(
        [sys.executable, "-m", "hri.cli", *args], capture_output=True, text=True, cwd=cwd, env=env
    )


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_on_every_command(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"] if command else ["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: hri" in out
    if command == "run":
        assert "examples:" in out and "--seeds" in out


def test_list_scenes(capsys):
    assert main(["list", "scenes"]) == 0
    out = capsys.readouterr().out
    assert "grid/fetch-v0" in out and "Fetch an object" in out


SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
options = {{ layout = "open" }}
[learner]
id = "random"
[budget]
practice_episodes = 4
max_steps = 20
[seeds]
n = 2
{extra}
"""


def read_rows(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def write(tmp_path: Path, text: str, name="s.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def test_run_writes_episodes_and_summary(tmp_path):
    sc = write(tmp_path, SCENARIO.format(extra=""))
    out = tmp_path / "out"
    r = hri("run", str(sc), "--out", str(out), "-q")
    assert r.returncode == 0, r.stderr
    rows = read_rows(out / "episodes.csv")
    assert len(rows) == 8
    for col in [
        "run_id",
        "scenario",
        "scene",
        "tutor",
        "learner",
        "seed",
        "episode",
        "return",
        "success",
        "steps",
        "demos",
        "pointing",
        "gaze",
        "feedback_pos",
        "feedback_neg",
    ]:
        assert col in rows[0]
    assert {r["run_id"] for r in rows} == {"tiny-s0", "tiny-s1"}
    assert all(
        int(r["steps"]) == 20 for r in rows
    )  # a random robot never finishes in 20 steps here
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 2 and summary["episodes"] == 8
    assert (out / "learning_curve.png").stat().st_size > 1000
    assert "final success" in r.stdout


def test_seeds_flag_overrides_the_file(tmp_path):
    sc = write(tmp_path, SCENARIO.format(extra=""))
    r = hri("run", str(sc), "--out", str(tmp_path / "o"), "--seeds", "1", "-q")
    assert r.returncode == 0, r.stderr
    assert len(read_rows(tmp_path / "o" / "episodes.csv")) == 4


BAD = {
    "typo in a key": (
        '[scene]\nid = "grid/fetch-v0"\n[budgett]\n',
        r"s.toml: budgett: unknown key; allowed: name, description, scene",
    ),
    "typo in a nested key": (
        '[scene]\nid = "grid/fetch-v0"\n[budget]\nmax_stepz = 3\n',
        r"s.toml: budget.max_stepz: unknown key; allowed: demo_episodes, practice_episodes, "
        r"max_steps, stop_at_criterion$",
    ),
    "typo in a key with an alias": (
        '[scene]\nid = "grid/fetch-v0"\n[seeds]\nlst = [1]\n',
        r"s.toml: seeds.lst: unknown key; allowed: n, start, list$",
    ),
    "typo in a tutor's key": (
        '[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "oracle"\nparms = {}\n',
        r"s.toml: tutors.0.parms: unknown key; allowed: id, params, when, ",
    ),
    "typo in an option": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { layuot = "open" }\n',
        r"s.toml: scene.options.layuot: unknown option; allowed: .*layout",
    ),
    "wrong type": (
        '[scene]\nid = "grid/fetch-v0"\n[budget]\npractice_episodes = "ten"\n',
        r"s.toml: budget.practice_episodes: expected a number, not a string \(got 'ten'\)",
    ),
    # lax parsing took these as 1, C = 1.0 and 0.8, and kept what was written
    "a flag for a number": (
        '[scene]\nid = "grid/fetch-v0"\n[budget]\nmax_steps = true\n',
        r"s.toml: budget.max_steps: expected a number, not true or false \(got True\)",
    ),
    "a number as a string": (
        '[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
        'params = { consistency = "0.8" }\n',
        r"s.toml: tutors.0.params.consistency: expected a number, not a string",
    ),
    "a string for a flag": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { random_start = "off" }\n',
        r"s.toml: scene.options.random_start: expected true or false, not a string",
    ),
    "a tutor window that never opens": (
        '[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
        "from_episode = 5\nuntil_episode = 2\n",
        r"s.toml: tutors.0: until_episode 2 is not after from_episode 5",
    ),
    "a study spec": (
        'name = "st"\nscenarios = ["../default.toml"]\n',
        r"s.toml: a study spec \(it lists 'scenarios'\), not a scenario: run it with hri eval",
    ),
    "a float for a count": (
        '[scene]\nid = "grid/fetch-v0"\n[seeds]\nn = 2.0\n',
        r"s.toml: seeds.n: expected a whole number",
    ),
    "out of range": (
        '[scene]\nid = "grid/fetch-v0"\n[budget]\nmax_steps = 0\n',
        r"s.toml: budget.max_steps: Input should be greater than or equal to 1",
    ),
    "unknown scene": (
        '[scene]\nid = "grid/fly-v0"\n',
        r"s.toml: scene.id: unknown scene 'grid/fly-v0'( \(did you mean .*\?\))?; known "
        r"scenes: .*grid/fetch-v0",
    ),
    "unknown tutor": (
        '[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "nobody"\n',
        r"s.toml: tutors.0.id: unknown tutor 'nobody'",
    ),
    "unknown learner": (
        '[scene]\nid = "grid/fetch-v0"\n[learner]\nid = "genius"\n',
        r"s.toml: learner.id: unknown learner 'genius'",
    ),
    "missing section": ('name = "x"\n', r"s.toml: scene: missing \(it is required\)$"),
    "invalid TOML": ('[scene\nid = "grid/fetch-v0"\n', r"s.toml: invalid TOML: "),
    "n_tutors given": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { n_tutors = 2 }\n',
        r"scene.options.n_tutors: set by the \[\[tutors\]\] list",
    ),
    "a module path without --allow-import": (
        '[scene]\nid = "grid/fetch-v0"\n[learner]\nid = "nowhere_xyz:Learner"\n',
        r"learner.id: learner 'nowhere_xyz:Learner' names a Python module, which is imported "
        r"only with --allow-import",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenarios_give_one_clear_line_and_exit_2(case, tmp_path):
    text, pattern = BAD[case]
    sc = write(tmp_path, text)
    out = tmp_path / "never"
    r = hri("run", str(sc), "--out", str(out))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    import re

    assert re.search(pattern, lines[0]), lines[0]
    assert not out.exists()  # nothing ran


def test_missing_file_and_binary_file(tmp_path):
    r = hri("run", str(tmp_path / "nope.toml"))
    assert (
        r.returncode == 2 and "nope.toml: no such file" in r.stderr and "Traceback" not in r.stderr
    )
    b = tmp_path / "b.toml"
    b.write_bytes(b"\xff\xfe\x00garbage")
    r = hri("run", str(b))
    assert r.returncode == 2 and "b.toml: not a UTF-8 text file" in r.stderr


def test_render_writes_a_gif(tmp_path):
    sc = write(tmp_path, SCENARIO.format(extra=""))
    gif = tmp_path / "ep.gif"
    r = hri("render", str(sc), "--out", str(gif))
    assert r.returncode == 0, r.stderr
    from PIL import Image

    with Image.open(gif) as im:
        # the reset frame and 20 steps; Pillow merges identical consecutive frames
        # (a random robot bumps into walls), adding up their durations
        total = 0
        for k in range(im.n_frames):
            im.seek(k)
            total += im.info["duration"]
        # GIF stores centiseconds: each frame's duration rounds by up to 10 ms
        assert im.n_frames >= 2 and abs(total - 21 * 1000 / 6) <= 10 * im.n_frames
    r = hri("render", str(sc), "--out", str(tmp_path / "ep.png"))
    assert r.returncode == 2 and "expected a .gif or .mp4 file" in r.stderr


def test_segment_writes_json_and_rejects_bad_files(tmp_path):
    import json as _json

    from agents.imitation.demos import record_grid_demos, save_demos

    demos = record_grid_demos("grid/sort-v0", 5, seed=0, noise=0.1)
    path = save_demos(tmp_path / "d.npz", demos.features, demos.phases, demos.meta)
    out = tmp_path / "seg.json"
    r = hri("segment", str(path), "--out", str(out))
    assert r.returncode == 0, r.stderr
    seg = _json.loads(out.read_text())
    assert seg["n_states"] == 6  # 3 objects: reach and carry each
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not an archive")
    r = hri("segment", str(bad), "--out", str(tmp_path / "x.json"))
    assert r.returncode == 2 and "bad.npz" in r.stderr and "Traceback" not in r.stderr


def test_segment_time_base_flag_is_the_segmenters_time_base(tmp_path, capsys):
    # the docs told 100-200 Hz users to try time_base=True, which the CLI could not pass
    import logging

    from agents.imitation.demos import save_demos
    from agents.imitation.segmentation import HMMSegmenter
    from agents.imitation.synthetic import make_set

    logging.getLogger("hmmlearn").setLevel(logging.ERROR)
    st = make_set("via_points", 4, 0)
    path = save_demos(tmp_path / "d.npz", st.demos, meta={"position_dims": st.position_dims})
    out = {}
    for flag in ([], ["--time-base"]):
        dest = tmp_path / f"seg{len(flag)}.json"
        assert main(["segment", str(path), "--out", str(dest), *flag]) == 0
        out[bool(flag)] = json.loads(dest.read_text())
    for time_base in (False, True):
        seg = HMMSegmenter(random_state=0, position_dims=st.position_dims, time_base=time_base)
        seg.fit(st.demos)
        labels = [d["labels"] for d in out[time_base]["demos"]]
        assert labels == [seg.predict(x).tolist() for x in st.demos]
        assert out[time_base]["count_from"] == "events"
    assert out[False]["demos"] != out[True]["demos"]  # the flag changed the segmentation


def test_every_option_of_every_command_says_what_it_is():
    # hri list's positional, hri report's directory, segment --seed and export-minari --kind
    # had no help text
    import argparse

    from hri.cli import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [
        f"hri {name} {action.dest}"
        for name, sub in subs.choices.items()
        for action in sub._actions
        if not isinstance(action, argparse._HelpAction) and not (action.help or "").strip()
    ]
    assert not missing, missing


def test_segment_never_writes_over_its_input_or_a_file_it_did_not_write(tmp_path, capsys):
    # --out DEMOS replaced the recordings with their segments (exit status 0)
    from agents.imitation.demos import record_grid_demos, save_demos

    (tmp_path / "rec").mkdir()
    demos = save_demos(tmp_path / "rec" / "demos.npz", record_grid_demos("grid/fetch-v0", 2, 0))
    before = demos.read_bytes()
    scenario = tmp_path / "scenario.toml"
    scenario.write_text('name = "mine"\n')
    cases = [
        (demos, demos, "is the input"),
        (demos.parent, demos.parent / "more.csv", "lies in the input directory"),
        (demos, scenario, "exists and was not written by a segmenter"),
    ]
    for given, out, message in cases:
        assert main(["segment", str(given), "--out", str(out)]) == 2
        assert message in capsys.readouterr().err
    assert demos.read_bytes() == before and scenario.read_text() == 'name = "mine"\n'
    out = tmp_path / "segments.json"
    assert main(["segment", str(demos), "--out", str(out)]) == 0
    assert main(["segment", str(demos), "--out", str(out)]) == 0  # its own JSON: replaced
