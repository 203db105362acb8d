"""What ``hri list`` prints: every registered plugin with its options, types in words.

An option's type is written for a person (``float in 0..3.2, or a list of them``,
``one of 'open', 'two_rooms'``, ``int >= 1, or none``), never as pydantic's repr; a
default that depends on the installation (a path inside the Python environment) is
shown as such. ``--json`` gives the same as data for tools.
"""

from __future__ import annotations

import json
import site
import sys
import types
import typing
from pathlib import Path
from typing import Any

from hri import registry
from hri.errors import HRIError

__all__ = ["describe_plugin", "list_json", "list_text", "type_text"]

KINDS = ("scenes", "tutors", "learners")
_NAMES = {bool: "true/false", int: "int", float: "float", str: "text", type(None): "none"}
_PLURAL = {"true/false": "true/false values", "text": "texts", "none": "nones"}


def _bounds(metadata: list[Any]) -> str:
    """``>= 0``, ``in 0..3.2``, ``< 1``, ``1 to 10 items`` from annotated-types metadata."""
    lo = hi = None
    lo_open = hi_open = False
    size = []
    flat: list[Any] = []
    for m in metadata:  # a pydantic FieldInfo inside Annotated carries its own constraints
        flat += list(m.metadata) if isinstance(getattr(m, "metadata", None), list) else [m]
    for m in flat:
        for attr, is_lo, opn in (("ge", True, False), ("gt", True, True), ("le", False, False), ("lt", False, True)):  # fmt: skip
            v = getattr(m, attr, None)
            if v is not None:
                if is_lo:
                    lo, lo_open = v, opn
                else:
                    hi, hi_open = v, opn
        if getattr(m, "min_length", None) is not None:
            size.append(f"at least {m.min_length}")
        if getattr(m, "max_length", None) is not None:
            size.append(f"at most {m.max_length}")
    out = ""
    if lo is not None and hi is not None and not lo_open and not hi_open:
        out = f" in {lo:g}..{hi:g}"
    else:
        if lo is not None:
            out += f" {'>' if lo_open else '>='} {lo:g}"
        if hi is not None:
            out += f"{',' if out else ''} {'<' if hi_open else '<='} {hi:g}"
    if size:
        out += f" ({' and '.join(size)} items)"
    return out


def _plural(text: str) -> str:
    head, _, rest = text.partition(" ")
    word = _PLURAL.get(head, head + "s" if not head.endswith("s") else head)
    return f"{word} {rest}".rstrip() if rest else word


def type_text(annotation: Any, metadata: list[Any] | None = None) -> str:
    """A type annotation (with its field's constraints) in words, e.g. ``float >= 0``."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return type_text(args[0], [*args[1:], *(metadata or [])])
    bounds = _bounds(metadata or [])
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (typing.Union, types.UnionType):
        rest = [a for a in args if a is not type(None)]
        optional = len(rest) < len(args)
        if len(rest) == 2 and typing.get_origin(rest[1]) is list:
            one = type_text(rest[0], metadata)
            text = f"{one}, or a list of them"
        else:
            text = " or ".join(type_text(a, metadata) for a in rest)
        return f"{text}, or none" if optional else text
    if origin in (list, tuple, set, frozenset):
        inner = [a for a in args if a is not Ellipsis]
        if origin is tuple and len(inner) > 1 and Ellipsis not in args:
            if len(set(inner)) == 1:
                return f"{len(inner)} {_plural(type_text(inner[0]))}"
            return "(" + ", ".join(type_text(a) for a in inner) + ")"
        item = _plural(type_text(inner[0])) if inner else "values"
        return f"list of {item}" + bounds
    if origin is dict:
        return "table"
    if annotation in _NAMES:
        return _NAMES[annotation] + bounds
    if annotation is Any:
        return "any value"
    if isinstance(annotation, type):
        return annotation.__name__ + bounds
    return str(annotation).replace("typing.", "") + bounds


def _install_paths() -> list[str]:
    paths = {sys.prefix, sys.exec_prefix, *site.getsitepackages(), site.getusersitepackages()}
    return sorted((p for p in paths if p), key=len, reverse=True)


def _default(field: Any) -> tuple[Any, bool]:
    """``(default, depends on the install)``; PydanticUndefined for a required option."""
    if field.default_factory is not None:
        value = field.default_factory()
    else:
        value = field.default
    if isinstance(value, str) and len(value) > 1 and Path(value).is_absolute():
        for root in _install_paths():
            if value.startswith(root.rstrip("/") + "/"):
                return value, True
    return value, False


def describe_plugin(group: str, name: str) -> dict[str, Any]:
    """A plugin as data: ``id``, ``description`` and ``options`` (each ``name``, ``type``,
    ``default``, ``required``, ``install_dependent``, ``description``), or ``error``."""
    from pydantic_core import PydanticUndefined  # pydantic only when a plugin is described

    try:
        obj = registry.load(group, name)
    except HRIError as exc:
        return {"id": name, "error": str(exc)}
    text = getattr(obj, "description", None) or next(
        iter((obj.__doc__ or "").strip().splitlines()), ""
    )
    model = getattr(obj, "options_model", None)
    model = model() if callable(model) else getattr(obj, "Params", None)
    presets = getattr(obj, "presets", {})
    options = []
    for opt, field in model.model_fields.items() if model is not None else []:
        default, install = _default(field)
        if opt in presets:
            default, install = presets[opt], False
        required = default is PydanticUndefined
        options.append(
            {
                "name": opt,
                "type": type_text(field.annotation, list(field.metadata)),
                "default": None if required else default,
                "required": required,
                "install_dependent": install,
                "description": field.description or "",
            }
        )
    return {"id": name, "description": text, "options": options}


def _default_text(o: dict[str, Any]) -> str:
    if o["required"]:
        return "required"
    if o["install_dependent"]:
        return f"depends on the install; here {o['default']}"
    return f"default {o['default']!r}"


def _record(group: str, name: str) -> dict[str, Any]:
    """A plugin's ``lines`` (the one of ``hri list``, then one per option for ``-v``) and its
    ``data`` as ``--json`` writes it (JSON values: what a stored record holds)."""
    d = describe_plugin(group, name)
    if "error" in d:
        return {"lines": [f"  {name:32s} (cannot load: {d['error']})"], "data": d}
    lines = [f"  {name:32s} {d['description']}"]
    for o in d["options"]:
        lines.append(f"      {o['name']} ({o['type']}; {_default_text(o)}): {o['description']}")
    return {"lines": lines, "data": json.loads(json.dumps(d, default=repr))}


def _records(kinds: list[str]) -> dict[str, list[dict[str, Any]]]:
    """Every plugin's record, kind by kind; installed plugins from :mod:`hri.plugin_cache`
    while their code is unchanged (so listing imports none of them)."""
    from hri.plugin_cache import PluginCache

    cache = PluginCache()
    out = {}
    for kind in kinds:
        group = f"hri.{kind}"
        out[kind] = [
            cache.get(group, entry, lambda g=group, n=name: _record(g, n))
            for name, entry in registry.entries(group).items()
        ]
    cache.save()
    return out


def list_text(kinds: list[str], verbose: bool) -> str:
    """The text of ``hri list [-v]``."""
    lines = []
    for kind, records in _records(kinds).items():
        lines.append(f"{kind}:")
        if not records:
            lines.append("  (none registered)")
        for record in records:
            lines.extend(record["lines"] if verbose else record["lines"][:1])
    return "\n".join(lines)


def list_json(kinds: list[str]) -> str:
    """``hri list --json``: ``{kind: [plugin, ...]}`` with every option (:func:`describe_plugin`)."""
    data = {kind: [r["data"] for r in records] for kind, records in _records(kinds).items()}
    return json.dumps(data, indent=1, default=repr)
