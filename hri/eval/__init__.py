"""Batch evaluation: study specs, resumable runs on a process pool or Ray, reports.

``run_study`` expands a study spec (conditions x scenarios x grid x seeds),
runs what its directory does not hold yet and stores every episode in SQLite;
``build_report`` turns a study directory into ``report.html`` and ``report.md``.
See ``docs/studies.md``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hri.eval.cli import cli_eval, cli_report
    from hri.eval.expand import Cell, RunSpec, Study, expand_study
    from hri.eval.spec import StudySpec, load_study
    from hri.eval.study import StudyResult, run_study

#: public name -> its module, imported on first use: ``hri eval`` starts the pool's server
#: (:mod:`hri.eval.warm`, standard library only) before it imports numpy and pydantic
_LAZY = {
    "cli_eval": "hri.eval.cli",
    "cli_report": "hri.eval.cli",
    "Cell": "hri.eval.expand",
    "RunSpec": "hri.eval.expand",
    "Study": "hri.eval.expand",
    "expand_study": "hri.eval.expand",
    "StudySpec": "hri.eval.spec",
    "load_study": "hri.eval.spec",
    "StudyResult": "hri.eval.study",
    "run_study": "hri.eval.study",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'hri.eval' has no attribute {name!r}")


def build_report(out_dir: str | Path, rng_seed: int = 0) -> tuple[Path, Path]:
    """Write ``DIR/report.html`` and ``DIR/report.md``; see :func:`hri.eval.report.build_report`.

    Imported lazily so that ``import hri.eval`` does not import matplotlib.
    """
    from hri.eval.report import build_report as _build

    return _build(out_dir, rng_seed=rng_seed)


__all__ = [
    "Cell",
    "RunSpec",
    "Study",
    "StudyResult",
    "StudySpec",
    "build_report",
    "cli_eval",
    "cli_report",
    "expand_study",
    "load_study",
    "run_study",
]
