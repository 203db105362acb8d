"""Behavioural cloning: conventions, determinism without global torch side effects, compounding error."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from agents.imitation.bc import BCPolicy
from agents.imitation.compounding import compounding_error_study

SEED = 424242


def xor_like(n: int, rng: np.random.Generator):
    X = rng.uniform(-1, 1, (n, 2))
    y = (X[:, 0] > 0).astype(int) + 2 * (X[:, 1] > 0).astype(int)
    return X, y


def test_learns_a_nonlinear_rule_and_keeps_conventions():
    rng = np.random.default_rng(0)
    X, y = xor_like(600, rng)
    Xt, yt = xor_like(400, rng)
    gen = np.random.default_rng(1)
    bc = BCPolicy(hidden=32, epochs=60, random_state=gen)
    assert bc.fit(X, y) is bc and bc.random_state is gen
    acc = bc.score(Xt, yt)
    print(f"held-out accuracy {acc:.3f}; loss {bc.loss_curve_[0]:.3f} -> {bc.loss_curve_[-1]:.3f}")
    assert acc > 0.95
    assert bc.loss_curve_[-1] < bc.loss_curve_[0]
    assert bc.predict_proba(Xt).shape == (400, 4)
    np.testing.assert_allclose(bc.predict_proba(Xt).sum(axis=1), 1.0, rtol=1e-5)
    assert isinstance(bc.act(Xt[0]), int)


def test_deterministic_from_random_state_and_leaves_torch_global_rng_alone():
    X, y = xor_like(200, np.random.default_rng(2))
    torch.manual_seed(123)
    before = torch.random.get_rng_state().clone()
    threads = torch.get_num_threads()
    a = BCPolicy(epochs=5, random_state=9).fit(X, y).predict_proba(X)
    assert torch.equal(torch.random.get_rng_state(), before)
    assert torch.get_num_threads() == threads
    b = BCPolicy(epochs=5, random_state=9).fit(X, y).predict_proba(X)
    c = BCPolicy(epochs=5, random_state=10).fit(X, y).predict_proba(X)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_input_errors():
    with pytest.raises(ValueError, match="obs_features"):
        BCPolicy().fit(np.zeros((3, 2)), np.zeros(4, int))
    with pytest.raises(ValueError, match="outside"):
        BCPolicy(n_actions=2).fit(np.zeros((3, 2)), np.array([0, 1, 2]))
    with pytest.raises(RuntimeError, match="not fitted"):
        BCPolicy().predict(np.zeros((1, 2)))


def test_compounding_error_on_the_grid():
    """High accuracy on demonstration states, much lower closed-loop success, worse with length."""
    print(f"seed {SEED}")
    rows = compounding_error_study(
        lengths=(1, 3), n_demos=50, n_eval=40, seed=SEED, bc_params={"epochs": 100}
    )
    for r in rows:
        print(
            f"length {r['task_length']}: demo-state accuracy {r['demo_accuracy']:.3f}, "
            f"closed-loop optimal {r['closed_loop_optimal']:.3f}, success {r['success_rate']:.3f} "
            f"({r['n_train_steps']} training steps, {r['mean_steps']:.1f} steps/episode)"
        )
    short, long = rows
    for r in rows:
        assert (
            r["demo_accuracy"] >= 0.85
        )  # the cloned policy agrees with the expert where the expert went
        assert (
            r["closed_loop_optimal"] < r["demo_accuracy"] - 0.2
        )  # its own states are another matter
        assert r["success_rate"] < r["demo_accuracy"]
    assert long["success_rate"] < short["success_rate"]
