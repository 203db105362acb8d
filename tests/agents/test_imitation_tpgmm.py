"""TPGMR: frames found from the demonstrations, product of Gaussians at new frames."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from agents.imitation.tpgmm import TPGMR, imitation_cost

SEED = 5


def _reaches(n: int, seed: int):
    """2-D reaches from a varying start to a varying target (a min-jerk line), plus a decoy frame."""
    rng = np.random.default_rng(seed)
    trajs, frames = [], []
    for _ in range(n):
        start = rng.uniform(-1, 1, 2)
        target = rng.uniform(2, 4, 2)
        decoy = rng.uniform(-3, 3, 2)
        s = np.linspace(0, 1, int(rng.integers(40, 60)))
        u = 10 * s**3 - 15 * s**4 + 6 * s**5
        x = start + u[:, None] * (target - start) + rng.normal(0, 0.01, (len(s), 2))
        trajs.append(np.column_stack([s, x]))
        frames.append({"start": start, "target": target, "decoy": decoy})
    return trajs, frames


def test_finds_the_start_and_goal_frames_and_reproduces_at_new_ones():
    print(f"seed {SEED}")
    trajs, frames = _reaches(12, SEED)
    model = TPGMR(n_components=4, random_state=0).fit(trajs, frames)
    assert model.frames_ == ("decoy", "start", "target", "world")
    assert model.start_frame_ == "start" and model.goal_frame_ == "target"
    new = {"start": np.array([0.5, -0.5]), "target": np.array([3.5, 2.2]), "decoy": np.zeros(2)}
    s = np.linspace(0, 1, 30)
    mean, cov = model.predict(s, new)
    print("start error", mean[0] - new["start"], "end error", mean[-1] - new["target"])
    assert np.linalg.norm(mean[0] - new["start"]) < 0.05
    assert np.linalg.norm(mean[-1] - new["target"]) < 0.05
    assert cov.shape == (30, 2, 2) and np.all(np.linalg.eigvalsh(cov) > 0)
    assert model.relevance_[:, 0].max() < 0.2  # the decoy never matters


def test_imitation_cost_is_zero_on_the_mean_and_d_one_sigma_off():
    mean = np.zeros((10, 2))
    cov = np.broadcast_to(np.diag([4.0, 1.0]), (10, 2, 2))
    assert imitation_cost(mean, mean, cov) == 0.0
    assert imitation_cost(mean + [2.0, 1.0], mean, cov) == pytest.approx(2.0)


def test_estimator_conventions_and_errors():
    trajs, frames = _reaches(4, 1)
    model = TPGMR(n_components=2, random_state=3)
    assert clone(model).get_params() == model.get_params()
    with pytest.raises(NotFittedError):
        model.predict([0.5], frames[0])
    with pytest.raises(ValueError, match="one frames mapping per trajectory"):
        model.fit(trajs, frames[:2])
    with pytest.raises(ValueError, match="trajectory 1 must be"):
        model.fit([trajs[0], trajs[1][:, :2], *trajs[2:]], frames)
    model.fit(trajs, frames)
    with pytest.raises(ValueError, match="frames \\['decoy'\\] are needed"):
        model.predict([0.5], {"start": np.zeros(2), "target": np.zeros(2)})


def test_lqr_follows_where_the_model_is_tight_and_smooths_where_it_is_loose():
    from agents.imitation.lqr import lqr_track

    n = 120
    s = np.linspace(0, 1, n)
    mean = np.column_stack([s, np.where(s < 0.5, 0.0, 1.0)])  # a step in y at s = 0.5
    var = np.where(np.abs(s - 0.5) < 0.15, 1.0, 1e-4)  # loose around the step, tight elsewhere
    cov = np.stack([np.diag([1e-4, v]) for v in var])
    path = lqr_track(mean, cov, start=np.zeros(2), dt=0.01, effort=1e-4)
    assert np.abs(path[s < 0.3] - mean[s < 0.3]).max() < 0.02  # tight: on the mean
    assert np.abs(path[s > 0.7] - mean[s > 0.7]).max() < 0.02
    assert np.abs(np.diff(path[:, 1])).max() < 0.05  # no jump where the mean jumps by 1
    assert imitation_cost(path, mean, cov) < imitation_cost(mean + 0.01, mean, cov)
    with pytest.raises(ValueError, match="cov must be"):
        lqr_track(mean, cov[:-1], np.zeros(2), 0.01)
