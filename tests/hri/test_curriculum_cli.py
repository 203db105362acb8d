"""hri run on a curriculum: every stage by one learner, per-stage results, resume without rerunning."""

from __future__ import annotations

import csv
import json
import time

from hri.cli import main

CURRICULUM = """
name = "cur"
[scene]
id = "grid/fetch-v0"
options = { layout = "open", target = "blue cup", object_layout = "random" }
[[tutors]]
id = "demonstrator"
when = "demo"
[learner]
id = "combined"
[budget]
demo_episodes = 2
practice_episodes = 4
max_steps = 60
[seeds]
n = 2
[[curriculum]]
name = "fetch"
[[curriculum]]
name = "put"
scene = { id = "grid/put-v0" }
budget = { demo_episodes = 1, practice_episodes = 3 }
"""


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_hri_run_writes_each_stage_and_resumes(tmp_path, capsys):
    spec = tmp_path / "cur.toml"
    spec.write_text(CURRICULUM)
    out = tmp_path / "out"
    t0 = time.perf_counter()
    assert main(["run", str(spec), "--out", str(out), "--quiet"]) == 0
    wall = time.perf_counter() - t0
    # each stage's own time: both were the time since the curriculum began (a sum of ~2 walls)
    own = [
        json.loads((out / st / "summary.json").read_text())["seconds"] for st in ("fetch", "put")
    ]
    assert all(s > 0 for s in own) and sum(own) <= wall
    fetch, put = rows(out / "fetch" / "episodes.csv"), rows(out / "put" / "episodes.csv")
    assert len(fetch) == 2 * 6 and len(put) == 2 * 4
    assert {r["seed"] for r in put} == {"0", "1"}
    assert all(r["n_skills"] == "2.0" for r in put)  # put starts with fetch's skills
    assert (out / "put" / "summary.json").is_file()
    # again: every stage of every seed is done, nothing is rerun or duplicated
    assert main(["run", str(spec), "--out", str(out), "--quiet"]) == 0
    assert rows(out / "put" / "episodes.csv") == put


def test_a_malformed_curriculum_is_one_line_and_writes_nothing(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text(CURRICULUM.replace('name = "put"', 'name = "put"\nepisodes = 3'))
    out = tmp_path / "out"
    assert main(["run", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "curriculum[1]" in err and "unknown key" in err and "Traceback" not in err
    assert not out.exists()


def test_two_stages_of_one_name_are_refused_by_name(tmp_path, capsys):
    """They shared a run directory: the run was refused as another 'hri run' writing to it."""
    spec = tmp_path / "dup.toml"
    spec.write_text(CURRICULUM.replace('name = "put"', 'name = "fetch"'))
    assert 'name = "fetch"' in CURRICULUM
    assert main(["run", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "curriculum[1].name: 'fetch' is used by an earlier stage already" in err


def test_a_seed_whose_curriculum_raises_is_one_line_and_the_others_run(
    tmp_path, capsys, monkeypatch
):
    # a plugin's exception ended the whole curriculum with a traceback
    import hri.curriculum

    real = hri.curriculum.run_curriculum

    def flaky(stages, seed):
        if seed == 0:
            raise RuntimeError("broken tutor")
        return real(stages, seed)

    monkeypatch.setattr(hri.curriculum, "run_curriculum", flaky)
    spec = tmp_path / "cur.toml"
    spec.write_text(CURRICULUM)
    out = tmp_path / "out"
    assert main(["run", str(spec), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "seed 0 failed: RuntimeError: broken tutor" in err and "Traceback" not in err
    assert "broken tutor" in (out / "errors.log").read_text()
    assert {r["seed"] for r in rows(out / "put" / "episodes.csv")} == {"1"}  # seed 1 ran
