"""Cue interpretation: von Mises likelihoods, the referent posterior, the approach bias."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, special

import hri
from agents.rl.cues import (
    GRID_MOVES,
    KAPPA_MAX,
    ReferentPosterior,
    approach_distribution,
    direction_loglik,
    grid_referents,
    kappa_from_sigma,
    referents,
)
from hri.cues import noisy_direction


# -- the likelihood ---------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("sigma", [0.02, 0.1, 0.5, 1.5])
def test_kappa_matches_the_mean_resultant_length_of_the_noise(dim, sigma):
    k = kappa_from_sigma(sigma, dim)
    mean_cos = special.i1e(k) / special.i0e(k) if dim == 2 else 1 / np.tanh(k) - 1 / k
    assert mean_cos == pytest.approx(np.exp(-0.5 * sigma**2), rel=1e-6)
    if sigma <= 0.1:  # small noise: kappa ~ 1 / sigma^2 in 2-D (and 2 / sigma^2 in 3-D)
        assert k * sigma**2 == pytest.approx(1.0 if dim == 2 else 2.0, rel=0.05)
    assert kappa_from_sigma(0.0, dim) == KAPPA_MAX
    with pytest.raises(ValueError, match="sigma"):
        kappa_from_sigma(-1.0)


@pytest.mark.parametrize("kappa", [0.5, 20.0, 400.0])
def test_direction_densities_are_normalised(kappa):
    two, _ = integrate.quad(
        lambda t: np.exp(direction_loglik(np.array([t]), kappa, 2)[0]),
        -np.pi,
        np.pi,
        points=[0.0],
        limit=200,
    )
    three, _ = integrate.quad(
        lambda t: np.exp(direction_loglik(np.array([t]), kappa, 3)[0]) * 2 * np.pi * np.sin(t),
        0,
        np.pi,
        points=[0.0],
        limit=200,
    )
    assert two == pytest.approx(1.0, rel=1e-6) and three == pytest.approx(1.0, rel=1e-6)


# -- the posterior on synthetic geometry ------------------------------------------------------
REFS = np.array([[5.0, 0.0], [0.0, 5.0], [-4.0, -3.0], [3.0, 3.0]])


def _ray(origin, target, active=1.0):
    d = np.asarray(target, float) - origin
    return np.concatenate([[active], origin, d / np.linalg.norm(d)])[None]


def test_noise_free_rays_pick_the_pointed_referent_and_inactive_rows_say_nothing():
    origin = np.zeros(2)
    for k in range(len(REFS)):
        post = ReferentPosterior(len(REFS), point_noise=0.0)
        p = post.update(REFS, point=_ray(origin, REFS[k]))
        assert int(np.argmax(p)) == k and p[k] > 0.999
    post = ReferentPosterior(len(REFS))
    np.testing.assert_allclose(post.update(REFS, point=_ray(origin, REFS[0], active=0.0)), 0.25)
    assert post.confidence() == pytest.approx(0.0) and post.n_rays_ == 0


def test_unknown_positions_get_the_uniform_density_and_evidence_decays():
    post = ReferentPosterior(4, point_noise=0.3, decay=0.5)
    known = np.array([True, True, False, True])
    p = post.update(REFS, point=_ray(np.zeros(2), REFS[0]), known=known)
    assert p[0] == p.max()
    loglik_uniform = -np.log(2 * np.pi)
    assert post.evidence_[2] == pytest.approx(loglik_uniform)
    before = post.evidence_.copy()
    post.update(REFS)  # no rays this step: evidence halves
    np.testing.assert_allclose(post.evidence_, 0.5 * before)
    prior = np.array([0.0, 0.5, 0.5, 0.0])
    biased = ReferentPosterior(4, prior=prior)
    assert (
        biased.update(REFS, point=_ray(np.zeros(2), REFS[0]))[0] == 0.0
    )  # a zero prior stays zero
    with pytest.raises(ValueError, match="prior"):
        ReferentPosterior(4, prior=np.ones(3))


def test_three_d_rays_on_tabletop_style_observations():
    obs = {
        "objects": np.array([[0.5, -0.2, 0.03], [0.5, 0.2, 0.03], [0.35, 0.0, 0.03]]),
        "bins": np.array([[0.3, -0.35, 0.0], [0.3, 0.35, 0.0]]),
    }
    pos, known = referents(obs)
    assert pos.shape == (5, 3) and known.all()
    hand = np.array([1.0, 0.0, 0.4])
    rng = np.random.default_rng(2)
    hits = 0
    for _ in range(100):
        k = int(rng.integers(5))
        d = pos[k] - hand
        d /= np.linalg.norm(d)
        noisy = noisy_direction(d, 0.05, rng)
        post = ReferentPosterior(5, point_noise=0.05, dim=3)
        p = post.update(pos, point=np.concatenate([[1.0], hand, noisy])[None])
        hits += int(np.argmax(p)) == k
    print(f"3-D pointing, sigma 0.05 rad, 5 referents, seed 2: mode accuracy {hits / 100:.2f}")
    assert hits >= 85
    with pytest.raises(ValueError, match="no referents"):
        referents({"objects": np.zeros((1, 2))})


# -- the posterior in the grid scene ----------------------------------------------------------
def _scene_trials(n_trials, steps, point_noise, gaze_noise, n_tutors=1, seed=0):
    """Fraction of trials whose posterior mode is the referent the tutors point and look at."""
    env = hri.make(
        "grid/fetch-v0",
        layout="open",
        n_tutors=n_tutors,
        point_noise=point_noise,
        gaze_noise=gaze_noise,
    )
    rng = np.random.default_rng(seed)
    hits = 0
    for trial in range(n_trials):
        obs, _ = env.reset(seed=seed * 10_000 + trial)
        target = int(rng.integers(env.n_referents))
        pos, known = grid_referents(obs["robot"])
        np.testing.assert_allclose(pos, obs["tutor_0"]["referents"])  # same referents, same order
        post = ReferentPosterior(len(pos), point_noise, gaze_noise, decay=1.0)
        cue = {"point": target + 1, "gaze": target + 1, "feedback": 1, "demo": 0}
        for _ in range(steps):
            obs, *_ = env.step({"robot": 0, **{f"tutor_{i}": cue for i in range(n_tutors)}})
            pos, known = grid_referents(obs["robot"])
            p = post.update(pos, obs["robot"]["point"], obs["robot"]["gaze"], known)
        hits += int(np.argmax(p)) == target
    return hits / n_trials


def test_noise_free_scene_cues_pick_every_referent():
    assert _scene_trials(40, 1, 0.0, 0.0) == 1.0


def test_noisy_scene_cues_mode_accuracy():
    """8 referents (chance 12.5 %), 150 trials, seed 0."""
    default_1 = _scene_trials(150, 1, 0.05, 0.15)
    default_3 = _scene_trials(150, 3, 0.05, 0.15)
    noisy_1 = _scene_trials(150, 1, 0.15, 0.3)
    noisy_3 = _scene_trials(150, 3, 0.15, 0.3)
    noisy_two_tutors = _scene_trials(150, 1, 0.15, 0.3, n_tutors=2)
    print(
        f"mode accuracy: sigma_point/gaze 0.05/0.15: 1 step {default_1:.3f}, 3 steps {default_3:.3f}; "
        f"0.15/0.3: 1 step {noisy_1:.3f}, 3 steps {noisy_3:.3f}, 2 tutors 1 step {noisy_two_tutors:.3f}"
    )
    assert default_1 >= 0.85 and default_3 >= 0.93
    assert noisy_3 >= 0.75 and noisy_3 >= noisy_1 + 0.1  # evidence accumulates over time
    assert noisy_two_tutors >= noisy_1 + 0.05  # and over tutors


# -- the approach bias -------------------------------------------------------------------------------
def test_approach_distribution_favours_moves_toward_the_likely_referent():
    here = np.array([2.5, 2.5])
    refs = np.array([[5.5, 2.5], [2.5, 0.5]])  # east, and north (y grows downward)
    p = approach_distribution(here, refs, np.array([1.0, 0.0]), 7)
    assert p.tolist() == [0, 0, 0, 0, 1, 0, 0]
    p = approach_distribution(here, refs, np.array([0.75, 0.25]), 7)
    np.testing.assert_allclose(p, [0, 0.25, 0, 0, 0.75, 0, 0])
    diag = approach_distribution(
        here, np.array([[4.5, 4.5]]), np.array([1.0]), 7
    )  # south-east: two moves help
    np.testing.assert_allclose(diag, [0, 0, 0.5, 0, 0.5, 0, 0])
    on_it = approach_distribution(here, np.array([[2.5, 2.5]]), np.array([1.0]), 7)
    np.testing.assert_allclose(on_it[list(GRID_MOVES)], 0.25)
    masked = approach_distribution(
        here, refs, np.array([0.75, 0.25]), 7, known=np.array([False, True])
    )
    assert masked.tolist() == [0, 1, 0, 0, 0, 0, 0]
    eu = approach_distribution(here, refs, np.array([1.0, 0.0]), 7, metric="euclidean")
    assert eu[4] == 1.0
