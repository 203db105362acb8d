"""``silent``: a tutor that shows and says nothing (the control condition)."""

from __future__ import annotations

from typing import Any, ClassVar

from hri.tutor_api import Tutor, no_cue

__all__ = ["Silent"]


class Silent(Tutor):
    """Never demonstrates, points, looks or gives feedback: learning without a teacher."""

    channels: ClassVar[frozenset[str]] = frozenset()
    description: ClassVar[str] = "shows and says nothing (control condition)"

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        return no_cue()
