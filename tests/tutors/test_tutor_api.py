"""The tutor protocol: validation at load, entry points, autoload switch, lazy import."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import pytest
from pydantic import BaseModel

from hri import registry
from hri.errors import PluginLoadError, UnknownPluginError
from hri.tutor_api import Tutor, TutorParams, body_options_of, no_cue, validate_tutor_class

BUILTINS = ["demonstrator", "feedback", "gazer", "human", "pointer", "silent"]


class Good(Tutor):
    channels: ClassVar[frozenset[str]] = frozenset({"point"})
    description: ClassVar[str] = "a good test tutor"

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        return no_cue()


# -- validate_tutor_class against deliberately broken doubles ---------------------


def test_the_base_class_and_every_builtin_pass_the_validator():
    validate_tutor_class(Tutor, "base")
    for name in BUILTINS:
        validate_tutor_class(registry.load("hri.tutors", name), name)


def test_validator_is_registered_for_the_tutor_group():
    assert registry._validators["hri.tutors"] is validate_tutor_class


def test_not_a_class_is_rejected():
    with pytest.raises(PluginLoadError, match=r"tutor 'inst': expected a class .* got Good"):
        validate_tutor_class(Good(), "inst")


def test_missing_act_is_rejected():
    class NoAct:
        channels = frozenset()
        description = ""
        Params = TutorParams

        def reset(self, generator): ...

        def end_episode(self): ...

    with pytest.raises(PluginLoadError, match=r"tutor 'noact' .*NoAct\): has no method act\(\)"):
        validate_tutor_class(NoAct, "noact")


def test_act_with_two_positional_parameters_is_rejected():
    class TwoArgs(Good):
        def act(self, observation, extra):  # type: ignore[override]
            return no_cue()

    with pytest.raises(
        PluginLoadError,
        match=r"tutor 'two'.*act\(self, observation, extra\) must take exactly 1 positional parameter",
    ):
        validate_tutor_class(TwoArgs, "two")


def test_act_with_no_parameter_and_required_keyword_are_rejected():
    class NoArgs(Good):
        def act(self):  # type: ignore[override]
            return no_cue()

    class Kw(Good):
        def act(self, observation, *, mode):  # type: ignore[override]
            return no_cue()

    for cls in (NoArgs, Kw):
        with pytest.raises(PluginLoadError, match=r"must take exactly 1 positional parameter"):
            validate_tutor_class(cls, "x")


def test_act_with_optional_extras_and_star_args_is_accepted():
    class Optional(Good):
        def act(self, observation, verbose=False):  # type: ignore[override]
            return no_cue()

    class Star(Good):
        def act(self, *args):  # type: ignore[override]
            return no_cue()

    validate_tutor_class(Optional, "optional")
    validate_tutor_class(Star, "star")


def test_static_act_is_rejected():
    class Static(Good):
        @staticmethod
        def act(observation):  # type: ignore[override]
            return no_cue()

    with pytest.raises(PluginLoadError, match=r"act must be a plain method .* got staticmethod"):
        validate_tutor_class(Static, "static")


def test_reset_signature_is_checked():
    class BadReset(Good):
        def reset(self):  # type: ignore[override]
            pass

    with pytest.raises(PluginLoadError, match=r"reset\(self\) must take exactly 1 positional"):
        validate_tutor_class(BadReset, "badreset")


def test_unknown_channels_are_rejected():
    class Shouts(Good):
        channels: ClassVar[frozenset[str]] = frozenset({"point", "speech"})

    with pytest.raises(PluginLoadError, match=r"tutor 'shouts'.*unknown channels \['speech'\]"):
        validate_tutor_class(Shouts, "shouts")


def test_channels_must_be_a_set():
    class Listed(Good):
        channels = ["point"]  # type: ignore[assignment]

    with pytest.raises(PluginLoadError, match=r"channels must be a frozenset"):
        validate_tutor_class(Listed, "listed")


def test_params_must_be_a_pydantic_model_that_forbids_extra_keys():
    class NoModel(Good):
        Params = dict  # type: ignore[assignment]

    class Lax(BaseModel):
        rate: float = 0.1

    class LaxParams(Good):
        Params = Lax  # type: ignore[assignment]

    with pytest.raises(PluginLoadError, match=r"Params must be a pydantic model"):
        validate_tutor_class(NoModel, "nomodel")
    with pytest.raises(PluginLoadError, match=r"tutor 'lax'.*Params must forbid unknown keys"):
        validate_tutor_class(LaxParams, "lax")


def test_description_must_be_a_string():
    class NoDesc(Good):
        description = None  # type: ignore[assignment]

    with pytest.raises(PluginLoadError, match=r"description must be a one-line string"):
        validate_tutor_class(NoDesc, "nodesc")


def test_unknown_params_are_an_error():
    from pydantic import ValidationError

    from tutors.pointer import Pointer

    with pytest.raises(ValidationError, match=r"lagg\n.*Extra inputs are not permitted"):
        Pointer(lagg=3)


# -- body options ---------------------------------------------------------------


def test_body_options_default_is_empty_and_human_reports_its_noise():
    assert Good().body_options() == {}
    assert body_options_of(Good()) == {}
    human = registry.load("hri.tutors", "human")(point_noise=0.2, gaze_noise=0.3)
    assert body_options_of(human) == {"point_noise": 0.2, "gaze_noise": 0.3}


@pytest.mark.parametrize(
    "opts,message",
    [
        ([0.1], r"body_options\(\) must return a dict, got list"),
        ({"arm_noise": 0.1}, r"body_options\(\) has unknown keys \['arm_noise'\]"),
        ({"point_noise": -0.1}, r"body_options\(\)\['point_noise'\] must be a number >= 0"),
        ({"gaze_noise": "high"}, r"body_options\(\)\['gaze_noise'\] must be a number >= 0"),
    ],
)
def test_invalid_body_options_are_rejected(opts, message):
    class Body(Good):
        def body_options(self):
            return opts

    with pytest.raises(PluginLoadError, match=r"tutor 'Body': " + message):
        body_options_of(Body())


# -- loading through entry points --------------------------------------------------


@dataclass
class FakeDist:
    name: str


@dataclass
class FakeEntryPoint:
    name: str
    value: str
    dist: FakeDist


PLUGIN_SOURCE = textwrap.dedent(
    """
    from typing import ClassVar
    from hri.tutor_api import Tutor, no_cue

    class Waver(Tutor):
        channels: ClassVar[frozenset[str]] = frozenset({"gaze"})
        description: ClassVar[str] = "looks at the first referent"

        def act(self, observation):
            return {**no_cue(), "gaze": 1}

    class TwoArgs(Tutor):
        def act(self, observation, extra):
            return no_cue()

    not_a_class = 3
    """
)


@pytest.fixture
def plugin_package(tmp_path, monkeypatch):
    """A third-party distribution 'acme-tutors' with good and broken entry points."""
    (tmp_path / "acme_tutors.py").write_text(PLUGIN_SOURCE)
    (tmp_path / "acme_broken.py").write_text("raise RuntimeError('acme is broken')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "_cache", {})
    real = registry.metadata.entry_points
    dist = FakeDist("acme-tutors")
    extra = [
        FakeEntryPoint("acme-waver", "acme_tutors:Waver", dist),
        FakeEntryPoint("acme-twoargs", "acme_tutors:TwoArgs", dist),
        FakeEntryPoint("acme-number", "acme_tutors:not_a_class", dist),
        FakeEntryPoint("acme-missing", "acme_tutors:Nope", dist),
        FakeEntryPoint("acme-broken", "acme_broken:Tutor", dist),
    ]

    def entry_points(group: str):
        found = list(real(group=group))
        return found + extra if group == "hri.tutors" else found

    monkeypatch.setattr(registry.metadata, "entry_points", entry_points)
    monkeypatch.delenv(registry.DISABLE_ENV, raising=False)
    return extra


def test_a_third_party_tutor_loads_from_its_entry_point(plugin_package):
    assert "acme-waver" in registry.names("hri.tutors")
    assert registry.entries("hri.tutors")["acme-waver"].distribution == "acme-tutors"
    cls = registry.load("hri.tutors", "acme-waver")
    assert cls.__name__ == "Waver"
    assert cls().act({})["gaze"] == 1


@pytest.mark.parametrize(
    "name,message",
    [
        (
            "acme-twoargs",
            r"tutor 'acme-twoargs' \(acme_tutors.TwoArgs\): act\(self, observation, extra\)",
        ),
        ("acme-number", r"tutor 'acme-number': expected a class"),
        (
            "acme-missing",
            r"tutor 'acme-missing' 'acme_tutors:Nope': module 'acme_tutors' has no attribute",
        ),
        (
            "acme-broken",
            r"tutor 'acme-broken' 'acme_broken:Tutor' failed to import .*acme is broken",
        ),
    ],
)
def test_a_broken_entry_point_fails_with_its_name(plugin_package, name, message):
    with pytest.raises(PluginLoadError, match=message):
        registry.load("hri.tutors", name)
    # the built-ins still load: one broken plugin never breaks the others
    assert registry.load("hri.tutors", "pointer").__name__ == "Pointer"


def test_disabling_autoload_hides_third_party_tutors_but_not_builtins(plugin_package, monkeypatch):
    monkeypatch.setenv(registry.DISABLE_ENV, "1")
    names = registry.names("hri.tutors")
    assert names == BUILTINS
    with pytest.raises(
        UnknownPluginError, match=r"unknown tutor 'acme-waver'; known tutors: demonstrator"
    ):
        registry.load("hri.tutors", "acme-waver")
    # naming the class directly still works with autoloading off
    assert registry.load("hri.tutors", "acme_tutors:Waver").__name__ == "Waver"


def test_register_in_process_is_validated(monkeypatch):
    monkeypatch.setattr(registry, "_cache", {})

    class Shouts(Good):
        channels: ClassVar[frozenset[str]] = frozenset({"speech"})

    registry.register("hri.tutors", "shouts", Shouts)
    try:
        with pytest.raises(PluginLoadError, match=r"tutor 'shouts'.*unknown channels"):
            registry.load("hri.tutors", "shouts")
        registry.register("hri.tutors", "good", Good)
        assert registry.load("hri.tutors", "good") is Good
    finally:
        registry.unregister("hri.tutors", "shouts")
        registry.unregister("hri.tutors", "good")


def test_import_hri_imports_no_tutor_module():
    code = (
        "import sys, hri, hri.tutor_api, hri.registry, hri.testing\n"
        "hri.registry.names('hri.tutors')\n"
        "print(sorted(m for m in sys.modules if m == 'tutors' or m.startswith('tutors.')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_default_reset_keeps_the_given_generator():
    tutor = Good()
    gen = np.random.default_rng(5)
    tutor.reset(gen)
    assert tutor.rng is gen
