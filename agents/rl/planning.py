"""Dynamic programming on an explicit finite MDP: policy evaluation and value iteration.

A model is ``P`` ``(S, A, S)`` transition probabilities and ``R`` ``(S, A)``
expected immediate rewards; terminal states are absorbing with zero reward
(``terminal`` ``(S,)`` bool masks them). :func:`from_toy_text` converts the
``env.unwrapped.P[s][a] = [(prob, next_state, reward, terminated), ...]`` lists
of gymnasium's toy-text environments.

Source: Sutton & Barto (2018), sections 4.1 (iterative policy evaluation, eq.
4.5) and 4.4 (value iteration, eq. 4.10).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["from_toy_text", "policy_evaluation", "q_from_v", "value_iteration"]


def _check(P: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    P = np.asarray(P, float)
    R = np.asarray(R, float)
    if P.ndim != 3 or P.shape[0] != P.shape[2] or R.shape != P.shape[:2]:
        raise ValueError(f"expected P (S, A, S) and R (S, A), got {P.shape} and {R.shape}")
    if not np.allclose(P.sum(axis=2), 1.0, atol=1e-8):
        raise ValueError("each P[s, a, :] must sum to 1")
    return P, R


def from_toy_text(
    transitions: Mapping[int, Mapping[int, Sequence[tuple[float, int, float, bool]]]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(P, R, terminal)`` from gymnasium toy-text ``P`` lists.

    An outcome flagged ``terminated`` leads to a state marked terminal; such a
    state's own rows are made absorbing (self-loop, reward 0) whatever the
    lists say, as the episode ends there.
    """
    n_s = len(transitions)
    n_a = len(transitions[0])
    P = np.zeros((n_s, n_a, n_s))
    R = np.zeros((n_s, n_a))
    terminal = np.zeros(n_s, dtype=bool)
    for s in range(n_s):
        for a in range(n_a):
            for prob, s2, reward, done in transitions[s][a]:
                P[s, a, s2] += prob
                R[s, a] += prob * reward
                terminal[s2] |= bool(done)
    for s in np.flatnonzero(terminal):
        P[s] = 0.0
        P[s, :, s] = 1.0
        R[s] = 0.0
    return P, R, terminal


def q_from_v(P: np.ndarray, R: np.ndarray, V: np.ndarray, gamma: float) -> np.ndarray:
    """``Q(s, a) = R(s, a) + gamma * sum_s' P(s'|s, a) V(s')``, shape ``(S, A)``."""
    P, R = _check(P, R)
    return R + gamma * P @ np.asarray(V, float)


def policy_evaluation(
    P: np.ndarray,
    R: np.ndarray,
    policy: np.ndarray,
    gamma: float,
    *,
    theta: float = 1e-10,
    max_iter: int = 100_000,
    terminal: np.ndarray | None = None,
) -> np.ndarray:
    """``V^pi`` ``(S,)`` by iterative policy evaluation (in place, S&B 4.1).

    ``policy``: ``(S, A)`` action probabilities, or ``(S,)`` action indices.
    Stops when the largest change of a sweep is below ``theta``; raises if
    ``max_iter`` sweeps are not enough (e.g. ``gamma = 1`` with a policy that
    never terminates).
    """
    P, R = _check(P, R)
    n_s, n_a = R.shape
    pi = np.asarray(policy)
    if pi.ndim == 1:
        pi = np.eye(n_a)[pi.astype(int)]
    V = np.zeros(n_s)
    term = np.zeros(n_s, bool) if terminal is None else np.asarray(terminal, bool)
    for _ in range(max_iter):
        biggest = 0.0
        for s in range(n_s):
            if term[s]:
                continue
            v = float(pi[s] @ (R[s] + gamma * P[s] @ V))
            biggest = max(biggest, abs(v - V[s]))
            V[s] = v
        if biggest < theta:
            return V
    raise RuntimeError(f"policy evaluation did not converge in {max_iter} sweeps (theta={theta})")


def value_iteration(
    P: np.ndarray,
    R: np.ndarray,
    gamma: float,
    *,
    theta: float = 1e-10,
    max_iter: int = 100_000,
    terminal: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Optimal ``V*`` ``(S,)`` and a greedy policy ``(S,)`` (lowest index on ties), S&B 4.4."""
    P, R = _check(P, R)
    n_s = R.shape[0]
    term = np.zeros(n_s, bool) if terminal is None else np.asarray(terminal, bool)
    V = np.zeros(n_s)
    for _ in range(max_iter):
        Q = R + gamma * P @ V
        new = np.where(term, 0.0, Q.max(axis=1))
        done = np.max(np.abs(new - V)) < theta
        V = new
        if done:
            return V, np.argmax(R + gamma * P @ V, axis=1)
    raise RuntimeError(f"value iteration did not converge in {max_iter} sweeps (theta={theta})")
