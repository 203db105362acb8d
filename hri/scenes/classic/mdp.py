"""Exact dynamic programming on a tabular MDP: the reference the classic scenes are checked by.

A model comes in the form of Gymnasium's toy-text ``P``:
``P[s][a] = [(probability, next_state, reward, done), ...]``, or as dense arrays
``T`` ``(S, A, S)`` (transition probabilities) and ``R`` ``(S, A)`` (expected
immediate reward). Terminal states are absorbing with reward 0, so values and
Q-values are the usual finite sums even for ``gamma = 1`` (stochastic shortest
path problems whose improper policies have unbounded cost, such as cliff
walking, converge under value iteration from ``V = 0``).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "Outcome",
    "TransitionModel",
    "greedy_mask",
    "model_arrays",
    "policy_evaluation",
    "q_from_values",
    "value_iteration",
]

#: one possible result of an action: (probability, next state, reward, episode ends)
Outcome = tuple[float, int, float, bool]
#: ``P[s][a]`` -> the list of outcomes of action ``a`` in state ``s``
TransitionModel = dict[int, dict[int, list[Outcome]]]


def model_arrays(P: TransitionModel) -> tuple[np.ndarray, np.ndarray]:
    """Dense ``T`` ``(S, A, S)`` and expected reward ``R`` ``(S, A)`` of a toy-text model."""
    n_states = len(P)
    n_actions = len(P[0])
    T = np.zeros((n_states, n_actions, n_states))
    R = np.zeros((n_states, n_actions))
    for s, row in P.items():
        for a, outcomes in row.items():
            for prob, s_next, reward, _done in outcomes:
                T[s, a, s_next] += prob
                R[s, a] += prob * reward
    return T, R


def q_from_values(T: np.ndarray, R: np.ndarray, V: np.ndarray, gamma: float) -> np.ndarray:
    """``Q(s, a) = R(s, a) + gamma * sum_s' T(s, a, s') V(s')``, shape ``(S, A)``."""
    return R + gamma * (T @ V)


def value_iteration(
    T: np.ndarray, R: np.ndarray, gamma: float, *, tol: float = 1e-10, max_iter: int = 100_000
) -> tuple[np.ndarray, np.ndarray, int]:
    """Optimal values by value iteration from ``V = 0``.

    ``T``: ``(S, A, S)``; ``R``: ``(S, A)``; ``gamma`` in ``(0, 1]``. Stops when
    the largest change of ``V`` in one sweep is below ``tol``. Returns
    ``(V (S,), Q (S, A), sweeps)``. Raises ``RuntimeError`` if it has not
    converged after ``max_iter`` sweeps (e.g. ``gamma = 1`` with a policy that
    can collect reward forever).
    """
    V = np.zeros(T.shape[0])
    for sweep in range(1, max_iter + 1):
        Q = q_from_values(T, R, V, gamma)
        V_new = Q.max(axis=1)
        delta = float(np.max(np.abs(V_new - V)))
        V = V_new
        if delta < tol:
            return V, q_from_values(T, R, V, gamma), sweep
    raise RuntimeError(
        f"value iteration did not converge in {max_iter} sweeps (last change {delta:.3g})"
    )


def policy_evaluation(
    T: np.ndarray, R: np.ndarray, gamma: float, policy: np.ndarray, terminal: np.ndarray
) -> np.ndarray:
    """Exact values of a stochastic policy by solving the Bellman equations.

    ``policy``: ``(S, A)`` action probabilities (rows sum to 1); ``terminal``:
    ``(S,)`` bool, the absorbing states whose value is 0. Solves
    ``(I - gamma T_pi) V = R_pi`` on the other states. Returns ``V`` ``(S,)``.
    Raises ``ValueError`` if the system is singular (with ``gamma = 1``: the
    policy does not terminate with probability 1 from some state).
    """
    policy = np.asarray(policy, float)
    if not np.allclose(policy.sum(axis=1), 1.0):
        raise ValueError("policy rows must be action probabilities summing to 1")
    T_pi = np.einsum("sa,sat->st", policy, T)
    R_pi = np.einsum("sa,sa->s", policy, R)
    live = ~np.asarray(terminal, bool)
    A = np.eye(int(live.sum())) - gamma * T_pi[np.ix_(live, live)]
    V = np.zeros(T.shape[0])
    try:
        V[live] = np.linalg.solve(A, R_pi[live])
    except np.linalg.LinAlgError:
        raise ValueError(
            "the policy does not terminate from every state (singular Bellman system)"
        ) from None
    return V


def greedy_mask(Q: np.ndarray, atol: float = 1e-6) -> np.ndarray:
    """``(S, A)`` bool: the actions within ``atol`` of the best Q-value of their state."""
    return Q >= Q.max(axis=1, keepdims=True) - atol
