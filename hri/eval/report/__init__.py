"""Study reports: learning curves, episodes to criterion, effort, sweeps, comparisons.

``build_report(out_dir, rng_seed=0)`` writes ``DIR/report.html`` (self-contained,
figures embedded) and ``DIR/report.md`` (figures in ``DIR/report_files/``).
"""

from __future__ import annotations

from hri.eval.report.build import build_report

__all__ = ["build_report"]
