"""The combined learner's SMDP Q-learning updates: a mixin of
:class:`~agents.skills.learner.SkillLearner`.

When an option ends, its discounted return plus potential-based shaping (the
demonstrations' relations reached, ``subgoal_bonus``) updates its value toward the best
option available where it ended; a learned skill that walked and then acted also teaches
the walk and the act (intra-option learning); cued options record whether the cue paid off.
"""

from __future__ import annotations

from agents.skills.values import act_key, walk_key

__all__ = ["SmdpUpdates"]


class SmdpUpdates:
    """Option-value updates over the learner's tables (see the module docstring)."""

    def _potential(self, state: tuple, terminal: bool) -> float:
        relations = self.relations_.get(state[3])
        if terminal or not relations:
            return 0.0
        done = len(relations.intersection(state[2]))
        holding = 0.5 if state[0] in self.carried_[state[3]] else 0.0
        return self.params.subgoal_bonus * (done + holding)

    def _acted_on(self) -> int | None:
        """The referent a bare pick or place just acted on: what is held now, else the place
        the robot stands on (None: neither)."""
        held = self._state[0]
        for r in self._refs:
            if (held is not None and r.key == held) or (
                held is None and r.kind == "place" and r.cell == self._cell
            ):
                return r.index
        return None

    def _update(self, state, okey, ret, tau, next_state, next_options, terminal) -> None:
        p = self.params
        target = ret
        if not terminal and next_options:
            target += p.gamma**tau * float(self._q(next_state, next_options).max())
        self.values_.update(state, okey, target, p.alpha)

    def _finish(self, terminal: bool = False, interrupted: bool = False) -> None:
        run, p = self._run, self.params
        run.done = True
        if run.tau == 0:
            return
        shaping = p.gamma**run.tau * self._potential(self._state, terminal) - self._potential(
            run.state, False
        )
        options = self._available(self._state, self._refs, self._cell)
        self._update(
            run.state, run.option.key, run.ret + shaping, run.tau, self._state, options, terminal
        )
        if run.cued is not None and abs(run.ret) > 0.5:
            # did the cues point at what paid off? A bound option's referent; for a bare pick
            # or place, what it acted on: without it a robot with no learned skill (no
            # demonstrations) never judged the cues, kept its prior trust in them and followed
            # a noisy or misleading pointer (final success 0.28 where silence gave 1.00)
            referent = (
                run.option.referent.index if run.option.referent is not None else self._acted_on()
            )
            if referent is not None:
                self.grounding_.record(run.cued, referent, run.ret)
        # intra-option learning: a skill that walked and then acted also teaches the walk and the act
        opt = run.option
        if not interrupted and opt.skill.learned and run.arrival is not None:
            a_state, a_refs, a_cell, a_ret, a_tau = run.arrival
            if a_tau > 0:
                self._update(
                    run.state,
                    walk_key(opt.skill.referent_kind, opt.referent.key),
                    a_ret,
                    a_tau,
                    a_state,
                    self._available(a_state, a_refs, a_cell),
                    False,
                )
            step_ret = (run.ret - a_ret) / p.gamma**a_tau
            self._update(
                a_state,
                act_key(opt.skill.end_action),
                step_ret,
                run.tau - a_tau,
                self._state,
                options,
                terminal,
            )
