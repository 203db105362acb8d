"""GMM/GMR: recovers known mean curves, covariance follows demo agreement, general input dims."""

from __future__ import annotations

import numpy as np
import pytest

from agents.imitation.gmr import GMR, time_normalise

SEED = 7


def noisy_sines(n_demos: int, rng: np.random.Generator):
    """2-D demos of different lengths: (sin 2pi t, cos 2pi t) with noise that is smallest at t=0, 0.5, 1."""
    demos = []
    for _ in range(n_demos):
        n = int(rng.integers(80, 130))
        t = np.linspace(0, 1, n)
        spread = 0.01 + 0.15 * np.sin(2 * np.pi * t) ** 2  # demos agree at t = 0, 0.5, 1
        demos.append(
            np.column_stack(
                [
                    np.sin(2 * np.pi * t) + spread * rng.normal(size=n),
                    np.cos(2 * np.pi * t) + 0.03 * rng.normal(size=n),
                ]
            )
        )
    return demos


def test_time_normalise_shapes_and_phase_column():
    out = time_normalise([np.arange(10.0), np.ones((5, 2))], n_points=20)
    assert out[0].shape == (20, 2) and out[1].shape == (20, 3)
    np.testing.assert_allclose(out[0][:, 0], np.linspace(0, 1, 20))
    np.testing.assert_allclose(out[0][:, 1], np.linspace(0, 9, 20))  # linear interpolation
    raw = time_normalise([np.zeros((4, 1))], n_points=None)[0]
    np.testing.assert_allclose(raw[:, 0], [0, 1 / 3, 2 / 3, 1])
    with pytest.raises(ValueError, match="n_steps >= 2"):
        time_normalise([np.zeros((1, 2))])


def test_recovers_the_mean_curve():
    print(f"seed {SEED}")
    rng = np.random.default_rng(SEED)
    g = GMR(n_components=8, random_state=SEED).fit(time_normalise(noisy_sines(12, rng), 100))
    q = np.linspace(0.05, 0.95, 37)
    mean, cov = g.predict(q)
    err = np.abs(mean - np.column_stack([np.sin(2 * np.pi * q), np.cos(2 * np.pi * q)])).max(axis=0)
    print("max abs error of the mean (sin, cos):", np.round(err, 4))
    assert mean.shape == (37, 2) and cov.shape == (37, 2, 2)
    assert err.max() < 0.1
    assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_covariance_shrinks_where_demonstrations_agree():
    rng = np.random.default_rng(SEED + 1)
    g = GMR(n_components=8, random_state=0).fit(time_normalise(noisy_sines(12, rng), 100))
    _, cov = g.predict(np.array([0.5, 0.25, 0.75]))
    sd = np.sqrt(cov[:, 0, 0])
    print("predicted sd of x at t=0.5 (agree), 0.25, 0.75 (disagree):", np.round(sd, 4))
    assert sd[0] < 0.5 * sd[1] and sd[0] < 0.5 * sd[2]
    assert 0.08 < sd[1] < 0.25  # true spread there is 0.16


def test_linear_data_is_reproduced_exactly_by_conditioning():
    """y = 2 t + 1 with no noise: one full-covariance component gives the line by conditioning."""
    t = np.linspace(0, 1, 50)
    g = GMR(n_components=1, random_state=0).fit([np.column_stack([t, 2 * t + 1])])
    mean, cov = g.predict([0.1, 0.9])
    np.testing.assert_allclose(mean[:, 0], [1.2, 2.8], atol=1e-4)
    assert cov.max() < 1e-4


def test_two_input_dims_and_output_in_the_middle():
    """Inputs need not be column 0 nor one-dimensional: z = x - 2 y with columns (x, z, y)."""
    rng = np.random.default_rng(SEED)
    x, y = rng.uniform(-1, 1, (2, 400))
    data = np.column_stack([x, x - 2 * y + 0.01 * rng.normal(size=400), y])
    g = GMR(n_components=3, input_dims=[0, 2], random_state=0).fit(data)
    mean, cov = g.predict(np.array([[0.5, 0.25], [-0.5, 0.0]]))
    assert mean.shape == (2, 1) and cov.shape == (2, 1, 1)
    np.testing.assert_allclose(mean[:, 0], [0.0, -0.5], atol=0.05)


@pytest.mark.parametrize("cov_type", ["diag", "tied", "spherical"])
def test_other_covariance_types_predict(cov_type):
    rng = np.random.default_rng(0)
    g = GMR(n_components=4, covariance_type=cov_type, random_state=0).fit(
        time_normalise(noisy_sines(4, rng), 50)
    )
    mean, cov = g.predict(np.linspace(0, 1, 5))
    assert np.isfinite(mean).all() and np.all(np.linalg.eigvalsh(cov) > 0)


def test_conventions_and_errors():
    rng = np.random.default_rng(0)
    gen = np.random.default_rng(5)
    g = GMR(n_components=3, random_state=gen)
    assert g.get_params()["random_state"] is gen
    demos = time_normalise(noisy_sines(3, rng), 30)
    assert g.fit(demos) is g and g.random_state is gen
    a = GMR(n_components=3, random_state=1).fit(demos).predict([0.3])[0]
    b = GMR(n_components=3, random_state=1).fit(demos).predict([0.3])[0]
    np.testing.assert_array_equal(a, b)
    with pytest.raises(RuntimeError, match="not fitted"):
        GMR().predict([0.5])
    with pytest.raises(ValueError, match="input_dims"):
        GMR(input_dims=[5]).fit(demos)
    with pytest.raises(ValueError, match="output"):
        GMR(input_dims=[0, 1, 2]).fit(demos)
    with pytest.raises(ValueError, match=r"\(n, 1\)"):
        g.predict(np.zeros((3, 2)))
