"""A linear-quadratic tracker: reproduce a skill by minimising its variance-weighted imitation cost.

:func:`lqr_track` drives a point mass (position and velocity per axis,
acceleration as the command, ``dt`` per step) along a sequence of Gaussians
``N(mean_t, cov_t)`` -- a GMR or TP-GMR prediction -- by minimising

    sum_t (x_t - mean_t)^T cov_t^-1 (x_t - mean_t) + r |u_t|^2

over the whole horizon (finite-horizon LQR, backward Riccati recursion with an
affine tracking term; Calinon 2016, section 4). Where the demonstrations agree
(small covariance) the path is held tight; where they differ it is free to
be smooth. The first term is :func:`~agents.imitation.tpgmm.imitation_cost`
(times the number of steps): the controller minimises the metric it is scored by,
plus effort.
"""

from __future__ import annotations

import numpy as np

__all__ = ["lqr_track"]


def lqr_track(
    mean: np.ndarray,
    cov: np.ndarray,
    start: np.ndarray,
    dt: float,
    effort: float = 1e-6,
    start_velocity: np.ndarray | None = None,
) -> np.ndarray:
    """``(n, d)`` positions of the optimal rollout from ``start`` ``(d,)``.

    ``mean`` ``(n, d)``, ``cov`` ``(n, d, d)`` the target Gaussians per step;
    ``effort`` the weight ``r`` of the squared acceleration (in units of the
    precision times s^4 / m^2... i.e. relative to ``cov``'s units).
    """
    mean = np.asarray(mean, dtype=float)
    n, d = mean.shape
    if cov.shape != (n, d, d):
        raise ValueError(f"cov must be ({n}, {d}, {d}), got {cov.shape}")
    eye, zero = np.eye(d), np.zeros((d, d))
    A = np.block([[eye, dt * eye], [zero, eye]])
    B = np.vstack([0.5 * dt**2 * eye, dt * eye])
    R = effort * eye
    Q = np.zeros((n, 2 * d, 2 * d))
    Q[:, :d, :d] = np.linalg.inv(cov)
    target = np.zeros((n, 2 * d))
    target[:, :d] = mean
    P = Q[-1].copy()
    p = Q[-1] @ target[-1]
    gains = np.zeros((n, d, 2 * d))
    offsets = np.zeros((n, d))
    for t in range(n - 2, -1, -1):
        S = R + B.T @ P @ B
        K = np.linalg.solve(S, B.T @ P @ A)
        k = np.linalg.solve(S, B.T @ p)
        gains[t], offsets[t] = K, k
        closed = A - B @ K
        P = Q[t] + A.T @ P @ closed
        P = 0.5 * (P + P.T)
        p = Q[t] @ target[t] + closed.T @ p
    x = np.concatenate(
        [np.asarray(start, float), np.zeros(d) if start_velocity is None else start_velocity]
    )
    out = np.empty((n, d))
    for t in range(n):
        out[t] = x[:d]
        u = -gains[t] @ x + offsets[t]
        x = A @ x + B @ u
    return out
