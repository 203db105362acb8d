"""Task-parameterised GMR: a skill seen from every candidate frame, the frames found from the data.

Calinon (2016, "A tutorial on task-parameterized movement learning and
retrieval") observes each demonstration from several candidate frames -- an
object, a bin, the start of the hand, the world -- and keeps, at every
moment of a skill, the frames in which the demonstrations agree. Here the
frames are translations (an origin per frame and demonstration, the
tabletop's top-down grasps need no rotation):

1. For each candidate frame ``j`` a :class:`~agents.imitation.gmr.GMR` is fitted
   to ``[s, x - b_j]``: the phase ``s`` in [0, 1] and the position relative to
   the frame's origin in that demonstration.
2. At reproduction, with new origins ``b_j'``, each frame's GMR predicts
   ``N(mu_j(s) + b_j', S_j(s))`` and the frames are combined by the product of
   Gaussians: ``S = (sum_j S_j^-1)^-1``, ``mu = S sum_j S_j^-1 (mu_j + b_j')``.
   A frame in which the demonstrations disagree has a wide ``S_j`` and
   hardly counts; the frame in which they agree dominates.
3. **Relevance**: the share of frame ``j`` in the product's precision,
   ``det(S_j)^(-1/d)`` normalised over frames, at every ``s``;
   :attr:`TPGMR.goal_frame_` is the frame most relevant at the end of the
   skill (where a reach ends: the object), :attr:`TPGMR.start_frame_` at its start.

One GMR per frame (rather than pbdlib's joint EM with components shared
across frames) keeps scikit-learn's ``GaussianMixture`` doing the fitting;
with time as the input, components of different frames cover the same time
windows, which is what the product needs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError

from agents.imitation.gmr import GMR

__all__ = ["TPGMR", "imitation_cost"]


class TPGMR(BaseEstimator):
    """Task-parameterised Gaussian mixture regression of positions on phase.

    Parameters
    ----------
    n_components
        Gaussians per frame's GMR.
    random_state
        Seed or Generator; every frame's GMR gets one seed drawn from it.
    reg_covar
        Added to every covariance's diagonal (scikit-learn's), in squared units.

    Attributes
    ----------
    frames_ : tuple of str, the candidate frames (those every demonstration gives)
    models_ : dict ``{frame: GMR}``
    relevance_ : ``(n_grid, n_frames)`` precision share of each frame on ``grid_``
    grid_ : ``(n_grid,)`` phases at which relevance is reported
    goal_frame_, start_frame_ : str, the most relevant frame at ``s = 1`` and ``s = 0``
    n_outputs_ : int, position dimensions
    """

    def __init__(
        self,
        n_components: int = 3,
        random_state: int | np.random.Generator | None = None,
        reg_covar: float = 1e-6,
    ) -> None:
        self.n_components = n_components
        self.random_state = random_state
        self.reg_covar = reg_covar

    def fit(
        self, trajectories: Sequence[np.ndarray], frames: Sequence[Mapping[str, np.ndarray]]
    ) -> TPGMR:
        """Fit one GMR per candidate frame.

        Parameters
        ----------
        trajectories
            Per demonstration ``(n_i, 1 + d)``: phase in column 0, world positions after.
        frames
            Per demonstration ``{name: origin (d,)}``; a frame counts if every
            demonstration gives it. ``"world"`` (origin 0) is always added.
        """
        if len(trajectories) != len(frames) or not trajectories:
            raise ValueError(
                f"need one frames mapping per trajectory, got {len(trajectories)} trajectories "
                f"and {len(frames)} frames"
            )
        trajs = [np.asarray(t, dtype=float) for t in trajectories]
        d = trajs[0].shape[1] - 1
        for i, t in enumerate(trajs):
            if t.ndim != 2 or t.shape[1] != d + 1 or len(t) < 2:
                raise ValueError(
                    f"trajectory {i} must be (n_steps >= 2, {d + 1}) [phase, positions], got {t.shape}"
                )
        names = set.intersection(*(set(f) for f in frames)) - {"world"}
        self.frames_ = (*sorted(names), "world")
        self.n_outputs_ = d
        rng = np.random.default_rng(self.random_state)
        self.random_state_ = rng
        self.models_ = {}
        for name in self.frames_:
            local = []
            for t, f in zip(trajs, frames, strict=True):
                origin = self._origin(f, name, d)
                local.append(np.column_stack([t[:, 0], t[:, 1:] - origin]))
            self.models_[name] = GMR(
                n_components=self.n_components,
                reg_covar=self.reg_covar,
                random_state=int(rng.integers(2**31 - 1)),
            ).fit(local)
        self.grid_ = np.linspace(0.0, 1.0, 21)
        self.relevance_ = self._relevance(self.grid_)
        self.goal_frame_ = self.frames_[int(np.argmax(self.relevance_[-1]))]
        self.start_frame_ = self.frames_[int(np.argmax(self.relevance_[0]))]
        return self

    @staticmethod
    def _origin(frames: Mapping[str, np.ndarray], name: str, d: int) -> np.ndarray:
        if name == "world":
            return np.zeros(d)
        origin = np.asarray(frames[name], dtype=float).reshape(-1)
        if origin.shape != (d,):
            raise ValueError(
                f"frame {name!r} has an origin of shape {origin.shape}, expected ({d},)"
            )
        return origin

    def _check_fitted(self) -> None:
        if not hasattr(self, "models_"):
            raise NotFittedError(
                "this TPGMR is not fitted yet; call fit(trajectories, frames) first"
            )

    def _per_frame(self, s) -> tuple[np.ndarray, np.ndarray]:
        """``(F, n, d)`` local means and ``(F, n, d, d)`` covariances of every frame."""
        out = [self.models_[name].predict(s) for name in self.frames_]
        return np.stack([m for m, _ in out]), np.stack([c for _, c in out])

    def _relevance(self, s) -> np.ndarray:
        _, cov = self._per_frame(s)
        _, logdet = np.linalg.slogdet(cov)  # (F, n)
        log_w = -logdet / self.n_outputs_
        w = np.exp(log_w - log_w.max(axis=0, keepdims=True))
        return (w / w.sum(axis=0, keepdims=True)).T  # (n, F)

    def relevance(self, s) -> np.ndarray:
        """``(n, n_frames)`` share of each frame in the product's precision at phases ``s``."""
        self._check_fitted()
        return self._relevance(s)

    def predict(self, s, frames: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """World positions at phases ``s`` ``(n,)`` for new frame origins.

        Returns the product-of-Gaussians mean ``(n, d)`` and covariance ``(n, d, d)``.
        """
        self._check_fitted()
        missing = [f for f in self.frames_ if f != "world" and f not in frames]
        if missing:
            raise ValueError(
                f"frames {missing} are needed to reproduce (the model was fitted with them)"
            )
        mean, cov = self._per_frame(s)
        origins = np.stack([self._origin(frames, f, self.n_outputs_) for f in self.frames_])
        mean = mean + origins[:, None, :]
        prec = np.linalg.inv(cov)  # (F, n, d, d)
        total = prec.sum(axis=0)
        out_cov = np.linalg.inv(total)
        out_mean = np.einsum("nij,nj->ni", out_cov, np.einsum("fnij,fnj->ni", prec, mean))
        return out_mean, 0.5 * (out_cov + np.transpose(out_cov, (0, 2, 1)))


def imitation_cost(path: np.ndarray, mean: np.ndarray, cov: np.ndarray) -> float:
    """Mean squared Mahalanobis distance of ``path`` ``(n, d)`` to ``N(mean (n, d), cov (n, d, d))``.

    The variance-weighted imitation metric: deviations where the
    demonstrations agree cost much, where they differ little. A path that
    follows the mean scores 0; one that stays one standard deviation off
    scores ``d``.
    """
    diff = np.asarray(path, dtype=float) - mean
    return float(np.mean(np.einsum("ni,nij,nj->n", diff, np.linalg.inv(cov), diff)))
