"""Kinesthetic demonstrations: a simulated person guiding the Panda's hand.

The demonstrator moves the hand through via-points (above the object, down,
grasp, lift, over and down into the bin in one sweep, release, up, back) with minimum-jerk timing
between them, durations that vary from one demonstration to the next
(log-normal, ~15 %), via-points that vary by a few millimetres, and a small
physiological tremor (AR(1) noise, 1.5 mm). Every draw comes from the
Generator it is given (normally the scene's), so a seed fixes a demonstration.

A recorded :class:`Demonstration` holds, per control tick (60 Hz): time, hand
position and orientation, finger opening, the 7 joint angles and the
ground-truth phase (:data:`~hri.scenes.tabletop.motion.PHASES`).
:func:`demo_arrays` turns it into ``(n_steps, n_features)`` + ``(n_steps,)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.motion import (
    CLOSED,
    CONTROL_EVERY,
    PHASES,
    Tremor,
    Waypoint,
    execute_cartesian,
    split_steps,
)
from hri.scenes.tabletop.skills import CARRY_Z, PREGRASP_DZ, RELEASE_Z, grasp_height
from hri.scenes.tabletop.world import SIM_HZ, TabletopWorld

if TYPE_CHECKING:
    from hri.scenes.tabletop.scene import TabletopScene

__all__ = [
    "FEATURES",
    "Demonstration",
    "Demonstrator",
    "demo_arrays",
    "load_demos",
    "record_demo",
    "save_demos",
]

#: columns of :func:`demo_arrays`
FEATURES = (
    ("t",)
    + tuple(f"ee_{a}" for a in "xyz")
    + tuple(f"quat_{a}" for a in "xyzw")
    + ("gripper",)
    + tuple(f"q{j}" for j in range(1, 8))
)
REACH, GRASP, TRANSPORT, RELEASE, RETREAT = range(len(PHASES))
#: nominal durations (s) of the via-point segments of a full demonstration
NOMINAL = {
    "above": 1.0,
    "down": 0.6,
    "close": 1.0,
    "lift": 0.5,
    "carry": 1.3,
    "open": 0.5,
    "up": 0.4,
    "home": 0.8,
}
HOME_EE = np.array([0.43, 0.0, 0.44])


@dataclass
class Demonstration:
    """One recorded pick-and-place. Arrays are per control tick (1/60 s).

    ``t`` (n,) s; ``ee_pos`` (n, 3) m; ``ee_quat`` (n, 4) x,y,z,w; ``gripper``
    (n,) finger opening m; ``joints`` (n, 7) rad; ``phases`` (n,) indices into
    :data:`PHASES`. ``object_pos``/``bin_pos`` (3,) m: where the object and the
    bin were when the demonstration began (the frames a learner may use).
    """

    t: np.ndarray
    ee_pos: np.ndarray
    ee_quat: np.ndarray
    gripper: np.ndarray
    joints: np.ndarray
    phases: np.ndarray
    object_pos: np.ndarray
    bin_pos: np.ndarray
    object_index: int
    bin_index: int
    success: bool
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)

    def boundaries(self) -> list[int]:
        """Indices where the ground-truth phase changes (first index of a new phase)."""
        return [int(i) for i in np.flatnonzero(np.diff(self.phases)) + 1]


def demo_arrays(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """``(X (n_steps, 16), phases (n_steps,))``; columns named by :data:`FEATURES`."""
    X = np.column_stack([demo.t, demo.ee_pos, demo.ee_quat, demo.gripper, demo.joints])
    return X, demo.phases.copy()


class _Recorder:
    def __init__(self, world: TabletopWorld) -> None:
        self.world = world
        self.rows: list[np.ndarray] = []
        self.phases: list[int] = []
        self.t0 = world.n_steps

    def __call__(self, phase: int) -> None:
        arm = self.world.arm
        pos, quat = arm.ee_pose()
        t = (self.world.n_steps - self.t0) / SIM_HZ
        self.rows.append(
            np.concatenate([[t], pos, quat, [arm.gripper_width()], arm.joint_positions()])
        )
        self.phases.append(phase)


def _vary(rng: np.random.Generator, seconds: float, spread: float) -> int:
    """Physics steps of a segment of nominal length ``seconds``, log-normally varied."""
    s = seconds * float(np.exp(rng.normal(0.0, spread)))
    return max(CONTROL_EVERY, int(round(s * SIM_HZ / CONTROL_EVERY)) * CONTROL_EVERY)


class Demonstrator:
    """A simulated person who guides the arm (kinesthetic teaching).

    ``tremor``: std of the hand's tremor (m); ``timing_spread``: log-std of
    segment durations; ``via_spread``: std of via-point offsets (m).
    """

    def __init__(
        self, tremor: float = 0.0015, timing_spread: float = 0.15, via_spread: float = 0.004
    ) -> None:
        self.tremor = tremor
        self.timing_spread = timing_spread
        self.via_spread = via_spread

    def perform(
        self, world: TabletopWorld, plan: list[Waypoint], n_steps: int, rng: np.random.Generator
    ) -> np.ndarray:
        """Guide one skill's ``plan`` in exactly ``n_steps`` physics steps (the scene's demo channel).

        Returns the path the hand took: ``(n_ticks, 4)`` hand position (m) and
        finger opening (m) after every control tick of the guided motion.
        """
        path: list[np.ndarray] = []

        def note(_phase: int) -> None:
            path.append(np.append(world.arm.ee_pose()[0], world.arm.gripper_width()))

        if not plan:
            world.step(n_steps)
            return np.zeros((0, 4))
        moving = int(n_steps * rng.uniform(0.75, 0.95))
        shares = [wp.share * float(np.exp(rng.normal(0.0, self.timing_spread))) for wp in plan]
        varied = [
            Waypoint(wp.position, wp.gripper, wp.phase, s)
            for wp, s in zip(plan, shares, strict=True)
        ]
        steps = split_steps(varied, moving)
        execute_cartesian(world, varied, steps, Tremor(rng, self.tremor), on_control=note)
        world.step(n_steps - sum(steps))
        return np.array(path).reshape(-1, 4)

    def pick_and_place_plan(
        self, world: TabletopWorld, obj: int, bin_: int, rng: np.random.Generator
    ) -> tuple[list[Waypoint], list[int]]:
        """Via-points and per-segment physics steps of a whole pick-and-place."""
        o = world.object_positions()[obj]
        b = world.bin_xy[bin_]
        jit = lambda: rng.normal(0.0, self.via_spread, 3)  # noqa: E731
        z_grasp = grasp_height(o[2])
        carry = CARRY_Z + rng.normal(0.0, 0.01)
        above = np.array([o[0], o[1], o[2] + PREGRASP_DZ]) + jit()
        down = np.array([o[0], o[1], z_grasp]) + np.array([*rng.normal(0.0, 0.002, 2), 0.0])
        lifted = np.array([down[0], down[1], carry])
        over = np.array([b[0], b[1], 0.0]) + jit() * [1, 1, 0]
        low = np.array([over[0], over[1], RELEASE_Z + rng.normal(0.0, 0.005)])
        up = np.array([low[0], low[1], carry])
        home = HOME_EE + jit() * 3
        plan = [
            ("above", Waypoint(above, GRIPPER_OPEN, REACH)),
            ("down", Waypoint(down, None, REACH)),
            ("close", Waypoint(down, CLOSED, GRASP)),
            ("lift", Waypoint(lifted, None, TRANSPORT)),
            ("carry", Waypoint(low, None, TRANSPORT)),
            ("open", Waypoint(low, GRIPPER_OPEN, RELEASE)),
            ("up", Waypoint(up, None, RETREAT)),
            ("home", Waypoint(home, None, RETREAT)),
        ]
        steps = [_vary(rng, NOMINAL[name], self.timing_spread) for name, _ in plan]
        return [wp for _, wp in plan], steps

    def record(
        self, world: TabletopWorld, obj: int, bin_: int, rng: np.random.Generator
    ) -> Demonstration:
        """Guide a whole pick-and-place of object ``obj`` into bin ``bin_`` and record it."""
        plan, steps = self.pick_and_place_plan(world, obj, bin_, rng)
        object_pos = world.object_positions()[obj].copy()
        bin_pos = world.bin_positions()[bin_].copy()
        rec = _Recorder(world)
        execute_cartesian(
            world, plan, steps, Tremor(rng, self.tremor), on_control=rec, feel_fingers=True
        )
        world.step(30)  # let the object settle in the bin
        rows = np.array(rec.rows)
        return Demonstration(
            t=rows[:, 0],
            ee_pos=rows[:, 1:4],
            ee_quat=rows[:, 4:8],
            gripper=rows[:, 8],
            joints=rows[:, 9:16],
            phases=np.array(rec.phases, dtype=np.int64),
            object_pos=object_pos,
            bin_pos=bin_pos,
            object_index=obj,
            bin_index=bin_,
            success=world.in_bin(obj, bin_),
        )


def record_demo(
    scene: TabletopScene,
    rng: np.random.Generator | None = None,
    demonstrator: Demonstrator | None = None,
) -> Demonstration:
    """Demonstrate the scene's current subgoal (its object into its bin) from the current state.

    Drives the scene's arm (call after ``reset``); ``rng`` defaults to the
    scene's Generator. The scene's episode state is not advanced: use a fresh
    ``reset`` before running the scene again.
    """
    rng = scene.np_random if rng is None else rng
    demonstrator = scene.demonstrator if demonstrator is None else demonstrator
    what, where = scene.current_subgoal()
    if what < 0:
        raise ValueError("nothing left to demonstrate: every object is already where it belongs")
    return demonstrator.record(scene.world, what, where, rng)


def save_demos(path: str, demos: list[Demonstration]) -> None:
    """Save demonstrations to one ``.npz`` (arrays per demo, prefixed ``d<i>_``)."""
    arrays: dict[str, np.ndarray] = {"n": np.array(len(demos))}
    for i, d in enumerate(demos):
        for name in (
            "t",
            "ee_pos",
            "ee_quat",
            "gripper",
            "joints",
            "phases",
            "object_pos",
            "bin_pos",
        ):
            arrays[f"d{i}_{name}"] = getattr(d, name)
        arrays[f"d{i}_ids"] = np.array([d.object_index, d.bin_index, int(d.success)])
    np.savez_compressed(path, **arrays)


def load_demos(path: str) -> list[Demonstration]:
    """Demonstrations saved by :func:`save_demos`."""
    with np.load(path) as f:
        out = []
        for i in range(int(f["n"])):
            g = {k[len(f"d{i}_") :]: f[k] for k in f.files if k.startswith(f"d{i}_")}
            obj, bin_, ok = (int(v) for v in g.pop("ids"))
            out.append(Demonstration(**g, object_index=obj, bin_index=bin_, success=bool(ok)))
        return out
