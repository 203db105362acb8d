"""The plugin registry: lazy entry points, clear errors, autoload switch."""

from __future__ import annotations

import subprocess
import sys
from importlib import metadata

import pytest

import hri
from hri import registry
from hri.errors import PluginLoadError, UnknownPluginError


def test_builtin_scenes_are_registered_as_entry_points():
    eps = {ep.name: ep for ep in metadata.entry_points(group="hri.scenes")}
    assert "grid/fetch-v0" in eps and eps["grid/fetch-v0"].value == "hri.scenes.grid:fetch_v0"
    assert set(hri.scene_ids()) >= {
        "grid/fetch-v0",
        "grid/put-v0",
        "grid/sort-v0",
        "grid/sequence-v0",
    }


def test_import_hri_imports_no_plugin():
    code = "import sys, hri; bad = [m for m in sys.modules if m.split('.')[0] in ('tutors', 'agents') or m.startswith('hri.scenes.grid')]; print(bad)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_registered_plugin_loads_lazily_and_broken_one_names_itself():
    registry.register("hri.scenes", "test/broken-v0", "no_such_module_xyz:factory")
    try:
        assert "test/broken-v0" in hri.scene_ids()  # listing does not import
        with pytest.raises(PluginLoadError, match="scene 'test/broken-v0'.*no_such_module_xyz"):
            hri.make("test/broken-v0")
    finally:
        registry.unregister("hri.scenes", "test/broken-v0")


def test_missing_attribute_is_a_clear_error():
    with pytest.raises(PluginLoadError, match="has no attribute 'nope'"):
        registry.load_object("hri.scenes.grid:nope")


def test_module_colon_attr_strings_work_without_registration():
    factory = registry.load("hri.scenes", "hri.scenes.grid:fetch_v0")
    assert factory.presets == {"task": "fetch"}


def test_unknown_id_lists_known_ids():
    with pytest.raises(
        UnknownPluginError, match="unknown scene 'nope'; known scenes: .*grid/fetch-v0"
    ):
        registry.load("hri.scenes", "nope")


def test_autoload_switch_hides_third_party_entry_points(monkeypatch):
    class FakeDist:
        name = "someone-elses-plugin"

    class FakeEP:
        name, value, dist = "third/party-v0", "elsewhere:factory", FakeDist()

    real = metadata.entry_points

    def fake_entry_points(group):
        return [*real(group=group), FakeEP()] if group == "hri.scenes" else real(group=group)

    monkeypatch.setattr(registry.metadata, "entry_points", fake_entry_points)
    monkeypatch.setenv(registry.DISABLE_ENV, "0")
    assert "third/party-v0" in hri.scene_ids()
    monkeypatch.setenv(registry.DISABLE_ENV, "1")
    assert "third/party-v0" not in hri.scene_ids()
    assert "grid/fetch-v0" in hri.scene_ids()  # our own stay


def test_installed_entry_points_are_read_once_per_group_and_reader(monkeypatch):
    """``hri list`` asks for a group once per plugin; importlib scans every distribution's
    metadata on each call, so the registry reads each group once (a swapped reader, as the
    plugin tests use, reads afresh)."""
    calls = []
    real = registry.metadata.entry_points

    def counting(group: str):
        calls.append(group)
        return real(group=group)

    monkeypatch.setattr(registry, "_cache", {})
    monkeypatch.setattr(registry.metadata, "entry_points", counting)
    for _ in range(5):
        assert "combined" in registry.names("hri.learners")
        registry.load("hri.learners", "random")
    assert calls == ["hri.learners"]
    monkeypatch.setattr(registry.metadata, "entry_points", lambda group: [])
    assert "combined" not in registry.names("hri.learners")  # the new reader is asked


def test_a_near_miss_id_gets_a_suggestion():
    from hri import registry
    from hri.errors import UnknownPluginError

    for group, typo, meant in [
        ("hri.tutors", "humen", "human"),
        ("hri.learners", "combind", "combined"),
        ("hri.scenes", "grid/fetch", "grid/fetch-v0"),
    ]:
        with pytest.raises(UnknownPluginError, match=rf"did you mean '{meant}'\?"):
            registry.load(group, typo)
    with pytest.raises(UnknownPluginError) as info:
        registry.load("hri.tutors", "zzzz")
    assert "did you mean" not in str(info.value)
