"""Pick-and-place from kinesthetic demonstrations in the tabletop scene.

:class:`PickPlaceImitation` is the imitation pipeline of DESIGN.md on
continuous demonstrations:

1. **Segment** every demonstration into phases with a left-right
   :class:`~agents.imitation.HMMSegmenter` on the hand's velocity and the
   finger opening (its level and its rate).
2. **Learn one task-parameterised GMR per phase**
   (:class:`~agents.imitation.tpgmm.TPGMR`): the hand's position is seen from
   every candidate frame the demonstration records -- the object, the bin,
   where the hand started, the world -- and each phase keeps the frames in
   which the demonstrations agree (``phase_frames_`` reports the most
   relevant frame at each phase's end: reach and grasp end at the object,
   transport and release at the bin, retreat where the hand started). Input
   is the phase's normalised time ``s`` in [0, 1]; the finger opening (m)
   has its own GMR on ``s``.
3. **Reproduce** at new object and bin positions: each phase's product of
   Gaussians over the frames, lasting the phase's mean duration, tracked by
   a linear-quadratic controller that minimises the variance-weighted
   imitation cost plus effort over the whole task (``controller="lqr"``;
   ``"blend"``: the mean, with a minimum-jerk blend where a phase starts away
   from where the last one ended); the finger opening becomes a
   close/open command (closed while the predicted opening is below
   ``GRIPPER_OPEN - close_margin``). Every reproduction carries its
   variance-weighted imitation cost per phase
   (:func:`~agents.imitation.tpgmm.imitation_cost`), and :meth:`perform`
   scores the path pybullet executed with the same metric.
4. **Execute** the trajectory in pybullet (:func:`hri.scenes.tabletop.motion.execute_trajectory`)
   and check that the object ended in the bin.

The learner is told how many phases a pick-and-place has (``n_phases = 5``);
the HMM finds where they are and the TP-GMR which frame each is about.

**What** to pick and where to put it comes from the tutor: :meth:`read_target`
turns the pointing and gaze rays the robot perceived into a posterior over
the table's objects and bins (:class:`agents.rl.cues.ReferentPosterior`, 3-D
rays) and takes the most likely object and the most likely bin;
``perform(scene, target=...)`` reproduces for them. ``perform(scene)``
without a target still asks the scene (``scene.current_subgoal()``), for
tests of reproduction alone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from threadpoolctl import threadpool_limits

from hri.scenes.tabletop import Demonstration, TabletopScene
from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.motion import execute_trajectory, min_jerk

__all__ = ["PickPlaceImitation", "Reproduction", "segmentation_features"]

SETTLE_STEPS = 60  # physics steps after a reproduction before checking the bin


def segmentation_features(demo: Demonstration) -> np.ndarray:
    """``(n_steps, 5)``: hand position (3, m), finger opening (m) twice.

    With ``position_dims=(0, 1, 2, 3)`` the segmenter models the velocity of
    the hand and of the fingers, and the level of the opening (last column).
    """
    return np.column_stack([demo.ee_pos, demo.gripper, demo.gripper])


@dataclass
class Reproduction:
    """A planned hand trajectory at the control rate (60 Hz).

    ``positions`` (n, 3) m; ``gripper`` (n,) predicted finger opening (m);
    ``commands`` (n,) finger commands sent to the arm (m); ``phases`` (n,);
    ``mean`` (n, 3) and ``cov`` (n, 3, 3) the model's prediction (m, m^2);
    ``costs`` (n_phases,) the imitation cost of ``positions`` per phase
    (mean squared Mahalanobis distance to the model).
    """

    positions: np.ndarray
    gripper: np.ndarray
    commands: np.ndarray
    phases: np.ndarray
    mean: np.ndarray
    cov: np.ndarray
    costs: np.ndarray

    def cost_of(self, path: np.ndarray) -> np.ndarray:
        """``(n_phases,)`` imitation cost of another path ``(n, 3)`` (e.g. the executed one)."""
        return _phase_costs(path, self.mean, self.cov, self.phases)


def _phase_costs(path, mean, cov, phases) -> np.ndarray:
    from agents.imitation.tpgmm import imitation_cost

    return np.array(
        [
            imitation_cost(path[phases == k], mean[phases == k], cov[phases == k])
            for k in np.unique(phases)
        ]
    )


def _default_segmenter(n_states: int, random_state: Any):
    try:
        from agents.imitation import HMMSegmenter
    except ImportError:  # the package does not re-export it (yet)
        from agents.imitation.segmentation import HMMSegmenter

    return HMMSegmenter(
        n_states=n_states,
        topology="left-right",
        random_state=random_state,
        position_dims=(0, 1, 2, 3),
        # the representation this pipeline was measured with (features="auto", the
        # segmenter's default, has not been measured on the scene's demonstrations yet)
        features=("velocity", "state"),
        # variance floors in standardised units: the hand's velocity is smooth
        # here (a 60 Hz record of a minimum-jerk motion), unlike grid moves
        min_covar=0.1,
        velocity_min_covar=0.1,
    )


def _default_gmr(n_components: int, random_state: Any):
    try:
        from agents.imitation import GMR
    except ImportError:  # the package does not re-export it (yet)
        from agents.imitation.gmr import GMR

    return GMR(n_components=n_components, random_state=random_state)


def _default_tpgmr(n_components: int, random_state: Any):
    from agents.imitation.tpgmm import TPGMR

    # 1e-5 m^2 (3 mm): below the demonstrator's tremor, keeps a frame in which the
    # hand is exactly where the frame is (the start, at s = 0) from an infinite precision
    return TPGMR(n_components=n_components, random_state=random_state, reg_covar=1e-5)


class PickPlaceImitation(BaseEstimator):
    """Segment, learn per-phase GMRs in object/bin frames, reproduce at new positions.

    Parameters
    ----------
    n_phases
        HMM states, one per phase (5 for reach, grasp, transport, release, retreat).
    n_components
        Gaussians per phase GMR (per frame). With 3, the transport's end is
        blurred across frames and a reproduction at a far layout releases 5 cm
        from the bin (measured); 6 brings it under 1 cm.
    close_margin
        The fingers are commanded closed while the predicted opening is more
        than this below fully open (m).
    random_state
        Seed or Generator; the segmenter and every GMR get seeds drawn from it.
    make_segmenter, make_gmr, make_tpgmr
        Factories ``(n, random_state) -> estimator`` (default: agents.imitation's).
    controller
        ``"lqr"`` (default): the hand path minimises the imitation cost plus
        ``effort`` times the squared acceleration over the whole task
        (:func:`~agents.imitation.lqr.lqr_track`, 60 Hz); ``"blend"``: each
        phase's mean, with a minimum-jerk blend from where the last phase ended.
    effort
        Weight of the squared acceleration (m/s^2) against the precision-weighted
        deviation in the LQR cost. Measured at a far layout: 1e-2 gives an
        imitation cost of 0.03-0.09 per phase (the blend: 0.7-11) and at most
        1.2 cm per control tick.

    Attributes
    ----------
    segmenter_ : the fitted segmenter
    labels_ : list of ``(n_steps,)`` phase labels of the training demonstrations
    models_ : list of fitted TPGMRs (hand position), one per phase
    gripper_models_ : list of fitted GMRs (finger opening), one per phase
    phase_frames_ : tuple of str, the most relevant frame at the end of each phase
    durations_ : ``(n_phases,)`` int, mean phase length in control ticks
    random_state_ : numpy Generator
    """

    def __init__(
        self,
        n_phases: int = 5,
        n_components: int = 6,
        close_margin: float = 0.012,
        random_state: int | np.random.Generator | None = None,
        make_segmenter: Callable[[int, Any], Any] | None = None,
        make_gmr: Callable[[int, Any], Any] | None = None,
        make_tpgmr: Callable[[int, Any], Any] | None = None,
        controller: str = "lqr",
        effort: float = 1e-2,
    ) -> None:
        self.n_phases = n_phases
        self.n_components = n_components
        self.close_margin = close_margin
        self.random_state = random_state
        self.make_segmenter = make_segmenter
        self.make_gmr = make_gmr
        self.make_tpgmr = make_tpgmr
        self.controller = controller
        self.effort = effort

    @staticmethod
    def _frames(object_pos, bin_pos, start) -> dict[str, np.ndarray]:
        """The candidate frames of one demonstration or reproduction (world origin is implicit)."""
        return {
            "object": np.asarray(object_pos, float),
            "bin": np.asarray(bin_pos, float),
            "start": np.asarray(start, float),
        }

    def fit(self, demos: Sequence[Demonstration]) -> PickPlaceImitation:
        """Segment ``demos`` and fit one TP-GMR (and one finger GMR) per phase; returns ``self``."""
        if not demos:
            raise ValueError("fit needs at least one demonstration")
        rng = np.random.default_rng(self.random_state)
        self.random_state_ = rng
        # the fits below solve thousands of 5x5 systems: threaded BLAS only adds
        # contention (25x slower measured on a busy 2-core machine)
        with threadpool_limits(1):
            self._fit(demos, rng)
        return self

    def _fit(self, demos: Sequence[Demonstration], rng: np.random.Generator) -> None:
        make_seg = self.make_segmenter or _default_segmenter
        make_gmr = self.make_gmr or _default_gmr
        make_tp = self.make_tpgmr or _default_tpgmr
        X = [segmentation_features(d) for d in demos]
        self.segmenter_ = make_seg(self.n_phases, int(rng.integers(2**31))).fit(X)
        self.labels_ = [np.asarray(self.segmenter_.predict(x)) for x in X]
        self.models_, self.gripper_models_, durations = [], [], []
        for k in range(self.n_phases):
            trajs, grips, frames, lengths = [], [], [], []
            for demo, labels in zip(demos, self.labels_, strict=True):
                idx = np.flatnonzero(labels == k)
                if len(idx) < 2:
                    continue
                s = np.linspace(0.0, 1.0, len(idx))
                trajs.append(np.column_stack([s, demo.ee_pos[idx]]))
                grips.append(np.column_stack([s, demo.gripper[idx]]))
                frames.append(self._frames(demo.object_pos, demo.bin_pos, demo.ee_pos[0]))
                lengths.append(len(idx))
            if not trajs:
                raise ValueError(
                    f"no demonstration has phase {k} (the segmenter found fewer phases)"
                )
            self.models_.append(
                make_tp(self.n_components, int(rng.integers(2**31))).fit(trajs, frames)
            )
            self.gripper_models_.append(
                make_gmr(self.n_components, int(rng.integers(2**31))).fit(grips)
            )
            durations.append(int(round(float(np.mean(lengths)))))
        self.durations_ = np.array(durations)
        self.phase_frames_ = tuple(m.goal_frame_ for m in self.models_)

    def reproduce(
        self, object_pos: np.ndarray, bin_pos: np.ndarray, start: np.ndarray
    ) -> Reproduction:
        """The hand trajectory for an object at ``object_pos`` and a bin at ``bin_pos``.

        ``start``: where the hand is now (3,) m. All positions in the world frame.
        """
        if not hasattr(self, "models_"):
            raise RuntimeError("PickPlaceImitation is not fitted; call fit(demos) first")
        pieces, grips, phases, means, covs = [], [], [], [], []
        here = np.asarray(start, float)
        frames = self._frames(object_pos, bin_pos, start)
        for k, (model, grip_model, n) in enumerate(
            zip(self.models_, self.gripper_models_, self.durations_, strict=True)
        ):
            s = np.linspace(0.0, 1.0, int(n))
            mean, cov = model.predict(s, frames)
            pos = mean + (1.0 - min_jerk(s))[:, None] * (here - mean[0])
            pieces.append(pos)
            means.append(mean)
            covs.append(cov)
            grips.append(grip_model.predict(s)[0][:, 0])
            phases.append(np.full(len(s), k))
            here = pos[-1]
        gripper = np.concatenate(grips)
        commands = np.where(gripper < GRIPPER_OPEN - self.close_margin, 0.0, GRIPPER_OPEN)
        positions, phase = np.concatenate(pieces), np.concatenate(phases)
        mean, cov = np.concatenate(means), np.concatenate(covs)
        if self.controller == "lqr":
            from agents.imitation.lqr import lqr_track

            positions = lqr_track(mean, cov, np.asarray(start, float), 1.0 / 60.0, self.effort)
        elif self.controller != "blend":
            raise ValueError(f"controller must be 'lqr' or 'blend', got {self.controller!r}")
        costs = _phase_costs(positions, mean, cov, phase)
        return Reproduction(positions, gripper, commands, phase, mean, cov, costs)

    @staticmethod
    def read_target(
        observations: Sequence[dict],
        point_noise: float = 0.05,
        gaze_noise: float = 0.15,
    ) -> tuple[int, int, np.ndarray]:
        """``(object, bin, posterior)`` the tutor's cues refer to, from robot observations.

        ``observations``: the robot's observations (``obs["robot"]``) over the
        steps the tutor pointed and looked. The rays of one step are taken to
        refer to one referent: each step gives a posterior over the table's
        referents (pointing and gaze, von Mises-Fisher likelihoods of
        :class:`agents.rl.cues.ReferentPosterior`), and the returned
        ``(n_objects + n_bins,)`` share is their average, objects first; the
        object and the bin are the most indicated of each kind. (One
        posterior over all the steps would let the rays aimed at the bin
        decide which object is meant.) ``point_noise``/``gaze_noise`` are the angular noise the
        robot assumes (rad).
        """
        from agents.rl.cues import ReferentPosterior, tabletop_referents

        if not observations:
            raise ValueError("read_target needs at least one observation with the tutor's cues")
        n_objects = len(observations[0]["objects"])
        positions, _ = tabletop_referents(observations[0])
        model = ReferentPosterior(len(positions), point_noise, gaze_noise, dim=3)
        votes = np.zeros(len(positions))
        evidence = np.zeros(len(positions))  # summed log-likelihood: breaks ties between votes
        for obs in observations:
            positions, known = tabletop_referents(obs)
            before = model.n_rays_
            ll = np.zeros(len(positions))
            if obs.get("point") is not None:
                ll += model.ray_loglik(obs["point"], positions, known, model.kappa_point_)
            if obs.get("gaze") is not None:
                ll += model.ray_loglik(obs["gaze"], positions, known, model.kappa_gaze_)
            if model.n_rays_ == before:
                continue  # nothing shown this step
            step = np.exp(ll - ll.max())
            votes += step / step.sum()  # this step's rays refer to one referent
            evidence += ll
        total = votes.sum()
        p = votes / total if total > 0 else np.full(len(votes), 1.0 / len(votes))

        def best(part: slice) -> int:
            v, e = p[part], evidence[part]
            tied = np.flatnonzero(v >= v.max() - 1e-9)
            return int(tied[np.argmax(e[tied])])

        return best(slice(0, n_objects)), best(slice(n_objects, None)), p

    def perform(
        self, scene: TabletopScene, target: tuple[int, int] | None = None
    ) -> tuple[bool, Reproduction]:
        """Reproduce a pick-and-place from the scene's state, in its pybullet world.

        ``target``: ``(object index, bin index)``, e.g. from :meth:`read_target`;
        None asks the scene for its current subgoal.

        Returns ``(success, reproduction)``: success means the scene's current
        subgoal is done afterwards (its object rests in its bin), whatever the
        target was. ``executed_costs_`` holds the
        imitation cost per phase of the path the hand actually took.
        """
        world = scene.world
        goal = scene.current_subgoal()
        what, where = goal if target is None else target
        if what < 0:
            raise ValueError("the scene's task is already done; nothing to reproduce")
        obj = world.object_positions()[what]
        bin_pos = world.bin_positions()[where]
        rep = self.reproduce(obj, bin_pos, world.arm.ee_pose()[0])
        executed = np.zeros_like(rep.positions)

        def record(i: int) -> None:
            executed[i] = world.arm.ee_pose()[0]

        execute_trajectory(world, rep.positions, rep.commands, on_control=record)
        self.executed_costs_ = rep.cost_of(executed)
        world.step(SETTLE_STEPS)
        return world.in_bin(*goal), rep
