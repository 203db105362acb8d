"""``human``: a simulated human teacher who uses every channel, imperfectly.

One tutor that demonstrates, looks, points and gives evaluative feedback with
the regularities measured in people who teach robots and agents. Every
parameter is in :class:`HumanParams`; where a number comes from:

Feedback (what is said)
    ``consistency`` (C, probability a given label is right) and ``likelihood``
    (L, probability of giving a label at all): Griffith, Subramanian, Scholz,
    Isbell & Thomaz (2013), "Policy Shaping: Integrating Human Feedback with
    Reinforcement Learning", NeurIPS -- their simulated teacher, with C and L
    varied as experimental factors; the defaults (C = 0.9, L = 0.6) are illustrative, not fitted.

    ``delay_*``: people react late. Knox & Stone (2009), "Interactively Shaping
    Agents via Human Reinforcement: the TAMER framework", K-CAP -- feedback
    arrives about 0.2-0.8 s after the event it judges (TAMER's credit
    assignment spreads each label over that window). Scenes have no wall-clock
    step; if a step stands for about 0.3 s that is 0-2 steps (defaults
    ``delay_min=0``, ``delay_max=2``, uniform): set them for your scene.
    ``"geometric"`` gives a long tail instead. The tutor keeps decided labels
    in its own queue and says them later, at most one per step (on top of the
    scene's own ``feedback_delay``, which is transmission, not reaction).

    ``positive_bias``: Thomaz & Breazeal (2008), "Teachable robots:
    Understanding human teaching behavior to build more effective robot
    learners", Artificial Intelligence 172 -- in Sophie's Kitchen people gave
    markedly more positive than negative rewards. Modelled as the probability
    that a negative label is withheld (``bias_mode="suppress"``) or turned into
    praise (``"flip"``).

    ``guidance_rate``: same source -- people used rewards to guide what the
    agent should do *next* (rewarding an object to mean "use this"), and a
    separate guidance channel when given one. Modelled as, with this
    probability per step, looking and pointing at the *next* referent of the
    task (after the current target) instead of the current one; with
    ``guidance_feedback`` the person also says +1 on that step, a reward about
    what to do next that a learner reading feedback as an evaluation of its
    last action will misread (the ambiguity that led Thomaz & Breazeal to add a
    separate guidance channel).

    ``policy_dependent`` and ``policy_*``: MacGlashan et al. (2017),
    "Interactive Learning from Policy-Dependent Human Feedback" (COACH), ICML
    -- people praise improvement relative to the learner's recent behaviour
    and stop praising what has become expected. When on, the label is the sign
    of (recent optimality - expected optimality), see
    :class:`tutors.teacher_model.ImprovementTracker`.

    ``feedback_levels`` and ``intensity_*``: graded, prosody-like feedback -- how
    strongly "good" or "bad" is said, with a right label said with more conviction
    than a mistaken one and praise louder than blame; sources in
    :mod:`tutors.intensity`. ``feedback_levels = 1`` (the default) is binary feedback
    and draws nothing.

Answering the robot and adapting to it
    ``responsiveness``, ``demo_answer``, ``correction_rate``, ``request_attention*``,
    ``adapt_rate``, ``feedback_thinning``, ``guidance_growth``: answering the robot's
    requests (a demonstration asked for lasts one step, the phase or the episode),
    correcting its gaze when it looks at the wrong referent, attending more after a
    request, and feedback that thins out as the robot succeeds while guidance grows
    when it fails; sources and the exact rules in :mod:`tutors.answering`. They act only
    in a scene with robot signals (``robot_signals = true``), except the adaptation,
    which is off by default (``feedback_thinning = guidance_growth = 0``).

Attention (whether anything is shown)
    ``attention_initial``, ``fatigue_tau``, ``attention_floor``: the chance of
    attending at a step is ``max(floor, initial * exp(-session_steps / tau))``,
    over the whole run (the tutor object persists across episodes). Trainers
    give feedback less often as a session goes on (Li, Whiteson, Knox & Hung
    2013, "Using informative behavior to increase engagement in the TAMER
    framework", AAMAS, observe trainers' feedback frequency falling over
    training and engagement-raising behaviour countering it). The
    exponential form and the default ``tau`` are a modelling choice. An
    inattentive step gives no new label, no gaze and no pointing; the
    demonstration proposal is unaffected and labels already decided are still said.

Reference (where the cues go)
    ``gaze_*`` and ``point_*`` schedules: joint attention -- gaze leads and
    pointing confirms: the eyes reach a target before the hand (Pelz, Hayhoe
    & Loeber 2001, "The coordination of eye, head, and hand movements in a
    natural task", Exp. Brain Res. 139); pointing with looking achieves joint
    focus of attention (Bangerter 2004, Psychological Science 15). Lags in
    steps are illustrative. See :mod:`tutors.schedule`.

    ``wrong_referent_rate``: the chance of referring to a wrong referent,
    drawn once per target change and shared by gaze and hand (a person who
    confuses two objects looks and points at the same wrong one). Illustrative
    default 0.05.

    ``point_noise``, ``gaze_noise``: the body's angular error (radians),
    returned by :meth:`HumanTutor.body_options` for the scene to apply.
    Observers misjudge the referent of a pointing gesture by a few degrees
    (Bangerter & Oppenheimer 2006, "Accuracy in detecting referents of
    pointing gestures unaccompanied by language", Gesture 6); for acuity of
    reading another's gaze toward an object see Symons, Lee, Cedrone &
    Nishimura (2004), "What are you looking at? Acuity for triadic eye gaze",
    J. Gen. Psychology 131. Defaults 0.08 rad (4.6 deg) and 0.15 rad
    (8.6 deg, the scene's own default) are illustrative orders of magnitude,
    not fitted values.

Demonstration (when the protocol lets the human drive)
    ``demo_*``: the imperfect demonstrations of :mod:`tutors.demonstrator`
    (slips, detours, hesitations). Illustrative defaults; that human
    demonstrations are often suboptimal is a standing concern of learning from
    demonstration (Argall, Chernova, Veloso & Browning 2009, "A survey of robot
    learning from demonstration", RAS 57).
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from hri.plain_values import ALLOW_INF
from hri.tutor_api import Tutor, TutorParams, no_cue
from tutors.answering import Answering
from tutors.demonstrator import PathFollower
from tutors.intensity import Intensity
from tutors.observation import evaluation, feedback_action, next_referent, other_referent
from tutors.schedule import CueSchedule
from tutors.teacher_model import DelayedLabels, ImprovementTracker, attention, draw_delay, label

__all__ = ["HumanParams", "HumanTutor"]

_P = {"ge": 0.0, "le": 1.0}


class HumanParams(TutorParams):
    """Parameters of the human-teacher model; sources in :mod:`tutors.human`."""

    # -- feedback ------------------------------------------------------------
    consistency: float = Field(
        0.9, **_P, description="C: probability a given label is right (Griffith et al. 2013)"
    )
    likelihood: float = Field(
        0.6, **_P, description="L: probability of labelling an action at all (Griffith et al. 2013)"
    )
    delay_distribution: Literal["uniform", "geometric"] = Field(
        "uniform",
        description="reaction delay in steps: 'uniform' on [delay_min, delay_max] or shifted 'geometric' (Knox & Stone 2009)",
    )
    delay_min: int = Field(0, ge=0, le=50, description="shortest reaction delay (steps)")
    delay_max: int = Field(2, ge=0, le=50, description="longest reaction delay (steps)")
    delay_p: float = Field(
        0.5,
        gt=0.0,
        le=1.0,
        description="'geometric': success probability (mean delay_min + 1/p - 1)",
    )
    positive_bias: float = Field(
        0.3,
        **_P,
        description="probability a negative label is withheld or flipped (Thomaz & Breazeal 2008)",
    )
    bias_mode: Literal["suppress", "flip"] = Field(
        "suppress",
        description="positive bias: 'suppress' the negative label or 'flip' it to praise",
    )
    guidance_rate: float = Field(
        0.1,
        **_P,
        description="probability per step of looking/pointing at the next referent instead (Thomaz & Breazeal 2008)",
    )
    guidance_feedback: bool = Field(
        False,
        description="on a guidance step also say +1 about the referent shown (future-directed reward, Thomaz & Breazeal 2008)",
    )
    feedback_levels: int = Field(
        1,
        ge=1,
        le=20,
        description="magnitudes per sign of graded feedback (1: binary; the scene gets the same)",
    )
    intensity_right: float = Field(
        0.8, **_P, description="mean magnitude of a right label (Brennan & Williams 1995)"
    )
    intensity_wrong: float = Field(
        0.4, **_P, description="mean magnitude of a mistaken label (Brennan & Williams 1995)"
    )
    intensity_noise: float = Field(
        0.2, ge=0.0, le=2.0, description="std of a label's magnitude around its mean"
    )
    intensity_positive_bias: float = Field(
        0.1,
        ge=0.0,
        le=1.0,
        description="praise this much louder, blame this much softer (Thomaz & Breazeal 2008)",
    )
    policy_dependent: bool = Field(
        False,
        description="COACH-style labels: sign(recent - expected optimality) (MacGlashan et al. 2017)",
    )
    policy_fast_rate: float = Field(
        0.5, gt=0.0, le=1.0, description="update rate of the recent-optimality average"
    )
    policy_slow_rate: float = Field(
        0.05, gt=0.0, le=1.0, description="update rate of the expected-optimality average"
    )
    policy_margin: float = Field(
        0.1, ge=0.0, le=1.0, description="smallest improvement (or decline) that gets a label"
    )
    judge_demonstrations: bool = Field(
        False, description="also label actions the tutor demonstrated"
    )
    # -- answering the robot and adapting to it (tutors/answering.py) -----------
    responsiveness: float = Field(
        0.8, **_P, description="probability of answering a robot's request (Cakmak & Thomaz 2012)"
    )
    correction_rate: float = Field(
        0.7,
        **_P,
        description="probability of pointing at the right referent when the robot looks at a "
        "wrong one (Thomaz & Breazeal 2008)",
    )
    demo_answer: Literal["step", "phase", "episode"] = Field(
        "phase",
        description="asked for a demonstration: show one step, drive until the task phase "
        "changes (the sub-task is done), or to the episode's end (tutors/answering.py)",
    )
    request_attention: float = Field(
        1.0, **_P, description="attention at least this high after a request (Li et al. 2013)"
    )
    request_attention_steps: int = Field(
        10, ge=0, le=1000, description="steps the raised attention lasts after a request"
    )
    adapt_rate: float = Field(
        0.05, gt=0.0, le=1.0, description="update rate of the tutor's record of the robot"
    )
    feedback_thinning: float = Field(
        0.0,
        **_P,
        description="L falls to L (1 - thinning * record) as the robot succeeds (Knox et al. 2012)",
    )
    guidance_growth: float = Field(
        0.0,
        ge=0.0,
        le=20.0,
        description="guidance rises to g (1 + growth (1 - record)) while the robot fails",
    )
    # -- attention and fatigue -------------------------------------------------
    attention_initial: float = Field(
        1.0, **_P, description="probability of attending at the start of a session"
    )
    fatigue_tau: float | None = Field(
        3000.0,
        gt=0.0,
        description="steps for attention to fall by 1/e over the session (inf or None: no fatigue)",
        json_schema_extra=ALLOW_INF,
    )
    attention_floor: float = Field(0.3, **_P, description="attention never falls below this")
    # -- reference: gaze leads, pointing confirms -------------------------------
    gaze_lag: int = Field(
        0, ge=0, description="steps after the target changes before the head turns to it"
    )
    gaze_duration: int = Field(
        0, ge=0, description="steps the gaze is held (0: until the target changes)"
    )
    point_lag: int = Field(
        2, ge=0, description="steps after the target changes before the hand points"
    )
    point_duration: int = Field(
        3, ge=0, description="steps the pointing is held each time (0: until the target changes)"
    )
    point_repeat_every: int = Field(
        8, ge=0, description="point again every this many steps (0: once per target)"
    )
    unprompted_cues: bool = Field(
        True,
        description="look and point on one's own schedule (off: only in answer to the robot)",
    )
    wrong_referent_rate: float = Field(
        0.05, **_P, description="probability of referring to a wrong referent (per target)"
    )
    point_noise: float = Field(
        0.08,
        ge=0.0,
        le=3.2,
        description="angular error of the pointing arm (rad; Bangerter & Oppenheimer 2006)",
    )
    gaze_noise: float = Field(
        0.15,
        ge=0.0,
        le=3.2,
        description="angular error of the gaze direction (rad; Symons et al. 2004)",
    )
    # -- demonstration ----------------------------------------------------------
    demo_random_action_rate: float = Field(
        0.02, **_P, description="probability per demonstrated step of a random action"
    )
    demo_detour_rate: float = Field(
        0.02, **_P, description="probability per demonstrated step of starting a detour"
    )
    demo_detour_length: int = Field(2, ge=1, le=50, description="steps of one detour")
    demo_hesitation_rate: float = Field(
        0.05, **_P, description="probability per demonstrated step of an extra wait"
    )

    @model_validator(mode="after")
    def _check(self) -> HumanParams:
        if self.delay_max < self.delay_min:
            raise ValueError(f"delay_max={self.delay_max} must be >= delay_min={self.delay_min}")
        rep, dur = self.point_repeat_every, self.point_duration
        if rep and (dur == 0 or rep <= dur):
            raise ValueError(
                "point_repeat_every must be 0 or greater than a nonzero point_duration "
                f"(got point_repeat_every={rep}, point_duration={dur})"
            )
        return self


class HumanTutor(Tutor):
    """A human teacher: demonstrates, looks, points and gives late, biased, tiring feedback."""

    channels: ClassVar[frozenset[str]] = frozenset({"demo", "point", "gaze", "feedback"})
    description: ClassVar[str] = (
        "a simulated human: every channel, with C/L, delays, positive bias, guidance, fatigue"
    )
    Params = HumanParams
    params: HumanParams

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        p = self.params
        self._path = PathFollower(
            p.demo_random_action_rate,
            p.demo_detour_rate,
            p.demo_detour_length,
            p.demo_hesitation_rate,
        )
        self._gaze = CueSchedule(p.gaze_lag, p.gaze_duration, 0)
        self._point = CueSchedule(p.point_lag, p.point_duration, p.point_repeat_every)
        self._labels = DelayedLabels()
        self._improvement = ImprovementTracker(
            p.policy_fast_rate, p.policy_slow_rate, p.policy_margin
        )
        self._intensity = Intensity(
            p.feedback_levels,
            p.intensity_right,
            p.intensity_wrong,
            p.intensity_noise,
            p.intensity_positive_bias,
        )
        self._answers = Answering(
            p.responsiveness,
            p.correction_rate,
            p.request_attention,
            p.request_attention_steps,
            p.adapt_rate,
            p.feedback_thinning,
            p.guidance_growth,
            p.demo_answer,
        )
        #: steps acted over the whole run (drives fatigue); persists across episodes
        self.session_steps = 0
        self._t = 0
        self._referent = 0

    def feedback_levels(self) -> int:
        return self.params.feedback_levels

    def demo_answer(self) -> str:
        return self.params.demo_answer

    def body_options(self) -> dict[str, float]:
        return {"point_noise": self.params.point_noise, "gaze_noise": self.params.gaze_noise}

    def attention(self) -> float:
        """Probability of attending at the current session step."""
        p = self.params
        return attention(self.session_steps, p.attention_initial, p.fatigue_tau, p.attention_floor)

    def reset(self, generator: np.random.Generator) -> None:
        super().reset(generator)
        self._path.reset()
        self._gaze.reset()
        self._point.reset()
        self._labels.clear()  # labels not said by the end of an episode are lost
        self._answers.reset()
        self._t = 0
        self._referent = 0

    def _decide_label(self, value: int) -> float:
        """From the true evaluation (+1/-1) to what the person decides to say (0: nothing),
        with its intensity when feedback is graded."""
        p, rng = self.params, self.rng
        truth = value
        value = label(value, p.consistency, self._answers.likelihood(p.likelihood), rng)
        if value < 0 and rng.random() < p.positive_bias:
            value = 0 if p.bias_mode == "suppress" else 1
        return self._intensity.say(value, value == truth, rng)

    def _judgement(self, observation: dict[str, Any]) -> int | None:
        """The feedback index of a label asked for: on the last action, right with
        probability C, said whatever L (None: nothing to judge)."""
        p, rng = self.params, self.rng
        value = evaluation(observation)
        if value == 0:
            return None
        said = label(value, p.consistency, 1.0, rng)
        return feedback_action(self._intensity.say(said, said == value, rng), p.feedback_levels)

    def answer_counts(self) -> dict[str, int]:
        """Requests seen and answered, wrong looks seen and corrected, over the run."""
        return dict(self._answers.counts)

    def act(self, observation: dict[str, Any]) -> dict[str, int]:
        p, rng = self.params, self.rng
        action = no_cue()
        self._answers.see(observation)
        attending = rng.random() < self._answers.attention(self.attention())

        action["demo"] = self._path.action(observation, rng) + 1

        value = evaluation(observation)
        if value != 0 and (p.judge_demonstrations or not observation["demonstrated"]):
            if p.policy_dependent:
                value = self._improvement.label(value > 0)
            if attending and value != 0:
                said = self._decide_label(value)
                if said != 0:
                    delay = draw_delay(
                        rng, p.delay_distribution, p.delay_min, p.delay_max, p.delay_p
                    )
                    self._labels.push(said, self._t + delay)

        target = int(observation["target"])
        look = self._gaze.update(target)
        point = self._point.update(target)
        if self._gaze.changed:
            self._referent = target
            if target > 0 and p.wrong_referent_rate and rng.random() < p.wrong_referent_rate:
                self._referent = other_referent(target - 1, len(observation["referents"]), rng) + 1
        guiding = (
            attending
            and p.unprompted_cues
            and target > 0
            and p.guidance_rate > 0
            and rng.random() < self._answers.guidance(p.guidance_rate)
        )
        if guiding:
            ahead = next_referent(observation)
            action["gaze"] = action["point"] = ahead + 1 if ahead >= 0 else self._referent
        elif attending and target > 0 and p.unprompted_cues:
            action["gaze"] = self._referent if look else 0
            action["point"] = self._referent if point else 0

        answered = self._answers.answer(
            observation, action, lambda: self._judgement(observation), rng
        )
        if answered:
            pass  # the asked-for label is said now; labels already decided wait a step
        elif guiding and p.guidance_feedback:
            action["feedback"] = feedback_action(+1)  # future-directed; queued labels wait a step
        else:
            action["feedback"] = feedback_action(self._labels.pop(self._t), p.feedback_levels)

        self._t += 1
        self.session_steps += 1
        return action
