"""The robot's view as a single-agent Gymnasium env, tutors driven by their policies.

``hri.as_gymnasium("grid/fetch-v0", tutors=["human"])`` or
``hri.as_gymnasium("scenarios/default.toml")``: every step, the tutors act on
their privileged observations through their policies and the scene turns that
into what the robot perceives; the env returns the robot's observation, the
task reward and the robot's info. Any single-agent RL library can train a robot
against simulated tutors this way. By default the tutors may use every channel
but demonstration (a demonstrated step would override the agent's action); pass
``demonstrations=True`` to let them drive.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from hri import registry
from hri.make import make
from hri.scenes.base import tutor_id
from hri.tutor_api import NO_CUE

__all__ = ["RobotView", "as_gymnasium"]


class RobotView(gymnasium.Env):
    """A PettingZoo social scene seen from its robot, with tutor policies inside."""

    metadata = {"render_modes": ["rgb_array", "ansi"]}

    def __init__(
        self,
        scene_id: str,
        scene_options: dict[str, Any],
        tutors: list[Any],
        channels: list[set[str]],
    ) -> None:
        self.scene = make(scene_id, **{**scene_options, "n_tutors": len(tutors)})
        self.render_mode = self.scene.render_mode
        self.tutors = tutors
        self.channels = channels
        self.observation_space = self.scene.observation_space("robot")
        self.action_space = self.scene.action_space("robot")
        self._obs: dict[str, Any] = {}
        self._tutor_seeds: np.random.SeedSequence | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        # the scene's seed and the tutors' generators both come from this env's np_random
        scene_seed = int(self.np_random.integers(2**31))
        if self._tutor_seeds is None or seed is not None:
            self._tutor_seeds = np.random.SeedSequence(int(self.np_random.integers(2**31)))
        self._obs, infos = self.scene.reset(seed=scene_seed)
        for tutor, ss in zip(self.tutors, self._tutor_seeds.spawn(len(self.tutors)), strict=True):
            tutor.reset(np.random.default_rng(ss))
        return self._obs["robot"], infos["robot"]

    def step(self, action):
        actions: dict[str, Any] = {"robot": int(action)}
        for i, (tutor, allowed) in enumerate(zip(self.tutors, self.channels, strict=True)):
            proposed = tutor.act(self._obs[tutor_id(i)])
            actions[tutor_id(i)] = {**NO_CUE, **{c: int(proposed[c]) for c in allowed}}
        obs, rewards, terms, truncs, infos = self.scene.step(actions)
        self._obs = obs
        if terms["robot"] or truncs["robot"]:
            for tutor in self.tutors:
                tutor.end_episode()
        return (
            obs["robot"],
            float(rewards["robot"]),
            bool(terms["robot"]),
            bool(truncs["robot"]),
            infos["robot"],
        )

    def render(self):
        return self.scene.render()

    def close(self) -> None:
        self.scene.close()


def as_gymnasium(
    scene_id_or_scenario: str | Path,
    *,
    tutors: list[str | tuple[str, dict[str, Any]]] | None = None,
    demonstrations: bool = False,
    **scene_options: Any,
) -> RobotView:
    """A Gymnasium env of the robot's view.

    ``scene_id_or_scenario``: a scene id (then ``tutors`` names tutor ids, or
    ``(id, params)`` pairs, and keyword arguments are scene options) or a
    scenario TOML file (its scene, options and tutors are used).
    """
    text = str(scene_id_or_scenario)
    if text.endswith(".toml"):
        from hri.scenario import load_scenario

        sc = load_scenario(text)
        specs = [(t.id, dict(t.params)) for t in sc.tutors]
        scene_id, options = sc.scene.id, {**sc.scene.options, **scene_options}
        if sc.budget.max_steps is not None:
            options.setdefault("max_cycles", sc.budget.max_steps)
    else:
        scene_id, options = text, dict(scene_options)
        specs = [(t, {}) if isinstance(t, str) else (t[0], dict(t[1])) for t in (tutors or [])]
    objs, channels = [], []
    for tid, params in specs:
        cls = registry.load("hri.tutors", tid)
        objs.append(cls(**params))
        allowed = set(cls.channels) if demonstrations else set(cls.channels) - {"demo"}
        channels.append(allowed)
    return RobotView(scene_id, options, objs, channels)
