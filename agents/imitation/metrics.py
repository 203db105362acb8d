"""Segmentation metrics, re-exported from :mod:`hri.metrics`.

Scoring against ground-truth phases is the simulator's job, so the one
implementation lives in the core; learners and studies import it from here or
from there.
"""

from hri.metrics import (
    BoundaryScore,
    adjusted_rand,
    boundary_f1,
    match_boundaries,
    phase_boundaries,
    segmentation_report,
)

__all__ = [
    "BoundaryScore",
    "adjusted_rand",
    "boundary_f1",
    "match_boundaries",
    "phase_boundaries",
    "segmentation_report",
]
