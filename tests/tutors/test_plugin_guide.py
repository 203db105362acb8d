"""The plugin in docs/tutor-plugins.md is complete, registers from its entry point and passes."""

from __future__ import annotations

import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

from hri import registry
from hri.testing import check_tutor

GUIDE = Path(__file__).resolve().parents[2] / "docs" / "tutor-plugins.md"


def code_blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", GUIDE.read_text(), flags=re.S)


def plugin_source() -> str:
    blocks = [b for b in code_blocks("python") if b.startswith("# my_tutors/corrective.py")]
    assert len(blocks) == 1, "the guide must hold exactly one complete plugin"
    return blocks[0]


@pytest.fixture
def guide_plugin(tmp_path, monkeypatch):
    """The guide's plugin written out as the package ``my_tutors``."""
    package = tmp_path / "my_tutors"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "corrective.py").write_text(plugin_source())
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "_cache", {})
    yield
    for name in [m for m in sys.modules if m == "my_tutors" or m.startswith("my_tutors.")]:
        del sys.modules[name]


def test_the_guide_plugin_passes_check_tutor(guide_plugin):
    from my_tutors.corrective import Corrective

    check_tutor(Corrective)
    check_tutor(Corrective, "grid/sort-v0", params={"patience": 1})


def test_the_guide_plugin_behaves_as_described(guide_plugin):
    import numpy as np
    from my_tutors.corrective import Corrective

    tutor = Corrective(patience=2, blame_rate=1.0)
    tutor.reset(np.random.default_rng(0))
    obs = {"target": 3, "last_action_optimal": 2}
    first, second = tutor.act(obs), tutor.act(obs)
    assert first == {"point": 0, "gaze": 0, "feedback": 0, "demo": 0}  # blamed, not yet pointed
    assert second == {"point": 3, "gaze": 3, "feedback": 0, "demo": 0}
    assert tutor.act({"target": 3, "last_action_optimal": 1})["point"] == 0


def test_the_guide_entry_point_loads_the_plugin(guide_plugin, monkeypatch):
    toml = [b for b in code_blocks("toml") if "hri.tutors" in b]
    table = tomllib.loads(toml[0])["project"]["entry-points"]["hri.tutors"]
    assert table == {"corrective": "my_tutors.corrective:Corrective"}

    @dataclass
    class EntryPoint:
        name: str
        value: str
        dist: object

    @dataclass
    class Dist:
        name: str

    real = registry.metadata.entry_points
    ours = [EntryPoint(n, v, Dist("my-tutors")) for n, v in table.items()]
    monkeypatch.setattr(
        registry.metadata,
        "entry_points",
        lambda group: list(real(group=group)) + (ours if group == "hri.tutors" else []),
    )
    monkeypatch.delenv(registry.DISABLE_ENV, raising=False)
    cls = registry.load("hri.tutors", "corrective")
    assert cls.__name__ == "Corrective"
    assert registry.load("hri.tutors", "my_tutors.corrective:Corrective") is cls


def test_the_guide_package_layout_builds_installs_and_registers(tmp_path):
    """The guide's pyproject.toml and module, as laid out there, build into a wheel that
    installs (into a target folder: no network, no new venv) and registers the tutor."""
    import os
    import subprocess
    import zipfile

    pytest.importorskip("setuptools")
    pyproject = [b for b in code_blocks("toml") if b.startswith("# my-tutors/pyproject.toml")]
    assert len(pyproject) == 1, "the guide must give the plugin's complete pyproject.toml"
    root = tmp_path / "my-tutors"
    (root / "my_tutors").mkdir(parents=True)
    (root / "pyproject.toml").write_text(pyproject[0])
    (root / "my_tutors" / "__init__.py").write_text("")
    (root / "my_tutors" / "corrective.py").write_text(plugin_source())
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(
        [
            *pip,
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path / "dist"),
            str(root),
        ],
        check=True,
        timeout=300,
    )
    (wheel,) = (tmp_path / "dist").glob("my_tutors-0.1.0-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        assert "my_tutors/corrective.py" in names
        entry = zf.read("my_tutors-0.1.0.dist-info/entry_points.txt").decode()
        requires = zf.read("my_tutors-0.1.0.dist-info/METADATA").decode()
    assert "[hri.tutors]\ncorrective = my_tutors.corrective:Corrective" in entry
    assert "Requires-Dist: hri-sim" in requires
    site = tmp_path / "site"
    subprocess.run(
        [*pip, "install", "--no-deps", "--target", str(site), str(wheel)], check=True, timeout=300
    )
    env = {k: v for k, v in os.environ.items() if k != registry.DISABLE_ENV}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run(
        [sys.executable, "-m", "hri.cli", "list", "tutors"],
        capture_output=True, text=True, env=env, timeout=120, check=True, cwd=tmp_path,
    ).stdout  # fmt: skip
    assert "corrective" in out and "blames mistakes and points at the target" in out
