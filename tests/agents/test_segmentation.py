"""HMMSegmenter: scikit-learn conventions, left-right topology, state selection, synthetic data."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hmmlearn.hmm import GaussianHMM

from agents.imitation.metrics import segmentation_report
from agents.imitation.segmentation import HMMSegmenter

logging.getLogger("hmmlearn").setLevel(
    logging.ERROR
)  # "not converging" chatter on purpose-made degenerate fits


def synthetic_demos(
    n: int, seed: int, levels=((0, 0), (1, 0), (1, 1), (0, 1))
) -> tuple[list, list]:
    """Demos ``(n_steps, 3)``: a 2-D point moving with a constant velocity per phase plus a gripper flag.

    Phase k moves by ``velocity[k]`` per step (with noise) and holds ``gripper[k]``.
    """
    rng = np.random.default_rng(seed)
    velocities = [np.array(v, float) - 0.5 for v in levels]
    gripper = [k % 2 for k in range(len(levels))]
    demos, phases = [], []
    for _ in range(n):
        durations = rng.integers(6, 14, size=len(levels))
        pos = np.zeros(2)
        rows, labels = [], []
        for k, d in enumerate(durations):
            for _ in range(d):
                rows.append([*pos, gripper[k]])
                labels.append(k)
                pos = pos + velocities[k] + rng.normal(0, 0.1, 2)
        demos.append(np.array(rows))
        phases.append(np.array(labels))
    return demos, phases


def test_init_stores_params_unchanged_and_fit_returns_self():
    rng = np.random.default_rng(3)
    seg = HMMSegmenter(n_states=None, random_state=rng, max_states=6)
    assert seg.get_params()["random_state"] is rng
    demos, _ = synthetic_demos(5, seed=0)
    assert seg.fit(demos) is seg
    assert seg.random_state is rng  # not overwritten
    assert seg.n_states is None and seg.n_states_ >= 2
    assert not hasattr(HMMSegmenter(), "model_")
    with pytest.raises(ValueError, match="(?i)invalid parameter"):
        seg.set_params(n_components=3)


def test_unfitted_use_is_a_clear_error():
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError, match="not fitted"):
        HMMSegmenter().predict(np.zeros((5, 3)))


def test_left_right_topology_holds_after_fitting_even_with_too_many_states():
    demos, _ = synthetic_demos(6, seed=1)
    # 12 states for 4 phases: some states receive almost no mass, the case that breaks hmmlearn's rows
    seg = HMMSegmenter(n_states=12, random_state=0).fit(demos)
    T = seg.transmat_
    n = T.shape[0]
    allowed = np.eye(n, dtype=bool) | np.eye(n, k=1, dtype=bool)
    print("transmat diag", np.round(np.diag(T), 3))
    assert np.all(T[~allowed] == 0.0)
    np.testing.assert_allclose(T.sum(axis=1), 1.0)
    assert np.all(seg.model_.startprob_ == np.eye(n)[0])
    for d in demos:  # labels never decrease and move by at most one state per step
        steps = np.diff(seg.predict(d))
        assert set(np.unique(steps)) <= {0, 1}


def test_hmmlearn_alone_does_not_keep_the_floor_we_rely_on():
    """The reason for our own M-step: hmmlearn 0.3 lets a constant feature's variance collapse."""
    X = np.column_stack(
        [np.r_[np.zeros(20), np.ones(20)], np.random.default_rng(0).normal(size=40)]
    )
    plain = GaussianHMM(
        2, covariance_type="diag", min_covar=0.1, init_params="", params="mc", n_iter=20
    )
    plain.startprob_ = np.array([1.0, 0.0])
    plain.transmat_ = np.array([[0.9, 0.1], [0.0, 1.0]])
    plain.means_ = np.array([[0.0, 0.0], [1.0, 0.0]])
    plain.covars_ = np.ones((2, 2))
    plain.fit(X)
    assert plain._covars_[:, 0].max() < 0.1  # collapsed below min_covar
    seg = HMMSegmenter(
        n_states=2, min_covar=0.1, features=("position", "state"), position_dims=[1]
    ).fit([X])
    assert seg.model_._covars_.min() >= 0.1 - 1e-12


def test_recovers_synthetic_phases_and_number_of_states():
    demos, phases = synthetic_demos(12, seed=2)
    seg = HMMSegmenter(random_state=0).fit(demos)
    report = segmentation_report([seg.predict(d) for d in demos], phases, tol=1)
    print(
        "synthetic: n_states",
        seg.n_states_,
        "scores",
        {k: round(v) for k, v in seg.scores_.items()},
        report,
    )
    assert seg.n_states_ == 4
    assert report["f1"] >= 0.95
    assert report["ari"] >= 0.9


def test_bic_criterion_also_recovers_synthetic_phases():
    demos, phases = synthetic_demos(12, seed=4)
    seg = HMMSegmenter(criterion="bic", random_state=0).fit(demos)
    assert seg.n_states_ == 4
    assert segmentation_report([seg.predict(d) for d in demos], phases, tol=1)["f1"] >= 0.95


def test_fit_with_lengths_equals_fit_with_a_list():
    demos, _ = synthetic_demos(5, seed=5)
    a = HMMSegmenter(n_states=4, random_state=0).fit(demos)
    b = HMMSegmenter(n_states=4, random_state=0).fit(
        np.concatenate(demos), lengths=[len(d) for d in demos]
    )
    np.testing.assert_allclose(a.transmat_, b.transmat_)
    np.testing.assert_allclose(a.model_.means_, b.model_.means_)
    with pytest.raises(ValueError, match="lengths"):
        HMMSegmenter(n_states=2).fit(np.zeros((10, 3)), lengths=[4, 4])


def test_same_random_state_same_model_with_restarts():
    demos, _ = synthetic_demos(5, seed=6)
    a = HMMSegmenter(n_states=4, n_init=3, random_state=7).fit(demos)
    b = HMMSegmenter(n_states=4, n_init=3, random_state=7).fit(demos)
    np.testing.assert_array_equal(a.model_.means_, b.model_.means_)


def test_boundaries_are_where_labels_change_without_zero():
    demos, _ = synthetic_demos(4, seed=8)
    seg = HMMSegmenter(n_states=4, random_state=0).fit(demos)
    labels = seg.predict(demos[0])
    b = seg.boundaries(demos[0])
    assert labels.shape == (len(demos[0]),)
    assert 0 not in b
    assert b == [t for t in range(1, len(labels)) if labels[t] != labels[t - 1]]
    assert len(b) == 3


def test_ergodic_topology_fits_and_selects():
    demos, _ = synthetic_demos(6, seed=9)
    seg = HMMSegmenter(topology="ergodic", max_states=5, random_state=0).fit(demos)
    assert 2 <= seg.n_states_ <= 5
    assert seg.transmat_.min() >= 0


def test_full_covariance_keeps_the_floor():
    demos, _ = synthetic_demos(6, seed=10)
    seg = HMMSegmenter(n_states=4, covariance_type="full", random_state=0).fit(demos)
    eig = np.linalg.eigvalsh(
        seg.model_._covars_
        / np.sqrt(seg.floor_)[None, :, None]
        / np.sqrt(seg.floor_)[None, None, :]
    )
    assert eig.min() >= 1 - 1e-9


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"topology": "ring"}, "topology"),
        ({"criterion": "aic"}, "criterion"),
        ({"n_states": 0}, "n_states"),
        ({"features": ("speed",)}, "features"),
        ({"features": "automatic"}, "features must be 'auto'"),
        ({"order": "bic"}, "order must be"),
    ],
)
def test_bad_parameters_fail_at_fit_with_a_message(kwargs, match):
    demos, _ = synthetic_demos(2, seed=0)
    with pytest.raises(ValueError, match=match):
        HMMSegmenter(**kwargs).fit(demos)


def test_wrong_demo_width_at_predict():
    demos, _ = synthetic_demos(3, seed=0)
    seg = HMMSegmenter(n_states=3).fit(demos)
    with pytest.raises(ValueError, match=r"\(n_steps, 3\)"):
        seg.predict(np.zeros((5, 4)))


def test_sklearn_clone_and_repr():
    from sklearn.base import clone

    seg = HMMSegmenter(n_states=3, min_covar=0.2, random_state=4)
    twin = clone(seg)
    assert twin.get_params() == seg.get_params() and twin is not seg
    assert "n_states=3" in repr(seg)


def test_chosen_model_has_no_one_step_states():
    demos, _ = synthetic_demos(8, seed=11)
    seg = HMMSegmenter(random_state=0).fit(demos)
    assert seg.durations_[seg.n_states_].min() >= seg.min_duration
    assert set(seg.durations_) == set(seg.scores_)
