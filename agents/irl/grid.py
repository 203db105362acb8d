"""``maxent_irl_grid``: maximum-entropy IRL on the grid with features relative to referents.

The grid has no exact model, so the learner enumerates an abstraction of each
episode from what it perceives: a state is ``(cell, what is held)``, the objects
that are not held stay where the episode's observation shows them, and a ``place``
ends the abstract episode (as putting the fetched object down ends a fetch). Moves
go to the neighbouring cell unless the learner has seen that move blocked (a wall
map learned from every executed move; the grid's bounds from the observation space).

Features are keyed on attributes, never on cells, so a reward learned in one layout
applies in any other: a step cost; ``pick`` of an object named by its
``(colour, shape)``; ``place`` of an object ``(colour, shape)`` at a place named by
its id (a bin, home, the table), or on the floor. Weights are fitted by MaxEnt IRL
(Ziebart et al. 2008, as :mod:`agents.irl.maxent`: feature counts of the soft policy
from each demonstration's start in *its* layout's abstraction, summed, matched to
the demonstrations'). The step weight is kept <= 0; a pick or a place can pay, but at
most once per abstract episode (a place ends it), so no plan loops. Each practice step plans by value iteration
on the learned reward in the current layout (plus ``plan_step_cost``) and acts
greedily, re-planning when the layout or the wall map changes.

Scope: one pick and one place per task (``grid/fetch-v0``, ``grid/put-v0``).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import Field

from agents.rl.cues import GRID_MOVES
from agents.rl.learner import executed_action
from hri.learner_api import Learner, LearnerParams

__all__ = ["GridAbstraction", "GridMaxEntIRLLearner", "GridMaxEntIRLParams"]

WAIT, NORTH, SOUTH, WEST, EAST, PICK, PLACE = range(7)
MOVES = GRID_MOVES  # the one table of grid moves (agents.rl.cues)


class GridAbstraction:
    """One layout's enumerated abstraction: ``(cell, held)`` states and a done state.

    ``objects``: ``[(cell or None, key)]`` of every object (``key = (colour, shape)``;
    None: not on the floor);
    ``places``: ``[(cell, id)]``; ``held`` is 0 (nothing) or ``i + 1`` (object ``i``);
    ``blocked``: the ``(cell, move)`` pairs seen blocked; ``size``: ``(width, height)``.
    ``next_`` ``(S, A)`` and ``keys_`` ``(S, A)`` (the feature key of each pair) are built
    once; state ``S - 1`` is the absorbing done state.
    """

    def __init__(self, objects, places, blocked, size) -> None:
        self.w, self.h = size
        n_hold = len(objects) + 1
        self.n_states = self.w * self.h * n_hold + 1
        self.done = self.n_states - 1
        n = self.n_states
        self.next_ = np.tile(np.arange(n)[:, None], (1, 7))
        self.keys_: list[list[tuple]] = [[("step",)] * 7 for _ in range(n)]
        obj_at: dict[tuple[int, int], int] = {}
        for i, (cell, _) in enumerate(objects):
            if cell is not None:
                obj_at.setdefault(cell, i)
        place_at = {cell: pid for cell, pid in places}
        for hold in range(n_hold):
            for y in range(self.h):
                for x in range(self.w):
                    s = self.index((x, y), hold)
                    for a, (dx, dy) in MOVES.items():
                        nx, ny = x + dx, y + dy
                        if 0 <= nx < self.w and 0 <= ny < self.h and ((x, y), a) not in blocked:
                            self.next_[s, a] = self.index((nx, ny), hold)
                    if hold == 0 and (x, y) in obj_at:
                        i = obj_at[(x, y)]
                        self.next_[s, PICK] = self.index((x, y), i + 1)
                        self.keys_[s][PICK] = ("pick", *objects[i][1])
                    if hold > 0:
                        self.next_[s, PLACE] = self.done
                        self.keys_[s][PLACE] = (
                            "place",
                            *objects[hold - 1][1],
                            place_at.get((x, y)),
                        )
        self.keys_[self.done] = [None] * 7

    def index(self, cell: tuple[int, int], hold: int) -> int:
        return (hold * self.h + cell[1]) * self.w + cell[0]

    def features(self, vocab: dict[tuple, int]) -> np.ndarray:
        """``(S, A, K)`` one-hot feature of each pair's key plus the step feature (index 0);
        keys missing from ``vocab`` are added to it."""
        for row in self.keys_:
            for key in row:
                if key is not None and key not in vocab:
                    vocab[key] = len(vocab)
        F = np.zeros((self.n_states, 7, len(vocab)))
        for s, row in enumerate(self.keys_):
            for a, key in enumerate(row):
                if key is not None:
                    F[s, a, 0] = 1.0
                    F[s, a, vocab[key]] = 1.0
        return F

    def soft_counts(
        self, reward: np.ndarray, start: int, horizon: int, F: np.ndarray
    ) -> np.ndarray:
        """Expected feature counts ``(K,)`` of the MaxEnt policy of ``reward`` ``(S, A)``
        from ``start`` over ``horizon`` steps (the done state stops the count)."""
        from scipy.special import logsumexp  # here: listing learners never needs scipy

        V = np.zeros(self.n_states)
        policies = []
        for _ in range(horizon):
            Q = reward + V[self.next_]
            V = logsumexp(Q, axis=1)
            V[self.done] = 0.0
            policies.append(np.exp(Q - V[:, None]))
        D = np.zeros(self.n_states)
        D[start] = 1.0
        mu = np.zeros(F.shape[2])
        for pi in reversed(policies):
            sa = D[:, None] * pi
            mu += np.einsum("sa,sak->k", sa, F)
            D = np.bincount(self.next_.ravel(), weights=sa.ravel(), minlength=self.n_states)
            D[self.done] = 0.0
        return mu

    def plan(self, reward: np.ndarray, max_sweeps: int = 10_000) -> np.ndarray:
        """``(S, A)`` Q values of the (undiscounted) plan on ``reward`` (all costs < 0)."""
        V = np.zeros(self.n_states)
        for _ in range(max_sweeps):
            Q = reward + V[self.next_]
            Q[self.done] = 0.0
            V_new = Q.max(axis=1)
            if np.max(np.abs(V_new - V)) < 1e-9:
                break
            V = V_new
        return Q


class GridMaxEntIRLParams(LearnerParams):
    lr: float = Field(1.0, gt=0.0, description="gradient-ascent step on the log-likelihood")
    max_iter: int = Field(300, ge=1, le=100_000, description="gradient steps per fit")
    tol: float = Field(
        0.01, gt=0.0, description="stop when the relative feature-count mismatch is below this"
    )
    plan_step_cost: float = Field(
        0.01, gt=0.0, description="cost per step added when planning (the shortest plan wins ties)"
    )


class GridMaxEntIRLLearner(Learner):
    """MaxEnt IRL on the grid with attribute-keyed features; plans in each new layout."""

    description: ClassVar[str] = (
        "maximum-entropy IRL on the grid, features keyed on referents' attributes (fetch, put)"
    )
    Params: ClassVar[type[LearnerParams]] = GridMaxEntIRLParams
    params: GridMaxEntIRLParams

    def setup(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        generator: np.random.Generator,
    ) -> None:
        super().setup(observation_space, action_space, generator)
        keys = set(getattr(observation_space, "spaces", {}))
        if not {"position", "holding", "objects", "places"} <= keys:
            raise ValueError(
                "maxent_irl_grid needs a grid observation (position, holding, objects, places); "
                f"got keys {sorted(keys)}"
            )
        high = observation_space["position"].high
        self.size_ = (int(high[0]) + 1, int(high[1]) + 1)
        self.blocked_: set[tuple[tuple[int, int], int]] = set()
        self.vocab_: dict[tuple, int] = {("step",): 0}
        self.theta_: np.ndarray | None = None
        self.demos_: list[tuple[tuple, list[tuple[int, int]]]] = []  # (layout, steps)
        self._fit = {"feature_error": math.nan, "irl_iterations": 0.0}
        self._plan_key: tuple | None = None
        self._abstractions: dict[tuple, GridAbstraction] = {}

    # -- perception -------------------------------------------------------------------
    @staticmethod
    def _layout(obs: dict[str, Any]) -> tuple:
        """``(objects, places)``: every object row as ``(cell or None, (colour, shape))``
        (None: not visible, or held), every place as ``(cell, id)``."""
        held = int(np.asarray(obs["holding"]).ravel()[0])
        objects = tuple(
            (
                (int(r[0]), int(r[1])) if r[2] > 0.5 and i + 1 != held else None,
                (int(r[3]), int(r[4])),
            )
            for i, r in enumerate(np.asarray(obs["objects"]))
        )
        places = tuple(((int(r[0]), int(r[1])), int(r[2])) for r in np.asarray(obs["places"]))
        return objects, places

    def _abstraction(self, layout: tuple) -> GridAbstraction:
        key = (layout, frozenset(self.blocked_))
        if key not in self._abstractions:
            if len(self._abstractions) > 64:
                self._abstractions.clear()
            self._abstractions[key] = GridAbstraction(
                layout[0], layout[1], self.blocked_, self.size_
            )
        return self._abstractions[key]

    @staticmethod
    def _cell(obs: dict[str, Any]) -> tuple[int, int]:
        pos = np.asarray(obs["position"])
        return int(pos[0]), int(pos[1])

    # -- the protocol -----------------------------------------------------------------
    def start_episode(self, observation: dict[str, Any]) -> None:
        self._obs = observation
        self._episode_layout = self._layout(observation)
        self._steps: list[tuple[int, int]] = []
        self._proposed: int | None = None

    def act(self, observation: dict[str, Any]) -> int:
        if self.theta_ is None:
            a = int(self.rng.integers(7))
        else:
            layout = self._layout(observation)
            key = (layout, len(self.blocked_))
            if key != self._plan_key:  # a new layout or a newly seen wall: plan again
                self._abs = self._abstraction(layout)
                F = self._abs.features(self.vocab_)
                reward = F @ self._weights(F.shape[2]) - self.params.plan_step_cost * F[:, :, 0]
                self._Q = self._abs.plan(reward)
                self._plan_key = key
            s = self._abs.index(self._cell(observation), self._held_index(observation))
            q = self._Q[s]
            best = np.flatnonzero(q >= q.max() - 1e-9)
            a = int(best[0]) if best.size == 1 else int(self.rng.choice(best))
        self._proposed = a
        return a

    @staticmethod
    def _held_index(obs: dict[str, Any]) -> int:
        """0 (nothing held), or ``i + 1`` for object row ``i``."""
        return int(np.asarray(obs["holding"]).ravel()[0])

    def observe(
        self,
        observation: dict[str, Any],
        reward: float,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        a = executed_action(observation, info, self._proposed)
        before, after = self._cell(self._obs), self._cell(observation)
        if a in MOVES and before == after:
            self.blocked_.add((before, a))
        if int(observation.get("demonstrated", 0)) == 1:
            w, h = self.size_
            s = (self._held_index(self._obs) * h + before[1]) * w + before[0]  # index()
            self._steps.append((s, a))
        self._obs = observation

    def end_episode(self) -> None:
        if self._steps:
            self.demos_.append((self._episode_layout, self._steps))
            self.fit()

    def _weights(self, k: int) -> np.ndarray:
        theta = np.zeros(k) if self.theta_ is None else self.theta_
        return np.concatenate([theta, np.zeros(k - len(theta))])

    def fit(self) -> GridMaxEntIRLLearner:
        """Refit the weights on every demonstration so far (each in its own layout)."""
        p = self.params
        problems = []
        for layout, steps in self.demos_:
            abs_ = self._abstraction(layout)
            problems.append((abs_, steps))
        feats = [abs_.features(self.vocab_) for abs_, _ in problems]
        k = len(self.vocab_)
        feats = [
            np.concatenate([F, np.zeros((*F.shape[:2], k - F.shape[2]))], axis=2) for F in feats
        ]
        mu_d = np.zeros(k)
        for (_, steps), F in zip(problems, feats, strict=True):
            for s, a in steps:
                mu_d += F[s, a]
        theta = self._weights(k)
        err, it = math.inf, 0
        while it < p.max_iter:
            it += 1
            mu = np.zeros(k)
            for (abs_, steps), F in zip(problems, feats, strict=True):
                mu += abs_.soft_counts(F @ theta, steps[0][0], len(steps), F)
            grad = mu_d - mu
            err = float(np.abs(grad).sum() / np.abs(mu_d).sum())
            if err < p.tol:
                break
            theta = theta + p.lr * grad / len(problems)
            theta[0] = min(theta[0], 0.0)  # a step never pays: no loop is worth walking
        self.theta_ = theta
        self._plan_key = None
        self._fit = {"feature_error": err, "irl_iterations": float(it)}
        return self

    def reward_table(self) -> dict[tuple, float]:
        """The learned weight of every feature key (``("step",)``, ``("pick", colour, shape)``,
        ``("place", colour, shape, place id or None)``)."""
        theta = self._weights(len(self.vocab_))
        return {key: float(theta[i]) for key, i in self.vocab_.items()}

    def stats(self) -> dict[str, float]:
        """``demos`` recorded, the fit's ``feature_error`` and ``irl_iterations``, and the
        walls learned (``walls``)."""
        return {"demos": float(len(self.demos_)), **self._fit, "walls": float(len(self.blocked_))}
