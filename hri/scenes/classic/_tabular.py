"""The shared base of the classic scenes: a finite MDP laid out on a grid of cells.

A subclass describes its MDP once -- the states and the cell each one is drawn
in, the start state, the absorbing terminal states, and the outcomes of every
action in every live state (:meth:`TabularScene._outcomes`) -- and this class
builds from it the exact model (:meth:`TabularScene.transition_model`, dense
arrays :meth:`TabularScene.model_arrays`), the optimal values by value
iteration (the oracle a privileged tutor reads), the PettingZoo scene hooks of
:class:`~hri.scenes.base.SocialScene` and the renderings.

Coordinates. ``position`` in the robot's observation is the ``(row, col)`` cell,
row 0 at the top. Cue geometry (referent and tutor positions, rays) uses the
frame of the grid scenes: ``x = col + 0.5`` to the right, ``y = row + 0.5``
downward, in cell units. Tutors stand in a row just above the grid (``y = -0.6``).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pydantic import Field

from hri.scenes.base import Oracle, SceneOptions, SocialScene
from hri.scenes.classic.episode_model import TabularEpisode
from hri.scenes.classic.mdp import (
    Outcome,
    TransitionModel,
    greedy_mask,
    model_arrays,
    value_iteration,
)

__all__ = ["COMPASS", "DOWN", "LEFT", "RIGHT", "UP", "TabularOptions", "TabularScene"]

#: y coordinate of the tutors' heads: just outside the top edge of the grid
TUTOR_Y = -0.6
#: (d_row, d_col) of the four compass moves, in the action order of every classic scene
UP, RIGHT, DOWN, LEFT = range(4)
COMPASS = ((-1, 0), (0, 1), (1, 0), (0, -1))


#: the hooks a TabularEpisode reproduces from the transition model
_EPISODE_HOOKS = (
    "_make_world",
    "_decode_robot_action",
    "_robot_act",
    "_demonstrate",
    "_after_step",
    "_task_done",
    "_task_success",
    "_robot_world_obs",
)


class TabularOptions(SceneOptions):
    """Options of every classic scene: the tutor is optional (none by default)."""

    n_tutors: int = Field(
        0, ge=0, le=8, description="number of tutors in the scene (default: none)"
    )
    max_cycles: int = Field(
        10_000,
        ge=1,
        le=1_000_000,
        description="steps before the episode is truncated (the book's episodes are unbounded)",
    )


class TabularScene(SocialScene):
    """A finite MDP on a grid; subclasses fill in the model hooks below."""

    Options: ClassVar[type[SceneOptions]] = TabularOptions
    options: TabularOptions
    #: the scene's intended discount (the book's gamma); the oracle optimises it
    discount: ClassVar[float] = 1.0
    #: robot action names, index = action; action 0 is what a silent robot does
    action_names: tuple[str, ...]
    #: the drawing of the grid, one character per cell (see ``_render.KINDS``)
    layout: tuple[str, ...]
    #: ``(n_states, 2)`` int: the ``(row, col)`` cell each state is drawn in
    state_cells: np.ndarray
    start_state: int
    #: ``(n_states,)`` bool: absorbing states (the episode has ended)
    terminal: np.ndarray
    #: terminal states that count as success (``info["success"]``)
    success_states: frozenset[int]
    #: ``(name, (row, col))`` of everything a tutor can point at; referent 0 is the goal
    referents: list[tuple[str, tuple[int, int]]]
    #: optional text under each column (e.g. the wind strengths)
    column_labels: str | None = None
    phase_name: ClassVar[str] = "reach:goal"
    max_phases = 2  # 0: the task, 1: done
    max_subgoals = 1

    # -- hooks --------------------------------------------------------------------
    def _setup(self) -> None:
        """Set ``layout``, ``state_cells``, ``start_state``, ``terminal``,
        ``success_states`` and ``referents`` from ``self.options``."""
        raise NotImplementedError

    def _outcomes(self, state: int, action: int) -> list[Outcome]:
        """``[(prob, next_state, reward, done), ...]`` of ``action`` in live ``state``.

        ``done`` must be True exactly when ``next_state`` is terminal. Outcomes
        with the same ``(next_state, reward)`` are merged; zero probabilities dropped.
        """
        raise NotImplementedError

    # -- construction -------------------------------------------------------------
    def __init__(self, options: SceneOptions | None = None, **kwargs: Any) -> None:
        super().__init__(options, **kwargs)
        self._setup()
        self.n_states = len(self.state_cells)
        self.n_robot_actions = len(self.action_names)
        self.n_referents = len(self.referents)
        self.shape = (len(self.layout), len(self.layout[0]))
        self.extent = float(max(self.shape)) + 1.0
        self._P = self._build_model()
        self._T, self._R = model_arrays(self._P)
        self._V, self._Q, _ = value_iteration(self._T, self._R, self.discount)
        self._optimal = greedy_mask(self._Q)

    def _build_model(self) -> TransitionModel:
        P: TransitionModel = {}
        for s in range(self.n_states):
            P[s] = {}
            for a in range(self.n_robot_actions):
                if self.terminal[s]:
                    P[s][a] = [(1.0, s, 0.0, True)]
                    continue
                merged: dict[tuple[int, float], float] = {}
                for prob, s_next, reward, done in self._outcomes(s, a):
                    if bool(done) != bool(self.terminal[s_next]):
                        raise AssertionError(
                            f"state {s} action {a}: done={done} but terminal[{s_next}]={self.terminal[s_next]}"
                        )
                    if prob > 0:
                        key = (int(s_next), float(reward))
                        merged[key] = merged.get(key, 0.0) + float(prob)
                total = sum(merged.values())
                if not abs(total - 1.0) <= 1e-8 + 1e-5:  # np.isclose(total, 1.0), without its cost
                    raise AssertionError(f"state {s} action {a}: probabilities sum to {total}")
                P[s][a] = [(p, sn, r, bool(self.terminal[sn])) for (sn, r), p in merged.items()]
        return P

    # -- the exact model (public) -------------------------------------------------
    def transition_model(self) -> TransitionModel:
        """Gymnasium toy-text model: ``P[s][a] = [(prob, next_state, reward, done), ...]``.

        Terminal states are absorbing: ``P[t][a] == [(1.0, t, 0.0, True)]``. A fresh copy.
        """
        return {s: {a: list(out) for a, out in row.items()} for s, row in self._P.items()}

    def model_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Dense model: ``T`` ``(S, A, S)`` probabilities and ``R`` ``(S, A)`` expected reward."""
        return self._T.copy(), self._R.copy()

    def optimal_values(self) -> np.ndarray:
        """``(S,)`` optimal state values under :attr:`discount` (value iteration, tol 1e-10)."""
        return self._V.copy()

    def optimal_q(self) -> np.ndarray:
        """``(S, A)`` optimal action values under :attr:`discount`."""
        return self._Q.copy()

    def optimal_actions(self, state: int | None = None) -> np.ndarray:
        """``(A,)`` bool, the optimal actions of ``state`` (default: the current state)."""
        return self._optimal[self.state if state is None else state].copy()

    def state_index(self, row: int, col: int) -> int:
        """The live state drawn in cell ``(row, col)`` (terminal states are not searched)."""
        hits = np.flatnonzero(
            (self.state_cells[:, 0] == row) & (self.state_cells[:, 1] == col) & ~self.terminal
        )
        if hits.size == 0:
            raise ValueError(f"no live state in cell ({row}, {col})")
        return int(hits[0])

    # -- SocialScene hooks ----------------------------------------------------------
    def _make_world(self, rng: np.random.Generator) -> None:
        self.state = self.start_state
        self._ended = False
        self._succeeded = False

    def _robot_act(self, action: int) -> float:
        outcomes = self._P[self.state][action]
        k = 0
        if len(outcomes) > 1:  # deterministic moves consume no randomness
            cum = np.cumsum([o[0] for o in outcomes])
            k = min(
                int(np.searchsorted(cum, self.np_random.random() * cum[-1], side="right")),
                len(outcomes) - 1,
            )
        _, s_next, reward, done = outcomes[k]
        self.state = s_next
        self._ended = done
        self._succeeded = done and s_next in self.success_states
        return reward

    def episode_model(self) -> TabularEpisode | None:
        """This episode as a :class:`~hri.scenes.classic.episode_model.TabularEpisode`; None
        for a subclass that changes a step or what the robot observes (the aliased short
        corridor shows every state as 0), which the model would not reproduce."""
        cls = type(self)
        if any(getattr(cls, h) is not getattr(TabularScene, h) for h in _EPISODE_HOOKS):
            return None
        return TabularEpisode(self)

    def _task_done(self) -> bool:
        return self._ended

    def _task_success(self) -> bool:
        return bool(self._succeeded)  # a -1 exit ends the episode but is not a success

    def _info(self, agent: str) -> dict[str, Any]:
        info = super()._info(agent)
        info["state"] = int(self.state)
        return info

    def _cell_xy(self, cell) -> np.ndarray:
        return np.array([cell[1] + 0.5, cell[0] + 0.5])

    def _referent_positions(self) -> np.ndarray:
        return np.array([self._cell_xy(cell) for _, cell in self.referents])

    def referent_names(self) -> list[str]:
        return [name for name, _ in self.referents]

    def _tutor_body(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        cols = self.shape[1]
        head = np.array([cols * (i + 1) / (self.options.n_tutors + 1), TUTOR_Y])
        centre = np.array([cols / 2, self.shape[0] / 2])
        heading = (centre - head) / np.linalg.norm(centre - head)
        right = np.array([-heading[1], heading[0]])
        return head + 0.3 * heading + 0.25 * right, head, heading

    def _oracle(self) -> Oracle:
        """The ground truth of the current state: one read-only Oracle per state (and one for
        an ended episode), built on first use, as the grid's are."""
        key = -1 if self._ended else int(self.state)
        cache = self.__dict__.setdefault("_oracles", {})
        oracle = cache.get(key)
        if oracle is None:
            goal = np.array([[-1, 0]], dtype=np.int64)  # no object carried; destination referent 0
            goal.flags.writeable = False
            if self._ended:
                oracle = Oracle(np.ones(self.n_robot_actions, dtype=bool), -1, 1, "done", goal)
            else:
                oracle = Oracle(self._optimal[key].copy(), 0, 0, self.phase_name, goal)
            oracle.optimal.flags.writeable = False
            cache[key] = oracle
        return oracle

    def _robot_position(self) -> np.ndarray:
        return self._cell_xy(self.state_cells[self.state])

    def _robot_world_space(self) -> dict[str, spaces.Space]:
        high = np.array(self.shape, dtype=np.int64) - 1
        return {
            "state": spaces.Discrete(self.n_states),
            "position": spaces.Box(np.zeros(2, np.int64), high, (2,), np.int64),
        }

    def _robot_world_obs(self) -> dict[str, Any]:
        return {"state": int(self.state), "position": self.state_cells[self.state].astype(np.int64)}

    def _render_rgb(self) -> np.ndarray:
        from hri.scenes.classic._render import render_rgb

        return render_rgb(self)

    def _render_ansi(self) -> str:
        from hri.scenes.classic._render import render_ansi

        return render_ansi(self)
