"""The social scene: a PettingZoo ParallelEnv with one robot and 0..N tutors.

This base class is the *body* shared by every scene (grid, classic, tabletop):
it turns each tutor's decision (point at k, gaze at k, feedback, demonstrate a)
into what the robot perceives -- a ray with angular motor noise, a gaze
direction with jitter, a feedback value -- after a configured delay, executes a
demonstrated action for the robot (kinesthetic teaching), and counts every cue
given (tutor effort). It never decides what a tutor says: that is the tutor
policy in ``tutors/``. What the channels are comes from
:mod:`hri.scenes.channels`; what a tutor's body does, from
:class:`~hri.scenes.bodies.TutorBody`.

:meth:`SocialScene.step` is one fixed pipeline (no scene overrides it), as
hmmlearn's ``fit`` calls ``_init``, ``_do_estep`` and ``_do_mstep``::

    check the actions            ActionError naming the agent, key, value and space
    aim the bodies               body.aim(part, referent), in the world the tutors saw
    decode the robot's action    _decode_robot_action(action) -> (action index, command)
    take the demonstration       the first demonstrating tutor drives the robot
    the world moves              _robot_act(command) or _demonstrate(action index)
    emit the cues                channel.emit per tutor: body.show, noise, effort
    rest the bodies              body.rest()
    perceive what arrives        channel.perceive, after each channel's delay
    after the step               _after_step() (e.g. draw the perceived rays)
    bookkeeping                  done, success, oracle, observations, infos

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

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from hri.cues import NormalStream, noisy_direction, noisy_ray_2d, ray_to
from hri.scenes import channels as channel_registry
from hri.scenes.actions import ActionError, check_discrete, check_tutor_action, is_plain_action
from hri.scenes.bodies import CHANNELS, TutorBody
from hri.scenes.channels import CueChannel, RayChannel
from hri.scenes.options import SceneOptions
from hri.scenes.privileged import Oracle, tutor_observation, tutor_observation_space
from hri.scenes.robot_signals import RobotSignals, check_supported

__all__ = [
    "CHANNELS",
    "ActionError",
    "Oracle",
    "SceneOptions",
    "SocialScene",
    "robot_id",
    "tutor_id",
]

ROBOT = "robot"


def robot_id() -> str:
    return ROBOT


def tutor_id(i: int) -> str:
    return f"tutor_{i}"


class SocialScene(ParallelEnv):
    """Base class of every scene. Subclasses set the class attributes and fill in the hooks.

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
    #: whether the scene has the robot-to-tutor channels (option ``robot_signals``,
    #: :mod:`hri.scenes.robot_signals`)
    has_robot_signals: ClassVar[bool] = False

    # -- hooks for subclasses -------------------------------------------------
    n_robot_actions: int
    n_referents: int
    max_phases: int
    max_subgoals: int
    extent: float  # |coordinate| bound of positions

    def _make_world(self, rng: np.random.Generator) -> None:
        raise NotImplementedError

    def _robot_action_space(self) -> spaces.Space:
        """The robot's action space (default ``Discrete(n_robot_actions)``)."""
        return spaces.Discrete(self.n_robot_actions)

    def _decode_robot_action(self, action: Any) -> tuple[int, Any]:
        """``(action index, command)`` of a robot action: the index is what the tutors see
        as executed (``last_action``, judged by the oracle), the command what
        :meth:`_robot_act` executes. Default: a checked ``Discrete`` index, both the same;
        None (no action) is action 0. Raise :class:`ActionError` for a wrong action."""
        if type(action) is int and 0 <= action < self.n_robot_actions:  # the common case, fast
            return action, action
        if action is None:
            return 0, 0
        a = check_discrete(ROBOT, None, action, self.robot_move_space())
        return a, a

    def _robot_act(self, command: Any) -> float:
        """Execute one robot command (see :meth:`_decode_robot_action`); return the task reward."""
        raise NotImplementedError

    def _demonstrate(self, action: int) -> float:
        """Execute action ``action`` as a tutor guides the robot through it; return the reward.
        Default: as if the robot did it (a scene with a real arm lets the tutor move it)."""
        return self._robot_act(action)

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

    def _tutor_body(self, i: int) -> TutorBody | tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tutor ``i``'s body after a reset: a :class:`TutorBody` or its (hand, head, heading)."""
        raise NotImplementedError

    def _oracle(self) -> Oracle:
        raise NotImplementedError

    def _robot_position(self) -> np.ndarray:
        raise NotImplementedError

    def _robot_world_space(self) -> dict[str, spaces.Space]:
        """The scene-specific part of the robot's observation space."""
        return {}

    def _robot_world_obs(self) -> dict[str, Any]:
        """The scene-specific part of the robot's observation, as a new dict."""
        return {}

    def _after_step(self) -> None:
        """Called once the step's cues are perceived, before the observations (default: nothing)."""

    def episode_model(self) -> Any:
        """The episode ``reset`` just started as a plain state machine for a learner's
        :meth:`~hri.learner_api.Learner.run_episode`, or None (default: the scene has none;
        the classic scenes' :class:`~hri.scenes.classic.episode_model.TabularEpisode`).
        Asked only of a scene without tutors (:meth:`hri.session.TutorSession.episode_model`)."""
        return None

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
        check_supported(self)
        self._signals: RobotSignals | None = None
        self.render_mode = options.render_mode
        self.possible_agents = [ROBOT] + [tutor_id(i) for i in range(options.n_tutors)]
        self._tutor_ids = self.possible_agents[1:]
        self._tutor_index = {a: i for i, a in enumerate(self._tutor_ids)}
        #: every channel of this scene (built-ins, then plugins), in effort-column order
        self.channels = channel_registry.registered()
        self.effort_columns = channel_registry.effort_columns(self.channels)
        cues = [c for c in self.channels if isinstance(c, CueChannel)]
        self._cues_by_rank = sorted(cues, key=lambda c: c.emit_rank)
        self._cues = cues
        # (channel, delay) in emission order: read every step, so built once here
        self._emitters = [
            (c, c.name, c.rest, int(getattr(options, c.delay_option))) for c in self._cues_by_rank
        ]
        # per-tutor body noise, read every cue: looked up once here, not through pydantic each step
        self._noise = {
            c.noise_option: [options.noise(c.noise_option, i) for i in range(options.n_tutors)]
            for c in cues
            if isinstance(c, RayChannel)
        }
        self._spaces: dict[tuple[str, str], spaces.Space] = {}  # per instance, as PettingZoo asks
        self.agents: list[str] = []
        self.np_random, self.np_random_seed = seeding.np_random(None)
        self._t = 0
        self._world_ready = False

    def observation_space(self, agent: str) -> spaces.Space:
        space = self._spaces.get(("obs", agent))
        if space is None:
            space = self._spaces["obs", agent] = self._make_observation_space(agent)
        return space

    def action_space(self, agent: str) -> spaces.Space:
        space = self._spaces.get(("act", agent))
        if space is None:
            if agent == ROBOT:
                space = self._robot_action_space()
                if self.options.robot_signals:
                    space = RobotSignals(self).action_space(space)
            else:
                self._check_agent(agent)
                space = spaces.Dict({c.name: c.action_space(self) for c in self.channels})
            self._spaces["act", agent] = space
        return space

    def robot_move_space(self) -> spaces.Space:
        """The robot's moves: its action space, or its ``move`` part with robot signals."""
        space = self.action_space(ROBOT)
        return space["move"] if self.options.robot_signals else space

    def _make_observation_space(self, agent: str) -> spaces.Space:
        if agent == ROBOT:
            return spaces.Dict(
                {
                    **self._robot_world_space(),
                    **{c.percept: c.percept_space(self) for c in self._cues},
                    "demonstrated": spaces.Discrete(2),
                    "last_action": spaces.Discrete(self.n_robot_actions + 1),
                }
            )
        self._check_agent(agent)
        space = tutor_observation_space(self)
        if self.options.robot_signals:
            space = spaces.Dict({**space.spaces, **RobotSignals(self).observation_space()})
        return space

    def _check_agent(self, agent: str) -> None:
        if agent not in self.possible_agents:
            raise KeyError(f"unknown agent {agent!r}; agents: {self.possible_agents}")

    def no_cue(self) -> dict[str, int]:
        """The action of a tutor of this scene that shows and says nothing."""
        return {c.name: c.rest for c in self.channels}

    # -- the episode ----------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None or not self._world_ready:
            self.np_random, self.np_random_seed = seeding.np_random(seed)
        rng = self.np_random
        self._make_world(rng)
        self._world_ready = True
        if self.options.robot_signals:
            self._signals = RobotSignals(self)
        self.agents = list(self.possible_agents)
        self._agent_set = frozenset(self.agents)
        self._t = 0
        # cues in flight: due step -> [(channel, tutor, cue)]
        self._pending: dict[int, list[tuple[CueChannel, int, Any]]] = {}
        # the cue noise of this episode, drawn from np_random a block at a time
        self._normals = NormalStream(rng)
        self._bodies: list[TutorBody] = []
        for i in range(self.options.n_tutors):
            body = self._tutor_body(i)
            if not isinstance(body, TutorBody):
                hand, head, heading = body
                body = TutorBody(
                    np.asarray(hand, float), np.asarray(head, float), np.asarray(heading, float)
                )
            body.effort = dict.fromkeys(self.effort_columns, 0)
            self._bodies.append(body)
        self._moving_bodies = [b for b in self._bodies if b.moves]
        self._effort_sum = dict.fromkeys(self.effort_columns, 0)
        if self.__dict__.get("_blanks") is None:  # a percept space per reset costs ~0.2 ms
            self._blanks = {c.name: c.blank(self) for c in self._cues}
        self._last_action = -1
        self._last_optimal = 0  # 0 none, 1 optimal, 2 not optimal
        self._demonstrated = False
        self._success = False
        self._return = 0.0
        self._tutor_bounds = (
            tuple(
                (name, int(space.n))
                for name, space in self.action_space(tutor_id(0)).spaces.items()
            )
            if self.options.n_tutors
            else ()
        )
        self._clear_perceived(all_channels=True)
        self._oracle_now = self._oracle()
        obs = {a: self._observe(a) for a in self.agents}
        return obs, {a: self._info(a) for a in self.agents}

    def _clear_perceived(self, all_channels: bool = False) -> None:
        # only the channels something arrived on last step need blanking again (the robot
        # gets copies, so the buffers themselves are never handed out)
        if all_channels:
            self._seen = {name: blank.copy() for name, blank in self._blanks.items()}
        else:
            for name in self._written:
                self._seen[name][...] = self._blanks[name]
        self._written: set[str] = set()
        #: True once a perceived ray leaves the observation bounds this step (channels clip then)
        self.rays_out_of_bounds = False

    def step(self, actions: dict[str, Any]):
        """One step of the fixed pipeline (see the module docstring); no scene overrides it."""
        if not self.agents:
            raise RuntimeError("step() called on a finished episode; call reset()")
        tutor_actions = self._read_actions(actions)
        oracle_before = self._oracle_now

        if tutor_actions and self._moving_bodies:
            self._aim_bodies(tutor_actions)
        robot_action = actions.get(ROBOT)
        if self._signals is not None:  # look / ask beside the move
            robot_action = self._signals.read(robot_action)
        executed, command = self._decode_robot_action(robot_action)
        demo = self._take_demonstration(tutor_actions)
        if demo is None:
            reward = float(self._robot_act(command))
        else:
            executed = demo
            reward = float(self._demonstrate(demo))
        self._return += reward
        self._last_action = executed
        self._last_optimal = 1 if oracle_before.optimal[executed] else 2
        self._demonstrated = demo is not None

        self._clear_perceived()
        if tutor_actions:
            self._emit_cues(tutor_actions)
        for body in self._moving_bodies:
            body.rest()
        for channel, tutor, cue in self._pending.pop(self._t, ()):
            channel.perceive(self, self._seen[channel.name], tutor, cue)
            self._written.add(channel.name)
        self._t += 1
        self._after_step()
        return self._finish_step(reward)

    def _read_actions(self, actions: dict[str, Any]) -> list[tuple[int, dict[str, int]]]:
        """The checked actions of the tutors that gave one, as ``(tutor index, action)``."""
        if not isinstance(actions, dict):
            raise ActionError(
                f"step() takes a dict of agent -> action, got {type(actions).__name__}"
            )
        if not actions.keys() <= self._agent_set:
            unknown = sorted(map(str, actions.keys() - self._agent_set))
            raise ActionError(f"actions for unknown agents {unknown}; agents now: {self.agents}")
        out = []
        for i, agent in enumerate(self._tutor_ids):
            act = actions.get(agent)
            if act is not None:
                if not is_plain_action(act, self._tutor_bounds):  # else: say what is wrong
                    act = check_tutor_action(agent, act, self.action_space(agent))
                out.append((i, act))
        return out

    def _aim_bodies(self, tutor_actions: list[tuple[int, dict[str, int]]]) -> None:
        referents = np.asarray(self._referent_positions(), float)
        for i, act in tutor_actions:
            body = self._bodies[i]
            for channel in self._cues_by_rank:
                channel.aim(self, body, act[channel.name], referents)

    def _take_demonstration(self, tutor_actions: list[tuple[int, dict[str, int]]]) -> int | None:
        """The action the first demonstrating tutor drives the robot with (None: nobody)."""
        for i, act in tutor_actions:
            demo = act["demo"]
            if demo > 0:
                self.count_effort(i, "demos")
                return demo - 1
        return None

    def _emit_cues(self, tutor_actions: list[tuple[int, dict[str, int]]]) -> None:
        """Turn each tutor's decisions into cues in flight, channel by channel."""
        referents = np.asarray(self._referent_positions(), float)
        if self.dim == 2:  # rows as float pairs for the scalar ray math
            referents = referents.tolist()
        t, bodies, seen = self._t, self._bodies, self._seen
        for i, act in tutor_actions:
            body = bodies[i]
            for channel, name, rest, delay in self._emitters:
                value = act[name]
                if value == rest:
                    continue
                cue = channel.emit(self, i, body, value, referents)
                if cue is None:
                    continue
                if delay == 0:  # perceived this very step
                    channel.perceive(self, seen[name], i, cue)
                    self._written.add(name)
                else:
                    self._pending.setdefault(t + delay, []).append((channel, i, cue))

    def _finish_step(self, reward: float):
        done = bool(self._task_done())
        self._success = done and bool(self._task_success())
        truncated = (not done) and self._t >= self.options.max_cycles
        self._oracle_now = self._oracle()
        agents = self.agents
        obs = {a: self._observe(a) for a in agents}
        rewards = dict.fromkeys(agents, reward)  # cooperative: tutors share the task reward
        terms = dict.fromkeys(agents, done)
        truncs = dict.fromkeys(agents, truncated)
        infos = {a: self._info(a) for a in agents}
        if done or truncated:
            self.agents = []
            self._agent_set = frozenset()
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    # -- for channels -------------------------------------------------------------
    def noisy_ray(self, origin: np.ndarray, target: Any, sigma: float) -> tuple[Any, Any]:
        """(origin, unit direction) of a ray toward ``target`` with angular noise ``sigma``.

        Exactly one standard normal per ray, whatever ``sigma`` (see :func:`noisy_direction`).
        """
        if self.dim == 2:  # scalar math: numpy's per-call cost dominates on 2-vectors
            if self._normals.rng is not self.np_random:  # the generator was replaced: follow it
                self._normals = NormalStream(self.np_random)
            o = tuple(origin.tolist())
            return o, noisy_ray_2d(o, target, self._normals() * sigma)
        return origin.copy(), noisy_direction(ray_to(origin, target), sigma, self.np_random)

    def body_noise(self, option: str, tutor: int) -> float:
        """The angular noise ``option`` (e.g. "point_noise", radians) of tutor ``tutor``'s body."""
        return self._noise[option][tutor]

    def count_effort(self, tutor: int, column: str) -> None:
        """One more cue in effort ``column`` by ``tutor``, in its body's counter and the total."""
        self._bodies[tutor].effort[column] += 1
        self._effort_sum[column] += 1

    # -- observations and infos --------------------------------------------------
    def _observe(self, agent: str) -> dict[str, Any]:
        last = self._last_action + 1
        if agent == ROBOT:
            obs = self._robot_world_obs()  # a fresh dict: filled in place (this runs every step)
            seen = self._seen
            for c in self._cues:
                obs[c.percept] = c.observe(self, seen[c.name])
            obs["demonstrated"] = int(self._demonstrated)
            obs["last_action"] = last
            return obs
        hand = self._bodies[self._tutor_index[agent]].hand
        obs = tutor_observation(
            self, self._oracle_now, hand, last, self._last_optimal, self._demonstrated
        )
        if self._signals is not None:
            obs.update(self._signals.observe())
        return obs

    def effort(self) -> dict[str, int]:
        """Cues given so far this episode, summed over tutors, by effort column."""
        if self._signals is not None:  # the robot's own signals, beside the tutors' cues
            return {**self._effort_sum, **self._signals.effort}
        return dict(self._effort_sum)  # kept equal to the sum of the bodies' counters

    def _info(self, agent: str) -> dict[str, Any]:
        o = self._oracle_now
        info = {
            "phase": o.phase,
            "phase_name": o.phase_name,
            "success": self._success,
            "step": self._t,
            "effort": self.effort(),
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
        """What the robot perceives now, by percept key: ``point``/``gaze`` rows
        ``[active, origin, dir]``, ``feedback`` values."""
        return {c.percept: self._seen[c.name].copy() for c in self._cues}

    def tutor_bodies(self) -> list[TutorBody]:
        return self._bodies
