"""What ``hri run`` writes: ``episodes.csv``, ``summary.json``, ``run.json`` and a plot.

A run directory keeps what it made. :class:`RunDir` holds ``DIR/.hri-run.lock``
(an advisory ``flock``, released by the kernel even on SIGKILL) while a run is
writing, so two ``hri run`` never share a directory; it records in ``run.json``
which scenario (a digest of everything but ``seeds`` and ``output``) and which
finished runs the directory holds, so running again resumes (finished runs are
kept, the others run) and a changed scenario is refused unless ``--force``.
Every file but ``episodes.csv`` is written to a temporary name and renamed;
``episodes.csv`` grows by appending a finished run's rows, and ``run.json``
(renamed last) records the file's size, so rows an interrupt left beyond it are
dropped when the directory is opened again: at any moment each run is either
fully recorded or absent.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from hri.code_digest import changed_plugins, plugin_code, plugins_of_scenario
from hri.errors import HRIError
from hri.plots import STYLE, bootstrap_band, plot_learning_curve, plot_metric
from hri.runner import COLUMNS

__all__ = [
    "MANIFEST",
    "STYLE",
    "RunDir",
    "bootstrap_band",
    "in_seed_order",
    "plot_learning_curve",
    "plot_metric",
    "scenario_digest",
    "summarise",
    "write_atomic",
]

#: the file that says which scenario and which finished runs a run directory holds
MANIFEST = "run.json"
LOCK = ".hri-run.lock"
_FILES = ("episodes.csv", "summary.json", "learning_curve.png", MANIFEST)


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``."""
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with tmp.open("wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def scenario_digest(scenario: Any) -> str:
    """A digest of what changes a run's episodes: the scenario without ``seeds``, ``output``
    and ``metric`` (how results are judged, not what they are)."""
    data = scenario.model_dump(mode="json", exclude={"seeds", "output", "metric"})
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _fields(rows: list[dict[str, Any]]) -> list[str]:
    """The CSV columns: the standard ones in order, then the extra ones sorted by name."""
    return [*COLUMNS, *sorted({k for r in rows for k in r} - set(COLUMNS))]


def _csv_text(rows: list[dict[str, Any]], fields: list[str], header: bool = True) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, restval="", lineterminator="\n")
    if header:
        w.writeheader()
    # a missing value is an empty field, as in a study's episodes.csv (pandas reads it as NaN)
    w.writerows(
        {k: "" if isinstance(v, float) and math.isnan(v) else v for k, v in r.items()} for r in rows
    )
    return buf.getvalue()


class RunDir:
    """The output directory of ``hri run``: lock, resume, refuse a changed scenario.

    Use :meth:`check` before anything runs (it writes nothing), then, inside
    :meth:`lock`, :meth:`open` (reads what the directory holds) and :meth:`add`
    after every finished run.
    """

    def __init__(self, out: Path, scenario: Any, *, force: bool = False) -> None:
        self.out = Path(out)
        self.scenario = scenario
        self.force = force
        self.digest = scenario_digest(scenario)
        #: the SHA-256 of each plugin's source (hri.code_digest), recorded in run.json
        self.code = plugin_code(plugins_of_scenario(scenario))
        self.rows: list[dict[str, Any]] = []
        self.per_run: dict[str, dict[str, Any]] = {}
        self.seeds: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        #: the columns and size of episodes.csv as run.json last recorded them
        self.fields: list[str] | None = None
        self.csv_bytes = 0
        #: messages about what was found (runs kept, runs to redo), for the user
        self.notes: list[str] = []

    def check(self) -> None:
        """Refuse an output path that cannot hold results, before anything is written."""
        out = self.out
        if "\x00" in str(out):
            raise HRIError(f"{out!r}: an output directory cannot contain a NUL character")
        if out.exists() and not out.is_dir():
            raise HRIError(f"{out}: output directory is a file; choose another --out")
        if (out / "study.sqlite").exists():  # --force replaced a study's episodes.csv
            raise HRIError(
                f"{out}: holds a study (study.sqlite, written by hri eval); hri run does not "
                "write into a study's directory, even with --force: choose another --out"
            )
        parent = next((p for p in [out, *out.parents] if p.exists()), Path("."))
        if not parent.is_dir():
            raise HRIError(f"{out}: {parent} is a file, not a directory; choose another --out")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise HRIError(f"{out}: {parent} is not writable; choose another --out")

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold ``DIR/.hri-run.lock``: a second ``hri run`` on this directory is refused.

        A directory this call created and that holds nothing but the lock when it ends
        (the first run failed or was interrupted) is removed again."""
        made = [p for p in [self.out, *self.out.parents] if not p.exists()]
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            fh = (self.out / LOCK).open("w")
        except OSError as exc:
            raise HRIError(f"{self.out}: cannot write there ({exc.strerror})") from None
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            fcntl = None
        with fh:
            if fcntl is not None:
                try:
                    fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    raise HRIError(
                        f"{self.out}: another 'hri run' is writing to this directory; "
                        "wait for it or choose another --out"
                    ) from None
            try:
                yield
            finally:
                if made and [p.name for p in self.out.iterdir()] == [LOCK]:
                    (self.out / LOCK).unlink()
                    for p in made:  # deepest first
                        try:
                            p.rmdir()
                        except OSError:
                            break
                if fcntl is not None:
                    fcntl.flock(fh, fcntl.LOCK_UN)

    def open(self) -> None:
        """Read the runs the directory holds; refuse one made by another scenario."""
        manifest = self.out / MANIFEST
        present = [f for f in _FILES if (self.out / f).exists()]
        if not manifest.exists():
            if present and not self.force:
                raise HRIError(
                    f"{self.out}: holds {', '.join(present)} but no {MANIFEST} (not written by "
                    "this version of 'hri run'); use --force to replace them or choose another --out"
                )
            return
        try:
            data = json.loads(manifest.read_text(encoding="utf-8"))
            digest, runs = data["scenario_digest"], dict(data["runs"])
        except (OSError, ValueError, KeyError, TypeError) as exc:
            if self.force:
                return
            raise HRIError(
                f"{manifest}: unreadable ({type(exc).__name__}: {exc}); use --force to replace "
                "the results or choose another --out"
            ) from None
        if digest != self.digest:
            if self.force:
                self.notes.append(
                    f"--force: replacing the results of scenario {data.get('name')!r}"
                )
                return
            raise HRIError(
                f"{self.out}: holds {len(runs)} run(s) of another version of scenario "
                f"{data.get('name')!r} (from {data.get('source')}): the scene, tutors, learner "
                "or budget differ; use --force to replace them or choose another --out"
            )
        edited = changed_plugins(data.get("code"), self.code)
        if edited and runs:
            if self.force:
                self.notes.append(
                    f"--force: running again the runs of earlier code of {', '.join(edited)}"
                )
                return
            raise HRIError(
                f"{self.out}: holds {len(runs)} run(s) made by other code of "
                + ", ".join(edited)
                + " (its source changed since): use --force to run them again with "
                "this code, or choose another --out"
            )
        by_run: dict[str, list[dict[str, Any]]] = defaultdict(list)
        path = self.out / "episodes.csv"
        recorded = data.get("csv_bytes")
        try:
            with path.open("rb") as raw:  # only what run.json vouches for
                text = raw.read(recorded if isinstance(recorded, int) else -1).decode("utf-8")
            for row in csv.DictReader(io.StringIO(text, newline="")):
                by_run[row.get("run_id", "")].append({k: v for k, v in row.items() if v != ""})
        except FileNotFoundError:
            pass
        except (OSError, csv.Error, UnicodeDecodeError) as exc:
            raise HRIError(f"{path}: unreadable ({exc}); use --force") from None
        clean = path.exists() and path.stat().st_size == recorded
        for run_id, info in runs.items():
            rows = by_run.get(run_id, [])
            if len(rows) != info.get("episodes"):
                self.notes.append(
                    f"{run_id}: episodes.csv holds {len(rows)} of its {info.get('episodes')} "
                    "episodes; running it again"
                )
                clean = False
                continue
            self.rows.extend(rows)
            self.per_run[run_id] = info["summary"]
            self.seeds[run_id] = int(info["seed"])
            self.counts[run_id] = len(rows)
        if self.per_run:
            self.notes.insert(0, f"{self.out}: resuming: {len(self.per_run)} finished run(s) kept")
        if clean:
            self.fields = _fields(self.rows)
            self.csv_bytes = recorded
        elif self.per_run:  # rows an interrupt left, or a run to redo: rewrite what is kept
            self._write_all()
            self._write_manifest()

    def done(self, run_id: str) -> bool:
        return run_id in self.per_run

    def add(self, run_id: str, seed: int, rows: list[dict[str, Any]], summary: dict) -> None:
        """Record one finished run: episodes.csv, summary.json, then run.json (atomically)."""
        self.rows.extend(rows)
        path = self.out / "episodes.csv"
        if self.fields is not None and _fields(rows) == self.fields and path.exists():
            with path.open("ab") as fh:
                fh.seek(0, os.SEEK_END)
                intact = fh.tell() == self.csv_bytes
                if intact:
                    fh.write(_csv_text(rows, self.fields, header=False).encode("utf-8"))
                    fh.flush()
                    os.fsync(fh.fileno())
                    self.csv_bytes = fh.tell()
            if not intact:  # changed behind our back: write it whole again
                self._write_all()
        else:  # the first run, or a new column: the whole file again
            self._write_all()
        self.per_run[run_id] = summary
        self.seeds[run_id] = seed
        self.counts[run_id] = len(rows)
        self.write_summary(summarise(self.rows, self.per_run))
        self._write_manifest()  # the commit point: the run now counts as finished

    def _write_all(self) -> None:
        self.fields = _fields(self.rows)
        text = _csv_text(self.rows, self.fields).encode("utf-8")
        write_atomic(self.out / "episodes.csv", text)
        self.csv_bytes = len(text)

    def _write_manifest(self) -> None:
        manifest = {
            "format": "hri-run",
            "version": 1,
            "name": self.scenario.name,
            "source": self.scenario.source,
            "scenario_digest": self.digest,
            "code": self.code,
            "csv_bytes": self.csv_bytes,
            "runs": {
                rid: {"seed": self.seeds[rid], "episodes": self.counts[rid], "summary": s}
                for rid, s in self.per_run.items()
            },
        }
        write_atomic(self.out / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True) + "\n")

    def write_summary(self, summary: dict[str, Any]) -> None:
        write_atomic(
            self.out / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n"
        )


def _seed_order(row: dict[str, Any]) -> tuple[int, str, int]:
    try:
        seed = int(row.get("seed", 0))
    except (TypeError, ValueError):
        seed = 0
    try:
        episode = int(row.get("episode", 0))
    except (TypeError, ValueError):
        episode = 0
    return seed, str(row.get("run_id", "")), episode


def in_seed_order(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` by seed, run and episode: what is summed and resampled across runs must
    not depend on the order the runs finished in (a resumed directory reads them back as
    run.json sorts its keys: s0, s1, s10, ...), so the same rows give the same figures."""
    return sorted(rows, key=_seed_order)


def summarise(
    rows: list[dict[str, Any]], run_summaries: dict[str, dict], metric: Any = None
) -> dict[str, Any]:
    """Across seeds: mean final success, median episodes to criterion, and the scenario's
    figure of merit (``metric``, a :class:`hri.merit.Metric`; default: success) with its
    references (``hri.merit.evaluate``). Runs are taken in seed order (:func:`in_seed_order`)."""
    from hri.merit import Metric, evaluate
    from hri.run_summary import EFFORT_UNITS, effort_of

    rows = in_seed_order(rows)
    rank = {}
    for r in rows:
        rank.setdefault(str(r.get("run_id", "")), len(rank))
    run_summaries = dict(
        sorted(run_summaries.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0]))
    )
    per_run_rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        per_run_rows[str(r.get("run_id", ""))].append(r)
    for run_rows in per_run_rows.values():
        run_rows.sort(key=lambda r: int(r["episode"]))
    finals = [s["final_success_rate"] for s in run_summaries.values()]
    etcs = [s["episodes_to_criterion"] for s in run_summaries.values()]
    reached = [e for e in etcs if e is not None]
    return {
        "runs": len(run_summaries),
        "episodes": len(rows),
        "final_success_rate_mean": float(np.mean(finals)) if finals else math.nan,
        "episodes_to_criterion_median": float(np.median(reached)) if reached else None,
        "runs_reaching_criterion": len(reached),
        "criterion": "success rate >= 0.95 over a 20-episode window (demonstration episodes count)",
        "per_run": run_summaries,
        "metric": evaluate(metric or Metric(), dict(per_run_rows)),
        "effort": effort_of(rows),
        "effort_units": EFFORT_UNITS,
    }
