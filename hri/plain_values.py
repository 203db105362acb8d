"""Values are taken as written: no flag read as a number, no string read as a number or a flag.

Pydantic's lax mode turns ``max_steps = true`` into 1 (every episode one step long),
``consistency = "0.8"`` into 0.8 and ``use_cues = "no"`` into False, and the scenario then
keeps the value as written, so two spellings of one number gave two digests. Its strict
mode would also refuse a TOML list where a tuple is declared and a string where a path is,
so the models here stay lax and :class:`PlainValues` refuses only what no one means: a
true/false for a number, a string for a number or a flag, a number for a flag, a
float for a count (``n = 2.0``: TOML tells 2 from 2.0, as the study spec's strict mode does),
and nan or inf for a number.
"""

from __future__ import annotations

import math
import types
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel, ValidationInfo, field_validator
from pydantic_core import PydanticCustomError

__all__ = ["ALLOW_INF", "PlainValues", "value_problem"]

_NUMBER = frozenset({int, float})


def _kinds(annotation: Any) -> tuple[set[Any], set[Any]]:
    """(the scalar types a field admits, the scalar types of its list elements); ``object``
    stands for anything else (a model, ``Any``, a path), which this check leaves alone."""
    origin = get_origin(annotation)
    if origin is Annotated:
        return _kinds(get_args(annotation)[0])
    if origin in (Union, types.UnionType):
        scalars: set[Any] = set()
        elements: set[Any] = set()
        for arg in get_args(annotation):
            s, e = _kinds(arg)
            scalars |= s
            elements |= e
        return scalars, elements
    if origin in (list, tuple):
        args = [a for a in get_args(annotation) if a is not Ellipsis]
        inner: set[Any] = set()
        for arg in args or [Any]:
            inner |= _kinds(arg)[0]
        return {list}, inner
    if origin is Literal:
        return {type(v) for v in get_args(annotation)}, set()
    if annotation in (int, float, bool, str, type(None)):
        return {annotation}, set()
    return {object}, set()


#: put ``json_schema_extra=ALLOW_INF`` on a field where +inf means "unbounded" (a human
#: tutor's ``fatigue_tau = inf``: no fatigue); nan is refused everywhere
ALLOW_INF = {"allow_inf": True}


def _scalar_problem(value: Any, kinds: set[Any], allow_inf: bool = False) -> str | None:
    if object in kinds:
        return None
    if isinstance(value, bool):
        if bool not in kinds and kinds & _NUMBER:
            return "a number, not true or false"
    elif isinstance(value, str):
        if str not in kinds and kinds & (_NUMBER | {bool}):
            return ("a number" if kinds & _NUMBER else "true or false") + ", not a string"
    elif isinstance(value, int | float):
        if bool in kinds and not kinds & (_NUMBER | {str}):
            return "true or false, not a number"
        if (
            isinstance(value, float)
            and not math.isfinite(value)
            and kinds & _NUMBER
            and not (allow_inf and value == math.inf)
        ):
            # nan passes every bound check (nan < 0 is false) and inf breaks the arithmetic
            # later, inside the run (q_init = nan: "an action distribution must have
            # positive finite mass")
            return f"a finite number, not {value}"
        if isinstance(value, float) and int in kinds and not kinds & {float, str}:
            return "a whole number (written without a decimal point)"
    return None


def value_problem(value: Any, annotation: Any, allow_inf: bool = False) -> str | None:
    """What is wrong with ``value`` for a field of ``annotation`` (None: nothing this checks);
    ``allow_inf``: +inf is a value of the field (:data:`ALLOW_INF`)."""
    scalars, elements = _kinds(annotation)
    if isinstance(value, list | tuple) and list in scalars:
        for k, item in enumerate(value):
            why = _scalar_problem(item, elements, allow_inf)
            if why:
                return f"{why} (item {k})"
        return None
    return _scalar_problem(value, scalars, allow_inf)


class PlainValues(BaseModel):
    """A model whose scalar fields take values as written (see the module docstring)."""

    @field_validator("*", mode="before")
    @classmethod
    def _as_written(cls, value: Any, info: ValidationInfo) -> Any:
        field = cls.model_fields.get(info.field_name or "")
        if field is not None:
            extra = field.json_schema_extra
            allow_inf = isinstance(extra, dict) and bool(extra.get("allow_inf"))
            why = value_problem(value, field.annotation, allow_inf)
            if why:
                raise PydanticCustomError("plain_value", "expected {why}", {"why": why})
        return value
