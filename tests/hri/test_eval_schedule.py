"""The pool's order of runs: one of each cell first, then the longest measured cells."""

from __future__ import annotations

from hri.eval.schedule import LongestFirst


def _tasks(cells: dict[str, int]) -> list[dict]:
    return [{"run_id": f"{c}-{s}", "cell": c} for c, n in cells.items() for s in range(n)]


def _finish(queue: LongestFirst, task: dict, cost: float) -> None:
    queue.finished(task, {"cpu_seconds": cost, "started": 0.0, "finished": 0.0})


def test_one_run_of_each_cell_then_the_most_expensive_cells():
    q = LongestFirst(_tasks({"short": 3, "long": 3, "mid": 3}))
    firsts = [q.pop() for _ in range(3)]
    assert [t["run_id"] for t in firsts] == ["short-0", "long-0", "mid-0"]  # plan order
    for task, cost in zip(firsts, (0.1, 5.0, 1.0), strict=True):
        _finish(q, task, cost)
    order = [q.pop()["run_id"] for _ in range(len(q))]
    assert order == ["long-1", "long-2", "mid-1", "mid-2", "short-1", "short-2"]


def test_a_cell_still_running_goes_before_measured_ones():
    q = LongestFirst(_tasks({"a": 2, "b": 2}))
    a0, b0 = q.pop(), q.pop()
    _finish(q, b0, 0.5)  # a-0 still running: it is taking longer than b-0
    assert q.pop()["run_id"] == "a-1"
    _finish(q, a0, 0.2)
    assert [q.pop()["run_id"] for _ in range(len(q))] == ["b-1"]


def test_a_task_put_back_is_taken_again_first_and_nothing_is_lost():
    tasks = _tasks({"x": 4, "y": 1})
    q = LongestFirst(tasks)
    t = q.pop()
    q.put_back(t)
    assert q.pop() is t
    _finish(q, t, 1.0)
    rest = [q.pop() for _ in range(len(q))]
    assert sorted(r["run_id"] for r in [t, *rest]) == sorted(r["run_id"] for r in tasks)
    assert len(q) == 0 and not q


def test_a_failed_run_without_cpu_time_is_costed_by_its_wall_time():
    q = LongestFirst(_tasks({"a": 2, "b": 2}))
    a0, b0 = q.pop(), q.pop()
    q.finished(a0, {"cpu_seconds": None, "started": 10.0, "finished": 13.0})
    _finish(q, b0, 1.0)
    assert q.pop()["run_id"] == "a-1"
