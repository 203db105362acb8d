"""How strongly a simulated person says "good" or "bad": graded, prosody-like feedback.

People's approval and prohibition differ in prosody, not only in words (Breazeal &
Aryananda 2002, "Recognition of affective communicative intent in robot-directed
speech", Autonomous Robots 12), and a speaker's confidence shows in how something is
said: answers given with less confidence come with weaker, more hesitant prosody
(Brennan & Williams 1995, "The feeling of another's knowing: prosody and filled pauses
as cues to listeners about the metacognitive states of speakers", J. Memory and
Language 34). Sophie's Kitchen let people give a graded reward with a slider, and they
gave more (and stronger) positive than negative reward (Thomaz & Breazeal 2008,
"Teachable robots", Artificial Intelligence 172).

Modelled as: a label's magnitude is drawn from ``N(mean, noise)``, clipped to
``[1 / levels, 1]``, where ``mean`` is ``right`` for a label that matches the action's true
evaluation and ``wrong`` for a mistaken one (a mistaken "good" is said with less
conviction), shifted by ``+positive_bias`` for praise and ``-positive_bias`` for blame.
The numbers are illustrative, not fitted. With one level (binary feedback) nothing is
drawn, so a binary teacher's random stream is what it always was.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Intensity"]


@dataclass(frozen=True)
class Intensity:
    """The intensity distribution of one teacher's feedback (see the module docstring)."""

    levels: int = 1
    right: float = 0.8
    wrong: float = 0.4
    noise: float = 0.2
    positive_bias: float = 0.1

    def mean(self, sign: int, is_right: bool) -> float:
        """The mean magnitude of a label of ``sign`` (+1/-1) that is right or mistaken."""
        base = self.right if is_right else self.wrong
        return base + (self.positive_bias if sign > 0 else -self.positive_bias)

    def say(self, sign: int, is_right: bool, rng: np.random.Generator) -> float:
        """The value in [-1, 1] said for a label of ``sign``; ``+-1`` with one level."""
        if sign == 0 or self.levels <= 1:
            return float(sign)
        low = 1.0 / self.levels
        m = float(np.clip(rng.normal(self.mean(sign, is_right), self.noise), low, 1.0))
        return m if sign > 0 else -m
