"""Adding a cue channel is one class: a toy channel from a test package, through the
``hri.channels`` entry point, reaches every place channels are listed."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import hri
from hri import registry
from hri.runner import run_scenario
from hri.scenario import scenario_from_dict
from hri.scenes import channels
from hri.testing import check_tutor
from hri.tutor_api import Tutor, channel_names, no_cue

TOY = '''
from gymnasium import spaces
import numpy as np

from hri.scenes.channels import CueChannel


class Nod(CueChannel):
    """A nod: 1 = nod now; the robot perceives 1.0 per nodding tutor after cue_delay."""

    name = "nod"
    effort = ("nods",)
    percept = "nod"

    def action_space(self, scene):
        return spaces.Discrete(2)

    def percept_space(self, scene):
        return spaces.Box(0.0, 1.0, (scene.options.n_tutors,), np.float32)

    def emit(self, scene, tutor, body, value, referents):
        scene.count_effort(tutor, "nods")
        return 1.0
'''


class Nodder(Tutor):
    """Nods whenever the robot's last action was optimal."""

    channels = frozenset({"nod"})
    description = "nods at good actions"

    def act(self, observation):
        return {**no_cue(), "nod": int(observation["last_action_optimal"] == 1)}


@pytest.fixture
def toy_channel(tmp_path, monkeypatch):
    """A distribution on sys.path whose entry point declares the channel, as pip would."""
    (tmp_path / "toy_channels.py").write_text(textwrap.dedent(TOY))
    dist = tmp_path / "toy_channels-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-channels\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[hri.channels]\nnod = toy_channels:Nod\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("HRI_DISABLE_PLUGIN_AUTOLOAD", raising=False)
    channels.clear_cache()
    registry.register("hri.tutors", "nodder", Nodder)
    yield
    registry.unregister("hri.tutors", "nodder")
    monkeypatch.setenv("HRI_DISABLE_PLUGIN_AUTOLOAD", "1")
    channels.clear_cache()


def test_the_channel_is_in_every_list_of_channels(toy_channel):
    assert "nod" in channel_names() and no_cue()["nod"] == 0
    env = hri.make("grid/fetch-v0", layout="open")
    assert "nod" in env.action_space("tutor_0").spaces
    assert "nod" in env.observation_space("robot").spaces
    assert "nods" in env.effort_columns
    env.reset(seed=0)
    obs, _, _, _, infos = env.step({"robot": 0, "tutor_0": {**no_cue(), "nod": 1}})
    assert obs["robot"]["nod"].tolist() == [1.0]
    assert infos["robot"]["effort"]["nods"] == 1


def test_a_tutor_using_it_passes_check_tutor_and_runs_with_the_builtins(toy_channel):
    check_tutor(Nodder)
    sc = scenario_from_dict(
        {
            "name": "nodding",
            "scene": {"id": "grid/fetch-v0", "options": {"layout": "open"}},
            "tutors": [{"id": "nodder"}, {"id": "feedback"}],
            "learner": {"id": "random"},
            "budget": {"practice_episodes": 3, "max_steps": 30},
        },
        "nodding",
    )
    rows = run_scenario(sc, 0).rows
    assert all("nods" in r for r in rows) and sum(r["nods"] for r in rows) > 0
    assert sum(r["feedback_pos"] + r["feedback_neg"] for r in rows) > 0


def test_without_autoload_the_channel_is_ignored(toy_channel, monkeypatch):
    monkeypatch.setenv("HRI_DISABLE_PLUGIN_AUTOLOAD", "1")
    channels.clear_cache()
    assert "nod" not in channel_names()
    assert "nod" not in hri.make("grid/fetch-v0").action_space("tutor_0").spaces


def test_a_channel_that_is_not_a_cue_channel_is_a_load_error(tmp_path, monkeypatch):
    (tmp_path / "bad_channels.py").write_text("class Bad:\n    name = 'bad'\n")
    dist = tmp_path / "bad_channels-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: bad-channels\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[hri.channels]\nbad = bad_channels:Bad\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("HRI_DISABLE_PLUGIN_AUTOLOAD", raising=False)
    channels.clear_cache()
    try:
        with pytest.raises(hri.PluginLoadError, match=r"channel 'bad' .* must be a subclass"):
            channels.registered()
    finally:
        channels.clear_cache()


def test_builtin_effort_columns_keep_their_order():
    assert channels.effort_columns(channels.BUILTIN) == (
        "demos",
        "pointing",
        "gaze",
        "feedback_pos",
        "feedback_neg",
    )
    assert np.array_equal([c.name for c in channels.BUILTIN], ["demo", "point", "gaze", "feedback"])


def test_a_scenario_may_mask_a_plugin_channel_by_name(toy_channel):
    data = {
        "name": "masked",
        "scene": {"id": "grid/fetch-v0", "options": {"layout": "open"}},
        "tutors": [{"id": "nodder", "practice_channels": []}],
        "learner": {"id": "random"},
        "budget": {"practice_episodes": 2, "max_steps": 20},
    }
    assert sum(r["nods"] for r in run_scenario(scenario_from_dict(data, "m"), 0).rows) == 0
    data["tutors"] = [{"id": "nodder", "practice_channels": ["nod"]}]
    assert sum(r["nods"] for r in run_scenario(scenario_from_dict(data, "m"), 0).rows) > 0


def test_a_scene_with_the_channel_passes_the_checkers(toy_channel):
    from pettingzoo.test import parallel_api_test

    from hri.testing import check_determinism

    parallel_api_test(hri.make("grid/fetch-v0", layout="open", cue_delay=1), num_cycles=100)
    check_determinism(lambda: hri.make("grid/fetch-v0", layout="open", cue_delay=1), n_steps=120)
