"""A path the file system refuses, or a learner that cannot work on the scene, is a one-line error."""

from __future__ import annotations

from hri.cli import main, os_error_message

LONG = "a" * 300 + ".toml"  # longer than any file name the file system allows (255 bytes)


def test_an_overlong_scenario_path_is_a_one_line_error(capsys):
    assert main(["run", LONG]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: aaaa") and "File name too long" in err
    assert err.count("\n") == 1 and "Traceback" not in err and "(305 characters)" in err


def test_a_study_naming_an_overlong_scenario_is_a_one_line_error(tmp_path, capsys):
    spec = tmp_path / "study.toml"
    spec.write_text(f'name = "s"\nscenarios = ["{LONG}"]\n[seeds]\nn = 1\n')
    assert main(["eval", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "File name too long" in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_os_error_message_names_the_path_and_the_reason():
    assert os_error_message(FileNotFoundError(2, "No such file or directory", "x.toml")) == (
        "x.toml: No such file or directory"
    )
    assert os_error_message(OSError("disk on fire")) == "disk on fire"


def test_a_learner_that_cannot_work_on_the_scene_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "mismatch.toml"
    path.write_text(
        'name = "mismatch"\n[scene]\nid = "classic/cliff-walking-v0"\n'
        '[learner]\nid = "combined"\n[budget]\npractice_episodes = 2\n'
    )
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    last = capsys.readouterr().err.splitlines()[-1]  # after the "running ..." line
    assert last.startswith(f"error: {path}: learner: 'combined' cannot learn in scene")
    assert "needs a grid observation" in last


def test_inconsistent_learner_parameters_are_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "rw.toml"
    path.write_text(
        'name = "rw"\n[scene]\nid = "classic/random-walk-v0"\n[learner]\nid = "td_prediction"\n'
        "params = { report_states = [1, 2], true_values = [0.5] }\n[budget]\npractice_episodes = 2\n"
    )
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "true_values needs report_states of the same length" in err and "Traceback" not in err


def test_the_default_number_of_workers_stays_within_the_limit_on_a_big_machine(monkeypatch):
    from hri import cli
    from hri.eval.study import MAX_WORKERS

    monkeypatch.setattr(cli.os, "cpu_count", lambda: 1000)
    args = cli.build_parser().parse_args(["eval", "study.toml"])
    assert args.workers == MAX_WORKERS
    monkeypatch.setattr(cli.os, "cpu_count", lambda: None)
    assert cli.build_parser().parse_args(["eval", "study.toml"]).workers == 1


def test_a_full_disk_says_what_to_do():
    # "error: No space left on device", with no file and no word of what was kept
    import errno

    from hri.cli import os_error_message

    line = os_error_message(OSError(errno.ENOSPC, "No space left on device"))
    assert line.startswith("No space left on device") and "run the same command again" in line
    assert os_error_message(OSError(errno.EACCES, "Permission denied", "/x")) == (
        "/x: Permission denied"
    )
