"""The run loop's fast path: a tutor-free classic episode played at once by the tabular
learner (hri/scenes/classic/episode_model.py, agents/rl/fast_episode.py) gives the rows,
the Q table and the scene state that stepping the scene gives."""

from __future__ import annotations

import numpy as np
import pytest

from agents.rl.exploration import epsilon_greedy_list, epsilon_greedy_probs, sample, sample_list
from hri.runner import make_learner, run_scenario
from hri.scenario import scenario_from_dict
from hri.scenes.classic.episode_model import TabularEpisode
from hri.session import TutorSession


def classic(scene: str, episodes: int, options: dict | None = None, **params) -> object:
    learner = {"algorithm": "q_learning", "alpha": 0.5, "gamma": 1.0, "epsilon": 0.1, **params}
    return scenario_from_dict(
        {
            "name": "fast",
            "scene": {"id": scene, "options": options or {}},
            "learner": {"id": "tabular", "params": learner},
            "budget": {"practice_episodes": episodes},
        },
        "test",
    )


def run_both(sc, seed, monkeypatch):
    """Rows with the fast path, rows without, and the steps of each episode it played."""
    played = []
    real = TabularEpisode.finish

    def counting_finish(self):
        played.append(self.t)
        return real(self)

    with monkeypatch.context() as m:
        m.setattr(TabularEpisode, "finish", counting_finish)
        fast = run_scenario(sc, seed)
    with monkeypatch.context() as m:
        m.setattr(TutorSession, "episode_model", lambda self: None)
        slow = run_scenario(sc, seed)
    return fast.rows, slow.rows, played


CASES = [
    ("classic/cliff-walking-v0", {}, {}),
    ("classic/cliff-walking-v0", {}, {"algorithm": "sarsa", "epsilon_decay": 0.9}),
    ("classic/cliff-walking-v0", {}, {"algorithm": "expected_sarsa", "q_init": -0.0}),
    # stochastic moves (the draw from the scene's generator) and 8 actions (numpy's
    # pairwise sum from 8 values on)
    (
        "classic/windy-gridworld-v0",
        {"moves": "king", "stochastic_wind": True},
        {"algorithm": "sarsa"},
    ),
    ("classic/windy-gridworld-v0", {"max_cycles": 30}, {}),  # truncated episodes
]


@pytest.mark.parametrize("algorithm", ["td0", "mc"])
def test_fast_path_gives_the_rows_of_the_stepped_loop_for_td_prediction(algorithm, monkeypatch):
    sc = scenario_from_dict(
        {
            "name": "walk",
            "scene": {"id": "classic/random-walk-v0"},
            "learner": {"id": "td_prediction", "params": {"algorithm": algorithm}},
            "budget": {"practice_episodes": 30},
        },
        "test",
    )
    fast, slow, played = run_both(sc, 2, monkeypatch)
    assert len(played) == 30 and sum(played) > 60
    assert fast == slow
    assert len({r["V[3]"] for r in fast}) > 10  # the values moved


@pytest.mark.parametrize(("scene", "options", "params"), CASES)
def test_fast_path_gives_the_rows_of_the_stepped_loop(scene, options, params, monkeypatch):
    sc = classic(scene, 40, options, **params)
    fast, slow, played = run_both(sc, 3, monkeypatch)
    assert len(played) == 40  # every episode took the fast path
    assert sum(played) == sum(r["steps"] for r in fast) > 40
    assert fast == slow
    if "max_cycles" in options:
        assert sum(r["steps"] == 30 for r in fast) >= 5  # truncations were exercised


def test_fast_path_leaves_the_learner_and_scene_as_steps_do():
    sc = classic("classic/cliff-walking-v0", 1, {}, algorithm="sarsa")
    ends = []
    for fast in (True, False):
        session = TutorSession.from_scenario(sc)
        seed = session.seed(5)
        learner = make_learner(sc, session.scene, seed)
        for _ in range(6):
            obs, _ = session.start_episode()
            learner.start_episode(obs)
            model = session.episode_model()
            assert model is not None
            if fast:
                assert learner.run_episode(model)
                session.finish_episode_model(model)
            while not session.done:
                obs, r, term, trunc, info = session.step(learner.act(obs))
                learner.observe(obs, r, term, trunc, info)
            learner.end_episode()
            session.end_episode()
        scene = session.scene
        ends.append(
            (
                learner.td.q.as_array().tolist(),
                dict(learner.td.q.index),
                learner.stats(),
                list(learner.history._steps),
                learner.rng.bit_generator.state,
                session.infos,
                {k: np.asarray(v).tolist() for k, v in session.observations["robot"].items()},
                (scene.state, scene._t, scene._last_action, scene._last_optimal, scene._return),
            )
        )
    assert ends[0] == ends[1]
    assert len(ends[0][1]) > 20  # states were learned


def test_the_fast_path_is_refused_where_it_would_differ(monkeypatch):
    # softmax exploration is not reproduced: the learner says so and the scene is untouched
    sc = classic("classic/cliff-walking-v0", 3, {}, exploration="softmax", temperature=0.5)
    session = TutorSession.from_scenario(sc)
    learner = make_learner(sc, session.scene, session.seed(0))
    obs, _ = session.start_episode()
    learner.start_episode(obs)
    model = session.episode_model()
    assert not learner.run_episode(model) and model.t == 0
    # a scene whose observation hides the state (the aliased corridor) offers none either
    corridor = TutorSession.make("classic/short-corridor-v0", aliased=True)
    corridor.seed(0)
    corridor.start_episode()
    assert corridor.episode_model() is None
    # a scene with a tutor offers no episode model
    with_tutor = TutorSession.make("classic/cliff-walking-v0", tutors=["feedback"])
    with_tutor.seed(0)
    with_tutor.start_episode()
    assert with_tutor.episode_model() is None


def test_list_exploration_is_the_numpy_functions_draw_for_draw():
    rng = np.random.default_rng(7)
    for n in (2, 4, 7, 8, 9, 12):
        for _ in range(300):
            vals = rng.choice([-1.0, 0.0, 0.5, 2.0], size=n) + rng.normal(0, 1e-13, size=n)
            eps = float(rng.uniform(0, 1))
            lst = epsilon_greedy_list(vals.tolist(), eps)
            arr = epsilon_greedy_probs(vals, eps)
            assert lst == arr.tolist()
            a, b = np.random.default_rng(n), np.random.default_rng(n)
            assert [sample_list(lst, a) for _ in range(5)] == [sample(arr, b) for _ in range(5)]
            assert a.bit_generator.state == b.bit_generator.state
