"""The local pool's warm workers: the forkserver preloads the study's plugins (hri.eval.warm)."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest
from test_eval import episodes  # every stored episode, sorted

from hri.eval import run_study, warm
from hri.eval.store import DB_NAME

SCENARIO = """
name = "warm"
[scene]
id = "grid/fetch-v0"
options = { layout = "open" }
[[tutors]]
id = "human"
[learner]
id = "combined"
[budget]
demo_episodes = 1
practice_episodes = 2
max_steps = 20
"""


def _study(tmp_path: Path, extra: str = "") -> Path:
    (tmp_path / "warm.toml").write_text(SCENARIO)
    spec = tmp_path / "study.toml"
    spec.write_text(f'name = "w"\nscenarios = ["warm.toml"]\nseeds = {{ n = 2 }}\n{extra}')
    return spec


def test_the_study_files_name_the_plugins_to_preload(tmp_path):
    extra = '[grid]\n"learner.id" = ["combined", "tabular"]\n"tutors.0.params.likelihood" = [0.5]\n'
    assert warm.plugins_of_study(_study(tmp_path, extra)) == [
        ("hri.learners", "combined"),
        ("hri.learners", "tabular"),
        ("hri.scenes", "grid/fetch-v0"),
        ("hri.tutors", "human"),
    ]
    assert warm.plugins_of_study(tmp_path / "missing.toml") == []  # validation reports it


@pytest.mark.skipif(warm.CONTEXT != "forkserver", reason="no forkserver on this platform")
def test_pool_workers_start_with_the_study_plugins_and_their_libraries_imported(tmp_path):
    out = tmp_path / "out"
    result = run_study(
        _study(tmp_path), out, workers=2, progress=False, run_fn="_fake_runs:preload_probe"
    )
    assert result.done == 2
    conn = sqlite3.connect(out / DB_NAME)
    summaries = [json.loads(s) for (s,) in conn.execute("SELECT summary_json FROM runs")]
    conn.close()
    # the combined learner declares its HMM libraries in worker_preload (hri.runner is not
    # probed: the probe's own module imports it, so it would be there in any worker)
    for key in ("had_agents.skills", "had_hmmlearn", "had_sklearn"):
        assert [s[key] for s in summaries] == [1.0] * 2, key


def test_one_worker_and_two_warm_workers_store_the_same_episodes(tmp_path):
    spec = _study(tmp_path)
    run_study(spec, tmp_path / "one", workers=1, progress=False)
    run_study(spec, tmp_path / "two", workers=2, progress=False)

    assert len(episodes(tmp_path / "one")) == 2 * 3
    assert episodes(tmp_path / "one") == episodes(tmp_path / "two")


def test_prefetch_imports_in_the_parent_while_a_pool_runs(tmp_path, monkeypatch):
    """``hri eval`` imports the report's modules while the pool runs; with one worker the runs
    share the parent, so nothing is prefetched there."""
    import sys

    site = tmp_path / "site"
    site.mkdir()
    for name in ("hri_probe_prefetch_a", "hri_probe_prefetch_b"):
        (site / f"{name}.py").write_text(
            "import threading\nTHREAD = threading.current_thread().name\n"
        )
    monkeypatch.syspath_prepend(str(site))
    for name in ("hri_probe_prefetch_a", "hri_probe_prefetch_b"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    spec = _study(tmp_path)
    run_study(spec, tmp_path / "one", workers=1, progress=False, prefetch=("hri_probe_prefetch_a",))
    assert "hri_probe_prefetch_a" not in sys.modules
    modules = ("hri_probe_prefetch_b", "no_such_module_for_prefetch")  # a bad one is skipped
    result = run_study(spec, tmp_path / "two", workers=2, progress=False, prefetch=modules)
    assert result.done == 2
    assert sys.modules["hri_probe_prefetch_b"].THREAD == "hri-prefetch"
    sys.modules.pop("hri_probe_prefetch_b")
