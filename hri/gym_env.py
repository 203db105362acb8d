"""The robot's view as a single-agent Gymnasium env, tutors driven by their policies.

``hri.as_gymnasium("grid/fetch-v0", tutors=["human"])`` or
``hri.as_gymnasium("scenarios/default.toml")``: every step, the tutors act on
their privileged observations through their policies and the scene turns that
into what the robot perceives; the env returns the robot's observation, the
task reward and the robot's info (the executed action and the step: no ground
truth). Any single-agent RL library can train a robot against simulated tutors
this way.

The tutors come from a :class:`~hri.session.TutorSession`, the one ``hri run``
uses: the same bodies (each tutor's own noise), schedules, channel masks and
seeding. From a scenario file, episode ``k`` after ``reset(seed=s)`` is the
scenario's practice episode ``k`` of ``hri run`` with seed ``s`` (same scene
seed, same tutor generators). By default the tutors may use every channel but
demonstration (a demonstrated step would override the agent's action); pass
``demonstrations=True`` to let them drive.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium

from hri.session import TutorSession

__all__ = ["RobotView", "as_gymnasium"]


class RobotView(gymnasium.Env):
    """A PettingZoo social scene seen from its robot, with tutor policies inside.

    ``first_episode``: the session episode the first reset plays (a scenario's
    first practice episode), so schedules and seeds line up with ``hri run``.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"]}

    def __init__(self, session: TutorSession, *, first_episode: int = 0) -> None:
        self.session = session
        self.scene = session.scene
        self.render_mode = self.scene.render_mode
        self.first_episode = first_episode
        self.observation_space = self.scene.observation_space("robot")
        self.action_space = self.scene.action_space("robot")
        self._episode: int | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._episode is None:
            # a seed roots the run as `hri run --seed` does; without one, draw it from np_random
            root = seed if seed is not None else int(self.np_random.integers(2**63))
            self.session.seed(root)
            self._episode = self.first_episode
        else:
            self._episode += 1
        return self.session.start_episode(self._episode)

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.session.step(action)
        if terminated or truncated:
            self.session.end_episode()
        return obs, reward, terminated, truncated, info

    def render(self):
        return self.scene.render()

    def close(self) -> None:
        self.session.close()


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
    scenario TOML file (its scene, options, tutors and their schedules are used;
    keyword arguments override its scene options).
    """
    text = str(scene_id_or_scenario)
    first = 0
    if text.endswith(".toml"):
        from hri.scenario import load_scenario

        scenario = load_scenario(text)
        session = TutorSession.from_scenario(scenario, **scene_options)
        first = scenario.budget.demo_episodes
    else:
        session = TutorSession.make(text, tutors or [], **scene_options)
    if demonstrations:
        for seat in session.seats:
            practice = seat.allowed("practice", session.scene.channels)
            seat.practice_channels = sorted(practice | {"demo"})
    return RobotView(session, first_episode=first)
