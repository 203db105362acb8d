"""The SQLite store of a study: ``DIR/study.sqlite``.

Tables::

    study     one row: name, spec path/text/json, spec_hash, created (UTC, ISO 8601)
    cells     the design cells in order: position, label, condition, scenario, params_json
    plan      every run the current spec asks for: run_id, position, cell, seed, scenario_json
    runs      every finished run: run_id, condition (the cell label), params_json, seed,
              status ('done' | 'failed'), error (traceback), log (the run's log
              warnings), summary_json, n_episodes,
              started, finished (Unix seconds), cpu_seconds, pid
    episodes  one row per episode of a done run: run_id, episode, then one column per
              key of the run function's rows, added as new keys appear
    episode_columns  the episode columns in the order the run function gives them
              (the order of ``episodes.csv`` and of ``hri run``'s CSV)

Only the parent process writes, in WAL mode, one transaction per finished run
(its ``runs`` row and all its episodes), so a process killed at any moment
leaves every run either fully recorded or absent: none lost, none doubled.
NaN values are stored as NULL and read back as NaN.

Integrity is checked, not assumed: an existing store that is empty, is not an
SQLite database or fails SQLite's ``quick_check`` is a one-line error saying how
to start over, and :meth:`Store.incomplete` finds done runs whose stored episode
count differs from their rows (they are run again on resume; ``hri eval --check``
reports them).
"""

from __future__ import annotations

import csv
import json
import math
import re
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from hri.errors import ScenarioError
from hri.eval.expand import Cell, Study

__all__ = ["DB_NAME", "Store"]

DB_NAME = "study.sqlite"
#: how a study's episodes.csv begins (see Store.export_csv)
STUDY_CSV_HEAD = b"run_id,condition,"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS study (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    name TEXT NOT NULL,
    spec_path TEXT NOT NULL,
    spec_text TEXT NOT NULL,
    spec_json TEXT NOT NULL,
    spec_hash TEXT NOT NULL,
    created TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS cells (
    position INTEGER PRIMARY KEY,
    label TEXT NOT NULL UNIQUE,
    condition TEXT NOT NULL,
    scenario TEXT NOT NULL,
    params_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS plan (
    run_id TEXT PRIMARY KEY,
    position INTEGER NOT NULL,
    cell TEXT NOT NULL,
    seed INTEGER NOT NULL,
    scenario_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    condition TEXT NOT NULL,
    params_json TEXT NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    error TEXT,
    log TEXT,
    summary_json TEXT,
    n_episodes INTEGER NOT NULL,
    started REAL,
    finished REAL,
    cpu_seconds REAL,
    pid INTEGER
);
CREATE TABLE IF NOT EXISTS episode_columns (
    position INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE
);
CREATE TABLE IF NOT EXISTS run_code (
    run_id TEXT PRIMARY KEY,
    code_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS episodes (
    run_id TEXT NOT NULL,
    episode INTEGER NOT NULL,
    PRIMARY KEY (run_id, episode)
);
"""

#: an episode column: any name a learner gives a statistic (``V[3]``, ``success rate (%)``), at most
#: 100 printable characters; always quoted in SQL (``_quote``), so no name can break a statement
_COLUMN_RE = re.compile(r"^[^\x00-\x1f\x7f]{1,100}$")
#: what an existing database must have to be opened as a study store
_REQUIRED = {
    "study": {"name", "spec_path", "spec_text", "spec_json", "spec_hash", "created"},
    "runs": {"run_id", "status", "n_episodes"},
    "plan": {"run_id", "position", "cell", "seed", "scenario_json"},
    "episodes": {"run_id", "episode"},
}


def _json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True, default=str)


def _spec_json(study: Study) -> str:
    return _json(study.spec.model_dump(mode="json", by_alias=True))


def _quote(column: str) -> str:
    return '"' + column.replace('"', '""') + '"'


def _sql_value(value: Any) -> Any:
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, (dict, list)):
        return _json(value)
    return value


class Store:
    """A study's SQLite database in ``out_dir`` (created if missing)."""

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.path = self.out_dir / DB_NAME

    def refuse_foreign_results(self) -> None:
        """A directory without a study store that holds results of another kind is refused
        before anything is written: ``hri run``'s (its ``run.json``), or an ``episodes.csv``
        or report that no study wrote (a study's CSV begins ``run_id,condition,``). What an
        earlier study left beside a store moved away is the study's to overwrite."""
        if self.path.exists() or not self.out_dir.is_dir():
            return
        csv = self.out_dir / "episodes.csv"
        try:
            with csv.open("rb") as fh:
                ours = fh.read(len(STUDY_CSV_HEAD)) == STUDY_CSV_HEAD
        except OSError:
            ours = False
        theirs = ["run.json"] if (self.out_dir / "run.json").exists() else []
        if not ours:
            theirs += [
                n
                for n in ("episodes.csv", "report.md", "report.html")
                if (self.out_dir / n).exists()
            ]
        if theirs:
            raise ScenarioError(
                f"{self.out_dir}: holds {', '.join(theirs)} but no {DB_NAME}: results that are "
                "not a study's, which a study would overwrite; choose another --out, or move "
                "them away"
            )

    # -- connection -------------------------------------------------------------------------
    #: seconds to wait for another process's lock on the store before giving up
    busy_timeout = 30.0

    def _unusable(self, why: str) -> ScenarioError:
        return ScenarioError(
            f"{self.path}: {why}; it is not a usable study store: move it away (or choose "
            "another --out) to start the study over"
        )

    def _check_schema(self, conn: sqlite3.Connection) -> None:
        """An existing database must be a study store (or empty) before anything writes to it."""
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if not tables:
            return
        for table, need in _REQUIRED.items():
            # a table may be missing only if a kill interrupted the schema's creation
            # (``study`` comes first); a table that exists must have our columns
            cols = {r[1] for r in conn.execute(f"PRAGMA table_info({table})")}
            if (cols or table == "study") and not need <= cols:
                conn.close()
                raise self._unusable(
                    f"is an SQLite database but not a study store (table {table!r} "
                    f"{'lacks ' + ', '.join(sorted(need - cols)) if cols else 'is missing'})"
                )

    def connect(self) -> sqlite3.Connection:
        """A connection in autocommit mode (transactions are explicit), WAL journal.

        An existing store is checked first: an empty file, a file that is not SQLite
        or a database that fails ``PRAGMA quick_check`` raises :class:`ScenarioError`.
        """
        existed = self.path.exists()
        if existed:
            if self.path.is_dir():
                raise self._unusable("is a directory")
            with self.path.open("rb") as fh:
                head = fh.read(16)
            if not head:
                raise self._unusable("is empty (0 bytes)")
            if head != b"SQLite format 3\x00":
                raise self._unusable("is not an SQLite database")
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ScenarioError(f"{self.out_dir}: cannot create it ({err.strerror})") from None
        try:
            conn = sqlite3.connect(self.path, isolation_level=None, timeout=self.busy_timeout)
            if existed:
                check = conn.execute("PRAGMA quick_check").fetchone()
                if check is None or check[0] != "ok":
                    conn.close()
                    raise self._unusable(f"fails SQLite's integrity check ({check and check[0]})")
                self._check_schema(conn)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")  # WAL + NORMAL: durable across a kill
            conn.executescript(_SCHEMA)
        except sqlite3.OperationalError as err:
            raise self._unreachable(err) from None
        except sqlite3.DatabaseError as err:
            raise self._unusable(f"cannot be read ({err})") from None
        return conn

    def _unreachable(self, err: sqlite3.OperationalError) -> ScenarioError:
        """A healthy store this process cannot use now: busy, or not writable. Not 'start
        over' (moving it away would throw the study away)."""
        text = str(err)
        if "locked" in text or "busy" in text:
            why = "is locked by another process (an hri eval or report still running, or a "
            why += "program holding it open); wait for it and run the command again"
        elif "readonly" in text or "unable to open" in text:
            why = f"cannot be opened for writing ({text}): is {self.out_dir} on a read-only "
            why += "file system, or not yours? Copy the directory somewhere writable"
        else:
            return self._unusable(f"cannot be read ({text})")
        return ScenarioError(f"{self.path}: {why}")

    @contextmanager
    def transaction(self, conn: sqlite3.Connection) -> Iterator[sqlite3.Connection]:
        conn.execute("BEGIN IMMEDIATE")
        try:
            yield conn
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        conn.execute("COMMIT")

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold ``DIR/study.lock`` so that two ``hri eval`` never run the same directory.

        An advisory ``flock``: the kernel releases it when the holder dies, even
        by SIGKILL, so a killed study never leaves a stale lock behind.
        """
        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise ScenarioError(f"{self.out_dir}: is a file, not a study directory")
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            fh = (self.out_dir / "study.lock").open("w")
        except OSError as err:
            raise ScenarioError(
                f"{self.out_dir}: cannot use it as the study directory ({err.strerror})"
            ) from None
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not on POSIX: no lock
            with fh:
                yield
            return
        with fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise ScenarioError(
                    f"{self.out_dir}: another 'hri eval' is running on this directory"
                ) from None
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def exists(self) -> bool:
        return self.path.exists()

    # -- writing ----------------------------------------------------------------------------
    def init_study(self, conn: sqlite3.Connection, study: Study, *, force: bool = False) -> None:
        """Record ``study``'s spec and plan; refuse a changed spec unless ``force``.

        A spec is changed when it plans other runs than the stored one (another
        set of run ids); a change of labels, comments or report settings only
        updates the stored spec. With ``force`` the plan is replaced; finished runs whose run id is still
        planned are kept, the others stay in ``runs`` but leave the study.
        """
        row = conn.execute("SELECT name, spec_path, spec_hash, created FROM study").fetchone()
        new_hash = study.plan_hash
        planned = {r[0] for r in conn.execute("SELECT run_id FROM plan")}
        new = {r.run_id for r in study.runs}
        same_spec = row is not None and row[2] == new_hash
        if same_spec and planned == new:  # (plan rows deleted behind our back: written again)
            # the same runs; the description or report settings may have changed
            with self.transaction(conn):
                conn.execute(
                    "UPDATE study SET spec_path = ?, spec_text = ?, spec_json = ?",
                    (str(study.path), study.text, _spec_json(study)),
                )
            return
        # Run ids digest each run's resolved scenario and seed: the same set of ids is the
        # same set of runs (only labels or cell order changed), so it needs no --force; the
        # same spec (hash) with a damaged plan is the same study too
        if row is not None and not force and planned != new and not same_spec:
            raise ScenarioError(
                f"{self.out_dir}: holds study '{row[0]}' from {row[1]} with a different spec "
                f"or scenarios than {study.path} ({len(new - planned)} runs new, "
                f"{len(planned - new)} no longer planned, {len(planned & new)} unchanged); "
                "use --force to update the study in place (finished runs that are still "
                "planned are kept) or choose another output directory"
            )
        # the creation time survives a forced update: it dates the study, not the spec
        stamp = row[3] if row is not None else datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
        with self.transaction(conn):
            conn.execute("DELETE FROM study")
            conn.execute(
                "INSERT INTO study VALUES (1, ?, ?, ?, ?, ?, ?)",
                (
                    study.spec.name,
                    str(study.path),
                    study.text,
                    _spec_json(study),
                    new_hash,
                    stamp,
                ),
            )
            conn.execute("DELETE FROM cells")
            conn.executemany(
                "INSERT INTO cells VALUES (?, ?, ?, ?, ?)",
                [
                    (i, c.label, c.condition, c.scenario, _json(c.params))
                    for i, c in enumerate(study.cells)
                ],
            )
            conn.execute("DELETE FROM plan")
            conn.executemany(
                "INSERT INTO plan VALUES (?, ?, ?, ?, ?)",
                [(r.run_id, r.index, r.cell.label, r.seed, _json(r.scenario)) for r in study.runs],
            )

    def _table_columns(self, conn: sqlite3.Connection) -> list[str]:
        return [r[1] for r in conn.execute("PRAGMA table_info(episodes)")]

    def episode_columns(self, conn: sqlite3.Connection) -> list[str]:
        """The episode columns in the run function's order (run_id and episode first if absent)."""
        named = [r[0] for r in conn.execute("SELECT name FROM episode_columns ORDER BY position")]
        head = [c for c in ("run_id", "episode") if c not in named]
        return head + named

    def record(
        self,
        conn: sqlite3.Connection,
        outcome: dict[str, Any],
        cell: Cell,
        seed: int,
        code: dict[str, str] | None = None,
    ) -> None:
        """Write one finished run (its ``runs`` row and every episode) in one transaction;
        ``code``: the digest of its plugins' files (:mod:`hri.code_digest`), kept in
        ``run_code``."""
        rows: list[dict[str, Any]] = outcome["rows"] if outcome["status"] == "done" else []
        run_id = outcome["run_id"]
        with self.transaction(conn):
            columns = self._table_columns(conn)
            named = {r[0] for r in conn.execute("SELECT name FROM episode_columns")}
            for row in rows:
                for key in row:
                    if key not in named:
                        if not isinstance(key, str) or not _COLUMN_RE.match(key):
                            raise ScenarioError(
                                f"run {run_id}: the episode column {key!r} cannot be stored: "
                                "expected a name of 1 to 100 printable characters (a learner's "
                                "stats() key)"
                            )
                        if key not in columns:
                            conn.execute(f"ALTER TABLE episodes ADD COLUMN {_quote(key)}")
                            columns.append(key)
                        conn.execute(
                            "INSERT INTO episode_columns (position, name) VALUES "
                            "((SELECT COALESCE(MAX(position), -1) + 1 FROM episode_columns), ?)",
                            (key,),
                        )
                        named.add(key)
            conn.execute("DELETE FROM episodes WHERE run_id = ?", (run_id,))
            conn.execute(
                "INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    run_id,
                    cell.label,
                    _json(cell.params),
                    seed,
                    outcome["status"],
                    outcome["error"],
                    outcome.get("log") or None,
                    _json(outcome["summary"]),
                    len(rows),
                    outcome["started"],
                    outcome["finished"],
                    outcome.get("cpu_seconds"),
                    outcome["pid"],
                ),
            )
            conn.execute("DELETE FROM run_code WHERE run_id = ?", (run_id,))
            if code:
                conn.execute("INSERT INTO run_code VALUES (?, ?)", (run_id, _json(code)))
            for i, row in enumerate(rows):
                values = dict(row)
                values["run_id"] = run_id
                values.setdefault("episode", i)
                keys = list(values)
                conn.execute(
                    f"INSERT INTO episodes ({', '.join(_quote(k) for k in keys)}) "
                    f"VALUES ({', '.join('?' * len(keys))})",
                    [_sql_value(values[k]) for k in keys],
                )

    # -- reading ----------------------------------------------------------------------------
    def incomplete(self, conn: sqlite3.Connection) -> list[tuple[str, int, int]]:
        """``(run_id, n_episodes recorded, episode rows found)`` of every planned done run
        whose rows do not match its recorded count (rows deleted or added behind our back)."""
        return conn.execute(
            "SELECT r.run_id, r.n_episodes, COUNT(e.episode) FROM runs r JOIN plan USING (run_id) "
            "LEFT JOIN episodes e USING (run_id) WHERE r.status = 'done' GROUP BY r.run_id "
            "HAVING COUNT(e.episode) != r.n_episodes ORDER BY r.run_id"
        ).fetchall()

    def run_code(self, conn: sqlite3.Connection) -> dict[str, dict[str, str]]:
        """Run id -> the digest of its plugins' files when it ran (runs from before this
        record, or with a damaged entry, are left out)."""
        out = {}
        for run_id, text in conn.execute("SELECT run_id, code_json FROM run_code"):
            try:
                code = json.loads(text)
            except (TypeError, ValueError):
                continue
            if isinstance(code, dict):
                out[run_id] = code
        return out

    def finished(self, conn: sqlite3.Connection) -> dict[str, str]:
        """Planned run id -> status, for every planned run that has finished."""
        return dict(
            conn.execute(
                "SELECT runs.run_id, runs.status FROM runs JOIN plan USING (run_id)"
            ).fetchall()
        )

    def study_row(self, conn: sqlite3.Connection) -> dict[str, Any]:
        cur = conn.execute("SELECT * FROM study")
        row = cur.fetchone()
        if row is None:
            raise ScenarioError(f"{self.out_dir}: no study recorded in {self.path}")
        study = dict(zip([d[0] for d in cur.description], row, strict=True))
        self._parsed(study["spec_json"], "study.spec_json")  # read again by the report
        return study

    def _parsed(self, text: Any, where: str) -> dict[str, Any]:
        """A JSON object stored in ``where`` (a table's column), or the store is unusable."""
        try:
            value = json.loads(text)
        except (TypeError, ValueError) as err:
            raise self._unusable(f"{where} is not valid JSON ({err})") from None
        if not isinstance(value, dict):
            raise self._unusable(f"{where} is not a JSON object")
        return value

    def cells(self, conn: sqlite3.Connection) -> list[dict[str, Any]]:
        cur = conn.execute(
            "SELECT label, condition, scenario, params_json FROM cells ORDER BY position"
        )
        return [
            {
                "label": lab,
                "condition": c,
                "scenario": s,
                "params": self._parsed(p, f"cells.params_json of cell {lab!r}"),
            }
            for lab, c, s, p in cur
        ]

    def runs(self, conn: sqlite3.Connection) -> list[dict[str, Any]]:
        """Every planned run in plan order, finished or not (``status`` None if not),
        with its resolved scenario dict."""
        cur = conn.execute(
            "SELECT plan.run_id, plan.cell, plan.seed, runs.status, runs.error, runs.summary_json, "
            "runs.n_episodes, runs.started, runs.finished, plan.scenario_json "
            "FROM plan LEFT JOIN runs USING (run_id) ORDER BY plan.position"
        )
        keys = [
            "run_id",
            "cell",
            "seed",
            "status",
            "error",
            "summary",
            "n_episodes",
            "started",
            "finished",
            "scenario",
        ]
        out = []
        for row in cur:
            d = dict(zip(keys, row, strict=True))
            run = d["run_id"]
            d["summary"] = (
                self._parsed(d["summary"], f"runs.summary_json of run {run!r}")
                if d["summary"]
                else {}
            )
            d["scenario"] = self._parsed(d["scenario"], f"plan.scenario_json of run {run!r}")
            out.append(d)
        return out

    def episodes(self, conn: sqlite3.Connection) -> tuple[list[str], list[tuple[Any, ...]]]:
        """Columns and rows of every episode of the planned done runs, in plan then episode order."""
        ordered = self.episode_columns(conn)
        select = ", ".join(f"e.{_quote(c)}" for c in ordered)
        cur = conn.execute(
            f"SELECT {select} FROM episodes e JOIN plan p USING (run_id) "
            "JOIN runs r USING (run_id) WHERE r.status = 'done' ORDER BY p.position, e.episode"
        )
        return ordered, [tuple(math.nan if v is None else v for v in row) for row in cur]

    def export_csv(self, conn: sqlite3.Connection, path: str | Path | None = None) -> Path:
        """Write every episode of the study to ``DIR/episodes.csv`` (NaN/missing as empty,
        as in ``hri run``'s CSV).

        Columns: ``run_id``, then the design: ``condition`` (the condition's name),
        ``cell`` (the cell's label) and one column per grid parameter (named by its
        key, e.g. ``tutors.0.params.consistency``), then the columns as ``hri run``
        writes them: the standard ones in their order, then the extra (learner
        statistics) columns sorted by name. So a study is analysed in pandas without
        opening the store: ``pd.read_csv(...).groupby(["condition", "cell"])``.
        """
        from hri.runner import COLUMNS  # the standard columns of `hri run`, in its order

        path = Path(path) if path is not None else self.out_dir / "episodes.csv"
        stored, rows = self.episodes(conn)
        columns = [c for c in COLUMNS if c in stored] + sorted(set(stored) - set(COLUMNS))
        order = [stored.index(c) for c in columns]
        cells = {c["label"]: c for c in self.cells(conn)}
        cell_of = {r["run_id"]: r["cell"] for r in self.runs(conn)}
        grid = list(
            self._parsed(self.study_row(conn)["spec_json"], "study.spec_json").get("grid", {})
        )
        design = ["condition", "cell", *(k for k in grid if k not in columns)]

        def design_of(run_id: Any) -> list[Any]:
            cell = cells.get(cell_of.get(run_id, ""), {})
            params = cell.get("params", {})
            return [cell.get("condition", ""), cell.get("label", "")] + [
                params.get(k, "") for k in design[2:]
            ]

        at = columns.index("run_id") + 1 if "run_id" in columns else 0
        rid = stored.index("run_id") if "run_id" in stored else None
        columns = columns[:at] + design + columns[at:]
        rows = [
            tuple(
                [row[i] for i in order[:at]]
                + design_of(row[rid] if rid is not None else None)
                + [row[i] for i in order[at:]]
            )
            for row in rows
        ]
        tmp = path.with_suffix(path.suffix + ".tmp")
        with tmp.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(columns)
            for row in rows:
                writer.writerow(["" if isinstance(v, float) and math.isnan(v) else v for v in row])
        tmp.replace(path)
        return path
