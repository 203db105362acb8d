"""The combined learner: imitation from HMM-segmented demonstrations, then
interactive Q-learning shaped by the tutors' feedback and cues.

Pipeline (every part can be switched off for ablations)::

    demonstrations --HMMSegmenter (left-right, states by BIC)--> skills and their subgoals
                   \\--demo replay + large margin-------------> imitation prior (warm-started Q)
    practice: TabularLearner (Q-learning) over world states
              + subgoal progress as potential-based shaping    (segmentation)
              + feedback strategy (default: Advise policy shaping)
              + cue posterior -> exploration toward the referent (use_cues)

- Imitation prior. After each episode with demonstrated steps, the recorded
  demonstrations are replayed ``demo_replays`` times, backward in time, with
  the TD rule, so the demonstrations' returns propagate along their paths
  (as in learning from demonstrations by replay; Hester et al. 2018, DQfD,
  use the same experience plus a large-margin loss). The margin: for every
  demonstrated ``(s, a)``, ``Q(s, a)`` is raised to at least
  ``max_b Q(s, b) + demo_margin``, so the greedy policy follows the demonstrator
  where it showed something, and explores elsewhere.
- Skills and subgoals. The HMM (``agents.imitation.HMMSegmenter``) segments the
  demonstrations' recorded features (position, holding) into skills aligned
  across demonstrations; the features at the end of each skill are its
  subgoal. In practice the learner counts the subgoals reached in order and
  adds the potential-based shaping ``F = gamma * Phi(s') - Phi(s)`` with
  ``Phi = subgoal_bonus * (subgoals reached)`` (Ng, Harada & Russell 1999),
  which speeds learning without changing which policy is optimal. Skills also
  give the run loop a segmentation to score (:meth:`demo_segmentation`).
- On the grid, the world-state key (cell, holding, object cells) already
  tells which skill is under way, so Q is indexed by state only; the skill
  index would be redundant in the key.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from agents.rl.learner import TabularLearner, TabularParams, executed_action
from hri.learner_api import demo_features

__all__ = ["CombinedLearner", "CombinedParams"]


class CombinedParams(TabularParams):
    # defaults differ from the plain learner: every channel is used
    alpha: float = Field(0.5, gt=0.0, le=1.0, description="TD step size")
    feedback: Literal[
        "none", "reward_shaping", "policy_shaping", "action_biasing", "control_sharing", "tamer"
    ] = Field("policy_shaping", description="how evaluative feedback is used (agents.rl.feedback)")
    use_cues: bool = Field(
        True, description="bias exploration toward referents inferred from pointing/gaze rays"
    )
    imitation: bool = Field(True, description="learn a prior from demonstrations (replay + margin)")
    demo_replays: int = Field(
        20,
        ge=0,
        le=1000,
        description="backward TD sweeps over the demonstrations after each demo episode",
    )
    demo_margin: float = Field(
        0.05, ge=0.0, description="Q margin of a demonstrated action over the others (DQfD-style)"
    )
    segmentation: bool = Field(
        True, description="segment demonstrations into skills (HMM) and shape by subgoal progress"
    )
    subgoal_bonus: float = Field(
        0.2, ge=0.0, description="potential per subgoal reached (potential-based shaping)"
    )
    n_skills: int | None = Field(
        None,
        ge=1,
        le=20,
        description="HMM states (None: chosen by ICL, a BIC with an assignment-entropy penalty)",
    )


class CombinedLearner(TabularLearner):
    """Demonstrations -> HMM skills + imitation prior -> interactive Q-learning with feedback and cues."""

    description: ClassVar[str] = (
        "first-round combined learner, Q keyed on absolute cells (memorises one layout): "
        "HMM imitation prior + Q-learning shaped by feedback and cues"
    )
    Params: ClassVar[type] = CombinedParams
    params: CombinedParams

    def setup(self, observation_space, action_space, generator) -> None:
        super().setup(observation_space, action_space, generator)
        self.demos_: list[dict[str, Any]] = []
        self.segmenter_ = None
        self.subgoals_: np.ndarray | None = None

    # -- the protocol ---------------------------------------------------------------
    def start_episode(self, observation: dict[str, Any]) -> None:
        super().start_episode(observation)
        self._trace: list[tuple] = []
        first = demo_features(observation)
        self._feats = [] if first is None else [first]
        self._demonstrated = False
        self._progress = 0

    def observe(self, observation, reward, terminated, truncated, info) -> None:
        a, s = executed_action(observation, info, self._proposed), self._state
        feats = demo_features(observation) if self._feats else None
        if feats is not None:
            self._feats.append(feats)
        if int(observation.get("demonstrated", 0)) == 1:
            self._demonstrated = True
        shaped = float(reward) + self._shaping(feats)
        super().observe(observation, shaped, terminated, truncated, info)
        # the parent keyed the new state (self._state); the trace keeps the scene's reward
        self._trace.append((s, a, float(reward), self._state, bool(terminated)))

    def end_episode(self) -> None:
        super().end_episode()
        if not self._demonstrated:
            return
        self.demos_.append({"trace": self._trace, "features": np.array(self._feats)})
        p = self.params
        if p.segmentation and self._feats:
            self._fit_skills()
        if p.imitation:
            self._replay_demos()

    # -- imitation ------------------------------------------------------------------
    def _replay_demos(self) -> None:
        p, td = self.params, self.td
        demo_pairs = set()
        for _ in range(p.demo_replays):
            for demo in self.demos_:
                for s, a, r, s2, done in reversed(demo["trace"]):
                    if td.method == "q_learning":
                        td.update(s, a, r, s2, done)
                    else:  # no next action is replayed: bootstrap on the policy's expectation
                        td.update(s, a, r, s2, done, next_probs=self._explore(td.q.row(s2)))
                    demo_pairs.add((s, a))
        if p.demo_margin > 0:
            for s, a in demo_pairs:
                row = td.q.row(s)
                others = np.delete(row, a)
                if others.size and row[a] < others.max() + p.demo_margin:
                    td.q.set(s, a, float(others.max() + p.demo_margin))

    def _fit_skills(self) -> None:
        from agents.imitation.segmentation import HMMSegmenter

        feats = [d["features"] for d in self.demos_ if len(d["features"]) >= 4]
        if not feats:
            return
        seed = int(self.rng.integers(2**31))
        self.segmenter_ = HMMSegmenter(n_states=self.params.n_skills, random_state=seed).fit(feats)
        ends = []
        labels = [self.segmenter_.predict(f) for f in feats]
        n = int(max(lab.max() for lab in labels)) + 1
        for k in range(n):
            # the subgoal of skill k: where the demonstrations were when it ended (the most common end)
            last = [
                f[np.flatnonzero(lab == k)[-1]]
                for f, lab in zip(feats, labels, strict=True)
                if (lab == k).any()
            ]
            values, counts = np.unique(np.round(np.array(last), 6), axis=0, return_counts=True)
            ends.append(values[int(np.argmax(counts))])
        self.subgoals_ = np.array(ends[:-1]) if len(ends) > 1 else np.zeros((0, feats[0].shape[1]))

    def _shaping(self, feats: np.ndarray | None) -> float:
        """Potential-based shaping by subgoals reached, in order, this episode.

        ``feats``: this step's :func:`~hri.learner_api.demo_features` (None: no position).
        Replayed demonstrations keep their own rewards; shaping applies online only.
        """
        if self.subgoals_ is None or not len(self.subgoals_) or feats is None:
            return 0.0
        before = self._progress
        if before < len(self.subgoals_) and np.allclose(feats, self.subgoals_[before]):
            self._progress += 1
        bonus = self.params.subgoal_bonus
        return self.td.gamma * bonus * self._progress - bonus * before

    def demo_segmentation(self) -> list[np.ndarray]:
        """Skill labels per step of each recorded demonstration (empty if not segmented)."""
        if self.segmenter_ is None:
            return []
        return [self.segmenter_.predict(d["features"]) for d in self.demos_]

    def stats(self) -> dict[str, float]:
        out = super().stats()
        out["n_demos"] = float(len(self.demos_))
        out["n_skills"] = float(len(self.subgoals_) + 1) if self.subgoals_ is not None else 0.0
        return out
