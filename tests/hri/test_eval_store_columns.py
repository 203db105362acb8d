"""The study store keeps whatever a learner names its statistics, quoted, and refuses clearly."""

from __future__ import annotations

import pytest

from hri.errors import ScenarioError
from hri.eval.expand import Cell
from hri.eval.store import Store, _quote

CELL = Cell(label="c", condition="c", scenario="s.toml", params={"condition": "c"})


def _outcome(run_id: str, rows: list[dict]) -> dict:
    return {
        "run_id": run_id, "status": "done", "error": None, "rows": rows, "summary": {},
        "started": 0.0, "finished": 1.0, "cpu_seconds": 1.0, "pid": 1,
    }  # fmt: skip


def test_statistic_names_that_are_not_identifiers_are_stored_and_read_back(tmp_path):
    store = Store(tmp_path)
    conn = store.connect()
    names = ["V[3]", "success rate (%)", 'say "hi"; DROP TABLE runs', "Δ trust"]
    store.record(conn, _outcome("r0", [{n: float(i) for i, n in enumerate(names)}]), CELL, 0)
    assert store.episode_columns(conn)[2:] == names  # after run_id, episode; in the run's order
    for i, n in enumerate(names):
        assert conn.execute(f"SELECT {_quote(n)} FROM episodes").fetchone() == (float(i),)
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 1  # the table survived


@pytest.mark.parametrize("bad", ["", "line\nbreak", "x" * 101])
def test_an_unstorable_name_is_a_clear_error_and_earlier_runs_stay(tmp_path, bad):
    store = Store(tmp_path)
    conn = store.connect()
    store.record(conn, _outcome("r0", [{"success": 1.0}]), CELL, 0)
    with pytest.raises(ScenarioError, match=r"run r1: the episode column .* cannot be stored"):
        store.record(conn, _outcome("r1", [{bad: 1.0}]), CELL, 1)
    assert [r[0] for r in conn.execute("SELECT run_id FROM runs")] == ["r0"]
