"""Parameters of the skill learner (names as in agents.rl.learner where they mean the same)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from hri.learner_api import LearnerParams

__all__ = ["SkillParams"]


class SkillParams(LearnerParams):
    alpha: float = Field(0.5, gt=0.0, le=1.0, description="SMDP Q-learning step size")
    gamma: float = Field(0.99, ge=0.0, le=1.0, description="discount per primitive step")
    q_init: float = Field(0.0, description="initial Q value of every (state, option)")
    exploration: Literal["epsilon_greedy", "softmax"] = Field(
        "epsilon_greedy", description="exploration rule over options"
    )
    epsilon: float = Field(0.1, ge=0.0, le=1.0, description="epsilon-greedy: at episode 0")
    epsilon_decay: float = Field(0.97, gt=0.0, le=1.0, description="per-episode decay of epsilon")
    epsilon_min: float = Field(0.0, ge=0.0, le=1.0, description="floor of the decayed epsilon")
    temperature: float = Field(0.05, ge=0.0, description="softmax: temperature in Q units")
    feedback: Literal["none", "reward_shaping", "policy_shaping"] = Field(
        "policy_shaping",
        description="how evaluative feedback is used, at the level of the option it lands on",
    )
    beta: float = Field(0.5, ge=0.0, description="reward_shaping: Q units per feedback unit")
    consistency: float = Field(
        0.8,
        gt=0.5,
        lt=1.0,
        description="policy_shaping and re-binding: the assumed consistency C of the tutor",
    )
    feedback_lag: int = Field(
        1, ge=0, le=50, description="steps back the feedback refers to (agents.rl.credit)"
    )
    credit: Literal["point", "uniform", "gamma"] = Field(
        "point", description="spread of one feedback signal over past steps"
    )
    credit_spread: int = Field(1, ge=0, le=20, description="uniform credit: half-width in steps")
    credit_shape: float = Field(2.0, gt=1.0, le=50.0, description="gamma credit: shape")
    use_cues: bool = Field(
        True, description="ground options in the referent inferred from pointing/gaze rays"
    )
    cue_weight: float = Field(
        0.8,
        ge=0.0,
        le=1.0,
        description="assumed reliability of cues: an option about referent k is weighted by "
        "(1 - w) + w n P(k | rays) (0: ignore cues, 1: trust them fully)",
    )
    cue_scale: float = Field(
        1.0,
        ge=0.0,
        description="Q units per nat of cue evidence when choosing a skill's binding, at full "
        "trust; scaled by 2 * trust - 1, trust being how often the cued referent paid off",
    )
    cue_decay: float = Field(0.9, ge=0.0, le=1.0, description="per-step discount of cue evidence")
    point_noise: float = Field(0.08, ge=0.0, description="assumed angular noise of pointing (rad)")
    gaze_noise: float = Field(0.15, ge=0.0, description="assumed angular noise of gaze (rad)")
    rebind_ratio: float = Field(
        4.0,
        gt=1.0,
        description="interrupt an option when another referent is this many times more probable",
    )
    imitation: bool = Field(
        True, description="learn option values from the demonstrations (SMDP replay + margin)"
    )
    segmentation: bool = Field(
        True,
        description="segment demonstrations (HMM) into skills bound to referents; off: "
        "demonstrations are replayed onto the innate walk and primitive options only",
    )
    n_skills: int | None = Field(
        None, ge=1, le=20, description="HMM states (None: chosen by the segmenter's criterion)"
    )
    demo_replays: int = Field(20, ge=0, le=1000, description="backward sweeps after each demo")
    demo_margin: float = Field(
        0.05, ge=0.0, description="Q margin of a demonstrated option over the others"
    )
    subgoal_bonus: float = Field(
        0.2, ge=0.0, description="potential per demonstrated relation reached (shaping)"
    )
    keep_goals: bool = Field(
        True,
        description="never pick up an object that already lies where the demonstrations of "
        "this task left it (off: any object may be picked, and pick/drop loops on a finished "
        "part cost almost nothing under discounting)",
    )
    transfer: bool = Field(
        False,
        description="a task never demonstrated before starts from the values other tasks learned "
        "about the same options (off: from q_init; skills and walls carry over either way)",
    )
    # -- asking and silence (agents.skills.asking; asking needs robot_signals = true) --------
    ask: Literal["never", "uncertain"] = Field(
        "never",
        description="'uncertain': ask for a point when the belief over a chosen skill's "
        "referents is vague or the state is new, for a judgement when the best two options "
        "are close (needs a scene with robot_signals = true)",
    )
    ask_demo: Literal["never", "unskilled", "unfamiliar"] = Field(
        "never",
        description="ask for a demonstration when no learned skill can start in the robot's "
        "hand condition ('unskilled'), or also when none it could start has a trained value "
        "in this state ('unfamiliar'); asked before points and judgements, within the same "
        "budgets (needs a scene with robot_signals = true)",
    )
    ask_budget: int = Field(100, ge=0, description="requests the robot may make over the run")
    ask_per_episode: int = Field(3, ge=0, description="requests the robot may make per episode")
    ask_confidence: float = Field(
        0.5, ge=0.0, le=1.0, description="ask for a point below this belief confidence"
    )
    ask_gap: float = Field(
        0.05, ge=0.0, description="ask for a judgement when the best two scores are this close"
    )
    ask_novelty: bool = Field(True, description="also ask in a state never met before")
    ask_credit: Literal["asked", "window"] = Field(
        "asked",
        description="labels heard on the step after asking for a judgement: credited to the "
        "step asked about (the tutor answers on the next step), or like any label ('window')",
    )
    look: bool = Field(
        True,
        description="with robot signals: look at the referent the running option is bound to",
    )
    silence: Literal["neutral", "positive", "negative"] = Field(
        "neutral",
        description="how a practice step without feedback is read (Cederborg et al. 2015)",
    )
    feedback_intensity: Literal["magnitude", "calibrated"] = Field(
        "magnitude",
        description="graded feedback: a label of intensity |h| counts |h| labels ('magnitude'), "
        "or logit(c) / logit(consistency) labels, c the chance a label of its intensity is "
        "right, by EM over the tutor's intensities and their agreement on repeated steps "
        "('calibrated', "
        "agents.rl.feedback.calibration; binary feedback counts 1 either way)",
    )
    silence_weight: float = Field(
        0.1, ge=0.0, le=1.0, description="intensity of a silent step read as positive/negative"
    )
    # -- whom to trust (agents.skills.trust) --------------------------------------------
    trust: bool = Field(
        False,
        description="estimate each tutor's consistency and cue reliability online and weigh "
        "them (off: every tutor's labels and rays count alike, naive pooling)",
    )
    trust_min_pairs: int = Field(
        30, ge=0, description="agreements counted before a tutor's labels are reweighted"
    )
    trust_min_cue: float = Field(
        0.75,
        ge=0.0,
        le=1.0,
        description="rays of a tutor whose cues named the right referent "
        "less often than this are ignored",
    )
    trust_noise: bool = Field(
        False,
        description="with trust: read each tutor's pointing rays with its own estimated "
        "angular noise (point_noise until 10 of its rays are judged; off: point_noise for "
        "all). Off by default: no measured gain (docs/interaction.md)",
    )
    tutor_point_noise: list[Annotated[float, Field(ge=0.0, le=math.pi)]] | None = Field(
        None,
        description="the angular noise of each tutor's pointing when known (rad, one per "
        "tutor): its rays are read with it, whatever trust estimates (None: not known)",
    )
    option_timeout: int = Field(60, ge=1, le=10_000, description="steps before an option gives up")

    @model_validator(mode="after")
    def _one_reliability_per_label(self):
        # a calibrated label's weight logit(c)/logit(C) already holds its tutor's reliability
        # (the mixture is fitted per tutor); trust's logit(C_i)/logit(C) would count it twice
        if self.trust and self.feedback_intensity == "calibrated":
            raise ValueError(
                "trust = true and feedback_intensity = 'calibrated' each weigh a tutor's "
                "labels by its reliability; choose one"
            )
        return self
