"""Whom to trust with cues (issue 15): each tutor's pointing noise and right-referent rate,
estimated without the censoring of the old "within 0.25 rad" counts, and the cue posterior
reading each tutor's rays with its own noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.rl.cues import ReferentPosterior, kappa_from_sigma
from agents.skills.cue_reliability import CueReliability, rays_loglik
from agents.skills.pointing_noise import PointingNoise, fit_noise_mixture
from hri.runner import episodes_to_criterion
from tests.agents.study_helpers import learner_after, trust_study


def angles(sigma: float, aimed: float, n: int, seed: int) -> np.ndarray:
    """``n`` angles to the right referent: ``|N(0, sigma)|`` with probability ``aimed``, else
    a ray aimed elsewhere (uniform on [0, pi])."""
    rng = np.random.default_rng(seed)
    noise = np.abs(rng.normal(0.0, sigma, n))
    return np.where(rng.random(n) < aimed, noise, rng.uniform(0.0, math.pi, n))


# 300 rays: the standard error of sigma from k half-normal angles is sigma / sqrt(2 k),
# 5% of sigma for all 300 aimed, 6% for half of them; 15% is about 3 standard errors
@pytest.mark.parametrize("sigma", [0.08, 0.3])
@pytest.mark.parametrize("aimed", [0.9, 0.5])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_mixture_recovers_the_noise_beside_rays_aimed_elsewhere(sigma, aimed, seed):
    est, w = fit_noise_mixture(angles(sigma, aimed, 300, seed), prior_sigma=0.08)
    print(f"sigma {sigma} aimed {aimed}: estimated {est:.3f}, weight {w:.2f}")
    assert est == pytest.approx(sigma, rel=0.15)
    assert w == pytest.approx(aimed, abs=0.08)


def test_the_old_censored_estimate_reads_half_the_noise():
    """The RMS of the angles below 0.25 rad, what trust reported before: 0.14 for 0.3."""
    theta = angles(0.3, 1.0, 3000, 0)
    censored = math.sqrt(float(np.mean(theta[theta <= 0.25] ** 2)))
    est, _ = fit_noise_mixture(theta, prior_sigma=0.08)
    print("censored", censored, "mixture", est)
    assert censored == pytest.approx(0.14, abs=0.01) and est == pytest.approx(0.3, abs=0.01)


def test_the_assumed_noise_holds_until_enough_rays_are_judged():
    noise = PointingNoise(2, assumed=0.08, min_rays=10)
    for theta in angles(0.3, 1.0, 9, 0):
        noise.add(1, theta)
    assert noise.for_cues() == (0.08, 0.08)
    assert np.isnan(noise.noise()[0]) and noise.noise()[1] > 0.15
    noise.add(1, 0.3)
    sigma = noise.for_cues()[1]
    assert sigma != 0.08 and sigma == pytest.approx(round(sigma / 0.005) * 0.005)


def test_a_per_tutor_kappa_is_the_shared_one_when_equal_and_weaker_when_noisier():
    # seen from the origin: referents at 0, 0.3 and pi / 2 rad; a ray 0.05 rad off the first
    origin = np.array([0.5, 0.5])
    positions = origin + 5.0 * np.array([[1.0, 0.0], [math.cos(0.3), math.sin(0.3)], [0.0, 1.0]])
    off = 0.05
    c, s = math.cos(off), math.sin(off)
    ray = [1.0, *origin, c, s]
    rays = np.array([ray, ray])
    shared = ReferentPosterior(3, point_noise=0.08, decay=0.0)
    per_tutor = ReferentPosterior(3, point_noise=0.08, decay=0.0)
    per_tutor.set_point_noise((0.08, 0.08))
    assert per_tutor.kappa_point_ == (kappa_from_sigma(0.08),) * 2
    np.testing.assert_array_equal(shared.update(positions, rays), per_tutor.update(positions, rays))
    # the same two rays read as 0.3 rad pointing: far less sure of either object
    noisy = ReferentPosterior(3, point_noise=0.08, decay=0.0)
    noisy.set_point_noise((0.3, 0.3))
    p_sharp, p_noisy = shared.posterior(), noisy.update(positions, rays)
    print("sharp", p_sharp, "noisy", p_noisy)
    assert noisy.confidence() < 0.5 * shared.confidence()
    noisy.set_point_noise(None)  # back to point_noise for every tutor
    np.testing.assert_array_equal(noisy.update(positions, rays), p_sharp)


RHO = (1.0, 0.95, 0.5)  # the study's tutors: good, noisy (always right), misleading


def _trips(n_trips: int, seed: int, spread: float = 0.6, judge_lost: bool = False):
    """Three tutors (right-referent rates ``RHO``) aim 4 pointing rays (0.1 rad noise) each
    per trip at one of 6 referents seen ``spread`` rad apart. The robot follows the
    misleading tutor on half the trips, else takes the right referent with probability 0.7.
    A trip that took the right referent is judged right. One that took a wrong referent the
    misleading tutor named is lost (its episode never pays: never judged) unless
    ``judge_lost``; other wrong trips are judged wrong."""
    rng = np.random.default_rng(seed)
    rel = CueReliability(3)
    directions = np.arange(6) * spread
    for _ in range(n_trips):
        right_ref = int(rng.integers(6))
        aims = [
            right_ref if rng.random() < rho else int(rng.choice(np.delete(np.arange(6), right_ref)))
            for rho in RHO
        ]
        rays = [
            rays_loglik(
                [(np.abs(directions - (directions[a] + z)), True) for z in rng.normal(0, 0.1, 4)],
                0.1,
                0.15,
            )
            for a in aims
        ]
        if rng.random() < 0.5:
            took = aims[2]
        elif rng.random() < 0.7:
            took = right_ref
        else:
            took = int(rng.choice(np.delete(np.arange(6), right_ref)))
        lost = took != right_ref and took == aims[2] and not judge_lost
        rel.add(rays, [took], None if lost else took == right_ref)
    return rel.rho()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_right_referent_rate_is_recovered_though_misled_trips_are_never_judged(seed):
    """400 trips; the binomial standard error of a rate of 0.5 is 0.025 -- tolerance 0.08."""
    est = _trips(400, seed)
    print("estimated", est.round(3))
    np.testing.assert_allclose(est, RHO, atol=0.08)


def test_judged_trips_alone_would_read_the_misleading_tutor_too_well():
    """The same trips with the lost ones left out altogether (no agreement on them) and no
    other tutor to agree with: its right cues are what the judged trips keep."""
    rng = np.random.default_rng(0)
    alone = CueReliability(1)
    directions = np.arange(6) * 0.6
    for _ in range(400):
        right_ref = int(rng.integers(6))
        aim = (
            right_ref if rng.random() < 0.5 else int(rng.choice(np.delete(np.arange(6), right_ref)))
        )
        took = aim if rng.random() < 0.5 else right_ref
        if took != right_ref:
            continue  # misled: never judged
        ray = [(np.abs(directions - (directions[aim] + z)), True) for z in rng.normal(0, 0.1, 4)]
        alone.add([rays_loglik(ray, 0.1, 0.15)], [took], True)
    print("judged trips alone", alone.rho())
    assert alone.rho()[0] > 0.6  # a true 0.5 (0.67 expected: P(right | judged) = 0.5 / 0.75)


def test_trips_whose_rays_cannot_tell_the_referents_apart_say_little():
    """Referents 0.02 rad apart seen with 0.1 rad noise (the tutors far away, the referents
    in a line): nobody is read as wrong whenever its rays fell nearer a neighbour (naming
    the nearest referent would read a good tutor right about 1 time in 6)."""
    est = _trips(400, 0, spread=0.02, judge_lost=True)
    print("ambiguous geometry", est)
    assert est[0] > 0.9 and est[1] > 0.8 and abs(est[2] - 0.5) < 0.15  # measured 0.96, 0.88, 0.61


def test_with_trust_noise_each_tutors_pointing_is_read_with_its_own_estimate():
    sc = trust_study("two_rooms", 10)
    d = sc.model_dump()
    d["learner"]["params"]["trust_noise"] = True
    learner = learner_after(type(sc).model_validate(d), 10)[0]
    kappas = learner.grounding_.cues.kappa_point_
    sigmas = learner.trust_.point_noise_for_cues()
    print("noise read", sigmas, "kappas", kappas)
    assert sigmas[0] == pytest.approx(0.08, abs=0.02) and sigmas[1] == pytest.approx(0.3, abs=0.05)
    # the rays are read with the estimates as they stood at the last step the robot saw (the
    # episode's end may update them once more)
    assert kappas == tuple(kappa_from_sigma(s) for s in learner._cue_sigmas)
    assert learner._cue_sigmas == pytest.approx(sigmas, abs=0.02)
    # off (the default): one concentration for every tutor's pointing, point_noise's
    assert learner_after(sc, 2)[0].grounding_.cues.kappa_point_ == kappa_from_sigma(0.08)


def test_known_noise_is_read_as_given_and_must_name_every_tutor():
    from hri.runner import make_learner
    from hri.session import TutorSession

    sc = trust_study("two_rooms", 1)
    d = sc.model_dump()
    d["learner"]["params"]["tutor_point_noise"] = [0.08, 0.3, 0.08]
    learner = learner_after(type(sc).model_validate(d), 1)[0]
    assert learner.grounding_.cues.kappa_point_ == tuple(
        kappa_from_sigma(s) for s in (0.08, 0.3, 0.08)
    )
    # the cue reliability reads the rays with them too (it read the estimates before)
    assert learner.trust_.reliability_noise() == (0.08, 0.3, 0.08)
    assert learner.trust_.pointing.for_cues() != (0.08, 0.3, 0.08)  # what it used instead
    d["learner"]["params"]["tutor_point_noise"] = [0.08, 0.3]
    bad = type(sc).model_validate(d)
    session = TutorSession.from_scenario(bad)
    with pytest.raises(ValueError, match="2 values for 3 tutors"):
        make_learner(bad, session.scene, session.seed(0))
    d["learner"]["params"]["use_cues"] = False  # trust alone reads them too: checked as well
    bad = type(sc).model_validate(d)
    with pytest.raises(ValueError, match="2 values for 3 tutors"):
        make_learner(bad, session.scene, session.seed(0))


@pytest.mark.parametrize("layout", ["two_rooms", "four_rooms"])
def test_the_study_tutors_noise_and_cue_reliability_are_recovered_in_the_scene(layout):
    """40 episodes of the trust study, seed 0. Noise: the good tutor's 0.08 within 0.02, the
    noisy tutor's 0.3 within 0.05 (after 50 episodes, 20 seeds x 4 maps: 0.067-0.093 and
    0.25-0.37, 95% within 0.05). The misleading tutor's own noise is not asserted: its wrong
    referents near the right one pass for noise (0.07-0.53 read for a true 0.08).
    Cue reliability: the good and noisy tutors (never wrong) above 0.8, the misleading one
    (wrong half the time) within 0.15 of 0.5 -- under 0.75, so its rays are dropped (0.81-0.99,
    0.89-0.99 and 0.35-0.61 over those 80 runs)."""
    from hri.runner import run_scenario

    last = run_scenario(trust_study(layout, 40), 0).rows[-1]
    noise = [last[f"trust_noise_{i}"] for i in range(3)]
    cue = [last[f"trust_cue_{i}"] for i in range(3)]
    print(layout, "noise", np.round(noise, 3), "cue reliability", np.round(cue, 3))
    assert noise[0] == pytest.approx(0.08, abs=0.02) and noise[1] == pytest.approx(0.3, abs=0.05)
    assert cue[0] > 0.8 and cue[1] > 0.8 and cue[2] == pytest.approx(0.5, abs=0.15)


def test_trust_weighting_is_within_the_target_of_the_good_tutor_alone_in_two_rooms():
    """Episodes to criterion, seeds 0-4, two_rooms (the map with the worst gap before): the
    trust-weighted learner against the good tutor alone. Mean ratio 22.8 / 21.2 = 1.08 now;
    with the old cue counts 27.6 / 21.2 = 1.30 (the misleading tutor's rays kept)."""
    from hri.runner import run_scenario

    def episodes(sc, seed):
        etc = episodes_to_criterion([r["success"] for r in run_scenario(sc, seed).rows])
        return 201 if etc is None else etc

    trusted = trust_study("two_rooms", 200)
    d = trusted.model_dump()
    d["budget"]["stop_at_criterion"] = True
    trusted = type(trusted).model_validate(d)
    d["tutors"] = d["tutors"][:1]
    d["learner"]["params"]["trust"] = False
    alone = type(trusted).model_validate(d)
    t = [episodes(trusted, s) for s in range(5)]
    a = [episodes(alone, s) for s in range(5)]
    print("trusted", t, "good alone", a)
    assert np.mean(t) / np.mean(a) < 1.15  # measured [21, 26, 23, 22, 22], [20, 20, 23, 21, 22]


def _one_tutor_trust(episodes: int, point_noise: float = 0.08, n: int = 1):
    """``n`` accurate tutors pointing at the right referent of 4 on every step; no trip ever
    judged (the robot never took anything)."""
    from agents.skills.trust import TutorTrust

    rng = np.random.default_rng(2)
    pos = np.array([[0, 0], [3, 0], [0, 3], [3, 3]], float)
    trust = TutorTrust(n, 0.8, point_noise=point_noise)
    for _ in range(episodes):
        right = int(rng.integers(4))
        for _ in range(3):
            rows = []
            for _ in range(n):
                origin = np.array([1.5, -4.0])
                d = pos[right] - origin
                a = np.arctan2(d[1], d[0]) + rng.normal(0, 0.05)
                rows.append([1, *origin, np.cos(a), np.sin(a)])
            trust.filter_rays(pos, np.ones(4, bool), np.array(rows), None)
        trust.episode_ended()
    return trust


def test_a_lone_tutors_unjudged_trips_are_no_evidence_against_its_cues():
    """With one tutor, a trip never judged has nothing to agree with: it said nothing about
    the tutor, and must not count toward min_cues (its rays were dropped after 5 such
    episodes: the estimate sat at the prior's 0.5, under min_cue_trust 0.75)."""
    trust = _one_tutor_trust(8)
    assert trust.cues.judged(0) == 0 and trust.cue_trusted(0)


def test_an_exact_tutor_point_noise_of_zero_reads_finite_reliabilities():
    """point_noise = 0 is allowed; the ray density was 0/0 there, every rate NaN, every
    tutor distrusted."""
    trust = _one_tutor_trust(8, point_noise=0.0, n=2)
    rho = trust.cue_reliability()
    assert np.isfinite(rho).all() and (rho > 0.8).all() and trust.cue_trusted(0)


def test_the_cue_reliability_em_runs_to_convergence():
    """Trips that say little about a tutor (its rays read as nearly uninformative, 2 rad)
    make EM slow: the estimate must be the fixed point. The fixed 30 iterations from 0.8
    used before stopped at 0.62 for the second tutor where the fixed point is 0.56."""

    def trips(iterations: int | None) -> CueReliability:
        rel = CueReliability(2) if iterations is None else CueReliability(2, iterations=iterations)
        rng = np.random.default_rng(4)
        directions = np.arange(5) * 0.7
        for t in range(1020):
            right_ref = int(rng.integers(5))
            aim = right_ref if rng.random() < 0.2 else (right_ref + 1) % 5
            vague = 0.08 if t < 20 else 2.0
            rays = [
                rays_loglik(
                    [(np.abs(directions - directions[a] - rng.normal(0, 0.08)), True)], s, 0.15
                )
                for a, s in ((right_ref, 0.08), (aim, vague))
            ]
            rel.add(rays, [right_ref], True if t < 20 else None)
        return rel

    np.testing.assert_allclose(trips(None).rho(), trips(20_000).rho(), atol=1e-4)


@pytest.mark.parametrize("bad", [[-0.1], [float("nan")], [4.0]])
def test_tutor_point_noise_values_are_checked(bad):
    from pydantic import ValidationError

    from agents.skills.params import SkillParams

    # nan is refused before the bounds (which it would pass: nan < 0 is false), as item 0
    with pytest.raises(ValidationError, match=r"tutor_point_noise(\.0|\n.*\(item 0\))"):
        SkillParams(tutor_point_noise=bad)


def test_the_cue_reliability_arrays_grow_with_the_trips_and_hold_what_each_trip_said():
    """EM's arrays are filled as trips come (not rebuilt from the trip list at each refit):
    every row must be what the trip gave, also after a trip with more referents widens them
    and after the rows outgrow their first capacity."""
    rel = CueReliability(2)
    rng = np.random.default_rng(0)
    for t in range(40):
        m = 5 if t < 25 else 7  # a larger floor after 25 trips
        right = int(rng.integers(m))
        rays = [
            rays_loglik(
                [(np.abs(np.arange(m) - right) * 0.4 + rng.normal(0, 0.05, m), True)], s, 0.15
            )
            for s in (0.08, 0.3)
        ]
        rel.add(rays, [right], True if t % 3 else None)  # right, or never judged
    assert len(rel.trips) == 40 and rel._f.shape[0] >= 40 and rel._f.shape[2] == 7
    for t, (ll, shown, seen, allowed) in enumerate(rel.trips):
        k = ll.shape[1]
        z = np.where(seen, ll, -np.inf)
        np.testing.assert_array_equal(rel._f[t, :, :k], np.exp(z - z.max(axis=1, keepdims=True)))
        assert not rel._f[t, :, k:].any() and not rel._seen[t, k:].any()
        np.testing.assert_array_equal(rel._seen[t, :k], seen)
        np.testing.assert_array_equal(rel._allowed[t, :k], allowed)
        np.testing.assert_array_equal(rel._shown[t], shown)
    rho = rel.rho()
    assert rho[0] > 0.8 and np.all((rho > 0) & (rho < 1))
