"""Modules imported on first use.

``hri list``, ``hri --help`` and ``import hri`` must answer at once, so a plugin whose
work needs torch or pybullet names them through :func:`lazy_module` and pays for the
import only when it first touches them (``setup`` of a deep learner, a tabletop scene's
reset). Listing reads the plugin's class, description and parameter model, and never
calls such code.

    torch = lazy_module("torch")
    torch.zeros(3)      # torch is imported here, once
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from types import ModuleType
from typing import Any

__all__ = ["LazyModule", "lazy_module"]


class LazyModule:
    """Stands for module ``name``; imports it at the first attribute access.

    ``before`` runs once just before the import (pybullet's quiet import uses it).
    """

    def __init__(self, name: str, before: Callable[[], None] | None = None) -> None:
        self.__dict__["_name"] = name
        self.__dict__["_before"] = before
        self.__dict__["_module"] = None

    def _load(self) -> ModuleType:
        module = self.__dict__["_module"]
        if module is None:
            before = self.__dict__["_before"]
            if before is not None:
                before()
            module = importlib.import_module(self.__dict__["_name"])
            self.__dict__["_module"] = module
        return module

    def __getattr__(self, attr: str) -> Any:
        return getattr(self._load(), attr)

    def __setattr__(self, attr: str, value: Any) -> None:
        setattr(self._load(), attr, value)

    def __repr__(self) -> str:
        state = "imported" if self.__dict__["_module"] is not None else "not imported yet"
        return f"<lazy module {self.__dict__['_name']!r} ({state})>"


def lazy_module(name: str, before: Callable[[], None] | None = None) -> Any:
    """A stand-in for ``import name`` that imports on first use (typed ``Any`` on purpose)."""
    return LazyModule(name, before)
