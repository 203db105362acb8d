"""``hri list``: option types in words, install-dependent defaults said as such, and --json."""

from __future__ import annotations

import json
import sys
from typing import Annotated, Any, Literal

import pytest
from pydantic import Field

from hri.cli import main
from hri.listing import type_text

Noise = Annotated[float, Field(ge=0.0, le=3.2)]


@pytest.mark.parametrize(
    ("annotation", "metadata", "text"),
    [
        (float, [], "float"),
        (Noise | list[Noise], [], "float in 0..3.2, or a list of them"),
        (Literal["open", "two_rooms"] | None, [], "one of 'open', 'two_rooms', or none"),
        (int | None, [], "int, or none"),
        (list[int] | None, [], "list of ints, or none"),
        (bool, [], "true/false"),
        (str, [], "text"),
        (dict[str, Any], [], "table"),
        (tuple[float, float], [], "2 floats"),
        (Annotated[int, Field(gt=0)], [], "int > 0"),
    ],
)
def test_type_text(annotation, metadata, text):
    assert type_text(annotation, metadata) == text


def test_field_constraints_are_read():
    from pydantic import BaseModel

    class P(BaseModel):
        alpha: float = Field(0.1, gt=0.0, le=1.0)
        n: int = Field(1, ge=1)

    assert type_text(P.model_fields["alpha"].annotation, P.model_fields["alpha"].metadata) == (
        "float > 0, <= 1"
    )
    assert type_text(P.model_fields["n"].annotation, P.model_fields["n"].metadata) == "int >= 1"


def test_list_verbose_has_no_pydantic_internals(capsys):
    assert main(["list", "-v"]) == 0
    out = capsys.readouterr().out
    for internal in (
        "FieldInfo",
        "Annotated[",
        "Union[",
        "Optional[",
        "Literal[",
        "typing.",
        "NoneType",
    ):
        assert internal not in out, internal
    assert "point_noise (float in 0..3.2, or a list of them; default 0.05)" in out
    # a default inside this Python environment is said to depend on the install
    for line in out.splitlines():
        if sys.prefix in line:
            assert "depends on the install; here " + sys.prefix in line, line


def test_list_json(capsys):
    assert main(["list", "learners", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data) == ["learners"]
    td = next(p for p in data["learners"] if p["id"] == "td_prediction")
    alpha = next(o for o in td["options"] if o["name"] == "alpha")
    assert alpha == {
        "name": "alpha",
        "type": "float > 0, <= 1",
        "default": 0.1,
        "required": False,
        "install_dependent": False,
        "description": "step size",
    }
