"""``hri segment``: segment recorded demonstrations with a registered segmenter.

A segmenter plugin (entry-point group ``hri.segmenters``) is a function
``segment_file(demos: Path, out: Path, *, n_states: int | None, seed: int) -> Path``
(given ``position_columns: list[str]`` too, indices or names, only when the user names them)
that reads demonstrations (an ``.npz`` file, a text table -- ``.csv``, ``.tsv``, ``.txt`` --
or a directory of tables; docs/demonstrations.md), fits itself, and
writes every demonstration's segments as JSON.

The plugin writes to a temporary file beside ``out``; it becomes ``out`` only
once it parses as strict JSON (no ``NaN`` or ``Infinity``, which JSON does not
have), so a failing or degenerate segmentation never leaves a broken ``out``.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hri import registry
from hri.errors import HRIError
from hri.out_guard import check_out, starts_with

__all__ = ["MAX_STATES", "segment_file"]

#: the largest ``--n-states`` (segments per demonstration)
MAX_STATES = 100


def _no_constant(name: str) -> None:
    raise ValueError(name)


class _Keep(logging.Handler):
    def __init__(self) -> None:
        super().__init__(level=logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(f"{record.name}: {record.getMessage()}")


@contextmanager
def _held_warnings() -> Iterator[list[str]]:
    """Hold the plugin's warnings and log records: printed (one line each) only if it
    succeeds; a failure is reported by one error line."""
    lines: list[str] = []
    handler = _Keep()
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield lines
    finally:
        root.removeHandler(handler)
        lines.extend(handler.lines)
        lines.extend(f"{w.category.__name__}: {w.message}" for w in caught)


def segment_file(
    demos: Path,
    out: Path,
    *,
    method: str = "hmm",
    n_states: int | None = None,
    seed: int = 0,
    position_columns: list[str] | None = None,
    tolerance: int | None = None,
    time_base: bool = False,
) -> Path:
    demos, out = Path(demos), Path(out)
    if not demos.exists():
        raise HRIError(
            f"{demos}: no such file (expected demonstrations in .npz, a .csv file or a directory "
            "of .csv files, see docs/demonstrations.md)"
        )
    if out.is_dir():
        raise HRIError(f"{out}: is a directory; --out names the JSON file to write")
    check_out(
        out,
        [demos],
        read_suffixes=(".npz", ".csv", ".tsv", ".txt"),
        ours=starts_with(b"{"),
        what="a segmenter (it is not JSON)",
    )
    fn = registry.load("hri.segmenters", method, allow_import=registry.imports_allowed())
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HRIError(f"{out}: cannot create its directory ({exc.strerror})") from None
    tmp = out.with_name(f".{out.name}.tmp{os.getpid()}")
    try:
        with _held_warnings() as held:
            extra: dict[str, Any] = {}
            if position_columns is not None:
                extra["position_columns"] = position_columns
            if tolerance is not None:
                extra["tol"] = tolerance
            if time_base:
                extra["time_base"] = True
            try:
                written = Path(fn(demos, tmp, n_states=n_states, seed=seed, **extra))
            except TypeError as exc:
                flags = {
                    "position_columns": "--position-columns",
                    "tol": "--tolerance",
                    "time_base": "--time-base",
                }
                for key, flag in flags.items():
                    if key in extra and key in str(exc):
                        raise HRIError(f"segmenter {method!r} does not take {flag}") from None
                raise
            except HRIError:
                raise
            except ValueError as exc:  # a segmenter rejects data it cannot segment
                raise HRIError(f"{demos}: segmenter {method!r}: {exc}") from None
        try:
            json.loads(written.read_text(encoding="utf-8"), parse_constant=_no_constant)
        except ValueError as exc:
            raise HRIError(
                f"{demos}: segmenter {method!r} produced no valid JSON ({exc}: a score is not a "
                "finite number; too few steps in the demonstrations?); nothing written"
            ) from None
        except OSError as exc:
            raise HRIError(f"segmenter {method!r} wrote no file ({exc.strerror})") from None
        os.replace(written, out)
        for line in dict.fromkeys(held):  # each distinct warning once
            print(f"warning: {line}", file=sys.stderr)
    except PermissionError as exc:
        raise HRIError(f"{out}: cannot write ({exc.strerror})") from None
    finally:
        tmp.unlink(missing_ok=True)
    return out
