"""What ``hri run`` prints at the end: the scenario's figure of merit per run and across
runs, next to its references, and the tutors' effort by channel with units."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hri.numfmt import sig

__all__ = ["EFFORT_UNITS", "effort_of", "print_summary"]

#: the effort columns of ``hri run``'s table and summary.json, each with its unit
EFFORT_UNITS = {
    "demo_episodes": "demonstration episodes (episodes with at least one demonstrated step)",
    "demo_steps": "demonstrated steps (the episodes.csv column 'demos')",
    "pointing": "pointing gestures (steps with a point cue)",
    "gaze": "gaze cues (steps with a gaze cue)",
    "feedback_pos": "positive feedback signals",
    "feedback_neg": "negative feedback signals",
}
_SHORT = {
    "demo_episodes": "demo eps",
    "demo_steps": "demo steps",
    "pointing": "points",
    "gaze": "gazes",
    "feedback_pos": "fb+",
    "feedback_neg": "fb-",
}
#: at most this many runs get a line of their own (summary.json has them all)
MAX_LINES = 20


def _int(v: Any) -> int:
    try:
        return int(float(v))
    except (TypeError, ValueError):
        return 0


def effort_of(rows: list[dict[str, Any]]) -> dict[str, int]:
    """The tutors' effort in ``rows`` by :data:`EFFORT_UNITS` key."""
    out = dict.fromkeys(EFFORT_UNITS, 0)
    for r in rows:
        steps = _int(r.get("demos"))
        out["demo_steps"] += steps
        out["demo_episodes"] += int(steps > 0)
        for key in ("pointing", "gaze", "feedback_pos", "feedback_neg"):
            out[key] += _int(r.get(key))
    return out


def _reference_lines(metric: dict[str, Any]) -> list[str]:
    lines = []
    for ref in metric["reference"]:
        tol = "" if ref["tolerance"] is None else f" ± {sig(ref['tolerance'])}"
        verdict = {True: "within", False: "OUTSIDE", None: "drawn, not judged"}[ref["within"]]
        col = f" ({ref['column']})" if ref.get("column") else ""
        lines.append(
            f"  reference{col} {ref['label']}: {sig(ref['value'])}{tol}; "
            f"measured {sig(ref['figure'])} -> {verdict}"
        )
    return lines


def print_summary(sc: Any, summary: dict[str, Any], out: Path, rows: list[dict[str, Any]]) -> None:
    """Print the figure of merit per run and across runs, and the effort by channel."""
    metric = summary["metric"]
    success = metric["kind"] == "success"
    print(
        f"\n{sc.name}: {summary['runs']} run(s), {summary['episodes']} episodes "
        f"in {summary.get('seconds', '?')} s"
    )
    print(f"figure of merit: {metric['how']}")
    for column in metric.get("missing_columns") or []:
        known = sorted({k for r in rows for k in r})
        print(
            f"warning: metric column {column!r} is in no episode of these runs, so the figure "
            f"is '-'; the columns are: {', '.join(known)}"
        )
    by_run: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        by_run.setdefault(str(r.get("run_id")), []).append(r)
    name = "largest |learned - ref.|" if metric["kind"] == "values" else metric["label"]
    fig_head = "final success" if success else name[:40]
    width = max(24, len(fig_head))  # "online return per episode" was cut to "...per episod"
    head = f"{'run':28s} {fig_head:>{width}s}"
    if success:
        head += f" {'episodes to criterion':>22s}"
    head += "".join(f" {_SHORT[k]:>10s}" for k in EFFORT_UNITS)
    print(head)
    items = list(summary["per_run"].items())
    for run_id, s in items[:MAX_LINES]:
        line = f"{run_id:28s} {sig(metric['per_run'].get(run_id)):>{width}s}"
        if success:
            etc = s["episodes_to_criterion"]
            line += f" {('not reached' if etc is None else str(etc)):>22s}"
        eff = effort_of(by_run.get(run_id, []))
        line += "".join(f" {eff[k]:10d}" for k in EFFORT_UNITS)
        print(line)
    if len(items) > MAX_LINES:
        print(f"... and {len(items) - MAX_LINES} more run(s) in {out}/summary.json")
    interval = f" [{sig(metric['low'])}, {sig(metric['high'])}]" if metric["runs"] > 1 else ""
    print(
        f"{name}: {sig(metric['mean'])}{interval} "
        f"(mean over {metric['runs']} run(s)"
        + (", 95% bootstrap interval across seeds)" if interval else ")")
    )
    if success:
        med = summary["episodes_to_criterion_median"]
        print(
            f"median episodes to criterion {'not reached' if med is None else sig(med)} "
            f"({summary['runs_reaching_criterion']}/{summary['runs']} runs reached it; "
            "the smallest possible is 20, the window)"
        )
        budget = sc.budget.demo_episodes + sc.budget.practice_episodes
        if budget < 20:
            print(
                f"warning: a run has {budget} episodes, fewer than the criterion's window of "
                "20: no run can reach it (give budget.practice_episodes more)"
            )
    for line in _reference_lines(metric):
        print(line)
    print(f"results: {out}/episodes.csv, {out}/summary.json, {out}/learning_curve.png (+ .svg)")
