"""The social scene: a PettingZoo ParallelEnv with one robot and 0..N tutors.

This base class is the *body* shared by every scene (grid, classic, tabletop):
it turns each tutor's decision (point at k, gaze at k, feedback, demonstrate a)
into what the robot perceives -- a ray with angular motor noise, a gaze
direction with jitter, a feedback value -- after a configured delay, executes a
demonstrated action for the robot (kinesthetic teaching), and counts every cue
given (tutor effort). It never decides what a tutor says: that is the tutor
policy in ``tutors/``.

A subclass supplies the world: the robot's dynamics, the referents (objects and
places a cue can refer to), the tutors' bodies, and an oracle that gives the
ground truth a tutor may know (the current subgoal, the optimal actions, the
task phase). See :class:`SocialScene` for the hooks.

Timing (simultaneous moves): every agent acts on the observation of step t.
A cue decided at step t is in the robot's observation returned by step
``t + delay``; feedback a tutor decides at step t judges the robot action it saw
(the one of step t-1), so with ``feedback_delay = d`` the feedback in the
observation returned by step t judges the robot action of step ``t - 1 - d``.
A demonstration at step t is executed at step t, in the state the tutor saw.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from hri.cues import (
    FEEDBACK_VALUES,
    NormalStream,
    cue_space,
    noisy_direction,
    noisy_ray_2d,
    ray_to,
    tutor_action_space,
)
from hri.scenes.bodies import CHANNELS, TutorBody
from hri.scenes.options import SceneOptions

__all__ = ["CHANNELS", "Oracle", "SceneOptions", "SocialScene", "robot_id", "tutor_id"]

ROBOT = "robot"


def robot_id() -> str:
    return ROBOT


def tutor_id(i: int) -> str:
    return f"tutor_{i}"


@dataclass
class Oracle:
    """Ground truth of the current state, as a privileged tutor may know it.

    ``optimal``: ``(n_robot_actions,)`` bool, the actions on a shortest path to
    the current subgoal. ``target``: referent index of the current subgoal's
    focus (``-1``: none). ``phase``: index of the ground-truth task phase.
    ``goal``: ``(max_subgoals, 2)`` int, the task as (what, where) referent
    pairs, ``-1``-padded.
    """

    optimal: np.ndarray
    target: int
    phase: int
    phase_name: str
    goal: np.ndarray


class SocialScene(ParallelEnv):
    """Base class of every scene. Subclasses set the class attributes and hooks.

    Cue noise: one standard normal per ray from :attr:`np_random`, whatever the
    noise setting. In 2-D they are fetched 256 at a time (:class:`~hri.cues.NormalStream`,
    restarted at every reset): a seed still fixes every draw, but a subclass's own
    draws (stochastic dynamics) interleave with the noise a block at a time.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array", "ansi", "human"],
        "name": "social_scene",
        "is_parallelizable": True,
    }
    Options: ClassVar[type[SceneOptions]] = SceneOptions
    #: spatial dimension of cue geometry (2 or 3)
    dim: ClassVar[int] = 2

    # -- hooks for subclasses -------------------------------------------------
    n_robot_actions: int
    n_referents: int
    max_phases: int
    max_subgoals: int
    extent: float  # |coordinate| bound of positions

    def _make_world(self, rng: np.random.Generator) -> None:
        raise NotImplementedError

    def _robot_act(self, action: int) -> float:
        """Execute one robot action; return the task reward."""
        raise NotImplementedError

    def _task_done(self) -> bool:
        raise NotImplementedError

    def _task_success(self) -> bool:
        """Whether an ended task ended well (default: every end is a success;
        a scene with failing ends, like the 4x3 gridworld's -1 exit, overrides it)."""
        return True

    def _referent_positions(self) -> np.ndarray:
        """``(n_referents, dim)`` current positions of everything a cue can refer to."""
        raise NotImplementedError

    def referent_names(self) -> list[str]:
        raise NotImplementedError

    def _tutor_body(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Initial (hand, head, heading) of tutor ``i`` after a reset."""
        raise NotImplementedError

    def _oracle(self) -> Oracle:
        raise NotImplementedError

    def _robot_position(self) -> np.ndarray:
        raise NotImplementedError

    def _robot_world_space(self) -> dict[str, spaces.Space]:
        """The scene-specific part of the robot's observation space."""
        return {}

    def _robot_world_obs(self) -> dict[str, Any]:
        return {}

    def _render_rgb(self) -> np.ndarray:
        raise NotImplementedError

    def _render_ansi(self) -> str:
        raise NotImplementedError

    # -- construction ---------------------------------------------------------
    def __init__(self, options: SceneOptions | None = None, **kwargs: Any) -> None:
        if options is None:
            options = self.Options(**kwargs)
        elif kwargs:
            options = options.model_copy(update=kwargs)
        self.options = options
        self.render_mode = options.render_mode
        self.possible_agents = [ROBOT] + [tutor_id(i) for i in range(options.n_tutors)]
        self._tutor_ids = self.possible_agents[1:]
        self._tutor_index = {a: i for i, a in enumerate(self._tutor_ids)}
        # per-tutor body noise, read every cue: looked up once here, not through pydantic each step
        self._point_sigma = [options.noise("point_noise", i) for i in range(options.n_tutors)]
        self._gaze_sigma = [options.noise("gaze_noise", i) for i in range(options.n_tutors)]
        self.agents: list[str] = []
        self.np_random, self.np_random_seed = seeding.np_random(None)
        self._t = 0
        self._world_ready = False

    @functools.cache  # noqa: B019 - one space object per agent, as PettingZoo asks
    def observation_space(self, agent: str) -> spaces.Space:
        n_t = self.options.n_tutors
        if agent == ROBOT:
            return spaces.Dict(
                {
                    **self._robot_world_space(),
                    "point": cue_space(n_t, self.dim, self.extent),
                    "gaze": cue_space(n_t, self.dim, self.extent),
                    "feedback": spaces.Box(-1.0, 1.0, (n_t,), np.float32),
                    "demonstrated": spaces.Discrete(2),
                    "last_action": spaces.Discrete(self.n_robot_actions + 1),
                }
            )
        self._check_tutor(agent)
        ext = self.extent
        return spaces.Dict(
            {
                "target": spaces.Discrete(self.n_referents + 1),
                "optimal_actions": spaces.MultiBinary(self.n_robot_actions),
                "last_action": spaces.Discrete(self.n_robot_actions + 1),
                "last_action_optimal": spaces.Discrete(3),
                "demonstrated": spaces.Discrete(2),
                "phase": spaces.Discrete(self.max_phases),
                "goal": spaces.Box(-1, self.n_referents, (self.max_subgoals, 2), np.int64),
                "robot_position": spaces.Box(-ext, ext, (self.dim,), np.float32),
                "referents": spaces.Box(-ext, ext, (self.n_referents, self.dim), np.float32),
                "hand": spaces.Box(-ext, ext, (self.dim,), np.float32),
            }
        )

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Space:
        if agent == ROBOT:
            return spaces.Discrete(self.n_robot_actions)
        self._check_tutor(agent)
        return tutor_action_space(self.n_referents, self.n_robot_actions)

    def _check_tutor(self, agent: str) -> None:
        if agent not in self.possible_agents:
            raise KeyError(f"unknown agent {agent!r}; agents: {self.possible_agents}")

    # -- the episode ----------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None or not self._world_ready:
            self.np_random, self.np_random_seed = seeding.np_random(seed)
        rng = self.np_random
        self._make_world(rng)
        self._world_ready = True
        self.agents = list(self.possible_agents)
        self._t = 0
        # cues in flight: due step -> [(tutor, kind, value)]; kind is "point" | "gaze" | "feedback"
        self._pending: dict[int, list[tuple[int, str, Any]]] = {}
        # the cue noise of this episode, drawn from np_random a block at a time
        self._normals = NormalStream(rng)
        self._bodies = []
        for i in range(self.options.n_tutors):
            hand, head, heading = self._tutor_body(i)
            self._bodies.append(
                TutorBody(
                    np.asarray(hand, float), np.asarray(head, float), np.asarray(heading, float)
                )
            )
        self._effort_sum = dict.fromkeys(CHANNELS, 0)
        self._last_action = -1
        self._last_optimal = 0  # 0 none, 1 optimal, 2 not optimal
        self._demonstrated = False
        self._success = False
        self._return = 0.0
        self._clear_perceived()
        self._oracle_now = self._oracle()
        obs = {a: self._observe(a) for a in self.agents}
        return obs, {a: self._info(a) for a in self.agents}

    def _clear_perceived(self) -> None:
        n_t, w = self.options.n_tutors, 1 + 2 * self.dim
        self._seen_point = np.zeros((n_t, w), np.float32)
        self._seen_gaze = np.zeros((n_t, w), np.float32)
        self._seen_feedback = np.zeros(n_t, np.float32)
        self._seen_out_of_bounds = False  # True once a perceived ray leaves the observation bounds

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset()")
        opts = self.options
        oracle_before = self._oracle_now
        tutor_actions = [
            (i, act) for i, a in enumerate(self._tutor_ids) if (act := actions.get(a)) is not None
        ]

        # 1. kinesthetic demonstration: the first demonstrating tutor drives the robot
        robot_action = actions.get(ROBOT)
        demonstrated = False
        for i, act in tutor_actions:
            demo = int(act["demo"])
            if demo > 0:
                robot_action = demo - 1
                demonstrated = True
                self._count_effort(i, "demos")
                break
        if robot_action is None:
            robot_action = (
                0  # a robot that gives no action takes action 0 (a no-op where the scene has one)
            )
        robot_action = int(robot_action)
        if not 0 <= robot_action < self.n_robot_actions:
            raise ValueError(
                f"robot action {robot_action} outside Discrete({self.n_robot_actions})"
            )

        # 2. the world moves
        reward = float(self._robot_act(robot_action))
        self._return += reward
        self._last_action = robot_action
        self._last_optimal = 1 if oracle_before.optimal[robot_action] else 2
        self._demonstrated = demonstrated

        # 3. cue physics: decisions become rays, delayed; 4. what arrives now is perceived
        self._clear_perceived()
        if tutor_actions:
            self._give_cues(tutor_actions)
        for tutor, kind, value in self._pending.pop(self._t, ()):
            self._perceive(tutor, kind, value)
        self._t += 1

        # 5. bookkeeping
        done = bool(self._task_done())
        self._success = done and bool(self._task_success())
        truncated = (not done) and self._t >= opts.max_cycles
        self._oracle_now = self._oracle()
        agents = self.agents
        obs = {a: self._observe(a) for a in agents}
        rewards = dict.fromkeys(agents, reward)  # cooperative: tutors share the task reward
        terms = dict.fromkeys(agents, done)
        truncs = dict.fromkeys(agents, truncated)
        infos = {a: self._info(a) for a in agents}
        if done or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    def _give_cues(self, tutor_actions: list[tuple[int, Any]]) -> None:
        """Turn each tutor's point/gaze/feedback decision into a cue in flight."""
        opts = self.options
        referents = np.asarray(self._referent_positions(), float)
        if self.dim == 2:  # rows as float pairs for the scalar ray math
            referents = referents.tolist()
        cue_due, feedback_due = self._t + opts.cue_delay, self._t + opts.feedback_delay
        for i, act in tutor_actions:
            body = self._bodies[i]
            point, gaze = int(act["point"]), int(act["gaze"])
            fb = FEEDBACK_VALUES[int(act["feedback"])]
            # gaze before point: the order of the noise draws is part of what a seed means
            if gaze > 0:
                target = referents[gaze - 1]
                origin, seen = self._noisy_ray(body.head, target, self._gaze_sigma[i])
                body.heading = seen  # the head turns where it looks
                self._send(cue_due, i, "gaze", (origin, seen))
                self._count_effort(i, "gaze")
            if point > 0:
                target = referents[point - 1]
                origin, seen = self._noisy_ray(body.hand, target, self._point_sigma[i])
                self._send(cue_due, i, "point", (origin, seen))
                self._count_effort(i, "pointing")
            if fb != 0:
                self._send(feedback_due, i, "feedback", fb)
                self._count_effort(i, "feedback_pos" if fb > 0 else "feedback_neg")

    def _noisy_ray(self, origin: np.ndarray, target: np.ndarray, sigma: float) -> tuple[Any, Any]:
        """(origin, unit direction) of a ray toward ``target`` with angular noise ``sigma``.

        Exactly one standard normal per ray, whatever ``sigma`` (see :func:`noisy_direction`).
        """
        if self.dim == 2:  # scalar math: numpy's per-call cost dominates on 2-vectors
            if self._normals.rng is not self.np_random:  # the generator was replaced: follow it
                self._normals = NormalStream(self.np_random)
            o = tuple(origin.tolist())
            return o, noisy_ray_2d(o, target, self._normals() * sigma)
        return origin.copy(), noisy_direction(ray_to(origin, target), sigma, self.np_random)

    def _send(self, due: int, tutor: int, kind: str, value: Any) -> None:
        """Put a cue in flight, perceived at step ``due`` (optional hook).

        ``kind`` is "point" or "gaze" with ``value`` = (origin, unit direction), or
        "feedback" with its value in {-1, +1}. Every cue a tutor gives passes here once,
        in the step it is given; a subclass may extend this to watch them (call super()).
        """
        if due == self._t:  # no delay: perceived this very step
            self._perceive(tutor, kind, value)
        else:
            self._pending.setdefault(due, []).append((tutor, kind, value))

    def _perceive(self, tutor: int, kind: str, value: Any) -> None:
        """Write an arriving cue into what the robot perceives this step.

        A tutor sends at most one cue of a kind per step and each kind has one
        delay, so at most one cue of a kind arrives per tutor and step.
        """
        if kind == "feedback":
            self._seen_feedback[tutor] = value
            return
        origin, direction = value
        row = (1.0, *origin, *direction)
        (self._seen_point if kind == "point" else self._seen_gaze)[tutor] = row
        # the active flag and a unit direction stay within any extent >= 1, so only the origin
        # can leave the bounds (after the float32 cast a unit component is at most 1.0)
        ext = self.extent
        if ext < 1.0 or max(origin) > ext or min(origin) < -ext:
            self._seen_out_of_bounds = True

    def _count_effort(self, tutor: int, channel: str) -> None:
        """One more cue on ``channel`` by ``tutor``, in its body's counter and in the total."""
        self._bodies[tutor].effort[channel] += 1
        self._effort_sum[channel] += 1

    # -- observations and infos --------------------------------------------------
    def _observe(self, agent: str) -> dict[str, Any]:
        last = self._last_action + 1
        if agent == ROBOT:
            if self._seen_out_of_bounds:
                ext = self.extent
                point, gaze = (
                    np.clip(self._seen_point, -ext, ext),
                    np.clip(self._seen_gaze, -ext, ext),
                )
            else:  # clipping would change nothing
                point, gaze = self._seen_point.copy(), self._seen_gaze.copy()
            return {
                **self._robot_world_obs(),
                "point": point,
                "gaze": gaze,
                "feedback": self._seen_feedback.copy(),
                "demonstrated": int(self._demonstrated),
                "last_action": last,
            }
        i = self._tutor_index[agent]
        o = self._oracle_now
        return {
            "target": o.target + 1,
            "optimal_actions": o.optimal.astype(np.int8),
            "last_action": last,
            "last_action_optimal": self._last_optimal,
            "demonstrated": int(self._demonstrated),
            "phase": min(o.phase, self.max_phases - 1),
            "goal": o.goal.astype(np.int64),
            "robot_position": self._robot_position().astype(np.float32),
            "referents": self._referent_positions().astype(np.float32),
            "hand": self._bodies[i].hand.astype(np.float32),
        }

    def effort(self) -> dict[str, int]:
        """Cues given so far this episode, summed over tutors, by channel."""
        return dict(self._effort_sum)  # kept equal to the sum of the bodies' counters

    def _info(self, agent: str) -> dict[str, Any]:
        o = self._oracle_now
        info = {
            "phase": o.phase,
            "phase_name": o.phase_name,
            "success": self._success,
            "step": self._t,
            "effort": dict(self._effort_sum),
        }
        if agent == ROBOT:
            info["executed_action"] = self._last_action
        else:
            info["own_effort"] = dict(self._bodies[self._tutor_index[agent]].effort)
        return info

    # -- rendering ----------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            return None
        if not self._world_ready:
            raise RuntimeError("render() before reset()")
        if self.render_mode == "rgb_array":
            return self._render_rgb()
        text = self._render_ansi()
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self) -> None:
        pass

    # -- helpers for renderers ----------------------------------------------------
    def perceived_cues(self) -> dict[str, np.ndarray]:
        """What the robot perceives now: ``point``/``gaze`` rows ``[active, origin, dir]``."""
        return {
            "point": self._seen_point.copy(),
            "gaze": self._seen_gaze.copy(),
            "feedback": self._seen_feedback.copy(),
        }

    def tutor_bodies(self) -> list[TutorBody]:
        return self._bodies
