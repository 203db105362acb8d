"""hri fit-tutor --model human: parameters recovered from simulated step logs, the output
table used by a scenario as is, the predictive check, errors."""

from __future__ import annotations

import re

import numpy as np
import pytest

from hri.cli import main
from hri.errors import ScenarioError
from hri.scenario import load_scenario
from hri.session import TutorSession
from tutors.fit.data import feedback_data
from tutors.fit.feedback import feedback_loglik
from tutors.fit.human import fit_human
from tutors.fit.queue import build_lattice
from tutors.fit.simulate import simulate_log
from tutors.human import HumanParams

SETS = [  # (seed, parameters): a few fixed sets of the benchmark's kind
    (
        11,
        dict(
            consistency=0.7,
            likelihood=0.7,
            delay_min=1,
            delay_max=2,
            positive_bias=0.3,
            fatigue_tau=3000.0,
            attention_floor=0.3,
            point_noise=0.05,
            gaze_noise=0.2,
            wrong_referent_rate=0.1,
        ),
    ),
    (
        12,
        dict(
            consistency=0.9,
            likelihood=0.4,
            delay_min=0,
            delay_max=2,
            positive_bias=0.1,
            fatigue_tau=6000.0,
            attention_floor=0.4,
            point_noise=0.2,
            gaze_noise=0.1,
            wrong_referent_rate=0.0,
        ),
    ),
]


@pytest.mark.parametrize("seed, true", SETS)
def test_recovery(seed, true):
    print("seed", seed)
    log = simulate_log(true, episodes=40, seed=seed, skill=(0.1, 0.6))
    fit = fit_human([log])
    p = fit["params"]
    assert abs(p["consistency"] - true["consistency"]) <= 0.05
    assert abs(p["likelihood"] - true["likelihood"]) <= 0.05
    full = HumanParams(**true).model_dump()
    from tutors.fit.feedback import delay_pmf

    def mean(q):
        pmf = delay_pmf(q["delay_distribution"], q["delay_min"], q["delay_max"], q["delay_p"], 40)
        return pmf @ np.arange(len(pmf))

    assert abs(mean(p) - mean(full)) <= 0.3
    assert abs(p["point_noise"] - true["point_noise"]) <= 0.1 * true["point_noise"]
    assert abs(p["gaze_noise"] - true["gaze_noise"]) <= 0.1 * true["gaze_noise"]
    # the fit explains the sayings about as well as the truth (it maximises them jointly with
    # the attention seen in the gaze, and the delay family is discrete), far better than defaults
    ll = fit["loglik"]
    truth = feedback_loglik(fit["feedback_data"], full)
    print(
        "fitted", ll["fitted"]["feedback"], "truth", truth, "defaults", ll["defaults"]["feedback"]
    )
    assert ll["fitted"]["feedback"] >= truth - 10
    assert truth > ll["defaults"]["feedback"]


def test_the_lattice_likelihood_is_a_probability():
    """Summed over every possible saying sequence of a tiny episode, the likelihood is 1."""
    import itertools

    from tutors.fit.data import FeedbackData
    from tutors.fit.feedback import lattice_weights

    judged = np.array([0, 1, -1, 1], np.int8)
    v = np.array([0.8, 0.7, 0.3, np.log(1e7), 0.0])
    pmf = np.array([0.2, 0.5, 0.3])
    total = 0.0
    for said in itertools.product((-1, 0, 1), repeat=4):
        data = FeedbackData(judged, np.array(said, np.int8), np.arange(4), np.zeros(4, int))
        lat = build_lattice(data, 2, 0)
        w = list(lattice_weights(data, v))
        ll, _ = lat.run(*w, pmf)
        total += np.exp(ll)
    # lapses add a little mass on top (never more than their probability allows)
    assert 1.0 - 1e-9 <= total <= 1.0 + 4 * 3 * 1e-4


def _log_file(tmp_path, params, episodes=20):
    path = tmp_path / "steps" / "sim.npz"
    simulate_log(params, episodes=episodes, seed=3, path=str(path))
    return path


def test_cli_writes_a_table_a_scenario_uses_as_is(tmp_path, capsys):
    true = dict(consistency=0.75, likelihood=0.6, delay_min=1, delay_max=2)
    log = _log_file(tmp_path, true)
    out = tmp_path / "fitted.toml"
    assert (
        main(["fit-tutor", str(log.parent), "--out", str(out), "--ppc", str(tmp_path / "ppc.png")])
        == 0
    )
    text = capsys.readouterr().out
    assert "log-likelihood: fitted" in text and "defaults" in text
    assert (tmp_path / "ppc.png").stat().st_size > 10_000
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'name = "s"\n[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
        'params_file = "fitted.toml"\nparams = { likelihood = 0.99 }\n[learner]\nid = "random"\n'
        "[budget]\npractice_episodes = 1\nmax_steps = 5\n"
    )
    sc = load_scenario(scenario)
    import tomllib

    fitted = tomllib.loads(out.read_text())["params"]
    assert sc.tutors[0].params["consistency"] == fitted["consistency"]
    assert sc.tutors[0].params["likelihood"] == 0.99  # inline params override the file
    session = TutorSession.from_scenario(sc)
    assert session.seats[0].tutor.params.point_noise == fitted["point_noise"]


def test_cli_errors(tmp_path, capsys):
    log = _log_file(tmp_path, {}, episodes=2)
    assert (
        main(["fit-tutor", str(log), "--model", "nobody", "--out", str(tmp_path / "x.toml")]) == 2
    )
    assert "nobody" in capsys.readouterr().err
    assert (
        main(["fit-tutor", str(log), "--tutor", "tutor_7", "--out", str(tmp_path / "x.toml")]) == 2
    )
    assert "no tutor 'tutor_7'" in capsys.readouterr().err
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"junk")
    assert main(["fit-tutor", str(bad), "--out", str(tmp_path / "x.toml")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "Traceback" not in err
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'name = "s"\n[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "pointer"\n'
        'params_file = "x.toml"\n[learner]\nid = "random"\n'
    )
    (tmp_path / "x.toml").write_text('model = "human"\n[params]\nconsistency = 0.5\n')
    assert main(["run", str(scenario), "--out", str(tmp_path / "o")]) == 2
    assert "holds parameters of tutor 'human', not 'pointer'" in capsys.readouterr().err


def test_feedback_data_reads_judgements_and_sayings():
    log = simulate_log(
        {
            "likelihood": 1.0,
            "consistency": 1.0,
            "positive_bias": 0.0,
            "delay_min": 0,
            "delay_max": 0,
            "fatigue_tau": None,
        },
        episodes=4,
        seed=1,
    )
    fb = feedback_data([log], ["tutor_0"])
    practice = fb.episode >= 2  # two demonstration episodes first: no feedback there
    # a perfect, immediate, untiring tutor says exactly the judgement of every practice step
    assert np.array_equal(fb.said[practice], fb.judged[practice])
    assert not fb.said[~practice].any()


def test_a_cue_at_its_own_origin_gives_no_angle_rather_than_nan():
    from tutors.fit.data import _signed_angles

    directions = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    wanted = np.array([[2.0, 0.0], [0.0, 0.0], [0.0, 3.0]])  # the second: referent at the origin
    angles = _signed_angles(directions, wanted)
    np.testing.assert_allclose(angles, [0.0, -np.pi / 2])
    three_d = _signed_angles(np.eye(3), np.array([[1.0, 0, 0], [0, 0, 0], [1.0, 0, 0]]))
    np.testing.assert_allclose(three_d, [0.0, np.pi / 2])


def test_the_summary_of_another_model_lists_its_own_parameters(tmp_path):
    from hri.fit_tutor import report_lines

    result = {
        "params": {"rate": 0.25, "mode": "eager"},
        "loglik": {
            "fitted_total": -10.0,
            "defaults_total": -12.5,
            "fitted": {"feedback": -10.0},
            "defaults": {"feedback": -12.5},
        },
        "data": {"episodes": 3, "steps": 40, "labels": 9},
        "seconds": 0.5,
    }
    lines = report_lines(result, tmp_path / "p.toml")
    assert lines[0] == "fitted 3 episodes, 40 steps, 9 labels in 0.50 s"
    assert lines[1:3] == ["  rate 0.25", "  mode eager"]
    assert lines[3] == "log-likelihood: fitted -10.00, defaults -12.50 (feedback -10.00 vs -12.50)"


def test_cli_checks_its_paths_before_fitting_and_names_what_it_wrote(tmp_path, capsys):
    """An unknown plot format failed after the fit had written its table (a matplotlib
    traceback); a bare name was written as name.png but reported as name."""
    log = _log_file(tmp_path, dict(consistency=0.8, likelihood=0.5), episodes=4)
    out = tmp_path / "fitted.toml"
    args = ["fit-tutor", str(log.parent), "--out", str(out)]
    assert main([*args, "--ppc", str(tmp_path / "plot.xyz")]) == 2
    assert "matplotlib does not write '.xyz'" in capsys.readouterr().err
    assert not out.exists()  # refused before anything was written
    assert main(["fit-tutor", str(log.parent), "--out", str(tmp_path)]) == 2
    assert "is a directory; expected the path of the .toml" in capsys.readouterr().err
    assert main([*args, "--ppc", str(tmp_path / "plot")]) == 0
    assert f"wrote {tmp_path / 'plot.png'}" in capsys.readouterr().out
    assert (tmp_path / "plot.png").exists()


def test_a_log_without_labels_does_not_invent_the_feedback_parameters(tmp_path, capsys):
    """With no label, EM found consistency 0.012 and it was written as a fit."""
    log = _log_file(tmp_path, dict(consistency=0.8, likelihood=0.0), episodes=3)
    out = tmp_path / "fitted.toml"
    assert main(["fit-tutor", str(log.parent), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "warning: 0 feedback labels: consistency, positive_bias" in text
    import tomllib

    from tutors.human import HumanParams

    table = tomllib.loads(out.read_text())
    assert table["params"]["consistency"] == 0.8  # as logged (the simulated tutor's own)
    assert table["params"]["positive_bias"] == HumanParams().positive_bias
    assert "consistency" in table["fit"]["not_estimated"]


def test_cli_never_writes_over_its_input_or_a_file_it_did_not_write(tmp_path, capsys):
    # --out LOG.npz replaced the step log with the fitted table, and --out scenario.toml a
    # scenario, both with exit status 0
    log = _log_file(tmp_path, dict(consistency=0.8, likelihood=0.5), episodes=4)
    before = log.read_bytes()
    scenario = tmp_path / "scenario.toml"
    scenario.write_text('name = "mine"\n')
    cases = [
        (log, log, r"is the input"),
        (log.parent, log.parent / "fit.npz", r"lies in the input directory .*\.npz files are read"),
        (log, scenario, r"exists and was not written by hri fit-tutor"),
    ]
    for given, out, pattern in cases:
        assert main(["fit-tutor", str(given), "--out", str(out)]) == 2
        assert re.search(pattern, capsys.readouterr().err), out
    assert log.read_bytes() == before and scenario.read_text() == 'name = "mine"\n'
    out = tmp_path / "fitted.toml"
    assert main(["fit-tutor", str(log), "--out", str(out), "--ppc", str(out)]) == 2  # the plot
    assert "--ppc" in capsys.readouterr().err  # would have overwritten the table just written
    assert main(["fit-tutor", str(log), "--out", str(out)]) == 0
    assert main(["fit-tutor", str(log), "--out", str(out)]) == 0  # its own table: replaced


def test_a_noise_the_logs_have_no_rays_of_is_printed_as_the_default(tmp_path):
    # "gaze noise 0.1500 rad" was printed as if fitted from a session without gaze
    from hri.fit_tutor import fit_tutor, report_lines

    log = _log_file(tmp_path, dict(consistency=0.8, likelihood=0.5), episodes=4)
    result = fit_tutor([str(log)], tmp_path / "fit.toml")
    lines = "\n".join(report_lines(result, tmp_path / "fit.toml"))
    assert "default: no rays" not in lines  # the simulated teacher points and looks
    result["estimates"]["gaze_noise"] = {"value": 0.15, "n": 0, "interval": None}
    lines = "\n".join(report_lines(result, tmp_path / "fit.toml"))
    assert re.search(r"gaze noise [0-9.]+ rad \(default: no rays in the logs\)", lines)
    assert "pointing noise" in lines and "pointing noise 0" in lines


def test_a_fit_that_finds_no_fatigue_writes_a_table_a_scenario_loads(tmp_path, capsys):
    # fit-tutor writes "no fatigue" as fatigue_tau = inf, which the nan/inf check refused
    log = tmp_path / "steps" / "tireless.npz"
    simulate_log(
        dict(consistency=0.8, likelihood=0.5, fatigue_tau=None), episodes=20, seed=1, path=str(log)
    )
    out = tmp_path / "fitted.toml"
    assert main(["fit-tutor", str(log), "--out", str(out)]) == 0
    fitted = out.read_text()
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        'name = "s"\n[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
        'params_file = "fitted.toml"\n[budget]\npractice_episodes = 1\nmax_steps = 5\n'
    )
    assert "fatigue_tau = inf" in fitted  # the fit found no fatigue
    assert load_scenario(scenario).tutors[0].params["fatigue_tau"] == float("inf")
    for bad in ("nan", "-inf"):
        scenario.write_text(
            'name = "s"\n[scene]\nid = "grid/fetch-v0"\n[[tutors]]\nid = "human"\n'
            f"params = {{ fatigue_tau = {bad} }}\n"
        )
        with pytest.raises(ScenarioError, match="fatigue_tau: expected a finite number"):
            load_scenario(scenario)
