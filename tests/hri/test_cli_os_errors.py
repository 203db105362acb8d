"""A path the file system refuses is a one-line error, not a traceback."""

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
