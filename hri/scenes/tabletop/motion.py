"""Via-point plans and the two ways of executing them.

A plan is a list of :class:`Waypoint` (end-effector position in m, finger
opening in m, the ground-truth phase it belongs to). The robot executes a plan
in joint space (:func:`execute_joint`: one inverse-kinematics solution per
via-point, minimum-jerk joint interpolation, position control); a human
demonstrator moves the hand in Cartesian space (:func:`execute_cartesian`:
minimum-jerk between via-points, IK at the control rate, a small tremor).
Both advance the physics a given number of 1/240 s steps, and both grasp when a
closing segment ends and let go when an opening segment starts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.world import TabletopWorld

__all__ = [
    "CONTROL_EVERY",
    "PHASES",
    "Waypoint",
    "execute_cartesian",
    "execute_joint",
    "execute_trajectory",
    "min_jerk",
]

#: ground-truth phases of a pick-and-place, in order
PHASES = ("reach", "grasp", "transport", "release", "retreat")
#: physics steps per control tick (240 Hz / 4 = 60 Hz control and recording)
CONTROL_EVERY = 4
CLOSED = 0.0
#: IK iterations per control tick when tracking a moving Cartesian target
TRACK_ITERATIONS = 10


@dataclass(frozen=True)
class Waypoint:
    """Go to ``position`` ``(3,)`` m with the fingers commanded to ``gripper`` m.

    ``gripper=None`` keeps the current command. ``share`` is the waypoint's
    share of a skill's time; ``phase`` indexes :data:`PHASES`.
    """

    position: np.ndarray
    gripper: float | None
    phase: int
    share: float = 1.0


def min_jerk(s: np.ndarray | float) -> np.ndarray | float:
    """Minimum-jerk time scaling ``10 s^3 - 15 s^4 + 6 s^5`` of ``s`` in [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def _gripper_events(world: TabletopWorld, wp: Waypoint, start: bool) -> None:
    """Let go when an opening segment starts; grasp when a closing one ends."""
    arm = world.arm
    if wp.gripper is None:
        return
    if start and wp.gripper > arm.gripper_target and arm.held is not None:
        arm.release()
    if not start and wp.gripper < 0.5 * GRIPPER_OPEN:
        arm.try_grasp(world.objects)


def split_steps(plan: list[Waypoint], n_steps: int) -> list[int]:
    """Whole physics steps per waypoint in proportion to ``share``, summing to ``n_steps``."""
    shares = np.array([wp.share for wp in plan], float)
    edges = np.round(np.cumsum(shares) / shares.sum() * n_steps).astype(int)
    return list(np.diff(np.concatenate([[0], edges])))


def execute_joint(world: TabletopWorld, plan: list[Waypoint], n_steps: int) -> None:
    """The robot's controller: exactly ``n_steps`` physics steps for the whole plan.

    Per waypoint, one IK solution from the current joint state; the joint
    targets follow a minimum-jerk profile from the current targets to it,
    updated every :data:`CONTROL_EVERY` steps. The last quarter of a waypoint's
    time holds the goal so the arm settles.
    """
    arm = world.arm
    if not plan:  # wait: the motors hold their targets
        world.step(n_steps)
        return
    for wp, steps in zip(plan, split_steps(plan, n_steps), strict=True):
        _gripper_events(world, wp, start=True)
        q0 = arm.q_target.copy()
        q1 = arm.ik(wp.position)
        move = max(1, int(0.75 * steps))
        grip = wp.gripper
        for k in range(0, steps, CONTROL_EVERY):
            s = min_jerk(min(1.0, (k + CONTROL_EVERY) / move))
            arm.command(q0 + s * (q1 - q0), grip)
            grip = None  # the finger command is sent once per waypoint
            world.step(min(CONTROL_EVERY, steps - k))
        _gripper_events(world, wp, start=False)


class Tremor:
    """Physiological tremor: AR(1)-filtered Gaussian noise on the hand position.

    ``sigma``: stationary std per axis (m); ``rho``: per-tick correlation.
    """

    def __init__(self, rng: np.random.Generator, sigma: float = 0.0015, rho: float = 0.85) -> None:
        self.rng, self.sigma, self.rho = rng, sigma, rho
        self.e = rng.normal(0.0, sigma, 3)

    def __call__(self) -> np.ndarray:
        innov = self.rng.normal(0.0, self.sigma * np.sqrt(1 - self.rho**2), 3)
        self.e = self.rho * self.e + innov
        return self.e


def execute_cartesian(
    world: TabletopWorld,
    plan: list[Waypoint],
    steps: list[int],
    tremor: Tremor | None,
    on_control=None,
    feel_fingers: bool = False,
) -> None:
    """The demonstrator's hand: minimum-jerk Cartesian motion between via-points.

    ``steps``: physics steps per waypoint. At every control tick the hand's
    target (plus tremor) is turned into joint targets by IK and
    ``on_control(phase)`` is called after the physics advanced (the recorder).
    The finger command ramps linearly from the measured opening to the
    waypoint's (a hand squeezing or releasing a trigger). With
    ``feel_fingers`` a finger segment ends as soon as the fingers stop on the
    object (closing; then they squeeze) or are fully open (opening), as a
    person who feels the grasp moves on -- so the recorded grasp and release
    phases are the times the fingers actually move.
    """
    arm = world.arm
    start = arm.ee_pose()[0]
    for wp, n in zip(plan, steps, strict=True):
        _gripper_events(world, wp, start=True)
        goal = np.asarray(wp.position, float)
        g0 = arm.gripper_width()
        fingers = wp.gripper is not None and abs(wp.gripper - arm.gripper_target) > 1e-9
        g1 = wp.gripper if fingers else None
        last = g0
        for k in range(0, n, CONTROL_EVERY):
            u = (k + CONTROL_EVERY) / max(n, 1)
            target = start + min_jerk(u) * (goal - start)
            if tremor is not None:
                target = target + tremor()
            grip = None if g1 is None else g0 + min(u, 1.0) * (g1 - g0)
            arm.command(arm.ik(target, iterations=TRACK_ITERATIONS), grip)
            world.step(min(CONTROL_EVERY, n - k))
            if on_control is not None:
                on_control(wp.phase)
            if feel_fingers and g1 is not None and k >= 2 * CONTROL_EVERY:
                width = arm.gripper_width()
                if g1 < g0 and last - width < 2e-4:  # blocked by the object (or shut)
                    arm.command(arm.q_target, CLOSED)
                    break
                if g1 > g0 and width > g1 - 1e-3:  # fully open
                    break
                last = width
            elif g1 is not None:
                last = arm.gripper_width()
        _gripper_events(world, wp, start=False)
        start = goal


def execute_trajectory(
    world: TabletopWorld,
    positions: np.ndarray,
    gripper: np.ndarray,
    on_control=None,
) -> None:
    """Track a hand trajectory sampled at the control rate (a learner's reproduction).

    ``positions``: ``(n, 3)`` hand targets (m), one per control tick (1/60 s);
    ``gripper``: ``(n,)`` finger commands (m). The arm grasps after a tick
    whose command is below half open, and lets go before a tick whose command
    is at least half open. ``on_control(i)`` runs after tick ``i``.
    """
    arm = world.arm
    positions = np.asarray(positions, float)
    gripper = np.asarray(gripper, float)
    if positions.ndim != 2 or positions.shape[1] != 3 or len(gripper) != len(positions):
        raise ValueError(
            f"need positions (n, 3) and gripper (n,), got {positions.shape} and {gripper.shape}"
        )
    for i, (target, g) in enumerate(zip(positions, gripper, strict=True)):
        closing = g < 0.5 * GRIPPER_OPEN
        if not closing and arm.held is not None:
            arm.release()
        arm.command(arm.ik(target, iterations=TRACK_ITERATIONS), float(g))
        world.step(CONTROL_EVERY)
        if closing and arm.held is None:
            arm.try_grasp(world.objects)
        if on_control is not None:
            on_control(i)
