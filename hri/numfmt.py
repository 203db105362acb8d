"""One rule for printing numbers, everywhere hri prints results (``hri run``, the study
report): three significant digits, trailing zeros kept (``1.00``, ``0.900``, ``20.0``,
``0.967``), whole numbers from 1000 up written whole (``1234``), and a missing value
(None, NaN) written ``-``. Counts (runs, episodes, steps) are integers and printed as such.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["MISSING", "SIG_DIGITS", "sig"]

#: how many significant digits a figure is printed with
SIG_DIGITS = 3
#: how a missing value is printed
MISSING = "-"


def sig(value: Any, digits: int = SIG_DIGITS) -> str:
    """``value`` to ``digits`` significant digits (see the module docstring)."""
    if value is None:
        return MISSING
    x = float(value)
    if not math.isfinite(x):
        return MISSING
    if abs(x) >= 10**digits - 0.5:  # no exponent for large figures: 1234, not 1.23e+03
        return f"{round(x):d}"
    if x != 0 and abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    text = f"{x:#.{digits}g}"
    return text.rstrip(".") if text.endswith(".") else text
