"""Gaussian mixture regression (GMM/GMR): reproduce a skill from its demonstrations.

A :class:`GMR` fits a Gaussian mixture (scikit-learn's ``GaussianMixture``) to
the *joint* distribution of input and output variables of every demonstration
step -- typically the input is time or phase in ``[0, 1]`` and the outputs a
position (in a frame relative to an object, say) -- and predicts the outputs
given the inputs by Gaussian conditioning (Calinon, Guenter & Billard, 2007;
Ghahramani & Jordan, 1994). For each component ``k``, with the joint mean and
covariance split into input ``i`` and output ``o`` blocks::

    h_k(t)  ~ pi_k N(t; mu_i, S_ii)                          (responsibility)
    m_k(t)  = mu_o + S_oi S_ii^-1 (t - mu_i)                 (conditional mean)
    C_k     = S_oo - S_oi S_ii^-1 S_io                       (conditional covariance)
    mean(t) = sum_k h_k m_k
    cov(t)  = sum_k h_k (C_k + m_k m_k^T) - mean mean^T      (law of total covariance)

so the predicted covariance is small where the demonstrations agree and large
where they differ. :func:`time_normalise` resamples demonstrations of
different lengths onto a common phase axis.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.mixture import GaussianMixture

__all__ = ["GMR", "time_normalise"]


def time_normalise(demos: Sequence[np.ndarray], n_points: int | None = 100) -> list[np.ndarray]:
    """Prepend a phase column in ``[0, 1]`` to each demonstration, optionally resampled.

    Parameters
    ----------
    demos
        Arrays ``(n_steps_i, d)`` (or ``(n_steps_i,)`` for ``d = 1``), of any lengths.
    n_points
        Resample each demonstration to this many equally spaced phases by
        linear interpolation; ``None`` keeps the original steps (phase
        ``t / (n_steps_i - 1)``).

    Returns
    -------
    list of ``(n_points, 1 + d)`` arrays (``(n_steps_i, 1 + d)`` if ``n_points`` is None),
    phase in column 0.
    """
    out = []
    for i, demo in enumerate(demos):
        demo = np.asarray(demo, dtype=float)
        if demo.ndim == 1:
            demo = demo[:, None]
        if demo.ndim != 2 or len(demo) < 2:
            raise ValueError(f"demonstration {i} must be (n_steps >= 2, d), got shape {demo.shape}")
        phase = np.linspace(0.0, 1.0, len(demo))
        if n_points is None:
            out.append(np.column_stack([phase, demo]))
            continue
        if n_points < 2:
            raise ValueError(f"n_points must be >= 2 or None, got {n_points}")
        grid = np.linspace(0.0, 1.0, n_points)
        cols = [np.interp(grid, phase, demo[:, j]) for j in range(demo.shape[1])]
        out.append(np.column_stack([grid, *cols]))
    return out


def _full_covariances(gmm: GaussianMixture) -> np.ndarray:
    """``(k, D, D)`` covariances of a fitted mixture, whatever its ``covariance_type``."""
    k, dim = gmm.means_.shape
    cov = gmm.covariances_
    if gmm.covariance_type == "full":
        return np.asarray(cov)
    if gmm.covariance_type == "tied":
        return np.broadcast_to(cov, (k, dim, dim)).copy()
    if gmm.covariance_type == "diag":
        return np.stack([np.diag(c) for c in cov])
    return np.stack([np.eye(dim) * c for c in cov])  # spherical


class GMR(BaseEstimator):
    """Gaussian mixture regression of outputs on inputs.

    Parameters
    ----------
    n_components
        Gaussians in the joint mixture.
    covariance_type
        scikit-learn's: ``"full"`` (needed to capture input-output
        correlation within a component), ``"tied"``, ``"diag"``, ``"spherical"``.
    random_state
        Seed or ``numpy.random.Generator``; drawn once per fit for the mixture's initialisation.
    reg_covar
        Added to the diagonal of every covariance (scikit-learn's).
    input_dims
        Columns of a trajectory that are inputs (default ``(0,)``: time or phase);
        the other columns are outputs, in order.
    max_iter, n_init, init_params
        Passed to ``GaussianMixture``.

    Attributes
    ----------
    gmm_ : the fitted ``sklearn.mixture.GaussianMixture`` on the joint
    input_dims_, output_dims_ : ``(n_in,)``, ``(d,)`` int arrays
    n_features_in_ : int, columns of a trajectory
    random_state_ : numpy Generator
    """

    def __init__(
        self,
        n_components: int = 5,
        covariance_type: Literal["full", "tied", "diag", "spherical"] = "full",
        random_state: int | np.random.Generator | None = None,
        reg_covar: float = 1e-6,
        input_dims: Sequence[int] = (0,),
        *,
        max_iter: int = 200,
        n_init: int = 1,
        init_params: str = "kmeans",
    ) -> None:
        self.n_components = n_components
        self.covariance_type = covariance_type
        self.random_state = random_state
        self.reg_covar = reg_covar
        self.input_dims = input_dims
        self.max_iter = max_iter
        self.n_init = n_init
        self.init_params = init_params

    def fit(self, trajectories, y=None) -> GMR:
        """Fit the joint mixture.

        Parameters
        ----------
        trajectories
            A list of ``(n_steps_i, n_in + d)`` arrays, or one stacked
            ``(n_samples, n_in + d)`` array; the inputs are the columns in
            ``input_dims``.
        y
            Ignored (scikit-learn convention).
        """
        if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
            data = np.asarray(trajectories, dtype=float)
        else:
            parts = [np.asarray(t, dtype=float) for t in trajectories]
            if (
                not parts
                or any(p.ndim != 2 for p in parts)
                or len({p.shape[1] for p in parts}) != 1
            ):
                raise ValueError(
                    f"trajectories must be 2-D arrays (n_steps, n_in + d) of one width; got shapes {[p.shape for p in parts]}"
                )
            data = np.concatenate(parts)
        n_cols = data.shape[1]
        inputs = np.asarray(list(self.input_dims), dtype=int)
        if (
            inputs.size == 0
            or inputs.min() < 0
            or inputs.max() >= n_cols
            or len(set(inputs.tolist())) != inputs.size
        ):
            raise ValueError(
                f"input_dims {list(self.input_dims)} must be distinct columns of 0..{n_cols - 1}"
            )
        outputs = np.setdiff1d(np.arange(n_cols), inputs)
        if outputs.size == 0:
            raise ValueError("every column is an input; GMR needs at least one output column")
        if not np.isfinite(data).all():
            raise ValueError("trajectories contain NaN or inf")
        if len(data) < self.n_components:
            raise ValueError(f"{len(data)} samples cannot fit {self.n_components} components")
        self.random_state_ = np.random.default_rng(self.random_state)
        self.gmm_ = GaussianMixture(
            n_components=self.n_components,
            covariance_type=self.covariance_type,
            reg_covar=self.reg_covar,
            max_iter=self.max_iter,
            n_init=self.n_init,
            init_params=self.init_params,
            random_state=int(self.random_state_.integers(2**31 - 1)),
        ).fit(data)
        self.n_features_in_ = n_cols
        self.input_dims_ = inputs
        self.output_dims_ = outputs
        cov = _full_covariances(self.gmm_)
        i, o = inputs, outputs
        s_ii = cov[:, i][:, :, i]
        s_oi = cov[:, o][:, :, i]
        s_oo = cov[:, o][:, :, o]
        self._s_ii_inv = np.linalg.inv(s_ii)
        self._gain = s_oi @ self._s_ii_inv  # (k, d, n_in)
        self._cond_cov = s_oo - self._gain @ np.transpose(s_oi, (0, 2, 1))
        _, logdet = np.linalg.slogdet(s_ii)
        self._log_norm = np.log(self.gmm_.weights_) - 0.5 * (logdet + len(i) * np.log(2 * np.pi))
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "gmm_"):
            raise RuntimeError("this GMR is not fitted yet; call fit(trajectories) first")

    def responsibilities(self, t) -> np.ndarray:
        """``(n, n_components)`` weight ``h_k(t)`` of each component at each input."""
        self._check_fitted()
        t = self._inputs(t)
        mu_i = self.gmm_.means_[:, self.input_dims_]  # (k, n_in)
        diff = t[:, None, :] - mu_i[None, :, :]  # (n, k, n_in)
        maha = np.einsum("nki,kij,nkj->nk", diff, self._s_ii_inv, diff)
        log_h = self._log_norm[None, :] - 0.5 * maha
        log_h -= log_h.max(axis=1, keepdims=True)
        h = np.exp(log_h)
        return h / h.sum(axis=1, keepdims=True)

    def _inputs(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        n_in = len(self.input_dims_)
        if t.ndim == 0:
            t = t.reshape(1, 1)
        elif t.ndim == 1:
            t = t[:, None] if n_in == 1 else t[None, :]
        if t.ndim != 2 or t.shape[1] != n_in:
            raise ValueError(
                f"inputs must be (n, {n_in}) (or (n,) for one input), got shape {np.shape(t)}"
            )
        return t

    def predict(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Conditional mean and covariance of the outputs at inputs ``t``.

        Parameters
        ----------
        t
            ``(n,)`` or ``(n, n_in)`` inputs (e.g. phases in ``[0, 1]``).

        Returns
        -------
        mean : ``(n, d)``
        cov : ``(n, d, d)``
        """
        self._check_fitted()
        t = self._inputs(t)
        h = self.responsibilities(t)  # (n, k)
        mu_i = self.gmm_.means_[:, self.input_dims_]
        mu_o = self.gmm_.means_[:, self.output_dims_]
        m = mu_o[None, :, :] + np.einsum(
            "kdi,nki->nkd", self._gain, t[:, None, :] - mu_i[None, :, :]
        )  # (n, k, d)
        mean = np.einsum("nk,nkd->nd", h, m)
        second = np.einsum("nk,kde->nde", h, self._cond_cov) + np.einsum("nk,nkd,nke->nde", h, m, m)
        cov = second - np.einsum("nd,ne->nde", mean, mean)
        cov = 0.5 * (cov + np.transpose(cov, (0, 2, 1)))
        return mean, cov

    def score(self, trajectories) -> float:
        """Mean joint log-likelihood per sample under the fitted mixture."""
        self._check_fitted()
        if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
            data = trajectories
        else:
            data = np.concatenate([np.asarray(t, dtype=float) for t in trajectories])
        return float(self.gmm_.score(data))
