"""Scene factories: what a ``hri.scenes`` entry point points at.

A :class:`SceneFactory` binds a scene class to preset options (the task of a
versioned id), validates user options with the class's pydantic ``Options``
model, and turns validation failures into an :class:`~hri.errors.OptionError`
that names the option and what is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from hri.errors import OptionError
from hri.model_paths import fields_at

__all__ = ["SceneFactory", "describe_options", "validation_message"]


def validation_message(
    exc: ValidationError,
    allowed: list[str],
    prefix: str = "",
    word: str = "option",
    model: type | None = None,
) -> str:
    """One line per problem: the option's name, what was given and what is expected.

    ``allowed`` lists the keys of the top level; with ``model`` (the validated pydantic
    model), an unknown key inside a nested table lists that table's own keys."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        key = f"{prefix}{loc}" if loc else prefix.rstrip(".") or "(options)"
        if err["type"] == "extra_forbidden":
            here = fields_at(model, err["loc"][:-1]) if model is not None else None
            keys = allowed if here is None else here
            if keys:
                lines.append(f"{key}: unknown {word}; allowed: {', '.join(keys)}")
            else:  # a plugin that declares no Params
                lines.append(f"{key}: unknown {word}; this takes no {word}s")
        elif err["type"] == "missing":  # the input is the whole table around it: not shown
            lines.append(f"{key}: missing (it is required)")
        elif loc:
            msg = err["msg"].removeprefix("Value error, ")
            lines.append(f"{key}: {msg} (got {_shown(err.get('input'))})")
        else:  # a check across several options: the message says which
            lines.append(f"{key}: {err['msg'].removeprefix('Value error, ')}")
    return "; ".join(lines)


def _shown(value: Any, limit: int = 120) -> str:
    """The value given, as written, cut short (a table's repr can run to pages)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 4] + " ..."


def describe_options(model: type) -> list[tuple[str, str, Any, str]]:
    """``(name, type, default, description)`` for every option of a pydantic model."""
    rows = []
    for name, f in model.model_fields.items():
        ann = f.annotation
        ann = ann.__name__ if isinstance(ann, type) else str(ann).replace("typing.", "")
        rows.append((name, ann, f.default, f.description or ""))
    return rows


@dataclass(frozen=True)
class SceneFactory:
    scene_class: type
    presets: dict[str, Any]
    description: str

    def options_model(self) -> type:
        return self.scene_class.Options

    def __call__(self, **options: Any):
        model = self.options_model()
        merged = {**self.presets, **options}
        try:
            validated = model(**merged)
        except ValidationError as exc:
            raise OptionError(validation_message(exc, list(model.model_fields))) from None
        return self.scene_class(validated)
