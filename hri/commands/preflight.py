"""Checks a command runs on a scenario before it writes anything."""

from __future__ import annotations

from hri import registry
from hri.errors import HRIError


def preflight(sc) -> None:
    """Build the scenario's scene once, so that an option only the scene can check (a
    ``target`` that is not one of its objects) fails before anything is written."""
    from hri.errors import ScenarioError
    from hri.make import scene_factory

    options = {**sc.scene.options, "n_tutors": len(sc.tutors)}
    if sc.budget.max_steps is not None:
        options["max_cycles"] = sc.budget.max_steps
    try:
        scene = scene_factory(sc.scene.id)(**options)
    except HRIError as exc:
        raise ScenarioError(f"{sc.source}: scene.options: {exc}") from None
    except (ValueError, TypeError, KeyError) as exc:
        raise ScenarioError(f"{sc.source}: scene.options: {type(exc).__name__}: {exc}") from None
    has_model = hasattr(scene, "model_arrays")
    scene.close()
    learner = registry.load("hri.learners", sc.learner.id)
    if getattr(learner, "requires_model", False) and not has_model:
        raise ScenarioError(
            f"{sc.source}: learner.id: learner {sc.learner.id!r} plans on an exact model, which "
            f"scene {sc.scene.id!r} does not have (the classic/ scenes do)"
        )
