"""The generalising combined learner: demonstrated skills bound to referents, SMDP Q-learning
over options shaped by feedback and cues, nothing keyed on cells (see :mod:`agents.skills.learner`)."""

from agents.skills.learner import Option, SkillLearner
from agents.skills.params import SkillParams

__all__ = ["Option", "SkillLearner", "SkillParams"]
