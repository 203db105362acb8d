"""HMM segmentation of demonstrations into skills (hmmlearn's GaussianHMM underneath).

:class:`HMMSegmenter` fits one hidden Markov model to a set of demonstrations
of the same task. With the default left-right topology, state ``k`` can only
stay or move on to ``k + 1``, so every demonstration walks through the states
in the same order and state ``k`` names the same skill in every demonstration:
segments are aligned across demonstrations by construction.

Cleaning and time base. Off a lattice, every demonstration is first cleaned
(:mod:`~agents.imitation.clean`: NaN dropouts, held values and single-sample
glitches filled by interpolation), and the noise of every column is measured
without the samples it filled (a straight line has no sensor noise). With
``time_base=True`` and ``features="auto"`` it is also resampled to one time base
(:mod:`~agents.imitation.timebase`: the median demonstration 200 samples, whatever
the rate), which makes the result the same at any sampling rate; labels are mapped
back to every sample. It is off by default: on held-out set B it cost 0.09
boundary F1 told the count (a 500 Hz hammering task loses its strikes at 200
samples), see docs/demonstrations.md.

Features. A demonstration is recorded as ``(n_steps, n_features)``: positions
(the columns in ``position_dims``, default all but the last) and state such as
holding or a gripper opening (the other columns). With ``features="auto"``
(the default) the representation is chosen from the data:

* **continuous recordings** (positions not on a regular lattice): the features,
  velocity smoothing and floors of :class:`~agents.imitation.adaptive.AdaptiveFeatures`,
  estimated from the demonstrations (activity from the rest mode of log
  speed, log speed, heading, state levels, state-change activity), and the
  number of phases from movement events (:mod:`agents.imitation.events`);
* **a lattice** (positions on a regular lattice: grid cells): the representation
  this docstring describes next, tuned and measured on the grid.

Lattice / explicit features. By default the segmenter models *velocities* of
the positions (forward differences, ``v[t] = p[t + 1] - p[t]``, last row 0)
and the *levels* of the state columns, each standardised over the training
set; ``features=("position", "velocity", "state")`` adds position levels (raw
positions change all the time, and a piecewise-constant Gaussian model of
them keeps gaining likelihood from more states).

Noise floors. Each feature's variance within a state is kept above a floor
(standardised units): ``min_covar`` (default 0.1) for state and position
levels, ``velocity_min_covar`` (default 1.0, the velocities' whole spread)
for velocities. Discrete features (a holding flag, grid moves) otherwise let a
state's Gaussian collapse onto a single value and buy likelihood without
bound; the large velocity floor says that one step's velocity is a noisy
sample of a skill's heading (grid moves, hesitations, tremor), so the model
does not pay a new state for every turn of a path. hmmlearn 0.3 applies its
own ``min_covar`` only when it initialises, never in the M-step, so the floor
is enforced in our M-step (:mod:`agents.imitation._hmm`).

Initialisation. For ``n`` states each demonstration is cut at its ``n - 1``
strongest change points, a jump counted in units of its feature's floor
(equal time slices where a demonstration has too few), and the slices give
the initial means and variances. Equal time slices alone often start EM in a
local optimum that merges two short phases and splits a long one.

Model selection. With ``n_states=None`` on a lattice (or ``order="criterion"``)
the number of states is chosen among ``min_states .. max_states`` by ``criterion``:

* ``"bic"``: ``-2 log p(X) + k log N``;
* ``"icl"`` (default): the integrated completed likelihood,
  ``-2 log p(X, Z*) + k log N`` with ``Z*`` the Viterbi path (Biernacki,
  Celeux & Govaert, 2000, in its classification form). It is BIC plus a
  penalty for states whose assignment is uncertain, so it prefers states
  that are well separated in time -- what a segment is -- over splitting a
  movement into overlapping sub-regimes.

``k`` counts free parameters (left-right: ``n - 1`` transition parameters, the
start state is fixed; ergodic: ``n(n - 1) + n - 1``; plus the Gaussians'
means and variances) and ``N`` is the number of time steps. Two guards: a
model with a state whose expected duration ``1 / (1 - a_kk)`` is below
``min_duration`` steps (default 2) is not eligible -- a one-step state is an
event such as the step of a grasp, not a skill -- and the search stops once
the criterion has not improved for ``patience`` consecutive ``n``.

On the grid scene's own imperfect demonstrations (10% random moves, 10%
hesitations) this finds the true number of phases and boundary F1 = 1.0
within 2 steps on fetch, put, sort (3 objects) and sequence (3 and 4
subgoals); see ``tests/agents/test_segmentation_grid.py`` and
``docs/demonstrations.md``. In the grid a phase boundary is always a change
of the holding flag, so the hard part is choosing the number of states.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Literal

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError

from agents.imitation._hmm import expected_durations
from agents.imitation.adaptive import (
    CHI2_1_MEDIAN,
    HF_GAIN,
    AdaptiveFeatures,
    discrete_columns,
    on_lattice,
)
from agents.imitation.clean import clean, fill_missing
from agents.imitation.columns import infer_position_dims
from agents.imitation.decimate import decimate, stride_for, upsample
from agents.imitation.events import event_phases
from agents.imitation.features import (
    FeatureKind,
    derive_features,
    feature_kinds,
)
from agents.imitation.hmm_fit import LeftRightEM, log_likelihood
from agents.imitation.timebase import TimeBase

logger = logging.getLogger(__name__)

#: a training demonstration shorter than this share of the median length is left out
SHORT_FRACTION = 0.1

__all__ = ["HMMSegmenter", "derive_features", "feature_kinds"]


def _numeric(demo, i: int) -> np.ndarray:
    """Demonstration ``i`` as a float array; text or complex values are a ValueError naming it."""
    arr = np.asarray(demo)
    if arr.dtype.kind == "c":
        raise ValueError(f"demonstration {i} holds complex numbers; expected real values")
    try:
        return arr.astype(float)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"demonstration {i} is not numeric ({exc}); expected an array of numbers"
        ) from None


def _as_sequences(X, lengths) -> list[np.ndarray]:
    """A list of demonstrations from either a list or a stacked array plus lengths.

    Every demonstration must be a 2-D ``(n_steps, n_features)`` array of one
    width; a ``ValueError`` names the first that is not. Missing values (NaN)
    are allowed: :mod:`~agents.imitation.clean` fills them.
    """
    if lengths is None:
        if isinstance(X, np.ndarray) and X.ndim == 2:
            seqs = [X]
        else:
            seqs = [_numeric(d, i) for i, d in enumerate(X)]
    else:
        X = np.asarray(X, dtype=float)
        lengths = np.asarray(lengths, dtype=int)
        if X.ndim != 2 or lengths.sum() != len(X) or (lengths <= 0).any():
            raise ValueError(
                f"lengths must be positive and sum to len(X)={len(X)}, got sum {lengths.sum()}"
            )
        seqs = np.split(X, np.cumsum(lengths)[:-1])
    if not seqs:
        raise ValueError("need at least one demonstration")
    seqs = [np.asarray(s, dtype=float) for s in seqs]
    for i, s in enumerate(seqs):
        if s.ndim != 2 or len(s) == 0:
            hint = ""
            if s.ndim < 2 and all(np.ndim(t) == s.ndim for t in seqs):
                # fit(one_1d_array) or fit(rows): the items were taken as demonstrations
                hint = (
                    "; every item of X is one demonstration -- to fit a single one, pass "
                    "[demo] with demo 2-D (a one-column recording: demo.reshape(-1, 1))"
                )
            raise ValueError(
                f"demonstration {i} must be a non-empty 2-D array (n_steps, n_features), "
                f"got shape {s.shape}{hint}"
            )
    width = seqs[0].shape[1]
    for i, s in enumerate(seqs):
        if s.shape[1] != width:
            raise ValueError(
                f"demonstration {i} has {s.shape[1]} features but demonstration 0 has {width}; "
                "every demonstration needs the same columns"
            )
    return seqs


def _observed_residual2(x: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """``(n - 2, d)`` squared high-frequency residual of ``x`` ``(n, d)`` (the one of
    :func:`~agents.imitation.adaptive.hf_noise_var`), NaN where its three samples are not all
    observed (``filled`` ``(n, d)`` bool: replaced by the cleaning, so noiseless or a step);
    a column with no observed residual keeps them all."""
    r2 = (x[1:-1] - 0.5 * (x[:-2] + x[2:])) ** 2
    touched = filled[1:-1] | filled[:-2] | filled[2:]
    touched &= ~touched.all(axis=0)
    return np.where(touched, np.nan, r2)


class HMMSegmenter(LeftRightEM, BaseEstimator):
    """Segment demonstrations into aligned skills with a left-right Gaussian HMM.

    Parameters
    ----------
    n_states
        Number of hidden states (skills). ``None``: chosen by ``criterion``
        among ``min_states .. max_states``.
    topology
        ``"left-right"`` (state k -> k or k + 1, start in state 0) or
        ``"ergodic"`` (any transition; states are then not ordered).
    n_iter, tol
        EM iterations and convergence threshold (hmmlearn's).
    max_states, min_states
        Range searched when ``n_states`` is None (capped by the shortest
        demonstration's length for left-right).
    criterion
        ``"icl"`` or ``"bic"``, see the module docstring.
    position_dims
        Columns of a demonstration that are positions (default: all but the last, and
        the last too when its activity follows the others':
        :func:`~agents.imitation.columns.infer_position_dims`).
    features
        ``"auto"`` (default): features, smoothing and floors estimated from the
        demonstrations (:mod:`agents.imitation.adaptive`; on a lattice -- grid
        cells -- the grid's representation, velocities and state levels); or
        the parts to model, see :func:`derive_features`.
    covariance_type
        ``"diag"`` or ``"full"`` Gaussians.
    min_covar
        Variance floor of state and position features, standardised units;
        or one value per derived feature (overrides ``velocity_min_covar``).
    velocity_min_covar
        Variance floor of velocity features, standardised units.
    n_init
        EM runs per number of states; run 0 starts from change points, the
        others from random cuts; the best log-likelihood is kept.
    min_duration
        Smallest expected state duration (steps) of an eligible model.
    velocity_window
        Centred moving average of velocities over this many steps (1: none).
    patience
        Stop the search after this many ``n`` without improvement (None: search all).
    init
        First EM run's start: ``"change_points"`` (default) or ``"slices"``
        (``n`` equal time slices of every demonstration).
    order
        With ``features="auto"`` off a lattice (continuous data) and
        ``n_states=None``: ``"events"`` (default) takes the number of phases
        from movement events (:mod:`agents.imitation.events`); ``"criterion"``
        searches ``min_states .. max_states`` by ``criterion`` as on the grid.
        Either way, demonstrations whose event count equals the number of
        states seed the first EM run with their event boundaries.
    time_base
        Resample continuous recordings to one time base (module docstring; off
        by default).
    random_state
        Seed or ``numpy.random.Generator`` for the random restarts and
        hmmlearn's own draws.

    Attributes
    ----------
    model_ : hmmlearn GaussianHMM, the fitted model
    n_states_ : int
    scores_ : dict ``{n_states: criterion value}`` (lower is better), for every ``n`` tried
    durations_ : dict ``{n_states: (n,) expected state durations}``
    events_ : :class:`~agents.imitation.events.EventSegmentation` of the training
        demonstrations (continuous data), or None
    features_ : the fitted :class:`~agents.imitation.adaptive.AdaptiveFeatures`, or None
    floor_ : ``(n_derived,)`` variance floor used
    feature_mean_, feature_scale_ : ``(n_derived,)`` standardisation
    lattice_ : bool, the positions are on a lattice (grid cells)
    time_base_ : the :class:`~agents.imitation.timebase.TimeBase` of continuous data
        (``time_base=True``, ``features="auto"`` off a lattice), or None (then ``stride_``
        block averaging)
    position_dims_ : list of the columns taken as positions
    discrete_cols_ : ``(n_features,)`` bool, columns with at most 10 distinct values
    n_features_in_ : int
    random_state_ : numpy Generator
    """

    def __init__(
        self,
        n_states: int | None = None,
        topology: Literal["left-right", "ergodic"] = "left-right",
        n_iter: int = 100,
        max_states: int = 12,
        random_state: int | np.random.Generator | None = None,
        *,
        min_states: int = 2,
        criterion: Literal["icl", "bic"] = "icl",
        position_dims: Sequence[int] | None = None,
        features: Literal["auto"] | Sequence[FeatureKind] = "auto",
        covariance_type: Literal["diag", "full"] = "diag",
        min_covar: float | Sequence[float] = 0.1,
        velocity_min_covar: float = 1.0,
        tol: float = 1e-3,
        n_init: int = 1,
        min_duration: float = 2.0,
        velocity_window: int = 1,
        patience: int | None = 3,
        init: Literal["change_points", "slices"] = "change_points",
        order: Literal["events", "criterion"] = "events",
        time_base: bool = False,
    ) -> None:
        self.n_states = n_states
        self.topology = topology
        self.n_iter = n_iter
        self.max_states = max_states
        self.random_state = random_state
        self.min_states = min_states
        self.criterion = criterion
        self.position_dims = position_dims
        self.features = features
        self.covariance_type = covariance_type
        self.min_covar = min_covar
        self.velocity_min_covar = velocity_min_covar
        self.tol = tol
        self.n_init = n_init
        self.min_duration = min_duration
        self.velocity_window = velocity_window
        self.patience = patience
        self.init = init
        self.order = order
        self.time_base = time_base

    # -- sklearn plumbing ------------------------------------------------------------
    def _check_params(self) -> None:
        if self.topology not in ("left-right", "ergodic"):
            raise ValueError(f"topology must be 'left-right' or 'ergodic', got {self.topology!r}")
        if self.criterion not in ("icl", "bic"):
            raise ValueError(f"criterion must be 'icl' or 'bic', got {self.criterion!r}")
        if self.covariance_type not in ("diag", "full"):
            raise ValueError(
                f"covariance_type must be 'diag' or 'full', got {self.covariance_type!r}"
            )
        if self.n_states is not None and self.n_states < 1:
            raise ValueError(f"n_states must be >= 1 or None, got {self.n_states}")
        if self.n_states is None and not 1 <= self.min_states <= self.max_states:
            raise ValueError(
                f"need 1 <= min_states <= max_states, got {self.min_states}, {self.max_states}"
            )
        if self.init not in ("change_points", "slices"):
            raise ValueError(f"init must be 'change_points' or 'slices', got {self.init!r}")
        if self.n_init < 1:
            raise ValueError(f"n_init must be >= 1, got {self.n_init}")
        if isinstance(self.features, str) and self.features != "auto":
            raise ValueError(
                f"features must be 'auto' or a tuple of 'position', 'velocity', 'state'; got {self.features!r}"
            )
        if self.order not in ("events", "criterion"):
            raise ValueError(f"order must be 'events' or 'criterion', got {self.order!r}")

    # -- features --------------------------------------------------------------------
    def _auto(self) -> bool:
        """True when this fit uses :class:`AdaptiveFeatures` (``features="auto"`` off a lattice)."""
        return getattr(self, "features_", None) is not None

    def _kinds(self) -> Sequence[FeatureKind]:
        if isinstance(self.features, str):
            return ("velocity", "state")  # "auto" on a lattice: the grid's representation
        return self.features

    def _position_dims(self) -> list[int]:
        if self.position_dims is not None:
            return [int(c) for c in self.position_dims]
        if hasattr(self, "position_dims_"):  # inferred at fit
            return self.position_dims_
        return list(range(max(self.n_features_in_ - 1, 1)))

    def _derive(self, demo: np.ndarray) -> np.ndarray:
        return derive_features(demo, self._position_dims(), self._kinds(), self.velocity_window)

    def transform(self, demo: np.ndarray) -> np.ndarray:
        """``(n_steps, n_derived)`` standardised features of one demonstration."""
        demo = self._checked(demo)
        return self._to_samples(self._transform_working(self._working(demo)), len(demo))

    def _checked(self, demo) -> np.ndarray:
        self._check_fitted()
        demo = np.asarray(demo, dtype=float)
        if demo.ndim != 2 or demo.shape[1] != self.n_features_in_ or len(demo) == 0:
            raise ValueError(
                f"expected a demonstration of shape (n_steps, {self.n_features_in_}) with "
                f"n_steps >= 1, got {demo.shape}"
            )
        return demo

    def _working(self, demo: np.ndarray, index: int = 0) -> np.ndarray:
        """The demonstration cleaned (:mod:`~agents.imitation.clean`: dropouts filled, glitches
        removed off a lattice) and at the working rate (:mod:`~agents.imitation.decimate`)."""
        return self._at_working_rate(self._clean(demo, index))

    def _clean(self, demo: np.ndarray, index: int = 0) -> np.ndarray:
        return clean(demo, self.discrete_cols_, index, glitch=not self.lattice_)

    def _at_working_rate(self, demo: np.ndarray) -> np.ndarray:
        if self.time_base_ is not None:
            return self.time_base_.to_working(demo, self.discrete_cols_)
        return decimate(demo, self.stride_, self.discrete_cols_)

    def _position_noise(self, native: list[np.ndarray], filled: list[np.ndarray]) -> np.ndarray:
        """``(n_positions,)`` noise standard deviation of each position column, at the
        recording's own rate (resampling would change it), robust to movement and glitches,
        measured on observed samples only (``filled``: what the cleaning replaced)."""
        pos = self._position_dims()
        r2 = _observed_residual2(
            np.concatenate([s[:, pos] for s in native]),
            np.concatenate([f[:, pos] for f in filled]),
        )
        return np.sqrt(np.nanmedian(r2, axis=0) / (HF_GAIN * CHI2_1_MEDIAN))  # robust_noise_var

    def _noise_var(self, native: list[np.ndarray], filled: list[np.ndarray]) -> np.ndarray:
        """``(n_features,)`` white-noise variance of every column per working sample: measured
        at the recording's own rate on observed samples, divided by the samples a working
        sample averages."""
        lengths = np.array([len(s) for s in native], dtype=float)
        var = sum(
            w * (np.nanmean(_observed_residual2(s, f), axis=0) / HF_GAIN if len(s) >= 3 else 0.0)
            for w, s, f in zip(lengths / lengths.sum(), native, filled, strict=True)
        )  # as hf_noise_var
        factor = self.time_base_.factor if self.time_base_ is not None else 1.0 / self.stride_
        return var * min(1.0, factor)

    def _labels_to_samples(self, labels: np.ndarray, n: int) -> np.ndarray:
        if self.time_base_ is not None:
            return self.time_base_.labels_to_samples(labels, n)
        return upsample(labels, self.stride_, n)

    def _to_samples(self, values: np.ndarray, n: int) -> np.ndarray:
        """Per-working-sample ``values`` back to the ``n`` samples of the demonstration."""
        if self.time_base_ is not None:
            return self.time_base_.to_samples(values, n)
        return upsample(values, self.stride_, n)

    def _transform_working(self, demo: np.ndarray) -> np.ndarray:
        if self._auto():
            return self.features_.transform(demo)
        return (self._derive(demo) - self.feature_mean_) / self.feature_scale_

    # -- fitting ---------------------------------------------------------------------
    def fit(self, X, y=None, *, lengths: Sequence[int] | None = None) -> HMMSegmenter:
        """Fit to demonstrations of one task.

        Parameters
        ----------
        X
            A list of demonstrations, each ``(n_steps_i, n_features)``; or one
            stacked ``(sum n_steps_i, n_features)`` array with ``lengths``.
        y
            Ignored (scikit-learn convention).
        lengths
            Lengths of the demonstrations stacked in ``X`` (hmmlearn style).
        """
        self._check_params()
        seqs = self._without_short(_as_sequences(X, lengths))
        self.n_features_in_ = seqs[0].shape[1]
        self.position_dims_ = (
            [int(c) for c in self.position_dims]
            if self.position_dims is not None
            else infer_position_dims(seqs)  # the convention, unless the last column follows
        )
        bad = [c for c in self.position_dims_ if not 0 <= c < self.n_features_in_]
        if bad or len(set(self.position_dims_)) != len(self.position_dims_):
            raise ValueError(
                f"position_dims {list(self.position_dims)}: expected distinct column indices in "
                f"0..{self.n_features_in_ - 1} (the demonstrations have {self.n_features_in_} "
                "columns)"
            )
        self.random_state_ = np.random.default_rng(self.random_state)
        self.discrete_cols_ = discrete_columns(np.concatenate(seqs))
        filled = [fill_missing(s, self.discrete_cols_, i) for i, s in enumerate(seqs)]
        self._check_demos(filled)
        # judged at the old working rate, as before the time base: a 500 Hz encoder's
        # quantisation is a lattice sample by sample, but not once blocks are averaged;
        # grid recordings are short (stride 1) and stay on theirs
        stride = stride_for([len(s) for s in seqs])
        self.lattice_ = on_lattice(
            [decimate(s, stride, self.discrete_cols_) for s in filled], self._position_dims()
        )
        auto = self.features == "auto" and not self.lattice_
        # continuous data: one time base whatever the rate; a lattice or explicit features:
        # the rate they were measured at, long recordings averaged down
        use_time_base = auto and self.time_base
        self.time_base_ = TimeBase([len(s) for s in seqs]) if use_time_base else None
        self.stride_ = 1 if use_time_base else stride
        # the samples the cleaning replaced carry no noise: the noise is measured without them
        cleaned = [
            clean(s, self.discrete_cols_, i, glitch=not self.lattice_, return_filled=True)
            for i, s in enumerate(seqs)
        ]
        native, replaced = [c[0] for c in cleaned], [c[1] for c in cleaned]
        seqs = [self._at_working_rate(s) for s in native]
        self.features_ = None
        if auto:
            self.features_ = AdaptiveFeatures(
                self._position_dims(),
                random_state=int(self.random_state_.integers(2**31 - 1)),
                position_noise=self._position_noise(native, replaced),
                noise_var=self._noise_var(native, replaced),
            ).fit(seqs)
            Z = [self.features_.transform(s) for s in seqs]
            self.feature_mean_, self.feature_scale_ = self.features_.mean_, self.features_.scale_
            self.floor_ = self.features_.floors(
                float(np.min(self.min_covar)), self.velocity_min_covar
            )
        else:
            derived = [self._derive(s) for s in seqs]
            stacked = np.concatenate(derived)
            self.feature_mean_ = stacked.mean(axis=0)
            scale = stacked.std(axis=0)
            self.feature_scale_ = np.where(scale > 1e-12, scale, 1.0)
            Z = [(d - self.feature_mean_) / self.feature_scale_ for d in derived]
            self.floor_ = self._floor(stacked.shape[1])
        stacked = np.concatenate(Z)
        shortest = min(len(z) for z in Z)
        self.events_ = event_phases(self.features_, seqs) if self._auto() else None
        #: where the count came from: "given" (n_states), "events" (the movement events of
        #: continuous data) or the criterion that chose among candidates ("icl", "bic")
        self.count_from_ = self.criterion
        if self.n_states is not None:
            candidates = [self.n_states]
            self.count_from_ = "given"
        elif self.events_ is not None and self.order == "events" and self._events_informative():
            # the events' count, within max_states like any other choice
            candidates = [int(np.clip(self.events_.n_phases, 1, min(shortest, self.max_states)))]
            self.count_from_ = "events"
        else:
            top = self.max_states if self.topology == "ergodic" else min(self.max_states, shortest)
            # a model with more free parameters than data points is degenerate: not a candidate
            n_points, d = stacked.shape
            while top > self.min_states and self._n_parameters(top, d) >= n_points:
                top -= 1
            candidates = list(range(self.min_states, max(top, self.min_states) + 1))
        self.scores_ = {}
        self.durations_ = {}
        best = fallback = None
        since_best = 0
        for n in candidates:
            if self.patience is not None and since_best >= self.patience:
                break  # the criterion has stopped improving
            model = self._fit_n(Z, n)
            score = self._criterion(model, Z)
            self.scores_[n] = score
            self.durations_[n] = expected_durations(model.transmat_)
            if fallback is None or score < fallback[0]:
                fallback = (score, n, model)
            # a state that lasts less than a skill does is an event, not a skill: not eligible
            eligible = self.durations_[n].min() >= self.min_duration or len(candidates) == 1
            if eligible and (best is None or score < best[0]):
                best = (score, n, model)
                since_best = 0
            elif best is not None:
                since_best += 1
        _, self.n_states_, self.model_ = best if best is not None else fallback
        return self

    def _without_short(self, seqs: list[np.ndarray]) -> list[np.ndarray]:
        """The demonstrations without those under ``SHORT_FRACTION`` of the median length,
        with a warning (``left_out_``: their indices). A left-right HMM walks every training
        demonstration through every state, so one 4-sample recording among 2,400-sample ones
        (a truncated file) capped the whole model at the states it could hold (1 there:
        no boundary in any demonstration). The left-out ones are still segmented by
        :meth:`predict`."""
        lengths = np.array([len(q) for q in seqs])
        short = np.flatnonzero(lengths < SHORT_FRACTION * np.median(lengths))
        self.left_out_ = [int(i) for i in short]
        if not len(short):
            return seqs
        logger.warning(
            "demonstration(s) %s have %s samples, under %d%% of the median %d: left out of "
            "the fit (a left-right model passes every training demonstration through every "
            "state), still segmented by predict",
            self.left_out_,
            [int(lengths[i]) for i in short],
            round(100 * SHORT_FRACTION),
            int(np.median(lengths)),
        )
        return [q for i, q in enumerate(seqs) if i not in self.left_out_]

    def _events_informative(self) -> bool:
        """Whether the movement events' count is used. Not when they saw a single phase and
        no activity tells rest from motion (an IMU: every column busy throughout): they had
        nothing to cut at, and the count is chosen by ``criterion``, with a warning. (A hand
        that never stops still has the speed dips that cut its movements.)"""
        if self.events_.n_phases > 1 or self.features_.tells_rest_from_motion():
            return True
        logger.warning(
            "no column tells rest from motion (no position column moves and stops, no state "
            "column changes and holds): the movement events cannot count the phases, so the "
            "number of states is chosen by %s (if the recording has position columns, name "
            "them: position_dims, hri segment --position-columns; if you know the count, give "
            "n_states)",
            self.criterion,
        )
        return False

    def _check_demos(self, seqs: list[np.ndarray]) -> None:
        """Raise a ``ValueError`` naming a demonstration that cannot be segmented."""
        need = self.n_states if self.n_states is not None else 2
        for i, s in enumerate(seqs):
            if len(s) < max(need, 2):
                raise ValueError(
                    f"demonstration {i} has {len(s)} steps, fewer than the {max(need, 2)} "
                    "states to segment it into"
                )
            if np.all(np.ptp(s, axis=0) == 0):
                raise ValueError(
                    f"demonstration {i} is constant (every column keeps one value over its "
                    f"{len(s)} steps): there is nothing to segment"
                )

    def _floor(self, d: int) -> np.ndarray:
        """``(d,)`` variance floor of each derived feature, in standardised units."""
        if np.ndim(self.min_covar) == 1:
            floor = np.asarray(self.min_covar, dtype=float)
            if floor.shape != (d,):
                raise ValueError(
                    f"min_covar has {floor.size} values but there are {d} derived features"
                )
            return floor
        kinds = feature_kinds(self.n_features_in_, self._position_dims(), self._kinds())
        return np.array(
            [self.velocity_min_covar if k == "velocity" else self.min_covar for k in kinds],
            dtype=float,
        )

    # -- using the fitted model -------------------------------------------------------
    def _check_fitted(self) -> None:
        if not hasattr(self, "model_"):
            raise NotFittedError("this HMMSegmenter is not fitted yet; call fit(demos) first")

    @property
    def transmat_(self) -> np.ndarray:
        """``(n_states_, n_states_)`` fitted transition matrix."""
        self._check_fitted()
        return self.model_.transmat_

    def predict(self, demo: np.ndarray) -> np.ndarray:
        """``(n_steps,)`` int: the segment (state) of every step.

        On continuous data (``features="auto"`` off a lattice, left-right), a
        demonstration whose movement events give ``n_states_`` phases is
        labelled by them (state ``k`` = its ``k``-th phase); any other by the
        HMM's Viterbi path. The HMM alone misplaces boundaries that fall in
        the middle of a rest (measured: pick-and-place F1 0.63 against 0.94 for
        the events), because it gives the whole rest to one neighbour.
        """
        demo = self._checked(demo)
        work, n = self._working(demo), len(demo)
        if self.events_ is not None and self.topology == "left-right":
            cuts = self.events_.apply(work)
            if len(cuts) + 1 == self.n_states_:
                edges = np.array([0, *cuts, len(work)])
                labels = np.searchsorted(edges, np.arange(len(work)), side="right") - 1
                return self._labels_to_samples(labels.astype(np.int64), n)
        labels = self.model_.decode(self._transform_working(work))[1].astype(np.int64)
        return self._labels_to_samples(labels, n)

    def boundaries(self, demo: np.ndarray) -> list[int]:
        """Indices at which a new segment starts (0 excluded)."""
        labels = self.predict(demo)
        return (np.flatnonzero(np.diff(labels)) + 1).tolist()

    def score(self, X, y=None, *, lengths: Sequence[int] | None = None) -> float:
        """Mean log-likelihood per step of demonstrations under the fitted model."""
        seqs = _as_sequences(X, lengths)
        self._check_fitted()
        Z = [self._transform_working(self._working(s, i)) for i, s in enumerate(seqs)]
        return float(sum(log_likelihood(self.model_, z) for z in Z) / sum(len(z) for z in Z))
