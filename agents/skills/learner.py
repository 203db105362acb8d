"""The combined learner that generalises across layouts: skills from demonstrations, bound to
referents by attribute and by the tutor's cues, chosen by SMDP Q-learning shaped by feedback.

Pipeline (every part switchable for ablations, :class:`~agents.skills.params.SkillParams`)::

    demonstrations --HMMSegmenter, boundaries snapped to hand events--> segments tied to referents
    segments --(referent kind, end action, hand condition)--> skills (options, agents.skills.library)
    options = learned skills x visible referents + innate walks to a referent + primitive actions
              + a search for what is out of view (agents.skills.search, limited views only)
    values: SMDP Q-learning over (symbolic state, option), both keyed by attributes, never cells
            + replay of the demonstrated segments (and their walk/primitive parts) with a margin
            + potential-based shaping by the demonstrations' relations reached
    feedback: lands on the option that was running at the credited step
              (Advise policy shaping or reward shaping) and, within the episode, on its binding
    cues: the pointing/gaze posterior ranks the referents a chosen skill may bind to, weighted
          by how often cued referents paid off (agents.skills.grounding); when another referent
          becomes far more likely, the running skill is re-bound
    navigation: a wall map learned from every move (agents.skills.navigation)

Here: choosing, running and ending options, and cues. Learning from the demonstrations is
:mod:`agents.skills.imitation`, feedback and the robot's looks and requests
:mod:`agents.skills.social`, the SMDP value updates :mod:`agents.skills.smdp`, save/load
:mod:`agents.skills.persist` (all mixins over this class's tables).

What it keeps (values, advice, skills, walls) is the same whichever cells the objects occupy,
so a skill learned in one layout runs in any other. Grid scenes only (``position``, ``holding``,
``objects``, ``places`` in the observation).
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from agents.rl.credit import StepHistory, credit_weights
from agents.rl.cues import ReferentPosterior
from agents.rl.exploration import DecaySchedule, epsilon_greedy_probs, sample, softmax_probs
from agents.rl.feedback.calibration import IntensityCalibration
from agents.rl.learner import executed_action
from agents.skills.asking import Asker, silence_value
from agents.skills.grounding import Grounding
from agents.skills.hindsight import Hindsight
from agents.skills.imitation import DemoLearning
from agents.skills.library import DemoStep, Skill
from agents.skills.navigation import MOVES, WallMap
from agents.skills.params import SkillParams
from agents.skills.persist import SavedLearner
from agents.skills.search import SEARCH, ViewSearch, out_of_view
from agents.skills.smdp import SmdpUpdates
from agents.skills.social import SocialLearning, demonstrated_step
from agents.skills.symbols import (
    Referent,
    grid_referents,
    symbolic_state,
)
from agents.skills.symbols import held_key as symbolic_held
from agents.skills.trust import TutorTrust, referent_positions
from agents.skills.values import (
    Option,
    OptionValues,
    Running,
    key_state,
    task_part,
)
from hri.learner_api import Learner, demo_features
from hri.scenes.robot_signals import ASK_DEMO

__all__ = ["Option", "SkillLearner"]

REQUIRED_KEYS = frozenset({"position", "holding", "objects", "places"})


def _innate_skills(n_actions: int) -> list[Skill]:
    """What the robot can do before any demonstration: walk to what it sees, or act in place."""
    out = [
        Skill("walk:object", "object", None, "any"),
        Skill("walk:place", "place", None, "any"),
    ]
    out += [Skill(f"act:a{a}", None, a, "any") for a in range(n_actions) if a not in MOVES]
    return out


def _in_view(refs: list[Referent]) -> frozenset:
    """The objects in view (a search ends when they change)."""
    return frozenset(r.key for r in refs if r.kind == "object" and r.cell is not None)


class SkillLearner(SocialLearning, SmdpUpdates, DemoLearning, SavedLearner, Learner):
    """Demonstrated skills bound to referents + SMDP Q-learning with feedback and cues (grid)."""

    description: ClassVar[str] = (
        "generalising combined learner: HMM skills bound to referents by attribute and cues, "
        "SMDP Q-learning over options with Advise feedback; layout-free; save/load"
    )
    Params: ClassVar[type] = SkillParams
    params: SkillParams
    #: the HMM segmentation (hmmlearn, scikit-learn) is imported at the first demonstration
    worker_preload: ClassVar[tuple[str, ...]] = ("agents.imitation.segmentation",)

    # -- set-up -------------------------------------------------------------------
    def setup(self, observation_space, action_space, generator) -> None:
        super().setup(observation_space, action_space, generator)
        keys = set(getattr(observation_space, "spaces", {}))
        if not REQUIRED_KEYS <= keys:
            raise ValueError(
                f"{type(self).__name__} needs a grid observation with {sorted(REQUIRED_KEYS)}; "
                f"got keys {sorted(keys)} (use 'tabular', 'dqn' or the tabletop pipeline elsewhere)"
            )
        p = self.params
        #: the robot can look and ask beside its moves (hri.scenes.robot_signals)
        self.signals_ = isinstance(action_space, spaces.Dict) and "move" in action_space.spaces
        moves = action_space["move"] if self.signals_ else action_space
        if not isinstance(moves, spaces.Discrete):
            raise TypeError(f"{type(self).__name__} needs Discrete moves, got {action_space}")
        for key in ("ask", "ask_demo"):
            if getattr(p, key) != "never" and not self.signals_:
                raise ValueError(
                    f"{key}={getattr(p, key)!r} needs a scene with robot signals "
                    "(scene option robot_signals = true)"
                )
        self.asker_ = Asker(
            p.ask_budget, p.ask_per_episode, p.ask_confidence, p.ask_gap, p.ask_novelty
        )
        self._silence = silence_value(p.silence, p.silence_weight)
        self.n_actions = int(moves.n)
        size = int(np.ceil(float(np.max(observation_space["position"].high))))
        self.walls_ = WallMap(size)
        self.search_ = ViewSearch()
        self.skills_: list[Skill] = _innate_skills(self.n_actions)
        self.values_ = OptionValues(p.q_init, p.transfer)
        self.advice_: dict[tuple, float] = {}
        # per task (the relations its demonstrations ended with): the final relations and the
        # objects carried, for shaping
        self.task_: tuple | None = None
        self.relations_: dict[tuple | None, set[tuple]] = {}
        self.carried_: dict[tuple | None, set[tuple]] = {}
        self.demos_: list[list[DemoStep]] = []
        #: per entry of demos_: a stretch shown mid-episode (asked for), not a whole demonstration
        self.demo_partial_: list[bool] = []
        self.n_demos_loaded_ = 0  # demonstrations behind a loaded file (their steps are not kept)
        self.demo_features_: list[np.ndarray] = []
        self.segmenter_ = None
        self.segment_counts_: dict[str, int] = {}
        self.credit_ = credit_weights(p.credit, p.feedback_lag, p.credit_spread, p.credit_shape)
        self._asked_credit = credit_weights("point", 1)  # an answer judges the step before
        self.history = StepHistory(len(self.credit_))
        #: the primitive steps themselves (cell, task part, where the referents are, action),
        #: for the intensity calibration's agreement between labels on one step (None: shown
        #: by a tutor, or waited): one key is one situation, in whichever episode it recurs
        self.steps_ = StepHistory(len(self.credit_))
        n_ref = observation_space["objects"].shape[0] + observation_space["places"].shape[0]
        cues = None
        if p.use_cues:
            dim = (observation_space["point"].shape[1] - 1) // 2
            cues = ReferentPosterior(n_ref, p.point_noise, p.gaze_noise, p.cue_decay, dim=dim)
        self.grounding_ = Grounding(n_ref, cues, p.cue_weight, p.cue_scale)
        n_tutors = int(observation_space["feedback"].shape[0]) if "feedback" in keys else 0
        #: the robot's judgement of its own moves once a trip is over (for trust)
        self.hindsight_ = Hindsight() if p.trust and n_tutors else None
        if p.tutor_point_noise is not None and len(p.tutor_point_noise) != n_tutors:
            raise ValueError(
                f"tutor_point_noise has {len(p.tutor_point_noise)} values for {n_tutors} tutors"
            )
        self.trust_ = (
            TutorTrust(
                n_tutors,
                p.consistency,
                p.trust_min_pairs,
                p.trust_min_cue,
                lag=p.feedback_lag,
                hindsight=self.hindsight_,
                point_noise=p.point_noise,
                gaze_noise=p.gaze_noise,
                known_point_noise=(
                    None if p.tutor_point_noise is None else tuple(p.tutor_point_noise)
                ),
            )
            if p.trust and n_tutors
            else None
        )
        if cues is not None and p.tutor_point_noise is not None:
            cues.set_point_noise(tuple(p.tutor_point_noise))
        #: each tutor's pointing read with its estimated noise (agents.skills.pointing_noise)
        self._noise_from_trust = (
            cues is not None
            and self.trust_ is not None
            and p.trust_noise
            and p.tutor_point_noise is None
        )
        self._cue_sigmas: tuple[float, ...] | None = None
        self.calibration_ = (
            IntensityCalibration(p.consistency) if p.feedback_intensity == "calibrated" else None
        )
        self._log_odds = float(np.log(p.consistency / (1.0 - p.consistency)))
        self.episode_ = -1
        self._views: dict[tuple, tuple] = {}  # observation -> (referents, symbolic state, cell)

    # -- options ------------------------------------------------------------------
    def _replaced_walks(self) -> set[str]:
        """Innate walks a learned skill of their kind replaces: that skill walks to its referent
        and acts, while a bare walk changes nothing the values see (its value is ever close to
        the best, so any bias would make the robot wander)."""
        taught = {s.referent_kind for s in self.skills_ if s.learned}
        return {
            s.name
            for s in self.skills_
            if not s.learned and s.end_action is None and s.referent_kind in taught
        }

    def _kept(self, state: tuple) -> set[tuple]:
        """Objects that lie where this task's demonstrations left them: a finished part of the
        task, not to be undone (``keep_goals``). Undoing one costs only a couple of steps of
        discount, so values alone let pick/drop loops on it creep in."""
        goals = self.relations_.get(state[3]) if self.params.keep_goals else None
        return {what for what, _ in goals.intersection(state[2])} if goals else set()

    def _available(self, state: tuple, refs: list[Referent], cell: tuple[int, int]) -> list[Option]:
        held = state[0]
        replaced = self._replaced_walks()
        kept = self._kept(state) if held is None else set()
        # grasps: the end actions of the demonstrated skills that take an empty hand
        grasps = {s.end_action for s in self.skills_ if s.learned and s.needs == "empty"}
        here = {r.key for r in refs if r.kind == "object" and r.cell == cell}
        out = []
        for skill in self.skills_:
            if skill.name in replaced:
                continue
            if (skill.needs == "empty" and held is not None) or (
                skill.needs == "holding" and held is None
            ):
                continue
            if skill.referent_kind is None:
                if not (kept and skill.end_action in grasps and here and here <= kept):
                    out.append(Option(skill, None))
                continue
            for r in refs:
                if r.kind != skill.referent_kind or r.cell is None or r.key == held:
                    continue
                if r.key in kept and skill.end_action in grasps:
                    continue
                if skill.end_action is None and r.cell == cell:
                    continue  # a walk to where the robot already is would take no step
                out.append(Option(skill, r))
        hidden = self._hidden if refs is self._refs else out_of_view(refs)  # once a step
        if hidden and self.search_.goal(cell, self.walls_) is not None:
            out.append(Option(SEARCH, None))
        return out

    def _q(self, state: tuple, options: list[Option]) -> np.ndarray:
        return np.array([self.values_.value(state, o.key) for o in options])

    def _scores(self, state: tuple, options: list[Option]) -> np.ndarray:
        """``Q(s, o)`` plus the cues' evidence for each option's binding."""
        scores = self._q(state, options)
        if self.params.cue_scale > 0 and self.grounding_.active:
            scores = scores + self.grounding_.strength() * self.grounding_.bias(options)
        return scores

    def option_probs(self, state: tuple, options: list[Option]) -> np.ndarray:
        """``(len(options),)`` the distribution an option is drawn from in ``state``.

        Exploration (epsilon-greedy or softmax) acts on ``Q(s, o) + cue_scale * b(o)``, the
        values plus the cues' evidence for the option's binding (:meth:`Grounding.bias`);
        Advise then multiplies by the feedback's probability that ``o`` is right.
        """
        p = self.params
        scores = self._scores(state, options)
        probs = (
            softmax_probs(scores, p.temperature)
            if p.exploration == "softmax"
            else epsilon_greedy_probs(scores, self.epsilon_)
        )
        if p.feedback == "policy_shaping":
            delta = np.array(
                [self.advice_.get((key_state(state, o.key), o.key), 0.0) for o in options]
            )
            # Advise, Griffith et al. 2013 (clipped: trust-weighted advice can grow large)
            probs = probs / (1.0 + np.exp(np.clip(-delta * self._log_odds, -700.0, 700.0)))
        total = probs.sum()
        return probs / total if total > 0 else np.full(len(options), 1.0 / len(options))

    def _choose(
        self, state: tuple, refs: list[Referent], cell: tuple[int, int], explore: bool = True
    ) -> None:
        options = self._available(state, refs, cell)
        epsilon = self.epsilon_
        if not explore:  # a deliberate re-decision, not another draw of exploration
            self.epsilon_ = 0.0
        try:
            option = options[sample(self.option_probs(state, options), self.rng)]
        finally:
            self.epsilon_ = epsilon
        self._run = Running(option, state)
        if option.skill is SEARCH:
            self._run.in_view = _in_view(refs)
        self._ep["options"] += 1
        p = self.params
        # no request while being shown, nor while the answer to one is on its way
        waiting = self._shown or self._ep["steps"] == self._demo_asked_at + 1
        if self.signals_ and (p.ask != "never" or p.ask_demo != "never") and not waiting:
            self._ask = self._what_to_ask(state, options, option)

    def _option_action(self, refs: list[Referent], cell: tuple[int, int]) -> int | None:
        """The running option's next primitive; None when it has nothing left to do."""
        run = self._run
        opt = run.option
        if opt.referent is None:
            if opt.skill is SEARCH:
                return self.search_.step(cell, self.walls_)
            return opt.skill.end_action if run.tau == 0 else None
        target = next((r for r in refs if r.key == opt.referent.key), None)
        if target is None or target.cell is None:
            return None  # lost from view
        if cell != target.cell:
            a = self.walls_.step_toward(cell, target.cell)
            if a is None:  # every referent in view can be reached: a map without a path is
                self.walls_.forget()  # stale (the robot was moved to another floor)
                a = self.walls_.step_toward(cell, target.cell)
            return a
        if run.arrival is None:
            run.arrival = (self._state, self._refs, cell, run.ret, run.tau)
        return opt.skill.end_action

    def _should_rebind(self) -> bool:
        """Interrupt when another referent of the same kind is far more likely than the bound one."""
        opt = self._run.option
        if opt.referent is None or self.grounding_.strength() <= 0.0:
            return False
        g = self.grounding_.belief()
        rivals = [
            g[r.index]
            for r in self._refs
            if r.kind == opt.referent.kind and r.cell is not None and r.key != opt.referent.key
        ]
        return bool(rivals) and max(rivals) > self.params.rebind_ratio * g[opt.referent.index]

    def _rechoose(self) -> None:
        """Re-bind the running skill: the best binding of the *same* skill now (values plus
        cues, no exploration); the skill itself is not reconsidered mid-way."""
        run = self._run
        same = [
            o
            for o in self._available(self._state, self._refs, self._cell)
            if o.skill.name == run.option.skill.name
        ]
        if len(same) < 2:
            return
        best = same[int(np.argmax(self._scores(self._state, same)))]
        if best.key == run.option.key:
            return
        self._ep["rebinds"] += 1
        self._finish(interrupted=True)
        self._run = Running(best, self._state)

    # -- the protocol -------------------------------------------------------------
    def start_episode(self, observation: dict[str, Any]) -> None:
        p = self.params
        self.episode_ += 1
        self.epsilon_ = DecaySchedule(p.epsilon, p.epsilon_decay, p.epsilon_min)(self.episode_)
        self.history.clear()
        self.steps_.clear()
        self.grounding_.reset()
        self.search_.start_episode()
        self._perceive(observation)
        self._run: Running | None = None
        self._proposed: int | None = None
        self._ask, self._look = 0, 0
        self._judged_step = -2
        self.asker_.start_episode()
        self._shown = False  # being shown: no requests (see observe)
        self._demo_asked_at = -2  # the step of the last request for a demonstration
        self._last_obs = observation
        self._was_demonstrated = False  # the last step
        #: the stretches shown this episode: (first step, steps, features of the observations)
        self._stretches: list[tuple[int, list[DemoStep], list[np.ndarray]]] = []
        self._ep = dict.fromkeys(
            ("return", "steps", "demonstrated_steps", "feedback_received", "options", "rebinds"),
            0.0,
        )

    def _perceive(self, observation: dict[str, Any]) -> None:
        objects = np.asarray(observation["objects"])
        position = np.asarray(observation["position"])
        holding = int(np.asarray(observation["holding"]).ravel()[0])
        # what is seen changes only when something moves: parse each distinct view once
        key = (
            objects.tobytes(),
            np.asarray(observation["places"]).tobytes(),
            position.tobytes(),
            holding,
        )
        seen = self._views.get(key)
        if seen is None:
            if len(self._views) >= 4096:
                self._views.clear()
            # the referents do not depend on where the robot stands: one list per arrangement
            # (the cue posterior reuses what it computed from the same list)
            refs = self._views.get(key[:2])
            if refs is None:
                refs = self._views[key[:2]] = grid_referents(observation)
            cell = tuple(int(v) for v in position.ravel()[:2])
            seen = self._views[key] = (refs, symbolic_state(observation, refs), cell)
            extent = 1 + max([*cell, *(c for r in refs if r.cell is not None for c in r.cell)])
            if extent > self.walls_.size:  # a larger floor than the one it was set up on
                self.walls_ = WallMap(extent)
        self._refs, state, self._cell = seen
        self._state = state + (self.task_,)
        self._hidden = out_of_view(self._refs)  # some object out of sight (a limited view)
        if self._hidden:
            self.search_.see(self._cell, self._refs)
        point, gaze = observation.get("point"), observation.get("gaze")
        if self.trust_ is not None:  # note whom each ray came from; drop distrusted tutors'
            point, gaze = self.trust_.filter_rays(*referent_positions(self._refs), point, gaze)
            if self._noise_from_trust:
                sigmas = self.trust_.point_noise_for_cues()
                if sigmas != self._cue_sigmas:
                    self.grounding_.cues.set_point_noise(sigmas)
                    self._cue_sigmas = sigmas
        self.grounding_.perceive(self._refs, point, gaze)

    def act(self, observation: dict[str, Any]) -> int:
        if self._run is not None and not self._run.done and self._should_rebind():
            self._rechoose()
        for _ in range(3):  # a walk that has arrived ends; choose again
            if self._run is None or self._run.done:
                self._choose(self._state, self._refs, self._cell)
            a = self._option_action(self._refs, self._cell)
            if a is not None:
                break
            self._finish()
        else:
            a = 0
        if self._ask == ASK_DEMO:  # asking to be shown, it waits for the tutor (Chernova &
            self._run, a = None, 0  # Veloso 2009): its own option could undo what was shown
        self._proposed = int(a)
        if self.signals_:
            return self._signals(self._proposed)
        return self._proposed

    def observe(self, observation, reward, terminated, truncated, info) -> None:
        a = executed_action(observation, info, self._proposed)
        before = (self._state, self._refs, self._cell)
        demonstrated = demonstrated_step(observation)
        if self._run is not None and not demonstrated:
            cued = self.grounding_.cued()
            self._run.cued = cued if cued is not None else self._run.cued
        if self.hindsight_ is not None:  # the move, to be judged once its trip is
            after = tuple(int(v) for v in np.asarray(observation["position"]).ravel()[:2])
            self.hindsight_.see_move(None if demonstrated else before[2], after)
        acted = not demonstrated and self._run is not None  # the robot's own move
        if symbolic_held(observation) != before[0][0]:
            # the hand changed: what the tutor showed so far was about the step just done
            self.grounding_.reset()
            if self.hindsight_ is not None:  # where did this trip lead, and did it pay?
                held = symbolic_held(observation)
                took = next((r.index for r in self._refs if r.key == held), None) if held else None
                verdicts = self.hindsight_.trip_ended(
                    float(reward) > 0.5, took, self.walls_.distances(before[2])
                )
                if self.trust_ is not None:  # whose labels and cues led here
                    here = [r.index for r in before[1] if r.cell == before[2]]
                    self.trust_.trip_ended(verdicts, here, took)
        self._perceive(observation)
        self.walls_.observe(before[2], a, self._cell)
        r = float(reward)
        if demonstrated:
            if not self._was_demonstrated:  # a new stretch, from the observation before it
                start = int(self._ep["steps"])
                self._stretches.append((start, [], [demo_features(self._last_obs)]))
            _, shown, feats = self._stretches[-1]
            feats.append(demo_features(observation))  # what the HMM will segment
            shown.append(
                DemoStep(
                    before[2],
                    before[0],
                    before[1],
                    a,
                    r,
                    self._state,
                    bool(terminated),
                    self._refs,
                    self._cell,
                )
            )
            self._run = None  # the tutor drove: whatever the robot had in mind is abandoned
            self.history.push(None, -1)
        elif self._run is None:  # it waited for a demonstration it asked for
            self.history.push(None, -1)
        else:
            run = self._run
            run.ret += self.params.gamma**run.tau * r
            run.tau += 1
            self.history.push((run.state, run.option.key, run.option.referent), a)
            opt = run.option
            ended = (
                (opt.referent is None and opt.skill is not SEARCH)
                or (opt.skill is SEARCH and _in_view(self._refs) != run.in_view)
                or (opt.skill.end_action is not None and run.arrival is not None)
                or task_part(self._state) != task_part(run.state)
                or run.tau >= self.params.option_timeout
            )
            if ended or terminated or truncated:
                self._finish(terminal=bool(terminated))
        if self.calibration_ is not None:  # what a label on this step judged (see steps_)
            situation = None  # shown by a tutor, or waited: no move of its own was judged
            if acted:
                situation = (before[2], task_part(before[0]), tuple(r.cell for r in before[1]))
            self.steps_.push(situation, a)
        self._learn_from_feedback(observation)
        self._ep["return"] += r
        self._ep["steps"] += 1
        self._ep["demonstrated_steps"] += float(demonstrated)
        # the tutor drove this step and the stretch may go on: no requests meanwhile (a stretch
        # that ended at a hand event showed its sub-task, and the robot may ask about the next,
        # unless it is the tutor's own demonstration from the episode's start)
        self._shown = demonstrated and (
            symbolic_held(observation) == before[0][0] or self._stretches[-1][0] == 0
        )
        self._was_demonstrated = demonstrated
        self._last_obs = observation

    def end_episode(self) -> None:
        if self._run is not None and not self._run.done:
            self._finish()
        if self.trust_ is not None:
            self.trust_.episode_ended()
        if self.calibration_ is not None:
            self.calibration_.episode_ended()
        if self.hindsight_ is not None:  # after trust has read it
            self.hindsight_.episode_ended()
        if self._stretches:
            self._take_demonstrations(self._stretches)
            self._learn_from_demos()

    # -- imitation ----------------------------------------------------------------
    # -- reporting ----------------------------------------------------------------
    def stats(self) -> dict[str, float]:
        out = dict(self._ep)
        out.update(
            {
                "epsilon": float(self.epsilon_),
                "n_values": float(len(self.values_)),
                "n_skills": float(sum(s.learned for s in self.skills_)),
                "n_demos": float(self.n_demos_loaded_ + self.demo_partial_.count(False)),
                "n_walls": float(self.walls_.n_walls()),
            }
        )
        if self.trust_ is not None:
            out.update(self.trust_.stats())
        if self.signals_:
            out["asked_point"] = float(self.asker_.asked_["point"])
            out["asked_judge"] = float(self.asker_.asked_["judge"])
            if self.params.ask_demo != "never":
                out["asked_demo"] = float(self.asker_.asked_.get("demo", 0))
                out["n_demo_stretches"] = float(self.demo_partial_.count(True))
        if self.grounding_.cues is not None:
            out["cue_confidence"] = self.grounding_.cues.confidence()
            out["cue_trust"] = self.grounding_.trust()
        return out

    def describe(self) -> dict[str, Any]:
        """What was learned, for people: skills, the demonstrations' segments, the best options."""
        hidden = self._replaced_walks()
        best: dict[Hashable, tuple[tuple, float]] = {}
        for (state, okey), v in self.values_.full.items():
            if okey[0] in hidden:  # walks a learned skill replaces are never offered
                continue
            if state not in best or v > best[state][1]:
                best[state] = (okey, v)
        return {
            "skills": [s.to_dict() for s in self.skills_ if s.learned],
            "segments": self.segment_counts_,
            "policy": {repr(s): (repr(o), round(v, 3)) for s, (o, v) in best.items()},
        }
