"""Demonstrations from CSV files, as other labs' recorders write them.

A recording exported from a robot (a ROS bag through ``rostopic echo -p``, a motion-capture
tool, a spreadsheet) is most often a CSV table: a header row, one row per sample, a time
column, and gaps where a sensor dropped out. :func:`load_csv_demos` reads such tables into
the arrays :func:`~agents.imitation.demos.load_demos` returns, so ``hri segment`` and
:class:`~agents.imitation.segmentation.HMMSegmenter` take them as they take ``.npz`` files:

- **one file, one demonstration**; a directory of tables (``.csv``, ``.tsv``, ``.txt``) is
  one demonstration per file, in name order; a ``demo`` column splits one file into several (by its value, in the
  order they first appear);
- **a time column** is optional: ``time``, ``t``, ``timestamp``, ``stamp``, ``sec``,
  ``secs`` or ``seconds``, or ROS's ``%time`` (nanoseconds), with a unit after ``_``, in
  brackets or in parentheses (``time_ms``, ``timestamp [us]``, ``t (ns)``; seconds
  without one). With one, samples taken at irregular times are resampled by linear interpolation onto a
  uniform time base at the recording's median interval (the HMM's state durations count
  steps, so unevenly spaced samples would distort them); without one the rows are taken as
  evenly spaced;
- **one** time column: two (``time`` and ``t``) are refused, and a feature that only
  increases under a clock-like name (``elapsed_time``, ``frame``) is warned of: it is not
  read as the time, so it would be segmented as a steadily moving position;
- **a phase column** (``phase``) holds ground-truth labels (integers) for scoring; it is
  never a feature;
- **empty cells** and ``nan`` are dropouts: filled by linear interpolation between the
  samples on either side (the nearest sample at either end), and counted in the
  metadata's ``filled``; a feature with no value at all in a demonstration is refused;
- a **discrete column** (a few whole-number levels: a grid cell, a gripper's open/closed)
  is never interpolated: gaps and resampled steps hold the last sample's value, as a
  value between two cells is no cell (phases likewise);
- every other column is a feature and must be numeric;
- **the delimiter** is found from the file (comma, semicolon or tab). Where it is not a
  comma, a **decimal comma** is read as a decimal point (``0,25`` as 0.25), as
  spreadsheets in many locales export tables (``;``-separated, decimal commas).

Anything else -- no header, a non-numeric cell, a time that goes backwards, a table too
large -- is a :class:`~agents.imitation.demos.DemoFileError` naming the file, the row and
the column.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from agents.imitation.demos import MAX_DEMO_FEATURES, MAX_DEMO_VALUES, MAX_DEMOS, DemoFileError

__all__ = ["TABLE_SUFFIXES", "TIME_COLUMNS", "TIME_UNITS", "load_csv_demos", "time_unit"]

#: file names read as text tables (a directory of them: one demonstration per file)
TABLE_SUFFIXES = (".csv", ".tsv", ".txt")

#: names a time column may have, case-insensitive (then an optional unit, see time_unit)
TIME_COLUMNS = ("time", "t", "timestamp", "stamp", "sec", "secs", "seconds")
#: a time column's unit -> seconds
TIME_UNITS = {
    "s": 1.0,
    "sec": 1.0,
    "secs": 1.0,
    "ms": 1e-3,
    "msec": 1e-3,
    "us": 1e-6,
    "usec": 1e-6,  # MAVLink / PX4 logs: time_usec
    "\u00b5s": 1e-6,  # micro sign
    "\u03bcs": 1e-6,  # Greek mu
    "ns": 1e-9,
    "nsec": 1e-9,
    "min": 60.0,
}
_TIME_NAME = re.compile(
    "^(?P<name>" + "|".join(TIME_COLUMNS) + ")"
    r"(?:_(?P<u1>[a-z\u00b5\u03bc]+)|\s*[\[(]\s*(?P<u2>[a-z\u00b5\u03bc]+)\s*[\])])?$"
)
_MISSING = {"", "nan", "na", "n/a", "null", "none"}
#: a whole-number column with more distinct values than this is a measurement, not a level
_MAX_LEVELS = 32
#: resampling never makes more than this many steps out of one sample
_MAX_UPSAMPLE = 50


def time_unit(name: str) -> float | None:
    """Seconds per unit of a column named ``name`` if it is a time column, else None.

    >>> time_unit("Time"), time_unit("timestamp_ms"), time_unit("t [us]"), time_unit("%time")
    (1.0, 0.001, 1e-06, 1e-09)
    >>> time_unit("x"), time_unit("time_zone")
    (None, None)
    """
    name = name.strip().lower()
    if name == "%time":  # rostopic echo -p: the receipt time in nanoseconds
        return 1e-9
    m = _TIME_NAME.match(name)
    if m is None:
        return None
    unit = m["u1"] or m["u2"]
    return 1.0 if unit is None else TIME_UNITS.get(unit)


def _where(path: Path, row: int | None = None, column: str | None = None) -> str:
    parts = [str(path)]
    if row is not None:
        parts.append(f"row {row}")
    if column is not None:
        parts.append(f"column {column!r}")
    return ": ".join(parts)


def _bad(where: str, why: str) -> DemoFileError:
    return DemoFileError(
        f"{where}: {why}; expected a CSV table with a header row, numeric feature columns, "
        "and optionally 'time' (s), 'phase' (integer) and 'demo' columns (docs/demonstrations.md)"
    )


def _csv_files(path: Path) -> list[Path]:
    if path.is_dir():
        files = sorted(
            p for p in path.iterdir() if p.suffix.lower() in TABLE_SUFFIXES and p.is_file()
        )
        if not files:
            raise _bad(str(path), "the directory holds no .csv, .tsv or .txt file")
        if len(files) > MAX_DEMOS:
            raise _bad(str(path), f"{len(files)} table files; at most {MAX_DEMOS}")
        return files
    return [path]


def _read_table(path: Path) -> tuple[list[str], list[list[str]], str]:
    """The header, the rows and the delimiter of one table (" " for a whitespace table)."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            sample = fh.read(4096)
            fh.seek(0)
            delimiter = _delimiter(sample)
            if delimiter == " ":  # columns aligned by runs of spaces (numpy.savetxt)
                rows = [line.split() for line in fh if line.strip()]
                rows[0] = _header_line(" ".join(rows[0])).split()
            else:
                dialect = type("Table", (csv.excel,), {"delimiter": delimiter})
                rows = [r for r in csv.reader(fh, dialect) if any(c.strip() for c in r)]
    except UnicodeDecodeError:
        raise _bad(str(path), "not a text file (UTF-8)") from None
    except (OSError, csv.Error) as exc:
        raise _bad(str(path), f"cannot be read ({exc})") from None
    if not rows:
        raise _bad(str(path), "the file is empty")
    header = [c.strip() for c in rows[0]]
    if all(_is_number(c, delimiter) for c in header):
        raise _bad(_where(path, 1), "the first row is numbers, not a header of column names")
    if len(set(header)) != len(header) or "" in header:
        raise _bad(_where(path, 1), f"the header {header} has an empty or repeated column name")
    return header, rows[1:], delimiter


def _delimiter(sample: str) -> str:
    """The table's separator, read from its first line (the header): the one of tab,
    semicolon and comma it holds most outside quotes, on a tie in that order (a column name
    holds a comma more often than a semicolon; the data rows may hold decimal commas). If
    the line is numbers under one of them, that one (a table without a header, refused as
    such). Runs of spaces where the line has none of them but several names (numpy.savetxt);
    else one column (a semicolon: no cell holds one, and decimal commas are read)."""
    first = next((line for line in sample.splitlines() if line.strip()), "")
    bare = re.sub(r'"[^"]*"', "", first)  # a quoted name's commas separate nothing
    order = ("\t", ";", ",")
    counts = {d: bare.count(d) for d in order}
    for d in order:
        if counts[d] and all(_is_number(c.strip().strip('"'), d) for c in first.split(d)):
            return d
    best = max(order, key=counts.__getitem__)  # the first of the most frequent
    if counts[best]:
        return best
    return " " if len(_header_line(first).split()) > 1 else ";"


def _header_line(line: str) -> str:
    """A header line without the comment mark numpy.savetxt writes before it ("# x y")."""
    return line.lstrip().removeprefix("#").strip() if line.lstrip().startswith("#") else line


_DECIMAL_COMMA = re.compile(r"^[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?$")


def _decimal_comma(text: str) -> float | None:
    """``text`` with a decimal comma (``-0,25``, ``1,5e-3``) as a float; None if it is not one."""
    return float(text.replace(",", ".")) if _DECIMAL_COMMA.match(text) else None


def _is_number(text: str, delimiter: str = ",") -> bool:
    try:
        float(text)
    except ValueError:
        return delimiter != "," and _decimal_comma(text) is not None
    return True


def _parse(
    path: Path, header: list[str], rows: list[list[str]], delimiter: str = ","
) -> np.ndarray:
    """Every cell as a float (NaN where missing); non-numeric cells named. Where the
    delimiter is not a comma, one comma in a number is its decimal point."""
    decimal_comma = delimiter != ","
    if len(rows) * len(header) > MAX_DEMO_VALUES:
        raise _bad(str(path), f"more than {MAX_DEMO_VALUES} values")
    table = np.full((len(rows), len(header)), np.nan)
    for i, row in enumerate(rows):
        if len(row) != len(header):
            raise _bad(
                _where(path, i + 2), f"{len(row)} cells, but the header names {len(header)} columns"
            )
        for j, cell in enumerate(row):
            text = cell.strip()
            if text.lower() in _MISSING:
                continue
            try:
                value = float(text)
            except ValueError:
                value = _decimal_comma(text) if decimal_comma else None
            if value is None:
                raise _bad(_where(path, i + 2, header[j]), f"{text[:40]!r} is not a number")
            if math.isinf(value):
                raise _bad(_where(path, i + 2, header[j]), "an infinite value")
            table[i, j] = value
    return table


def _discrete(x: np.ndarray) -> np.ndarray:
    """Columns of a few whole-number levels (a grid cell, a gripper state): at most
    :data:`_MAX_LEVELS` distinct values, and at most one per two samples (a position logged
    in whole millimetres takes many)."""
    out = np.zeros(x.shape[1], bool)
    for j in range(x.shape[1]):
        known = x[~np.isnan(x[:, j]), j]
        levels = np.unique(known)
        out[j] = bool(
            (levels == np.round(levels)).all()
            and len(levels) <= min(_MAX_LEVELS, max(2, len(known) // 2))
        )
    return out


def _fill_gaps(x: np.ndarray, discrete: np.ndarray, where: str, names: list[str]) -> int:
    """Fill NaN in place -- linearly between the known samples, or by holding the last
    one in a discrete column (a value between two cells is no cell); returns the count."""
    missing = np.isnan(x)
    for j in np.flatnonzero(missing.any(axis=0)):
        known = np.flatnonzero(~missing[:, j])
        if known.size == 0:
            raise _bad(where, f"feature {names[j]!r} has no value at all")
        gaps = np.flatnonzero(missing[:, j])
        if discrete[j]:
            held = known[np.maximum(np.searchsorted(known, gaps, side="right") - 1, 0)]
            x[gaps, j] = x[held, j]
        else:
            x[gaps, j] = np.interp(gaps, known, x[known, j])
    return int(missing.sum())


def _resample(
    t: np.ndarray,
    x: np.ndarray,
    discrete: np.ndarray,
    phases: np.ndarray | None,
    where: str,
    rows: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None, float]:
    """Samples at times ``t`` onto a uniform base at the median interval: linear
    interpolation, but discrete columns and phases hold the last sample's value.
    ``rows``: each sample's data row in the file (0 = the row under the header)."""
    if np.isnan(t).any():
        k = int(np.argmax(np.isnan(t)))
        row = int(rows[k] if rows is not None else k) + 2  # the header is row 1
        raise _bad(where, f"the time column has an empty cell (row {row})")
    dt = np.diff(t)
    if (dt <= 0).any():
        k = int(np.argmax(dt <= 0))
        raise _bad(where, f"time does not increase (from {t[k]} to {t[k + 1]})")
    if len(t) < 2:
        return x, phases, 0.0
    step = float(np.median(dt))
    n = int(math.floor((t[-1] - t[0]) / step + 1e-9)) + 1
    if n > _MAX_UPSAMPLE * len(t):
        raise _bad(where, f"the time column spans {n} median intervals for {len(t)} samples")
    grid = t[0] + step * np.arange(n)
    # the last sample at or before each grid time (a tolerance for the clock's rounding)
    last = np.searchsorted(t, grid + 1e-6 * step, side="right") - 1
    out = np.column_stack(
        [x[last, j] if discrete[j] else np.interp(grid, t, x[:, j]) for j in range(x.shape[1])]
    )
    if phases is not None:
        phases = phases[last]
    return out, phases, step


def load_csv_demos(
    path: str | Path,
) -> tuple[list[np.ndarray], list[np.ndarray] | None, dict[str, Any]]:
    """Read demonstrations from a ``.csv`` file or a directory of them (module docstring).

    Returns what :func:`~agents.imitation.demos.load_demos` returns: the demonstrations
    ``(n_steps_i, n_features)``, all finite; their phases (or None without a ``phase``
    column); and metadata (``feature_names``, ``files``, ``time_step`` per demonstration
    when resampled, ``filled``: values filled per demonstration).
    """
    path = Path(path)
    if not path.exists():
        raise _bad(str(path), "no such file or directory")
    demos: list[np.ndarray] = []
    phases: list[np.ndarray] = []
    meta: dict[str, Any] = {"format": "csv", "files": [], "filled": [], "time_step": []}
    names_seen: list[str] | None = None
    has_phases: bool | None = None
    for file in _csv_files(path):
        header, rows, delimiter = _read_table(file)
        lower = [h.lower() for h in header]
        units = [time_unit(h) for h in header]
        clocks = [j for j, u in enumerate(units) if u is not None]
        if len(clocks) > 1:  # which one is the time? taking one left the other as a feature
            raise _bad(
                str(file),
                f"two time columns, {header[clocks[0]]!r} and {header[clocks[1]]!r}; keep one "
                "(or rename the other so it is not read as a time)",
            )
        time_col = clocks[0] if clocks else None
        phase_col = lower.index("phase") if "phase" in lower else None
        demo_col = lower.index("demo") if "demo" in lower else None
        special = {time_col, phase_col, demo_col} - {None}
        feature_cols = [j for j in range(len(header)) if j not in special]
        names = [header[j] for j in feature_cols]
        if not names:
            raise _bad(str(file), "no feature column (only time/phase/demo)")
        if len(names) > MAX_DEMO_FEATURES:
            raise _bad(str(file), f"{len(names)} feature columns; at most {MAX_DEMO_FEATURES}")
        if names_seen is not None and names != names_seen:
            raise _bad(
                str(file), f"feature columns {names} differ from the first file's {names_seen}"
            )
        if has_phases is not None and has_phases != (phase_col is not None):
            raise _bad(str(file), "some files have a 'phase' column and others not")
        names_seen, has_phases = names, phase_col is not None
        if not rows:
            raise _bad(str(file), "a header but no samples")
        table = _parse(file, header, rows, delimiter)
        clock_warned = False
        for key, idx in _split(file, table, demo_col, header):
            where = f"{file}: demo {key}" if demo_col is not None else str(file)
            if not clock_warned:  # per demonstration: a clock may restart in each
                clock_warned = _warn_clock_features(file, header, feature_cols, table[idx])
            x = table[np.ix_(idx, feature_cols)]
            ph = None
            if phase_col is not None:
                ph_raw = table[idx, phase_col]
                if np.isnan(ph_raw).any() or (ph_raw != np.round(ph_raw)).any():
                    bad_row = int(idx[np.argmax(np.isnan(ph_raw) | (ph_raw != np.round(ph_raw)))])
                    raise _bad(
                        _where(file, bad_row + 2, header[phase_col]), "phases must be integers"
                    )
                ph = ph_raw.astype(np.int64)
            discrete = _discrete(table[:, feature_cols])
            filled = _fill_gaps(x, discrete, where, names)
            step = 0.0
            if time_col is not None:
                seconds = table[idx, time_col] * units[time_col]
                x, ph, step = _resample(seconds, x, discrete, ph, where, idx)
            demos.append(x)
            if ph is not None:
                phases.append(ph)
            meta["files"].append(str(file))
            meta["filled"].append(filled)
            meta["time_step"].append(step)
            if len(demos) > MAX_DEMOS:
                raise _bad(str(path), f"more than {MAX_DEMOS} demonstrations")
    meta["feature_names"] = names_seen
    if sum(d.size for d in demos) > MAX_DEMO_VALUES:
        raise _bad(str(path), f"the demonstrations hold more than {MAX_DEMO_VALUES} values")
    return demos, (phases if has_phases else None), meta


#: a feature whose name has one of these words and whose values only increase is a clock
_CLOCK_WORDS = re.compile(
    r"(?:^|[^a-z])(?:time|timestamp|stamp|frames?|secs?|clock|ticks?)(?:$|[^a-z])", re.IGNORECASE
)


def _warn_clock_features(
    file: Path, header: list[str], feature_cols: list[int], table: np.ndarray
) -> bool:
    """Warn of a feature that looks like a clock (``elapsed_time``, ``frame``): it is not read as
    the time (its name is not one of TIME_COLUMNS with a unit), so it is segmented as a
    position that moves steadily, which changes the result."""
    for j in feature_cols:
        col = table[:, j]
        col = col[np.isfinite(col)]
        if len(col) >= 10 and _CLOCK_WORDS.search(header[j]) and (np.diff(col) > 0).all():
            warnings.warn(
                f"{file}: column {header[j]!r} only increases, like a clock, but is not read as "
                f"the time (a time column is named {', '.join(TIME_COLUMNS)}, with an optional "
                "unit: time_ms, t [us]); it is a feature here: rename or drop it if it is a clock",
                stacklevel=3,
            )
            return True
    return False


def _split(
    file: Path, table: np.ndarray, demo_col: int | None, header: list[str]
) -> list[tuple[Any, np.ndarray]]:
    """Row indices of each demonstration in one file (all rows without a demo column)."""
    if demo_col is None:
        return [(None, np.arange(len(table)))]
    ids = table[:, demo_col]
    if np.isnan(ids).any():
        row = int(np.argmax(np.isnan(ids)))
        raise _bad(_where(file, row + 2, header[demo_col]), "an empty demo id")
    order = list(dict.fromkeys(ids.tolist()))
    return [(_label(v), np.flatnonzero(ids == v)) for v in order]


def _label(value: float) -> Any:
    return int(value) if value == int(value) else value
