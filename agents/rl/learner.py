"""Plain interactive-RL learners for the run loop (:class:`hri.learner_api.Learner`).

:class:`TabularLearner` is tabular TD control over the robot's world state
(:func:`~agents.rl.state_keys.state_key`) with a selectable feedback strategy
(:mod:`agents.rl.feedback`) and an optional cue-driven exploration bias
(:mod:`agents.rl.cues`). :class:`TDPredictionLearner` evaluates the policy that
generates the episodes (the random walk of Sutton & Barto, Example 6.2).

Demonstrated steps: when a tutor drove the robot (``obs["demonstrated"] == 1``)
the action that was executed is not the one the learner proposed; every
update uses the executed action (``info["executed_action"]``, else
``obs["last_action"] - 1``), so demonstrations are off-policy experience for
Q-learning and the executed trajectory for Sarsa.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from typing import Any, ClassVar, Literal

import numpy as np
from gymnasium import spaces
from pydantic import Field, model_validator

from agents.rl.credit import StepHistory, credit_weights
from agents.rl.cues import (
    ReferentPosterior,
    approach_distribution,
    grid_referents,
    referents,
    skill_distribution,
)
from agents.rl.exact import np_max
from agents.rl.exploration import (
    DecaySchedule,
    epsilon_greedy_list,
    epsilon_greedy_probs,
    sample,
    sample_list,
    softmax_list,
    softmax_probs,
)
from agents.rl.fast_episode import play_tabular_episode
from agents.rl.feedback import FeedbackStrategy, make_strategy
from agents.rl.feedback.calibration import IntensityCalibration
from agents.rl.state_keys import GRID_OBSERVATION, STATE_KEYS, state_key
from agents.rl.td import ConstantAlphaMC, TD0Prediction, TDControl
from hri.learner_api import Learner, LearnerParams

__all__ = ["TDPredictionLearner", "TabularLearner", "executed_action"]


def executed_action(obs: dict[str, Any], info: dict[str, Any], proposed: int | None) -> int:
    """The robot action the scene executed this step (a demonstration may override ours)."""
    if "executed_action" in info and int(info["executed_action"]) >= 0:
        return int(info["executed_action"])
    last = int(obs.get("last_action", 0))
    if last > 0:
        return last - 1
    if proposed is None:
        raise ValueError(
            "cannot tell which action was executed: no info['executed_action'] nor obs['last_action']"
        )
    return int(proposed)


class TabularParams(LearnerParams):
    algorithm: Literal["q_learning", "sarsa", "expected_sarsa"] = Field(
        "q_learning", description="TD control rule (Sutton & Barto 2018, ch. 6)"
    )
    alpha: float = Field(0.1, gt=0.0, le=1.0, description="TD step size")
    gamma: float = Field(0.99, ge=0.0, le=1.0, description="discount factor")
    q_init: float = Field(0.0, description="initial Q value of every (state, action)")
    state: Literal["world", "directions"] = Field(
        "world",
        description="table key (agents.rl.state_keys): 'world', the robot's and every "
        "object's cell; 'directions' (grid), what the robot holds and the direction of each "
        "object (hands empty) or place (carrying), for objects placed anew every episode",
    )
    exploration: Literal["epsilon_greedy", "softmax"] = Field(
        "epsilon_greedy", description="exploration rule"
    )
    epsilon: float = Field(
        0.1, ge=0.0, le=1.0, description="epsilon-greedy: exploration probability at episode 0"
    )
    epsilon_decay: float = Field(
        1.0, gt=0.0, le=1.0, description="per-episode multiplicative decay of epsilon"
    )
    epsilon_min: float = Field(0.0, ge=0.0, le=1.0, description="floor of the decayed epsilon")
    temperature: float = Field(
        0.1, ge=0.0, description="softmax: temperature in Q units (0: greedy)"
    )
    feedback: Literal[
        "none", "reward_shaping", "policy_shaping", "action_biasing", "control_sharing", "tamer"
    ] = Field("none", description="how evaluative feedback is used (agents.rl.feedback)")
    beta: float = Field(1.0, description="reward_shaping: reward units per feedback unit")
    consistency: float | None = Field(
        None,
        gt=0.0,
        lt=1.0,
        description="policy_shaping: the tutor's consistency C (None: estimated online); "
        "Advise works best with exploration='softmax' (the paper's Boltzmann Q policy)",
    )
    consistency_estimate: Literal["self_agreement", "greedy_agreement"] = Field(
        "self_agreement", description="policy_shaping: evidence used to estimate C online"
    )
    feedback_intensity: Literal["magnitude", "calibrated"] = Field(
        "magnitude",
        description="policy_shaping, graded feedback: a label of intensity |h| counts |h| "
        "labels ('magnitude'), or logit(c) / logit(C) labels, c the chance a label of its "
        "tutor and intensity is right (agents.rl.feedback.calibration), C the consistency "
        "Advise uses ('calibrated'); binary feedback counts 1 either way. Reward shaping "
        "scales by h and the TAMER family regresses on h",
    )
    h_alpha: float = Field(
        0.3, gt=0.0, le=1.0, description="tamer/action_biasing/control_sharing: step size of H(s,a)"
    )
    bias_weight: float = Field(
        1.0, ge=0.0, description="action_biasing: initial weight w of H in Q + w H"
    )
    bias_decay: float = Field(
        0.98, gt=0.0, le=1.0, description="action_biasing: per-episode decay of w"
    )
    share_probability: float = Field(
        0.8, ge=0.0, le=1.0, description="control_sharing: initial probability of argmax H"
    )
    share_decay: float = Field(
        0.98, gt=0.0, le=1.0, description="control_sharing: per-episode decay of p"
    )
    feedback_lag: int = Field(
        1,
        ge=0,
        le=50,
        description="steps back the feedback refers to (1 + the scene's feedback_delay; 0 = just executed)",
    )
    credit: Literal["point", "uniform", "gamma"] = Field(
        "point", description="spread of one feedback signal over past steps (agents.rl.credit)"
    )
    credit_spread: int = Field(
        1, ge=0, le=20, description="uniform credit: half-width in steps around the lag"
    )
    credit_shape: float = Field(
        2.0,
        gt=1.0,
        le=50.0,
        description="gamma credit: shape of the delay density (mode at the lag)",
    )
    use_cues: bool = Field(
        False, description="bias exploration toward referents inferred from pointing/gaze rays"
    )
    cue_weight: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="mixture weight of the cue bias (times the posterior's confidence)",
    )
    cue_decay: float = Field(0.9, ge=0.0, le=1.0, description="per-step discount of cue evidence")
    point_noise: float = Field(0.05, ge=0.0, description="assumed angular noise of pointing (rad)")
    gaze_noise: float = Field(0.15, ge=0.0, description="assumed angular noise of gaze (rad)")

    @model_validator(mode="after")
    def _calibration_is_advise_s(self):
        # a calibrated label is a vote's log-odds, which only Advise's product of votes reads
        if self.feedback_intensity == "calibrated" and self.feedback != "policy_shaping":
            raise ValueError(
                "feedback_intensity = 'calibrated' reads a label as a vote's log-odds, which "
                f"only feedback = 'policy_shaping' uses; got feedback = {self.feedback!r}"
            )
        return self


class TabularLearner(Learner):
    """Tabular Q-learning / Sarsa / expected Sarsa with human feedback and cues.

    Subclasses (``agents.combined``) may use ``td`` (the :class:`TDControl`),
    ``_explore(values)``, ``_state`` (the key of the last observation) and
    ``_proposed`` (the action :meth:`act` returned last).
    """

    description: ClassVar[str] = (
        "tabular TD control with feedback strategies (shaping, Advise, TAMER+RL) and cue bias"
    )
    Params: ClassVar[type[LearnerParams]] = TabularParams
    params: TabularParams

    # -- construction ---------------------------------------------------------------
    def _make_strategy(self) -> FeedbackStrategy:
        p = self.params
        kwargs: dict[str, Any] = {
            "none": {},
            "reward_shaping": {"beta": p.beta},
            "policy_shaping": {"consistency": p.consistency, "estimate": p.consistency_estimate},
            "action_biasing": {
                "weight": p.bias_weight,
                "decay": p.bias_decay,
                "alpha_h": p.h_alpha,
            },
            "control_sharing": {
                "probability": p.share_probability,
                "decay": p.share_decay,
                "alpha_h": p.h_alpha,
            },
            "tamer": {"alpha_h": p.h_alpha},
        }[p.feedback]
        return make_strategy(p.feedback, **kwargs)

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(f"TabularLearner needs a Discrete action space, got {action_space}")
        p = self.params
        self.n_actions = int(action_space.n)
        self.td = TDControl(self.n_actions, p.algorithm, p.alpha, p.gamma, p.q_init)
        self.strategy = self._make_strategy()
        self.strategy.setup(self.n_actions)
        self.credit_ = credit_weights(p.credit, p.feedback_lag, p.credit_spread, p.credit_shape)
        self.history = StepHistory(len(self.credit_))
        self._state_fn = STATE_KEYS[p.state]  # what a table row is keyed by
        if p.state == "directions" and not GRID_OBSERVATION <= set(
            getattr(observation_space, "spaces", {})
        ):
            raise ValueError(
                "state = 'directions' needs a grid observation (position, holding, objects, places)"
            )
        # the mixture's own log-odds unit; _label_value re-expresses a vote in Advise's C
        self.calibration_ = (
            IntensityCalibration(0.75) if p.feedback_intensity == "calibrated" else None
        )
        self.cues_: ReferentPosterior | None = None
        if p.use_cues:
            keys = set(getattr(observation_space, "spaces", {}))
            if {"objects", "places", "position"} <= keys:
                self._cue_mode = "grid"  # moves that approach the likely referent
                n_ref = observation_space["objects"].shape[0] + observation_space["places"].shape[0]
            elif {"objects", "bins"} <= keys:
                self._cue_mode = "skills"  # the skill aimed at the likely referent
                n_ref = observation_space["objects"].shape[0] + observation_space["bins"].shape[0]
            else:
                raise ValueError(
                    "use_cues needs a grid observation (objects, places, position) or a tabletop one "
                    f"(objects, bins); got keys {sorted(keys)}"
                )
            dim = (
                observation_space["point"].shape[1] - 1
            ) // 2  # rows are [active, origin, direction]
            self.cues_ = ReferentPosterior(n_ref, p.point_noise, p.gaze_noise, p.cue_decay, dim=dim)
        self.episode_ = -1
        self._state_obs: tuple[Any, tuple[int, ...]] = (None, ())
        # act on lists (the same numbers, see _probs_list) unless a cue bias reshapes the
        # distribution or a subclass changes how it is made
        cls = type(self)
        self._list_path = self.cues_ is None and all(
            getattr(cls, m) is getattr(TabularLearner, m) for m in ("action_probs", "_explore")
        )

    # -- the protocol ------------------------------------------------------------------
    def _explore(self, values: np.ndarray) -> np.ndarray:
        p = self.params
        if p.exploration == "softmax":
            return softmax_probs(values, p.temperature)
        return epsilon_greedy_probs(values, self.epsilon_)

    def _explore_list(self, values: list[float]) -> list[float] | None:
        """:meth:`_explore` on a list, the same numbers; None where it cannot say (then
        :meth:`_explore` does, with its checks and errors)."""
        p = self.params
        if p.exploration == "softmax":
            return softmax_list(values, p.temperature)
        if not math.isfinite(sum(values)) or not 0.0 <= self.epsilon_ <= 1.0:
            return None
        return epsilon_greedy_list(values, self.epsilon_)

    def _key(self, observation: dict[str, Any]) -> Hashable:
        """The state key of ``observation``: the one :meth:`observe` (or
        :meth:`start_episode`) just computed when it is that same observation, holding
        the same objects (a loop that refills one dict gets its new state keyed)."""
        seen, held = self._state_obs
        if observation is seen and held == tuple(map(id, observation.values())):
            return self._state
        return self._state_fn(observation)

    def _keyed(self, observation: dict[str, Any]) -> tuple[Any, tuple[int, ...]]:
        """What :meth:`_key` recognises ``observation`` by."""
        return observation, tuple(map(id, observation.values()))

    def start_episode(self, observation: dict[str, Any]) -> None:
        p = self.params
        self.episode_ += 1
        self.epsilon_ = DecaySchedule(p.epsilon, p.epsilon_decay, p.epsilon_min)(self.episode_)
        self.strategy.start_episode(self.episode_)
        self.history.clear()
        self._state: Hashable = self._state_fn(observation)
        self._state_obs = self._keyed(observation)
        self._proposed: int | None = None
        self._pending: tuple[Hashable, int, float, Hashable] | None = None
        self._ep = {
            "return": 0.0,
            "steps": 0.0,
            "demonstrated_steps": 0.0,
            "feedback_received": 0.0,
        }
        if self.cues_ is not None:
            self.cues_.reset()
            self._update_cues(observation)

    def action_probs(self, observation: dict[str, Any]) -> np.ndarray:
        """``(n_actions,)`` the distribution :meth:`act` samples from."""
        s = self._key(observation)
        probs = self.strategy.action_probs(s, self.td.q.row(s), self._explore)
        if self.cues_ is not None:
            w = self.params.cue_weight * self.cues_.confidence()
            if w > 0.0:
                if self._cue_mode == "grid":
                    positions, known = grid_referents(observation)
                    here = np.asarray(observation["position"], float) + 0.5
                    bias = approach_distribution(
                        here, positions, self.cues_.posterior(), self.n_actions, known=known
                    )
                else:
                    bias = skill_distribution(observation, self.cues_.posterior(), self.n_actions)
                probs = (1.0 - w) * probs + w * bias
        return probs

    def act(self, observation: dict[str, Any]) -> int:
        probs = self._probs_list(observation) if self._list_path else None
        if probs is None:
            self._proposed = sample(self.action_probs(observation), self.rng)
        else:
            self._proposed = sample_list(probs, self.rng)
        return self._proposed

    def _probs_list(self, observation: dict[str, Any]) -> list[float] | None:
        """:meth:`action_probs` as a list, when the exploration rule and the strategy can
        give the very same numbers on lists (no cue bias); None: use the array path."""
        s = self._key(observation)
        probs = self.strategy.action_probs_list(s, self.td.q.values(s), self._explore_list)
        if probs is None:
            return None
        total = sum(probs)  # what sample() checks, else it raises its error
        if not (math.isfinite(total) and total > 0.0 and min(probs) >= 0.0):
            return None
        return probs

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        a = executed_action(observation, info, self._proposed)
        s, s2 = self._state, self._key(observation)
        self._td_step(s, a, float(reward), s2, bool(terminated), bool(truncated))
        self.history.push(s, a)
        labels = np.asarray(observation.get("feedback", ()), float).ravel().tolist()
        heard = [(i, h) for i, h in enumerate(labels) if h != 0.0]
        credited = self.history.credited(self.credit_) if heard else []
        if self.calibration_ is not None and heard:
            # what each label judged, where its credit falls on one step
            step = (credited[0][0], credited[0][1]) if len(credited) == 1 else None
            self.calibration_.see_labels(heard, [step] * len(heard))
        for tutor, h in heard:
            self._ep["feedback_received"] += 1
            if credited:
                # the signal with its intensity (graded feedback); binary: exactly +-1
                self.strategy.give(credited, self._label_value(tutor, float(h)), self.td)
        if self.cues_ is not None:
            self._update_cues(observation)
        self._ep["return"] += float(reward)
        self._ep["steps"] += 1
        self._ep["demonstrated_steps"] += float(int(observation.get("demonstrated", 0)) == 1)
        self._state, self._state_obs = s2, self._keyed(observation)

    def run_episode(self, episode: Any) -> bool:
        """A tutor-free classic episode at once (:mod:`agents.rl.fast_episode`)."""
        return play_tabular_episode(self, episode)

    def _label_value(self, tutor: int, h: float) -> float:
        """What the strategy hears of one label: ``h`` itself, or calibrated, its sign times
        ``logit(c) / logit(C)`` -- Advise's vote of a label right with chance ``c``, in units
        of a label at the consistency ``C`` Advise uses now (1 until calibrated)."""
        if self.calibration_ is not None:
            lo = self.calibration_.log_odds(tutor, h)
            c = self.strategy.consistency_
            unit = float(np.log(c / (1.0 - c))) if 0.0 < c < 1.0 else 0.0
            # at C = 0.5 a label moves Advise's policy by nothing whatever its count, and
            # there is no unit to count in (the estimate starts there): the label itself
            if lo is not None and abs(unit) > 1e-9:
                return float(np.sign(h)) * lo / unit
        return float(np.clip(h, -1.0, 1.0))

    def _td_step(
        self, s: Hashable, a: int, r: float, s2: Hashable, terminated: bool, truncated: bool
    ) -> None:
        td = self.td
        if td.method == "q_learning" and type(td) is TDControl:  # TDControl.update, spelled out
            q = td.q
            target = r if terminated else r + td.gamma * np_max(q.values(s2))
            row = q.rows[q.ensure(s)]
            row[a] += td.alpha * (target - row[a])
        elif td.method == "q_learning":
            td.update(s, a, r, s2, terminated)
        elif td.method == "expected_sarsa":
            td.update(s, a, r, s2, terminated, next_probs=self._explore(td.q.row(s2)))
        else:  # sarsa: the update of (s, a) waits for the action executed in s2
            if self._pending is not None:
                ps, pa, pr, _ = self._pending
                td.update(ps, pa, pr, s, False, next_action=a)
            self._pending = (s, a, r, s2)
            if terminated:
                td.update(s, a, r, s2, True)
                self._pending = None
            elif truncated:
                self._flush_pending()

    def _flush_pending(self) -> None:
        """Sarsa at truncation: no next action exists; bootstrap on the policy's expectation."""
        if self._pending is not None:
            ps, pa, pr, ps2 = self._pending
            self.td.update(ps, pa, pr, ps2, False, next_probs=self._explore(self.td.q.row(ps2)))
            self._pending = None

    def _update_cues(self, observation: dict[str, Any]) -> None:
        positions, known = referents(observation)
        self.cues_.update(positions, observation.get("point"), observation.get("gaze"), known)

    def end_episode(self) -> None:
        self._flush_pending()
        if self.calibration_ is not None:
            self.calibration_.episode_ended()

    def stats(self) -> dict[str, float]:
        """This episode's ``return``, ``steps``, ``demonstrated_steps`` and
        ``feedback_received`` (nonzero signals), the current ``epsilon``, the
        states in the Q table, and the strategy's figures (``feedback_signals``
        counts every signal it learned from since :meth:`setup`)."""
        out = dict(self._ep)
        out.update({"epsilon": float(self.epsilon_), "n_states": float(len(self.td.q))})
        out.update(self.strategy.stats())
        if self.cues_ is not None:
            out["cue_confidence"] = self.cues_.confidence()
        return out


class TDPredictionParams(LearnerParams):
    algorithm: Literal["td0", "mc"] = Field(
        "td0", description="TD(0) or constant-alpha Monte Carlo (S&B eqs. 6.2, 6.1)"
    )
    alpha: float = Field(0.1, gt=0.0, le=1.0, description="step size")
    gamma: float = Field(1.0, ge=0.0, le=1.0, description="discount factor")
    v_init: float = Field(0.5, description="initial V of every state (0.5 in Example 6.2)")
    report_states: list[int] | None = Field(
        None,
        description="states whose V stats() reports, in order (None: every state seen, sorted)",
    )
    true_values: list[float] | None = Field(
        None,
        description="true V of report_states, for the RMS error in stats() (Example 6.2: 1/6..5/6)",
    )


class TDPredictionLearner(Learner):
    """Evaluates the behaviour policy (uniform random actions) by TD(0) or constant-alpha MC."""

    description: ClassVar[str] = (
        "TD(0) / constant-alpha MC prediction of a random policy (S&B Example 6.2)"
    )
    Params: ClassVar[type[LearnerParams]] = TDPredictionParams
    params: TDPredictionParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        p = self.params
        if p.true_values is not None and (
            p.report_states is None or len(p.true_values) != len(p.report_states)
        ):
            raise ValueError("true_values needs report_states of the same length")
        cls = TD0Prediction if p.algorithm == "td0" else ConstantAlphaMC
        self.predictor = cls(p.alpha, p.gamma, p.v_init)
        self.n_actions = int(action_space.n)

    def start_episode(self, observation: dict[str, Any]) -> None:
        self.predictor.start_episode()
        self._state = state_key(observation)

    def act(self, observation: dict[str, Any]) -> int:
        return int(self.rng.integers(self.n_actions))

    def run_episode(self, episode: Any) -> bool:
        """A tutor-free classic episode at once: :meth:`act`'s draw and :meth:`observe`'s
        update on the state index (unless a subclass changed either)."""
        cls = type(self)
        plain = cls.act is TDPredictionLearner.act and cls.observe is TDPredictionLearner.observe
        if not plain or self._state != episode.state:
            return False
        rng, n, update = self.rng, self.n_actions, self.predictor.update
        s = episode.state
        while True:
            s2, r, terminated, truncated = episode.step(int(rng.integers(n)))
            update(s, r, s2, terminated)
            s = self._state = s2
            if terminated or truncated:
                return True

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        s2 = state_key(observation)
        self.predictor.update(self._state, float(reward), s2, bool(terminated))
        self._state = s2

    def end_episode(self) -> None:
        self.predictor.end_episode()

    def values(self) -> tuple[list[Hashable], np.ndarray]:
        """The reported states and their current ``V`` ``(n,)``."""
        p = self.params
        states = (
            list(p.report_states)
            if p.report_states is not None
            else sorted(self.predictor.v.values)
        )
        return states, self.predictor.v.vector(states)

    def stats(self) -> dict[str, float]:
        states, v = self.values()
        out = {f"V[{s}]": float(x) for s, x in zip(states, v, strict=True)}
        if self.params.true_values is not None:
            out["rms_error"] = float(
                np.sqrt(np.mean((v - np.asarray(self.params.true_values)) ** 2))
            )
        return out
