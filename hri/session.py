"""The tutor session: tutor policies driving a scene's tutors, under one experimental protocol.

One object does, for every entry point alike (``hri run``, :func:`hri.as_gymnasium`,
:func:`hri.testing.check_tutor`), what giving a robot its tutors means:

* **bodies**: a tutor's own pointing and gaze accuracy (``Tutor.body_options()``)
  becomes per-tutor scene noise, so the session builds the scene;
* **schedules**: which tutors act in an episode (``when``, ``from_episode``,
  ``until_episode``);
* **masks**: which channels each may use (``demo_channels``/``practice_channels``,
  by default each channel's :attr:`~hri.scenes.channels.Channel.default_in`);
  every other channel stays at rest, so a tutor never needs to know a channel;
* **requested demonstrations**: when the robot asks for one (``ask = demo``,
  :mod:`hri.scenes.robot_signals`), a tutor's ``demo`` channel opens from the next step
  for as long as its answer lasts (:meth:`~hri.tutor_api.Tutor.demo_answer`: one step,
  until the task phase changes, or to the episode's end), or until it stops demonstrating;
* **seeding**: a run's seed roots a ``SeedSequence`` that spawns the scene's reset
  seeds, one stream per tutor (a child per episode it acts in) and the learner's;
* **what the robot is told**: its observation and an info without ground truth
  (:data:`~hri.learner_api.ROBOT_INFO_KEYS`).

>>> import hri
>>> session = hri.Session.make("grid/fetch-v0", tutors=["human"], layout="open")
>>> learner_seed = session.seed(0)
>>> obs, info = session.start_episode(0)
>>> while not session.done:
...     obs, reward, terminated, truncated, info = session.step(0)
>>> session.end_episode()
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError

from hri import registry
from hri.errors import OptionError, warn_once
from hri.learner_api import ROBOT_INFO_KEYS
from hri.make import scene_factory
from hri.scenes.actions import ActionError
from hri.scenes.base import ROBOT, SocialScene, tutor_id
from hri.scenes.robot_signals import ASK_DEMO
from hri.scenes.spec import validation_message
from hri.tutor_api import body_options_of, demo_answer_of

__all__ = ["Seat", "TutorSession", "robot_info"]

#: a requested demonstration that lasts to the episode's end (phases are >= 0)
_WHOLE_EPISODE = -1
#: what each tutor spec may be: a registered id, ``(id, params)``, or a TutorSpec-like object
TutorLike = Any


#: the robot's info keys a learner may see
_ROBOT_KEYS = (*ROBOT_INFO_KEYS, "demo_path")


def robot_info(info: dict[str, Any]) -> dict[str, Any]:
    """The part of the robot's scene info a learner may see (no phase, no success)."""
    return {k: info[k] for k in _ROBOT_KEYS if k in info}


@dataclass
class Seat:
    """One tutor in a session: the policy object and its protocol (a scenario's ``[[tutors]]``)."""

    tutor: Any
    name: str
    when: str = "always"
    from_episode: int = 0
    until_episode: int | None = None
    demo_channels: Sequence[str] | None = None
    practice_channels: Sequence[str] | None = None

    def active(self, kind: str, episode: int) -> bool:
        if self.when not in ("always", kind) or episode < self.from_episode:
            return False
        return self.until_episode is None or episode < self.until_episode

    def allowed(self, kind: str, channels: Sequence[Any]) -> frozenset[str]:
        """The channels this tutor may use in an episode of ``kind`` ("demo" or "practice")."""
        chosen = self.demo_channels if kind == "demo" else self.practice_channels
        if chosen is None:
            chosen = [c.name for c in channels if kind in c.default_in]
        return frozenset(chosen) & frozenset(self.tutor.channels)


def _seat(spec: TutorLike) -> Seat:
    """Build the tutor a spec names, with an error naming it if its params are wrong
    (a :class:`Seat` already built is taken as it is)."""
    if isinstance(spec, Seat):
        return spec
    if isinstance(spec, (str, type)):
        tid, params, protocol = spec, {}, {}
    elif isinstance(spec, tuple):
        tid, params, protocol = spec[0], dict(spec[1]), {}
    else:
        tid, params = spec.id, dict(spec.params)
        keys = ("when", "from_episode", "until_episode", "demo_channels", "practice_channels")
        protocol = {k: getattr(spec, k) for k in keys}
    if isinstance(tid, type):  # a Tutor class itself (a notebook's, not registered)
        from hri.tutor_api import validate_tutor_class

        cls, tid = tid, f"{tid.__module__}:{tid.__qualname__}"
        validate_tutor_class(cls, tid)
    else:
        cls = registry.load("hri.tutors", tid)
    try:
        tutor = cls(**params)
    except ValidationError as exc:
        allowed = list(cls.Params.model_fields)
        raise OptionError(
            f"tutor {tid!r}: {validation_message(exc, allowed, prefix='params.', word='parameter')}"
        ) from None
    return Seat(tutor, tid, **protocol)


class TutorSession:
    """A scene with its tutors' policies inside; the robot's actions come from outside.

    ``scene``: a :class:`~hri.scenes.base.SocialScene`. ``seats``: the tutors, acting as
    ``tutor_0..`` in order (tutors of the scene without a seat stay at rest). ``demo_episodes``: how many
    episodes at the start are demonstration episodes (the rest are practice).
    Build one from ids with :meth:`make`, from a scenario with :meth:`from_scenario`.
    """

    def __init__(self, scene: SocialScene, seats: Sequence[Seat], *, demo_episodes: int = 0):
        if len(seats) > scene.options.n_tutors:
            raise ValueError(f"{len(seats)} tutors for a scene with {scene.options.n_tutors}")
        self.scene = scene
        self.seats = list(seats)
        self.demo_episodes = demo_episodes
        self._rest = scene.no_cue()
        self._names = frozenset(self._rest)
        #: per tutor, the channels it does not declare and the steps its cues are still
        #: checked against them
        self._unchecked: dict[str, tuple[frozenset[str], int]] = {}
        self._live: list[tuple[str, Seat, frozenset[str]]] = []
        #: how long each seat's tutor demonstrates when asked (Tutor.demo_answer)
        self._demo_answers = {id(s): demo_answer_of(s.tutor, s.name) for s in self.seats}
        #: tutors answering a request for a demonstration -> the phase it lasts for
        #: (_WHOLE_EPISODE: to the episode's end)
        self._showing: dict[str, int] = {}
        self.seed(None)

    # -- construction -------------------------------------------------------------
    @classmethod
    def make(
        cls,
        scene_id: str,
        tutors: Sequence[TutorLike] = (),
        *,
        demo_episodes: int = 0,
        max_steps: int | None = None,
        **scene_options: Any,
    ) -> TutorSession:
        """A session of scene ``scene_id`` with ``tutors`` (ids, Tutor classes, ``(id or
        class, params)`` pairs or scenario tutor specs); keyword arguments are scene options."""
        if isinstance(tutors, (str, type)):  # one tutor id or class, not a sequence of them
            tutors = [tutors]
        seats = [_seat(t) for t in tutors]
        options = dict(scene_options)
        options["n_tutors"] = len(seats)
        if max_steps is not None:
            options["max_cycles"] = max_steps
        factory = scene_factory(scene_id)
        options.update(_body_noise(factory, options, seats))
        options.update(_feedback_levels(options, seats))
        return cls(factory(**options), seats, demo_episodes=demo_episodes)

    @classmethod
    def from_scenario(cls, scenario: Any, **scene_options: Any) -> TutorSession:
        """The session of a :class:`~hri.scenario.Scenario`: its scene, options, tutors and
        budget (``max_steps``, ``demo_episodes``); keyword arguments override scene options."""
        return cls.make(
            scenario.scene.id,
            scenario.tutors,
            demo_episodes=scenario.budget.demo_episodes,
            max_steps=scenario.budget.max_steps,
            **{**scenario.scene.options, **scene_options},
        )

    # -- seeding -----------------------------------------------------------------
    def seed(self, seed: int | None) -> np.random.SeedSequence:
        """Root every draw of a run at ``seed`` (None: fresh entropy) and start at episode 0.

        Returns the learner's ``SeedSequence`` (the third child of the root, after the
        scene's and the tutors')."""
        root = np.random.SeedSequence(seed)
        self._scene_ss, tutor_ss, learner_ss = root.spawn(3)
        self._tutor_streams = tutor_ss.spawn(len(self.seats))
        self._scene_seeds = np.zeros(0, np.uint32)
        self._next_episode = 0
        return learner_ss

    def scene_seed(self, episode: int) -> int:
        """The scene's reset seed of ``episode`` (the same whatever the number of episodes)."""
        if episode >= len(self._scene_seeds):  # a prefix of generate_state(n) is generate_state(k)
            n = max(64, 2 * episode + 1)
            self._scene_seeds = self._scene_ss.generate_state(n, dtype=np.uint32)
        return int(self._scene_seeds[episode])

    def kind(self, episode: int) -> str:
        return "demo" if episode < self.demo_episodes else "practice"

    # -- the episode ---------------------------------------------------------------
    def start_episode(
        self,
        episode: int | None = None,
        *,
        scene_seed: int | None = None,
        tutor_generators: dict[int, np.random.Generator] | None = None,
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the scene and the tutors acting in ``episode`` (default: the next one).

        Episodes run in order after :meth:`seed`; skipping ahead advances every tutor's
        stream as if the skipped episodes had run. ``scene_seed`` and ``tutor_generators``
        (tutor index -> generator) replace the run's own (:func:`hri.testing.rollout`).
        Returns the robot's observation and info.
        """
        episode = self._next_episode if episode is None else episode
        if episode < self._next_episode:
            raise ValueError(f"episode {episode} already ran; call seed() to start over")
        for skipped in range(self._next_episode, episode):
            self._tutor_generators(skipped)
        kind = self.kind(episode)
        seed = self.scene_seed(episode) if scene_seed is None else scene_seed
        obs, infos = self.scene.reset(seed=seed)
        if tutor_generators is None:
            tutor_generators = self._tutor_generators(episode)
        self._live = []
        for i, rng in tutor_generators.items():
            seat = self.seats[i]
            seat.tutor.reset(rng)
            self._live.append((tutor_id(i), seat, seat.allowed(kind, self.scene.channels)))
        self._showing = {}
        self._next_episode = episode + 1
        self.episode = episode
        self.observations, self.infos = obs, infos
        return obs[ROBOT], robot_info(infos[ROBOT])

    def _tutor_generators(self, episode: int) -> dict[int, np.random.Generator]:
        """A fresh generator for each tutor acting in ``episode``, from its own stream."""
        kind = self.kind(episode)
        return {
            i: np.random.default_rng(self._tutor_streams[i].spawn(1)[0])
            for i, seat in enumerate(self.seats)
            if seat.active(kind, episode)
        }

    @property
    def done(self) -> bool:
        """Whether the current episode has ended (terminated or truncated)."""
        return not self.scene.agents

    def tutor_actions(self) -> dict[str, dict[str, Any]]:
        """Every tutor's action this step: acting tutors' allowed channels, the rest at rest."""
        out = dict.fromkeys(self.scene.possible_agents[1:], self._rest)
        showing = False  # a tutor before this one demonstrates this step (the scene takes it)
        for agent, seat, allowed in self._live:
            seen = self.observations[agent]
            proposed = seat.tutor.act(seen)
            asked = "demo" not in allowed and "demo" in seat.tutor.channels
            if asked and self._demo_requested(agent, seen) and not showing:
                allowed = allowed | {"demo"}
            else:
                if asked:  # another tutor answers the request: this one's answer is not used
                    self._showing.pop(agent, None)
                asked = False
            if not isinstance(proposed, dict) or not proposed.keys() <= self._names:
                raise ActionError(
                    f"tutor {seat.name!r} ({agent}) returned {proposed!r}: expected a dict with "
                    f"keys among {sorted(self._names)} (start from hri.tutor_api.no_cue())"
                )
            check = self._unchecked.get(agent)
            if check is None:  # its undeclared channels, and the steps left to check them
                undeclared = self._names - set(seat.tutor.channels)
                check = self._unchecked[agent] = (undeclared, UNDECLARED_CHECKS)
            if check[0] and check[1] > 0:
                self._check_undeclared(agent, seat, proposed, *check)
            try:  # the rest values, then the allowed channels' (as {**rest, **chosen})
                act = self._rest.copy()
                for c in allowed:
                    act[c] = proposed[c]
                out[agent] = act
            except KeyError as exc:
                raise ActionError(
                    f"tutor {seat.name!r} ({agent}) returned {proposed!r}: missing key {exc} "
                    f"of a channel it declares"
                ) from None
            if asked:
                self._answer_lasts(agent, seat, seen, int(proposed["demo"]) > 0)
            showing = showing or ("demo" in allowed and int(out[agent]["demo"]) > 0)
        return out

    def _check_undeclared(
        self, agent: str, seat: Seat, proposed: dict[str, Any], undeclared: frozenset, left: int
    ) -> None:
        """Warn (once) of a cue on a channel the tutor does not declare: it is set back to
        rest, which a plugin's author would otherwise never learn (check_tutor says it).
        Checked for the first UNDECLARED_CHECKS steps of a seat (~1 us a step), or until
        it has been said."""
        odd = sorted(c for c in undeclared if c in proposed and proposed[c] != self._rest[c])
        self._unchecked[agent] = (undeclared, 0 if odd else left - 1)
        if odd:
            warn_once(
                __name__,
                f"tutor {seat.name!r} gives cues on {odd}, which its channels "
                f"{sorted(seat.tutor.channels)} do not declare: they are set back to rest "
                "(declare them in its channels to use them)",
            )

    def _demo_requested(self, agent: str, seen: dict[str, Any]) -> bool:
        """Whether a request for a demonstration opens ``demo`` to this tutor now: on the
        step after the robot asked, then while the tutor's answer lasts."""
        lasts = self._showing.get(agent)
        if lasts is not None:
            if lasts == _WHOLE_EPISODE or int(seen["phase"]) == lasts:
                return True
            del self._showing[agent]  # the phase asked about is done
        return seen.get("robot_ask") == ASK_DEMO

    def _answer_lasts(self, agent: str, seat: Seat, seen: dict[str, Any], shown: bool) -> None:
        """Keep the channel open after this step as long as the tutor's answer lasts; a
        tutor that proposes no demonstration (declines, or is done) closes it."""
        answer = self._demo_answers[id(seat)]
        if not shown or answer == "step":
            self._showing.pop(agent, None)
        elif agent not in self._showing:
            self._showing[agent] = _WHOLE_EPISODE if answer == "episode" else int(seen["phase"])

    def step(self, robot_action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        """One step: the tutors act on what they see, the robot does ``robot_action``.

        Returns the robot's ``(observation, reward, terminated, truncated, info)``;
        every agent's observations and infos stay in :attr:`observations`, :attr:`infos`.
        """
        actions = {ROBOT: robot_action, **self.tutor_actions()}
        self.actions = actions  # every agent's action of the last step (step logs read it)
        try:
            obs, rewards, terms, truncs, infos = self.scene.step(actions)
        except ActionError as exc:  # say which tutor plugin it was
            names = {a: s.name for a, s, _ in self._live}
            if exc.agent in names:
                raise ActionError(f"tutor {names[exc.agent]!r}: {exc}", exc.agent) from None
            raise
        self.observations, self.infos = obs, infos
        return (
            obs[ROBOT],
            float(rewards[ROBOT]),
            bool(terms[ROBOT]),
            bool(truncs[ROBOT]),
            robot_info(infos[ROBOT]),
        )

    def episode_model(self) -> Any:
        """The episode just started as the scene's plain state machine, for a learner's
        :meth:`~hri.learner_api.Learner.run_episode`; None unless the scene has no tutor,
        renders nothing, has taken no step and offers one (the classic scenes)."""
        scene = self.scene
        if scene.options.n_tutors or scene.render_mode is not None or scene._t or self._live:
            return None
        return scene.episode_model()

    def finish_episode_model(self, model: Any) -> None:
        """Take the scene's state after a learner played ``model`` to its end."""
        obs, _, _, _, infos = model.finish()
        self.observations, self.infos = obs, infos

    def end_episode(self) -> None:
        """Tell the tutors that acted that the episode is over (fatigue, memory)."""
        for _, seat, _ in self._live:
            seat.tutor.end_episode()
        self._live = []

    def close(self) -> None:
        self.scene.close()


#: steps a tutor's cues are checked against the channels it declares (then it is trusted)
UNDECLARED_CHECKS = 2000


def _body_noise(factory: Any, options: dict[str, Any], seats: Sequence[Seat]) -> dict[str, Any]:
    """Per-tutor ``point_noise``/``gaze_noise`` options where a tutor's body has its own."""
    bodies = [body_options_of(s.tutor, s.name) for s in seats]
    defaults = {**getattr(factory, "presets", {}), **options}
    out: dict[str, Any] = {}
    for key in ("point_noise", "gaze_noise"):
        own = [f"{s.name} ({key} {b[key]})" for s, b in zip(seats, bodies, strict=True) if key in b]
        if own and key in options:  # the user's scene option: say where it does not apply
            warn_once(
                __name__,
                f"scene option {key} = {options[key]!r} is not used for "
                f"{', '.join(own)}: a tutor whose body has its own {key} (its body_options) "
                f"uses that; change it there (the human model's is its own {key} parameter)",
            )
        if own:
            base = defaults.get(key, factory.options_model().model_fields[key].default)
            per = base if isinstance(base, list) else [base] * len(seats)
            out[key] = [float(b.get(key, per[i])) for i, b in enumerate(bodies)]
    return out


def _feedback_levels(options: dict[str, Any], seats: Sequence[Seat]) -> dict[str, Any]:
    """The scene's ``feedback_levels`` where a tutor grades its feedback: every graded tutor
    and the scene must agree (an index means ``k / L``); binary tutors work with any ``L``."""
    graded = [(s.name, int(s.tutor.feedback_levels())) for s in seats]
    graded = [(name, n) for name, n in graded if n > 1]
    levels = {n for _, n in graded}
    if "feedback_levels" in options and int(options["feedback_levels"]) > 1:
        levels.add(int(options["feedback_levels"]))
    if len(levels) > 1:
        raise OptionError(
            f"feedback_levels: tutors {graded} and the scene option "
            f"{options.get('feedback_levels', 1)} disagree; graded tutors and the scene must "
            "use one number of levels"
        )
    return {"feedback_levels": levels.pop()} if levels and graded else {}
