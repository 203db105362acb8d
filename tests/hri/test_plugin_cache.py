"""``hri list``'s plugin cache: the same output as describing every plugin, no plugin imported
once it is warm, and a record used again only while the plugin's code is unchanged."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from hri import listing, plugin_cache, registry
from hri.cli import main


@pytest.fixture
def cache(monkeypatch, tmp_path):
    monkeypatch.setenv(plugin_cache.CACHE_DIR_ENV, str(tmp_path / "cache"))
    monkeypatch.setenv(plugin_cache.NO_CACHE_ENV, "0")
    yield tmp_path / "cache"
    sys.modules.pop("hri_fake_plugin_pkg", None)


def _out(capsys, *args: str) -> str:
    assert main(["list", *args]) == 0
    return capsys.readouterr().out


def _no_describe(group, name):
    raise AssertionError(f"{group} {name} was described, not read from the cache")


def test_warm_listing_is_the_same_and_describes_nothing(cache, capsys, monkeypatch):
    monkeypatch.setenv(plugin_cache.NO_CACHE_ENV, "1")
    fresh = [_out(capsys, *a) for a in ((), ("-v",), ("--json",))]
    monkeypatch.setenv(plugin_cache.NO_CACHE_ENV, "0")
    cold = [_out(capsys, *a) for a in ((), ("-v",), ("--json",))]
    assert len(list(cache.iterdir())) == 1
    monkeypatch.setattr(listing, "describe_plugin", _no_describe)
    warm = [_out(capsys, *a) for a in ((), ("-v",), ("--json",))]
    assert fresh == cold == warm
    n = sum(len(registry.names(f"hri.{k}")) for k in listing.KINDS)
    assert len(json.loads(warm[2])["learners"]) >= 10 and warm[1].count("\n") > n + 3


def test_warm_listing_imports_no_plugin_and_no_heavy_library(cache):
    code = (
        "import sys\nfrom hri.cli import main\nmain(['list', '-v'])\n"
        "heavy = ('numpy', 'gymnasium', 'pettingzoo', 'pydantic', 'tutors', 'agents', 'torch')\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & set(heavy)), file=sys.stderr)\n"
    )
    env = {**os.environ}
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        for _ in range(2)
    ]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert runs[0].stdout == runs[1].stdout and "combined" in runs[0].stdout
    assert "numpy" in runs[0].stderr  # the cold run described the plugins
    assert runs[1].stderr.strip() == "[]"


def _fake_plugin(tmp_path, monkeypatch, text: str):
    """A third-party tutor in package ``hri_fake_plugin_pkg`` behind an entry point."""
    _forget_plugin(monkeypatch)
    pkg = tmp_path / "site" / "hri_fake_plugin_pkg"
    pkg.mkdir(parents=True, exist_ok=True)
    (pkg / "__init__.py").write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))

    class FakeDist:
        name = "fake-plugin"

    class FakeEP:
        name, value, dist = "fake_tutor", "hri_fake_plugin_pkg:FakeTutor", FakeDist()

    real = registry.metadata.entry_points
    monkeypatch.setattr(
        registry.metadata,
        "entry_points",
        lambda group: (
            [*real(group=group), FakeEP()] if group == "hri.tutors" else real(group=group)
        ),
    )
    monkeypatch.setenv(registry.DISABLE_ENV, "0")
    return pkg / "__init__.py"


def _forget_plugin(monkeypatch):
    monkeypatch.delitem(sys.modules, "hri_fake_plugin_pkg", raising=False)
    monkeypatch.setattr(registry, "_cache", {})


TUTOR = textwrap.dedent(
    """
    from tutors.silent import Silent

    class FakeTutor(Silent):
        description = "{doc}"
    """
)


def test_an_edited_plugin_is_described_afresh(cache, capsys, tmp_path, monkeypatch):
    src = _fake_plugin(tmp_path, monkeypatch, TUTOR.format(doc="first version"))
    assert "fake_tutor" in _out(capsys, "tutors") and "first version" in _out(capsys, "tutors")
    src.write_text(TUTOR.format(doc="the second version, longer"))
    _forget_plugin(monkeypatch)
    out = _out(capsys, "tutors")
    assert "the second version, longer" in out and "first version" not in out


def test_a_plugin_that_fails_to_load_is_never_stored(cache, capsys, tmp_path, monkeypatch):
    fixed = TUTOR.format(doc="now it loads")
    broken = "raise ImportError('needs hri-fake[extra]')\n"
    src = _fake_plugin(tmp_path, monkeypatch, broken + "#" * (len(fixed) - len(broken) - 1) + "\n")
    assert "(cannot load: " in _out(capsys, "tutors")
    before = src.stat()
    src.write_text(fixed)  # the same size and modification time: only "errors are not kept" helps
    os.utime(src, ns=(before.st_atime_ns, before.st_mtime_ns))
    assert src.stat().st_size == before.st_size
    _forget_plugin(monkeypatch)
    out = _out(capsys, "tutors")
    assert "now it loads" in out and "cannot load" not in out


def test_another_environment_or_a_corrupt_file_is_not_used(cache, capsys, monkeypatch):
    first = _out(capsys, "-v")
    (path,) = cache.iterdir()
    calls = []
    real = listing.describe_plugin

    def counting(group, name):
        calls.append(name)
        return real(group, name)

    monkeypatch.setattr(listing, "describe_plugin", counting)
    monkeypatch.setattr(plugin_cache, "_environment_key", lambda: "another environment")
    assert _out(capsys, "-v") == first
    n = len(calls)
    assert n == sum(len(registry.names(f"hri.{k}")) for k in listing.KINDS)
    assert _out(capsys, "-v") == first and len(calls) == n  # stored again for the new one
    path.write_text("{not json")
    assert _out(capsys, "-v") == first and len(calls) == 2 * n


def test_no_home_directory_means_no_cache(capsys, monkeypatch, tmp_path):
    monkeypatch.delenv(plugin_cache.CACHE_DIR_ENV, raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv(plugin_cache.NO_CACHE_ENV, "0")
    monkeypatch.setattr(plugin_cache.os.path, "expanduser", lambda p: p)  # "~" stays "~"
    monkeypatch.chdir(tmp_path)
    assert "combined" in _out(capsys, "learners")
    assert list(tmp_path.iterdir()) == []  # no folder named "~" here
    assert plugin_cache.PluginCache().enabled is False
