"""One tutor session for every entry point: `hri run`, as_gymnasium and check_tutor give the
robot the same tutors (bodies, schedules, masks, seeds)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import pytest

import hri
from hri import registry
from hri.errors import OptionError
from hri.learner_api import ROBOT_INFO_KEYS, Learner
from hri.runner import run_scenario
from hri.scenario import load_scenario
from hri.scenes.actions import ActionError
from hri.session import TutorSession
from hri.tutor_api import Tutor, no_cue

# memoryless tutors with a schedule after demonstration episodes; and the human (its
# fatigue carries across episodes, so its run starts with the robot's first episode)
SCENARIOS = {
    "scheduled": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { layout = "open", cue_delay = 1 }\n'
        '[[tutors]]\nid = "feedback"\nparams = { consistency = 0.8, likelihood = 0.6 }\n'
        '[[tutors]]\nid = "pointer"\nfrom_episode = 3\n'
        '[[tutors]]\nid = "demonstrator"\nwhen = "demo"\n'
        "[budget]\ndemo_episodes = 2\npractice_episodes = 3\nmax_steps = 25\n"
    ),
    "human": (
        '[scene]\nid = "grid/fetch-v0"\noptions = { layout = "open" }\n'
        '[[tutors]]\nid = "human"\nparams = { consistency = 0.8, likelihood = 0.6, delay_max = 2 }\n'
        "[budget]\npractice_episodes = 3\nmax_steps = 25\n"
    ),
}


def scripted_action(t: int) -> int:
    return (1, 4, 2, 3, 5, 0, 6)[t % 7]


def cues(obs: dict[str, Any]) -> np.ndarray:
    return np.concatenate([obs["point"].ravel(), obs["gaze"].ravel(), obs["feedback"]])


class Scripted(Learner):
    """Acts by a fixed script and records the cues it perceives (one list per episode)."""

    description: ClassVar[str] = "scripted test learner"
    episodes: ClassVar[list[list[np.ndarray]]] = []

    def start_episode(self, observation):
        self.t = 0
        Scripted.episodes.append([cues(observation)])

    def act(self, observation):
        return scripted_action(self.t)

    def observe(self, observation, reward, terminated, truncated, info):
        self.t += 1
        Scripted.episodes[-1].append(cues(observation))
        assert set(info) <= set(ROBOT_INFO_KEYS), info


@pytest.fixture
def scripted():
    registry.register("hri.learners", "test_scripted", Scripted)
    Scripted.episodes = []
    yield Scripted
    registry.unregister("hri.learners", "test_scripted")


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_as_gymnasium_gives_the_cues_of_hri_run_for_the_same_seed(scripted, tmp_path, name):
    seed = 7
    print("seed", seed)
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n' + SCENARIOS[name] + '[learner]\nid = "test_scripted"\n')
    sc = load_scenario(path)
    run_scenario(sc, seed)
    practice = scripted.episodes[sc.budget.demo_episodes :]
    env = hri.as_gymnasium(path)
    for k, expected in enumerate(practice):
        obs, info = env.reset(seed=seed) if k == 0 else env.reset()
        seen, t, done = [cues(obs)], 0, False
        while not done:
            obs, _, term, trunc, info = env.step(scripted_action(t))
            seen.append(cues(obs))
            t, done = t + 1, term or trunc
        assert set(info) <= set(ROBOT_INFO_KEYS)
        assert len(seen) == len(expected)
        assert all(np.array_equal(a, b) for a, b in zip(seen, expected, strict=True)), k
    assert any(np.any(c != 0) for ep in practice for c in ep)  # the tutors did cue


def test_as_gymnasium_uses_the_tutors_own_body_noise():
    env = hri.as_gymnasium("grid/fetch-v0", tutors=[("human", {"point_noise": 0.08})])
    assert env.scene.options.point_noise == [0.08]
    default = hri.as_gymnasium("grid/fetch-v0", tutors=["human"])
    human_default = registry.load("hri.tutors", "human").Params().point_noise
    assert default.scene.options.point_noise == [human_default]


def test_a_scene_noise_a_tutors_body_overrides_is_not_silently_dropped(caplog):
    """With a human tutor, scene options point_noise / gaze_noise of 3.0 gave rows identical
    to the defaults and no word about it (the body's own noise wins)."""
    import hri.session

    hri.errors._warned.clear()
    with caplog.at_level("WARNING", logger="hri.session"):
        env = hri.as_gymnasium("grid/fetch-v0", tutors=["human", "pointer"], point_noise=3.0)
    human = registry.load("hri.tutors", "human").Params().point_noise
    assert env.scene.options.point_noise == [human, 3.0]  # the pointer has no body of its own
    (record,) = [r for r in caplog.records if "point_noise" in r.getMessage()]
    assert "scene option point_noise = 3.0 is not used for" in record.getMessage()
    assert "gaze_noise" not in caplog.text  # not given: nothing to say


def test_one_tutor_id_as_a_string_is_one_tutor():
    """``tutors="pointer"`` was read as the tutors 'p', 'o', ... ("unknown tutor 'p'")."""
    env = hri.as_gymnasium("grid/fetch-v0", tutors="pointer")
    assert [type(s.tutor).__name__ for s in env.session.seats] == ["Pointer"]


def test_robot_info_carries_no_ground_truth():
    env = hri.as_gymnasium("grid/fetch-v0", tutors=["human"])
    _, info = env.reset(seed=0)
    _, _, _, _, info = env.step(0)
    assert "phase" not in info and "phase_name" not in info and "success" not in info
    assert set(info) == {"executed_action", "step"}


def test_bad_tutor_params_are_an_hri_error_naming_the_tutor():
    with pytest.raises(OptionError, match=r"tutor 'human': params.consistency"):
        hri.as_gymnasium("grid/fetch-v0", tutors=[("human", {"consistency": 7})])


class Casting(Tutor):
    """Returns a float where an int belongs (the session must not cast it)."""

    channels = frozenset({"point"})
    description = "float pointer"

    def act(self, observation):
        return {**no_cue(), "point": 1.7}


class Forgetful(Tutor):
    channels = frozenset({"point", "gaze"})
    description = "forgets the gaze key"

    def act(self, observation):
        return {"point": 0, "feedback": 1, "demo": 0}


@pytest.mark.parametrize(
    ("cls", "match"),
    [
        (Casting, r"tutor 'cast'.*tutor_0\['point'\] = 1\.7: not an integer"),
        (Forgetful, r"tutor 'forget' \(tutor_0\).*missing key 'gaze'"),
    ],
)
def test_the_session_checks_tutor_actions(cls, match):
    name = "cast" if cls is Casting else "forget"
    registry.register("hri.tutors", name, cls)
    try:
        session = TutorSession.make("grid/fetch-v0", [name], layout="open")
        session.seed(0)
        session.start_episode()
        with pytest.raises(ActionError, match=match):
            session.step(0)
    finally:
        registry.unregister("hri.tutors", name)


def test_skipping_episodes_gives_the_tutor_generators_of_running_them():
    def first_feedback(session, episode):
        session.start_episode(episode)
        out = []
        while not session.done:
            obs, *_ = session.step(scripted_action(len(out)))
            out.append(obs["feedback"].copy())
        session.end_episode()
        return np.concatenate(out)

    a = TutorSession.make("grid/fetch-v0", ["feedback"], layout="open", max_steps=30)
    a.seed(3)
    ran = [first_feedback(a, e) for e in range(3)]
    b = TutorSession.make("grid/fetch-v0", ["feedback"], layout="open", max_steps=30)
    b.seed(3)
    assert np.array_equal(first_feedback(b, 2), ran[2])


def test_as_gymnasium_passes_box_actions_to_the_tabletop_velocity_mode():
    env = hri.as_gymnasium("tabletop/pick-place-v0", tutors=["pointer"], action_mode="velocity")
    try:
        obs, _ = env.reset(seed=0)
        before = obs["ee"].copy()
        for _ in range(3):
            obs, _, _, _, info = env.step(np.array([0.0, 0.0, 1.0, -1.0], np.float32))
        assert obs["ee"][2] > before[2] + 0.01  # the hand rose: the command was executed
        assert set(info) == {"executed_action", "step", "demo_path"}
    finally:
        env.close()


def test_a_scenario_built_in_python_with_bad_learner_params_is_an_hri_error():
    """``Scenario.model_validate`` (docs/irl_pg.md's pattern) skips the plugins' checks, and a
    bad learner parameter surfaced as a raw pydantic ValidationError."""
    from hri.errors import ScenarioError
    from hri.scenario import Scenario

    sc = Scenario.model_validate(
        {"scene": {"id": "grid/fetch-v0"}, "learner": {"id": "tabular", "params": {"alpha": "x"}}}
    )
    with pytest.raises(ScenarioError, match=r"learner\.params\.alpha: expected a number"):
        run_scenario(sc, 0)


def test_a_tutor_class_itself_takes_a_seat():
    # only registered ids and "module:Class" strings did: a class from a notebook was
    # "is not a plugin id"

    import hri
    from hri.errors import PluginLoadError
    from hri.tutor_api import Tutor, no_cue

    class Quiet(Tutor):
        """Points at nothing."""

        channels: ClassVar[frozenset[str]] = frozenset({"point"})
        description: ClassVar[str] = "does nothing"

        def act(self, observation):
            return no_cue()

    assert len(hri.Session.make("grid/fetch-v0", tutors=Quiet).seats) == 1  # one, unwrapped
    session = hri.Session.make("grid/fetch-v0", tutors=[Quiet, (Quiet, {})])
    session.seed(0)
    session.start_episode()
    assert [s.name for s in session.seats] == [f"{__name__}:{Quiet.__qualname__}"] * 2
    with pytest.raises(PluginLoadError, match="has no method act"):
        hri.Session.make("grid/fetch-v0", tutors=[int])


def test_a_cue_on_an_undeclared_channel_is_warned_of_once(caplog):
    # it was set back to rest without a word: the plugin's author never learned why the
    # robot saw no gaze
    import logging

    import hri
    from hri import errors as errors_module
    from hri.tutor_api import Tutor, no_cue

    class Gazes(Tutor):
        """Declares pointing, but looks."""

        channels: ClassVar[frozenset[str]] = frozenset({"point"})
        description: ClassVar[str] = "looks without declaring it"

        def act(self, observation):
            action = no_cue()
            action["gaze"] = 1
            return action

    errors_module._warned.clear()
    session = hri.Session.make("grid/fetch-v0", tutors=[Gazes])
    session.seed(0)
    session.start_episode()
    with caplog.at_level(logging.WARNING, logger="hri.session"):
        for _ in range(3):
            assert session.tutor_actions()["tutor_0"]["gaze"] == 0  # still masked
    said = [r.getMessage() for r in caplog.records if "do not declare" in r.getMessage()]
    assert len(said) == 1 and "['gaze']" in said[0]
