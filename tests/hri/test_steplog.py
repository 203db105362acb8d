"""Step logs: what `hri run --log-steps` writes, read back, checked against the run itself."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

from hri.cli import main
from hri.runner import run_scenario
from hri.scenario import load_scenario
from hri.steplog import StepLogError, StepLogPlan, feedback_given, parse_episodes, read_step_log

SCENARIO = """
name = "tiny"
[scene]
id = "grid/fetch-v0"
options = { layout = "two_rooms", target = "blue cup", object_layout = "random", random_start = true, feedback_delay = 1 }
[[tutors]]
id = "human"
params = { consistency = 0.8, likelihood = 0.5, delay_min = 1, delay_max = 3 }
[learner]
id = "combined"
[budget]
demo_episodes = 2
practice_episodes = 4
max_steps = 40
[seeds]
n = 1
"""


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(SCENARIO)
    return path


@pytest.fixture
def logged(scenario_file, tmp_path):
    sc = load_scenario(scenario_file)
    result = run_scenario(sc, 3, step_log=StepLogPlan(tmp_path / "steps"))
    return result, read_step_log(tmp_path / "steps" / "tiny-s3.npz")


def test_the_log_holds_every_step_of_every_episode(logged):
    result, log = logged
    assert log.n_episodes == len(result.rows) == 6
    assert log.episodes["steps"].tolist() == [r["steps"] for r in result.rows]
    assert log.episodes["kind"].tolist() == [0, 0, 1, 1, 1, 1]
    assert np.allclose(log.episodes["return"], [r["return"] for r in result.rows])
    assert log.episodes["effort/pointing"].tolist() == [r["pointing"] for r in result.rows]
    n = int(log.episodes["steps"].sum())
    assert len(log.steps["reward"]) == n and len(log.obs["robot/position"]) == n + len(result.rows)
    assert log.meta["referents"][2] == "blue cup" and log.meta["tutors"][0]["id"] == "human"
    assert log.meta["tutors"][0]["params"]["consistency"] == 0.8


def test_feedback_as_given_reaches_the_robot_after_the_scene_delay(logged):
    _, log = logged
    for steps, obs in log.episode_slices():
        given = feedback_given(log, "tutor_0")[steps]
        perceived = log.obs["robot/feedback"][obs][1:, 0]  # obs row i+1 follows step i
        # feedback_delay = 1: given at step t, in the observation returned by step t + 1
        assert np.array_equal(perceived[1:], given[:-1])
    assert (log.steps["act/tutor_0/feedback"] != 1).sum() > 5  # some feedback was given


def test_pointing_as_perceived_is_a_ray_toward_the_referent_pointed_at(logged):
    _, log = logged
    checked = 0
    for steps, obs in log.episode_slices():
        point = log.steps["act/tutor_0/point"][steps]
        rays = log.obs["robot/point"][obs][1:, 0]  # cue_delay 0: the same step
        refs = log.obs["tutor_0/referents"][obs][1:]
        for t in np.flatnonzero(point):
            active, origin, direction = rays[t, 0], rays[t, 1:3], rays[t, 3:5]
            assert active == 1.0
            to_ref = refs[t, point[t] - 1] - origin
            cos = direction @ to_ref / np.linalg.norm(to_ref)
            assert cos > np.cos(0.6)  # noise 0.08 rad: far within 0.6 rad
            checked += 1
    assert checked > 10


def test_demonstrated_steps_execute_the_tutors_action(logged):
    _, log = logged
    demo = log.steps["act/tutor_0/demo"]
    shown = demo > 0
    assert shown.sum() > 5
    assert np.array_equal(log.steps["executed"][shown], demo[shown] - 1)


def test_chosen_episodes_only(scenario_file, tmp_path):
    sc = load_scenario(scenario_file)
    run_scenario(sc, 0, step_log=StepLogPlan(tmp_path, parse_episodes("0,3-4")))
    assert read_step_log(tmp_path / "tiny-s0.npz").episodes["episode"].tolist() == [0, 3, 4]


def test_the_log_does_not_change_the_run(scenario_file, tmp_path):
    sc = load_scenario(scenario_file)
    plain = run_scenario(sc, 5)
    logged = run_scenario(sc, 5, step_log=StepLogPlan(tmp_path))
    assert plain.rows == logged.rows


def test_hri_run_log_steps(scenario_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(scenario_file), "--out", str(out), "-q", "--log-steps", "2-3"]) == 0
    log = read_step_log(out / "steps" / "tiny-s0.npz")
    assert log.episodes["episode"].tolist() == [2, 3]
    capsys.readouterr()
    assert main(["run", str(scenario_file), "--out", str(out), "-q", "--log-steps", "0"]) == 0
    err = capsys.readouterr().err
    assert "finished run(s) are kept, not run again, so their steps are not logged" in err
    # it said "resuming" and wrote nothing; then it said --force would log them, which it did not
    assert "run into another --out" in err and "--force" not in err
    assert main(["run", str(scenario_file), "--out", str(tmp_path / "o2"), "--log-steps", "x"]) == 2
    assert "--log-steps 'x': expected 'all' or episodes" in capsys.readouterr().err
    # episodes past the budget only: the log held its meta alone, refused later as corrupt
    assert (
        main(["run", str(scenario_file), "--out", str(tmp_path / "o3"), "--log-steps", "999"]) == 2
    )
    assert "no episode of the budget's" in capsys.readouterr().err
    assert not (tmp_path / "o3").exists()
    assert main(["run", str(scenario_file), "--out", ""]) == 2
    assert "--out '': expected a directory" in capsys.readouterr().err


@pytest.mark.parametrize(
    "damage, message",
    [
        # numpy read it as a pickle and advised allow_pickle=True
        (lambda p: p.write_bytes(b"not a zip at all"), "zip. archive at all"),
        (lambda p: p.write_bytes(p.read_bytes()[:200]), "not a readable step log"),
        (lambda p: np.savez(p, x=np.zeros(3)), "not an hri step log (no 'meta' entry"),
        (
            lambda p: np.savez(
                p, meta=np.frombuffer(json.dumps({"format": "x"}).encode(), np.uint8)
            ),
            "key 'meta.format' is 'x', expected 'hri-steplog'",
        ),
        (
            lambda p: np.savez(
                p, meta=np.frombuffer(b'{"format": "hri-steplog", "version": 99}', np.uint8)
            ),
            "key 'meta.version' is 99",
        ),
        (lambda p: _drop(p, "steps/reward"), "key 'steps/reward' is missing"),
        (lambda p: _truncate(p, "obs/robot/position"), "key 'obs/robot/position' has"),
    ],
)
def test_corrupt_or_foreign_logs_get_one_line_naming_the_file_and_key(
    logged, tmp_path, capsys, damage, message
):
    _, log = logged
    path = tmp_path / "bad.npz"
    log.save(path)
    damage(path)
    with pytest.raises(StepLogError, match=message.replace("(", r"\(").replace("'", "'")) as exc:
        read_step_log(path)
    assert str(path) in str(exc.value) and "\n" not in str(exc.value)
    assert main(["export-minari", str(path), "--id", "hri/y-v0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "Traceback" not in err and str(path) in err


def test_a_pickled_object_array_is_refused(logged, tmp_path):
    _, log = logged
    path = tmp_path / "pickled.npz"
    log.save(path)
    arrays = dict(np.load(path))
    arrays["steps/reward"] = np.array([object()] * 3, dtype=object)
    np.savez(path, **arrays)
    with pytest.raises(StepLogError, match="not a readable step log"):
        read_step_log(path)


def _drop(path, key):
    arrays = dict(np.load(path))
    del arrays[key]
    np.savez(path, **arrays)


def _truncate(path, key):
    arrays = dict(np.load(path))
    arrays[key] = arrays[key][:-2]
    np.savez(path, **arrays)


def test_missing_file(tmp_path):
    with pytest.raises(StepLogError, match="no such step log"):
        read_step_log(tmp_path / "nothing.npz")


def test_minari_export(logged, tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    _, log = logged
    from hri.steplog_minari import export_minari

    export_minari([log], "hri/fetch/test-v0", kinds=["demo"])
    ds = minari.load_dataset("hri/fetch/test-v0")
    assert ds.total_episodes == 2
    ep = next(ds.iterate_episodes())
    steps, obs = log.episode_slices()[0]
    assert np.array_equal(ep.actions, log.steps["executed"][steps])
    assert np.array_equal(ep.observations["position"], log.obs["robot/position"][obs])
    assert ep.infos["demonstrated"][1:].all()  # a demonstration episode: every step was shown
    # every episode's feedback, one row per observation (none before the first step)
    from hri.steplog import feedback_given

    export_minari([log], "hri/fetch/all-v0")
    given = sum(feedback_given(log, t["agent"]) for t in log.tutors())
    episodes = list(minari.load_dataset("hri/fetch/all-v0").iterate_episodes())
    assert len(episodes) == len(log.episode_slices())
    for ep, (steps, _) in zip(episodes, log.episode_slices(), strict=True):
        assert np.array_equal(ep.infos["feedback_given"], np.r_[0, given[steps]].astype(np.float32))
    assert np.abs(given).sum() > 0  # the practice episodes had feedback to export


def test_zip_of_other_things_is_not_a_log(tmp_path):
    path = tmp_path / "other.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("readme.txt", "hello")
    with pytest.raises(StepLogError, match=r"not a readable step log|not an hri step log"):
        read_step_log(path)


def test_hri_eval_log_steps(tmp_path, monkeypatch):
    """The study runner writes one step log per run, from its worker processes."""
    from hri.eval import cli_eval

    (tmp_path / "tiny.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text('name = "t"\nscenarios = ["tiny.toml"]\nseeds = { n = 2 }\n')
    out = tmp_path / "study"
    assert cli_eval(spec, out, workers=2, log_steps="0,5") == 0
    logs = sorted((out / "steps").glob("*.npz"))
    assert len(logs) == 2
    for path in logs:
        assert read_step_log(path).episodes["episode"].tolist() == [0, 5]


def test_a_bad_or_taken_minari_id_is_one_line_before_any_work(
    logged, tmp_path, capsys, monkeypatch
):
    """Both gave a Minari traceback (a malformed id, a dataset that exists), the second after
    the logs had been read and converted."""
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    _, log = logged
    path = tmp_path / "log.npz"
    log.save(path)
    assert main(["export-minari", str(path), "--id", "../../evil-v0"]) == 2
    err = capsys.readouterr().err
    assert "--id '../../evil-v0': not a Minari dataset id" in err
    assert main(["export-minari", str(path), "--id", "hri/t/x-v0"]) == 0
    capsys.readouterr()
    assert main(["export-minari", str(path), "--id", "hri/t/x-v0"]) == 2
    err = capsys.readouterr().err
    assert "a Minari dataset of that id exists already" in err and "Traceback" not in err


def test_a_demonstrations_file_is_named_as_such(tmp_path):
    """It was "key 'meta' is not UTF-8 JSON", though its meta is JSON: another kind of file."""
    from agents.imitation.demos import save_demos

    path = save_demos(tmp_path / "demos.npz", [np.zeros((5, 3))])
    with pytest.raises(StepLogError, match=r"a demonstrations file \(hri segment reads it\)"):
        read_step_log(path)
