"""How the combined learner hears its tutors and speaks to them: a mixin of
:class:`~agents.skills.learner.SkillLearner`.

Feedback (each label, weighted by its tutor's trust and its intensity's calibration, lands
on the options running at the credited steps: Advise's advice or a reward nudge, and within
the episode on the binding the robot went for; silence as the configured model reads it)
and the robot-to-tutor signals (it looks at its running option's referent and asks for a
point, a judgement or a demonstration, agents.skills.asking). Reads and writes the learner's tables.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.skills.values import Option, key_state, task_part
from hri.scenes.robot_signals import ASK_DEMO, ASK_JUDGE

__all__ = ["SocialLearning", "demonstrated_step"]


def demonstrated_step(observation: dict[str, Any]) -> bool:
    return int(observation.get("demonstrated", 0)) == 1


class SocialLearning:
    """Feedback in, looks and requests out (see the module docstring)."""

    def _what_to_ask(self, state: tuple, options: list[Option], chosen: Option) -> int:
        """The request (agents.skills.asking) on choosing ``chosen`` among ``options``."""
        belief = None
        if chosen.referent is not None:
            g = self.grounding_.belief()
            idx = [o.referent.index for o in options if o.skill.name == chosen.skill.name]
            belief = g[idx] if len(idx) > 1 else None
        return self.asker_.decide(
            task_part(state),
            belief,
            self._scores(state, options),
            uncertain=self.params.ask != "never",
            demo=self._wants_demo(state, options),
        )

    def _wants_demo(self, state: tuple, options: list[Option]) -> bool:
        """Whether to ask to be shown (``ask_demo``): no learned skill can start here, or
        (``"unfamiliar"``) none of those that can has a trained value in this state."""
        mode = self.params.ask_demo
        if mode == "never":
            return False
        skilled = [o for o in options if o.skill.learned]
        if not skilled:
            return True
        return mode == "unfamiliar" and not any(self.values_.trained(state, o.key) for o in skilled)

    def _signals(self, move: int) -> dict[str, int]:
        """The move with the robot's look (its running option's referent) and request."""
        opt = self._run.option if self._run is not None else None
        if self.params.look and opt is not None and opt.referent is not None:
            self._look = opt.referent.index + 1
        out = {"move": move, "look": self._look, "ask": self._ask}
        if self._ask == ASK_JUDGE:  # the answer, next step, is about this step's action
            self._judged_step = int(self._ep["steps"])
        elif self._ask == ASK_DEMO:  # answered (if at all) on the next step
            self._demo_asked_at = int(self._ep["steps"])
        self._ask = 0
        return out

    def _learn_from_feedback(self, observation: dict[str, Any]) -> None:
        labels = np.asarray(observation.get("feedback", ()), float).ravel()
        heard = [(i, float(h)) for i, h in enumerate(labels) if h != 0.0]
        if self.trust_ is not None:
            self.trust_.see_labels(heard)
        # the answer to "was that right?" judges the action asked about, one step back
        answer = self._judged_step == self._ep["steps"] - 1 and self.params.ask_credit == "asked"
        credit = (
            self._asked_credit if answer and len(self._asked_credit) <= len(self.credit_) else None
        )
        if self.calibration_ is not None and heard:
            self.calibration_.see_labels(heard, [self._judged_primitive(credit)] * len(heard))
        for tutor, h in heard:
            self._ep["feedback_received"] += 1
            weight = 1.0 if self.trust_ is None else self.trust_.label_weight(tutor)
            value = float(np.clip(h, -1.0, 1.0))
            if self.calibration_ is not None:  # what a label of this intensity is worth
                value = float(np.sign(h)) * self.calibration_.weight(tutor, h)
            self._credit_feedback(value * weight, cue_evidence=True, credit=credit)
        if not heard and self._silence and not demonstrated_step(observation):
            self._credit_feedback(
                self._silence, cue_evidence=False
            )  # silence, as the model reads it

    def _judged_primitive(self, credit=None):
        """What a label judged, for the intensity calibration: the primitive step (the
        situation and the action, see ``steps_``) where the label's credit falls on one (else
        None). The tutor judges the action, so labels on one such step agree when right."""
        judged = self.steps_.credited(self.credit_ if credit is None else credit)
        if len(judged) != 1 or judged[0][0] is None:
            return None
        return judged[0][0], judged[0][1]

    def _credit_feedback(self, sign: float, cue_evidence: bool, credit=None) -> None:
        """One label of value ``sign`` (its intensity and tutor weight included) on the options
        running at the credited steps (``credit``: weights over lags, the learner's own if None)."""
        p = self.params
        weights = self.credit_ if credit is None else credit
        for entry, _, w in self.history.credited(weights):
            if entry is None:
                continue
            state, okey, referent = entry
            if p.feedback == "policy_shaping":
                key = (key_state(state, okey), okey)
                self.advice_[key] = self.advice_.get(key, 0.0) + sign * w
            elif p.feedback == "reward_shaping":
                self.values_.nudge(state, okey, p.alpha * p.beta * sign * w)
            if cue_evidence and p.feedback != "none" and referent is not None:
                # within this episode, feedback on what the robot went for is about the binding
                self.grounding_.add_feedback(referent.index, sign * w * self._log_odds)
