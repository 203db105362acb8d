"""Behavioural cloning: a small torch MLP classifier from state features to discrete actions.

:class:`BCPolicy` learns ``pi(a | s)`` by supervised learning on demonstrated
``(features, action)`` pairs (Pomerleau, 1989). It is deliberately plain: it
is the baseline whose compounding error (Ross & Bagnell, 2010) the
interactive learners are compared against -- trained only on the states a
demonstrator visits, a cloned policy that makes one mistake in closed loop
lands in states it has never seen (see :mod:`agents.imitation.compounding`).

Randomness: the weights' initialisation and the mini-batch order come from a
``torch.Generator`` seeded from ``random_state``; fitting runs inside
``torch.random.fork_rng`` so torch's global generator is left as it was.

Threads: the network is tiny, and on a busy machine torch's intra-op thread
pool makes each step orders of magnitude slower (measured: 100 epochs on 200
samples took 12-22 s with 2 threads on a loaded 2-core machine, 0.2 s with 1).
Fitting and prediction therefore run with ``torch.set_num_threads(n_threads)``
(default 1) and restore the previous setting afterwards.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np
import torch
from sklearn.base import BaseEstimator
from torch import nn

__all__ = ["BCPolicy"]


@contextmanager
def _threads(n: int | None) -> Iterator[None]:
    """Run torch with ``n`` intra-op threads, restoring the previous count afterwards."""
    if n is None:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def _make_mlp(
    n_in: int, hidden: Sequence[int], n_out: int, generator: torch.Generator
) -> nn.Sequential:
    layers: list[nn.Module] = []
    sizes = [n_in, *hidden, n_out]
    for a, b in zip(sizes[:-1], sizes[1:], strict=True):
        lin = nn.Linear(a, b)
        bound = 1.0 / np.sqrt(a)  # PyTorch's default Linear initialisation, from our generator
        with torch.no_grad():
            nn.init.uniform_(lin.weight, -bound, bound, generator=generator)
            nn.init.uniform_(lin.bias, -bound, bound, generator=generator)
        layers += [lin, nn.ReLU()]
    return nn.Sequential(*layers[:-1])


class BCPolicy(BaseEstimator):
    """Behavioural cloning with a multilayer perceptron (cross-entropy, Adam).

    Parameters
    ----------
    hidden
        Width of each hidden layer: an int (two layers of that width) or a sequence of widths.
    epochs
        Passes over the training data.
    lr
        Adam's learning rate.
    batch_size
        Mini-batch size.
    weight_decay
        Adam's L2 penalty.
    n_actions
        Size of the action set (default: ``max(actions) + 1`` seen in fit).
    n_threads
        torch intra-op threads while fitting and predicting (None: leave torch's setting).
    random_state
        Seed (int) or ``numpy.random.Generator`` for initialisation and batch order.

    Attributes
    ----------
    model_ : torch.nn.Sequential
    n_actions_ : int
    n_features_in_ : int
    feature_mean_, feature_scale_ : ``(n_features,)`` standardisation
    loss_curve_ : list of float, mean training loss per epoch
    random_state_ : numpy Generator
    """

    def __init__(
        self,
        hidden: int | Sequence[int] = 64,
        epochs: int = 200,
        lr: float = 3e-3,
        random_state: int | np.random.Generator | None = None,
        *,
        batch_size: int = 64,
        weight_decay: float = 0.0,
        n_actions: int | None = None,
        n_threads: int | None = 1,
    ) -> None:
        self.hidden = hidden
        self.epochs = epochs
        self.lr = lr
        self.random_state = random_state
        self.batch_size = batch_size
        self.weight_decay = weight_decay
        self.n_actions = n_actions
        self.n_threads = n_threads

    def fit(self, obs_features, actions) -> BCPolicy:
        """Fit to demonstrated pairs.

        Parameters
        ----------
        obs_features
            ``(n, f)`` float: the state features of each demonstrated step.
        actions
            ``(n,)`` int: the demonstrated action of each step.
        """
        X = np.asarray(obs_features, dtype=np.float32)
        y = np.asarray(actions)
        if X.ndim != 2 or y.shape != (len(X),) or len(X) == 0:
            raise ValueError(
                f"expected obs_features (n, f) and actions (n,), got {X.shape} and {y.shape}"
            )
        if not np.issubdtype(y.dtype, np.integer) or y.min() < 0:
            raise ValueError("actions must be non-negative integers")
        n_actions = int(self.n_actions if self.n_actions is not None else y.max() + 1)
        if y.max() >= n_actions:
            raise ValueError(f"action {int(y.max())} outside 0..{n_actions - 1}")
        hidden = (self.hidden, self.hidden) if isinstance(self.hidden, int) else tuple(self.hidden)
        self.random_state_ = np.random.default_rng(self.random_state)
        seed = int(self.random_state_.integers(2**63 - 1))
        self.n_features_in_ = X.shape[1]
        self.n_actions_ = n_actions
        self.feature_mean_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.feature_scale_ = np.where(scale > 1e-8, scale, 1.0).astype(np.float32)
        Xt = torch.from_numpy((X - self.feature_mean_) / self.feature_scale_)
        yt = torch.from_numpy(y.astype(np.int64))
        with torch.random.fork_rng(devices=[]), _threads(self.n_threads):
            gen = torch.Generator().manual_seed(seed)
            model = _make_mlp(X.shape[1], hidden, n_actions, gen)
            opt = torch.optim.Adam(model.parameters(), lr=self.lr, weight_decay=self.weight_decay)
            loss_fn = nn.CrossEntropyLoss()
            self.loss_curve_ = []
            for _ in range(self.epochs):
                order = torch.randperm(len(Xt), generator=gen)
                total = 0.0
                for start in range(0, len(Xt), self.batch_size):
                    idx = order[start : start + self.batch_size]
                    opt.zero_grad()
                    loss = loss_fn(model(Xt[idx]), yt[idx])
                    loss.backward()
                    opt.step()
                    total += loss.item() * len(idx)
                self.loss_curve_.append(total / len(Xt))
        model.eval()
        self.model_ = model
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "model_"):
            raise RuntimeError(
                "this BCPolicy is not fitted yet; call fit(obs_features, actions) first"
            )

    def predict_proba(self, obs_features) -> np.ndarray:
        """``(n, n_actions)`` action probabilities."""
        self._check_fitted()
        X = np.asarray(obs_features, dtype=np.float32)
        if X.ndim == 1:
            X = X[None, :]
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"expected {self.n_features_in_} features, got {X.shape[1]}")
        with torch.no_grad(), _threads(self.n_threads):
            logits = self.model_(torch.from_numpy((X - self.feature_mean_) / self.feature_scale_))
            return torch.softmax(logits, dim=1).numpy().astype(float)

    def predict(self, obs_features) -> np.ndarray:
        """``(n,)`` int: the most probable action of each row."""
        return self.predict_proba(obs_features).argmax(axis=1)

    def act(self, features) -> int:
        """The greedy action for one state's ``(f,)`` features."""
        return int(self.predict(np.asarray(features)[None, :])[0])

    def score(self, obs_features, actions) -> float:
        """Fraction of rows whose predicted action equals ``actions``."""
        return float(np.mean(self.predict(obs_features) == np.asarray(actions)))
