"""Pick-and-place from kinesthetic demonstrations in the tabletop scene.

:class:`PickPlaceImitation` is the imitation pipeline of DESIGN.md on
continuous demonstrations:

1. **Segment** every demonstration into phases with a left-right
   :class:`~agents.imitation.HMMSegmenter` on the hand's velocity and the
   finger opening (its level and its rate).
2. **Learn one GMR per phase in a task frame**: reach and grasp relative to
   the object's position, transport, release and retreat relative to the
   bin's. Input is the phase's normalised time ``s`` in [0, 1], outputs the
   hand's position in that frame (m) and the finger opening (m).
3. **Reproduce** at new object and bin positions: each phase's GMR mean in the
   new frame, lasting the phase's mean duration; where a phase starts away
   from where the last one ended, the gap is closed by a minimum-jerk blend
   over the phase (so the path is continuous); the finger opening becomes a
   close/open command (closed while the predicted opening is below
   ``GRIPPER_OPEN - close_margin``).
4. **Execute** the trajectory in pybullet (:func:`hri.scenes.tabletop.motion.execute_trajectory`)
   and check that the object ended in the bin.

The learner knows how many phases a pick-and-place has (``n_phases = 5``)
and which frame each is learned in; the HMM finds where they are.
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

__all__ = ["FRAMES", "PickPlaceImitation", "Reproduction", "segmentation_features"]

#: the frame each phase (reach, grasp, transport, release, retreat) is learned in
FRAMES = ("object", "object", "bin", "bin", "bin")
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
    ``commands`` (n,) finger commands sent to the arm (m); ``phases`` (n,).
    """

    positions: np.ndarray
    gripper: np.ndarray
    commands: np.ndarray
    phases: np.ndarray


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


class PickPlaceImitation(BaseEstimator):
    """Segment, learn per-phase GMRs in object/bin frames, reproduce at new positions.

    Parameters
    ----------
    n_phases
        HMM states, one per phase (5 for reach, grasp, transport, release, retreat).
    n_components
        Gaussians per phase GMR.
    frames
        ``"object"`` or ``"bin"`` per phase.
    close_margin
        The fingers are commanded closed while the predicted opening is more
        than this below fully open (m).
    random_state
        Seed or Generator; the segmenter and every GMR get seeds drawn from it.
    make_segmenter, make_gmr
        Factories ``(n, random_state) -> estimator`` (default: agents.imitation's).

    Attributes
    ----------
    segmenter_ : the fitted segmenter
    labels_ : list of ``(n_steps,)`` phase labels of the training demonstrations
    models_ : list of fitted GMRs, one per phase
    durations_ : ``(n_phases,)`` int, mean phase length in control ticks
    random_state_ : numpy Generator
    """

    def __init__(
        self,
        n_phases: int = 5,
        n_components: int = 3,
        frames: Sequence[str] = FRAMES,
        close_margin: float = 0.012,
        random_state: int | np.random.Generator | None = None,
        make_segmenter: Callable[[int, Any], Any] | None = None,
        make_gmr: Callable[[int, Any], Any] | None = None,
    ) -> None:
        self.n_phases = n_phases
        self.n_components = n_components
        self.frames = frames
        self.close_margin = close_margin
        self.random_state = random_state
        self.make_segmenter = make_segmenter
        self.make_gmr = make_gmr

    @staticmethod
    def _origin(frame: str, object_pos: np.ndarray, bin_pos: np.ndarray) -> np.ndarray:
        if frame == "object":
            return np.asarray(object_pos, float)
        if frame == "bin":
            return np.asarray(bin_pos, float)
        raise ValueError(f"frame must be 'object' or 'bin', got {frame!r}")

    def fit(self, demos: Sequence[Demonstration]) -> PickPlaceImitation:
        """Segment ``demos`` and fit one GMR per phase; returns ``self``."""
        if len(self.frames) != self.n_phases:
            raise ValueError(f"frames lists {len(self.frames)} frames for n_phases={self.n_phases}")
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
        X = [segmentation_features(d) for d in demos]
        self.segmenter_ = make_seg(self.n_phases, int(rng.integers(2**31))).fit(X)
        self.labels_ = [np.asarray(self.segmenter_.predict(x)) for x in X]
        self.models_, durations = [], []
        for k, frame in enumerate(self.frames):
            rows, lengths = [], []
            for demo, labels in zip(demos, self.labels_, strict=True):
                idx = np.flatnonzero(labels == k)
                if len(idx) < 2:
                    continue
                origin = self._origin(frame, demo.object_pos, demo.bin_pos)
                s = np.linspace(0.0, 1.0, len(idx))
                rows.append(np.column_stack([s, demo.ee_pos[idx] - origin, demo.gripper[idx]]))
                lengths.append(len(idx))
            if not rows:
                raise ValueError(
                    f"no demonstration has phase {k} (the segmenter found fewer phases)"
                )
            self.models_.append(make_gmr(self.n_components, int(rng.integers(2**31))).fit(rows))
            durations.append(int(round(float(np.mean(lengths)))))
        self.durations_ = np.array(durations)

    def reproduce(
        self, object_pos: np.ndarray, bin_pos: np.ndarray, start: np.ndarray
    ) -> Reproduction:
        """The hand trajectory for an object at ``object_pos`` and a bin at ``bin_pos``.

        ``start``: where the hand is now (3,) m. All positions in the world frame.
        """
        if not hasattr(self, "models_"):
            raise RuntimeError("PickPlaceImitation is not fitted; call fit(demos) first")
        pieces, grips, phases = [], [], []
        here = np.asarray(start, float)
        for k, (model, frame, n) in enumerate(
            zip(self.models_, self.frames, self.durations_, strict=True)
        ):
            s = np.linspace(0.0, 1.0, int(n))
            mean, _ = model.predict(s)
            pos = mean[:, :3] + self._origin(frame, object_pos, bin_pos)
            pos = pos + (1.0 - min_jerk(s))[:, None] * (here - pos[0])
            pieces.append(pos)
            grips.append(mean[:, 3])
            phases.append(np.full(len(s), k))
            here = pos[-1]
        gripper = np.concatenate(grips)
        commands = np.where(gripper < GRIPPER_OPEN - self.close_margin, 0.0, GRIPPER_OPEN)
        return Reproduction(np.concatenate(pieces), gripper, commands, np.concatenate(phases))

    def perform(self, scene: TabletopScene) -> tuple[bool, Reproduction]:
        """Reproduce the scene's current subgoal from its state, in its pybullet world.

        Returns ``(success, reproduction)``: success means the subgoal's
        object rests in its bin afterwards.
        """
        world = scene.world
        what, where = scene.current_subgoal()
        if what < 0:
            raise ValueError("the scene's task is already done; nothing to reproduce")
        obj = world.object_positions()[what]
        bin_pos = world.bin_positions()[where]
        rep = self.reproduce(obj, bin_pos, world.arm.ee_pose()[0])
        execute_trajectory(world, rep.positions, rep.commands)
        world.step(SETTLE_STEPS)
        return world.in_bin(what, where), rep
