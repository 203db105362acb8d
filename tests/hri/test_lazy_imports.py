"""``import hri``, ``hri --help`` and ``hri list`` import no heavy library (issue 12).

Each check runs in a fresh interpreter and reads ``sys.modules`` afterwards: an import
at the top of any plugin module (a deep learner's torch, the tabletop's pybullet, the
IRL learners' scipy) shows up here.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from hri.lazy import lazy_module

HEAVY = ("torch", "pybullet", "matplotlib", "scipy.stats", "scipy.special", "scipy.optimize")

PROBE = """
import contextlib, io, json, sys
{code}
print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))
"""


def _heavy_after(code: str) -> list[str]:
    out = subprocess.run(
        [sys.executable, "-c", PROBE.format(code=code, heavy=HEAVY)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


CLI = (
    "from hri.cli import main\n"
    "with contextlib.redirect_stdout(io.StringIO()) as buf:\n"
    "    status = main({argv!r})\n"
    "assert status == 0 and {expect!r} in buf.getvalue(), buf.getvalue()\n"
)


def test_import_hri_imports_no_heavy_library_and_not_the_scenes():
    code = "import hri\nassert 'gymnasium' not in sys.modules and 'pettingzoo' not in sys.modules"
    assert _heavy_after(code) == []


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        (["list"], "deep_maxent_irl_grid"),
        (["list", "-v"], "hidden (list of ints"),  # the deep learners' parameter schemas
        (["list", "scenes", "-v"], "tabletop/pick-place-v0"),
    ],
)
def test_hri_list_reads_plugin_metadata_without_heavy_libraries(argv, expect):
    assert _heavy_after(CLI.format(argv=argv, expect=expect)) == []


def test_hri_help_imports_no_heavy_library():
    code = (
        "from hri.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        main(['--help'])\n    except SystemExit as exc:\n"
        "        assert exc.code == 0\n"
    )
    assert _heavy_after(code) == []


def test_the_heavy_library_loads_when_a_deep_learner_is_used():
    code = (
        "import numpy as np\nfrom hri.make import make\nfrom hri import registry\n"
        "scene = make('classic/cliff-walking-v0')\n"
        "learner = registry.load('hri.learners', 'dqn')()\n"
        "learner.setup(scene.observation_space('robot'), scene.action_space('robot'),"
        " np.random.default_rng(0))\n"
    )
    assert _heavy_after(code) == ["torch"]


def test_lazy_module_imports_at_first_attribute_and_runs_its_hook_once():
    calls = []
    mod = lazy_module("json", before=lambda: calls.append(1))
    assert "not imported yet" in repr(mod) and calls == []
    assert mod.dumps([1]) == "[1]" and mod.loads("2") == 2
    assert calls == [1] and "imported" in repr(mod)
    with pytest.raises(AttributeError):
        _ = mod.no_such_name
