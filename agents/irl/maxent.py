"""Maximum-entropy inverse reinforcement learning on an exact model (Ziebart et al. 2008).

Source: B. D. Ziebart, A. Maas, J. A. Bagnell, A. K. Dey (2008), "Maximum entropy
inverse reinforcement learning", AAAI. Trajectories are distributed as
``P(tau) ~ exp(sum_t r(s_t, a_t))`` with a reward linear in features,
``r(s, a) = theta . f(s, a)``; the weights maximise the demonstrations'
likelihood, whose gradient is the difference of feature counts::

    grad = mu_D - mu_theta,   mu_D = mean over demonstrations of sum_t f(s_t, a_t)

``mu_theta`` comes from the paper's two passes over a horizon ``H`` (the longest
demonstration): a backward pass of soft value iteration,
``Q_t(s, a) = r(s, a) + gamma sum_s' T(s, a, s') V_{t+1}(s')``,
``V_t = log sum_a exp Q_t`` (absorbing states are worth 0), gives the
time-dependent policy ``pi_t(a|s) = exp(Q_t - V_t)``; a forward pass from the
demonstrations' start states gives the expected visits. Gradient ascent stops when
the relative feature mismatch ``|mu_D - mu_theta|_1 / |mu_D|_1`` is below ``tol``.

Rewards are learned as costs (``nonpositive = True``, the paper's route-planning
setting): weights are kept at or below 0 and the features are non-negative, so
planning on the learned reward with the scene's own discount (even 1) converges and
no loop pays. Features: ``"state"`` (one-hot live state, plus a constant step
feature) or ``"state_action"`` (one-hot live state-action pair, plus the step).

Absorbing states are found from the transitions alone (every action stays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MaxEntResult", "absorbing_states", "feature_tensor", "maxent_irl", "soft_passes"]


def absorbing_states(T: np.ndarray) -> np.ndarray:
    """``(S,)`` bool: states that every action leaves unchanged with probability 1."""
    idx = np.arange(T.shape[0])
    return np.all(np.isclose(T[idx, :, idx], 1.0), axis=1)


def feature_tensor(T: np.ndarray, kind: str) -> np.ndarray:
    """``(S, A, K)`` non-negative features of every (state, action); absorbing states: 0.

    ``kind``: ``"state"`` (one-hot live state) or ``"state_action"`` (one-hot live pair);
    the last feature is 1 for every live pair (the cost of a step).
    """
    n_s, n_a, _ = T.shape
    live = np.flatnonzero(~absorbing_states(T))
    if kind == "state":
        F = np.zeros((n_s, n_a, len(live) + 1))
        for k, s in enumerate(live):
            F[s, :, k] = 1.0
    elif kind == "state_action":
        F = np.zeros((n_s, n_a, len(live) * n_a + 1))
        for k, s in enumerate(live):
            F[s, np.arange(n_a), k * n_a + np.arange(n_a)] = 1.0
    else:
        raise ValueError(f"unknown features {kind!r}: expected 'state' or 'state_action'")
    F[live, :, -1] = 1.0
    return F


def soft_passes(
    T: np.ndarray,
    reward: np.ndarray,
    gamma: float,
    p0: np.ndarray,
    horizon: int,
    features: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The MaxEnt policy's expected feature counts ``(K,)`` and its time-0 policy ``(S, A)``.

    ``reward``: ``(S, A)``; ``p0``: ``(S,)`` start distribution; absorbing states end
    the count (the mass that reaches them is no longer counted).
    """
    from scipy.special import logsumexp  # here: listing learners never needs scipy

    absorbing = absorbing_states(T)
    V = np.zeros(T.shape[0])
    policies = []
    for _ in range(horizon):
        Q = reward + gamma * (T @ V)
        V = logsumexp(Q, axis=1)
        V[absorbing] = 0.0
        policies.append(np.exp(Q - V[:, None]))
    policies.reverse()
    D = np.where(absorbing, 0.0, p0)
    mu = np.zeros(features.shape[2])
    for pi in policies:
        sa = D[:, None] * pi  # (S, A) expected state-action visits at this step
        mu += np.einsum("sa,sak->k", sa, features)
        D = np.einsum("sa,sat->t", sa, T)
        D[absorbing] = 0.0
    return mu, policies[0]


@dataclass
class MaxEntResult:
    """``theta`` ``(K,)`` weights, ``reward`` ``(S, A)``, the relative feature mismatch
    ``feature_error`` at the end, the ``iterations`` run."""

    theta: np.ndarray
    reward: np.ndarray
    feature_error: float
    iterations: int


def maxent_irl(
    T: np.ndarray,
    features: np.ndarray,
    demos: list[list[tuple[int, int]]],
    *,
    gamma: float = 1.0,
    lr: float = 0.1,
    max_iter: int = 500,
    tol: float = 0.01,
    nonpositive: bool = True,
    theta0: np.ndarray | None = None,
) -> MaxEntResult:
    """Fit MaxEnt IRL weights to ``demos`` (each a list of ``(state, action)`` steps).

    ``T``: ``(S, A, S)``; ``features``: ``(S, A, K)``. Gradient ascent with step ``lr``
    on the (concave) log-likelihood, weights projected onto ``theta <= 0`` when
    ``nonpositive``; stops when the relative feature mismatch is below ``tol``.
    ``theta0``: the starting weights (default 0), e.g. the last fit's.
    """
    demos = [d for d in demos if d]
    if not demos:
        raise ValueError("maxent_irl needs at least one non-empty demonstration")
    n_s = T.shape[0]
    mu_d = np.zeros(features.shape[2])
    p0 = np.zeros(n_s)
    for d in demos:
        p0[d[0][0]] += 1.0 / len(demos)
        for s, a in d:
            mu_d += features[s, a] / len(demos)
    horizon = max(len(d) for d in demos)
    theta = np.zeros(features.shape[2]) if theta0 is None else np.array(theta0, float)
    err = np.inf
    it = 0
    while it < max_iter:
        it += 1
        reward = features @ theta
        mu, _ = soft_passes(T, reward, gamma, p0, horizon, features)
        grad = mu_d - mu
        err = float(np.abs(grad).sum() / np.abs(mu_d).sum())
        if err < tol:
            break
        theta = theta + lr * grad
        if nonpositive:
            theta = np.minimum(theta, 0.0)
    return MaxEntResult(theta, features @ theta, err, it)
