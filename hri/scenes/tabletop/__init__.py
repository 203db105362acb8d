"""Tabletop scenes: ``tabletop/pick-place-v0``, ``tabletop/sort-v0``.

pybullet in DIRECT mode (one client per scene): a Franka Panda from
``pybullet_data`` on a table with 3-6 objects of distinct colours and shapes
(red cube, green cylinder, blue sphere, yellow block, magenta capsule, orange
disc) and 2-3 open bins (grey, brown, white), placed at random from the
scene's Generator at every reset. Tutor avatars (torso, head, a two-segment
arm) stand across the table; the arm points and the head turns toward the
referent the tutor policy chooses, and the rays the robot perceives are drawn
as thin cylinders. Lengths in m, angles in rad; the table top is ``z = 0``
and the robot's base is at the origin, ``x`` toward the tutors.

Agents
    ``robot``, ``tutor_0`` .. ``tutor_{n-1}`` (``n_tutors``, 0-3, default 1).

Spaces
    ============  =========================================================
    robot action  ``action_mode="skills"`` (default): ``Discrete(3+n+m)``
                  for n objects, m bins: 0 wait, 1..n reach above object k,
                  n+1 grasp (down, close, lift), n+2..n+m+1 carry over bin j,
                  n+m+2 release (lower, open, rise); each skill runs
                  ``skill_steps`` physics steps (default 240 = 1 s) through
                  IK and position control.
                  ``action_mode="velocity"``: ``Box(-1, 1, (4,))``, hand
                  velocity (x ``max_speed`` m/s) + gripper (> 0 close), for
                  ``velocity_steps`` physics steps (default 24 = 0.1 s).
    tutor action  ``Dict(point, gaze, feedback, demo)`` -- see
                  :mod:`hri.scenes.channels`; referents are the
                  objects then the bins; ``demo = a + 1`` makes the scene's
                  demonstrator guide the arm through skill a's via-points
                  (minimum-jerk, tremor), in both action modes.
    robot obs     ``ee`` (3,) hand position; ``gripper`` (1,) opening m;
                  ``joints`` (7,) rad; ``holding`` (0 nothing, i+1 object
                  i); ``objects`` (n, 3) centres; ``object_features`` (n, 4)
                  ``[r, g, b, shape id]``; ``bins`` (m, 3) centres;
                  ``state`` (2+n,) int, a discrete summary for tabular
                  learners: ``[hand (0 elsewhere, 1+k ready to grasp
                  object k, 1+n+j over bin j), holding, in which bin each
                  object is (0 none, 1+j)]``;
                  ``point``/``gaze`` (n_tutors, 7) ``[active, origin (3),
                  direction (3)]``; ``feedback`` (n_tutors,);
                  ``demonstrated``; ``last_action`` (0 none, a+1)
    tutor obs     privileged, as in every social scene (see
                  :class:`hri.scenes.base.SocialScene`): target referent,
                  optimal skills, phase, goal, positions
    ============  =========================================================

Tasks
    ``pick-place-v0`` (``task="pick_place"``): put ``target`` (default the
    first object) into ``destination`` (default the first bin).
    ``sort-v0`` (``task="sort"``): every object into the bin of its shape:
    boxes -> bin 0, cylinders and discs -> bin 1, spheres and capsules ->
    bin 2 (with two bins, all round objects -> bin 1); in any order.

Rewards
    Shared by all agents. ``reward="dense"`` (default): +1 per object put
    where it belongs, -0.01 per step; ``"sparse"``: 1 when the task is done.

Phases
    ``infos[agent]["phase"]`` = ``4 j + p``: step p (reach, grasp,
    transport, release) of subgoal j, ``4 n`` when done (pick-and-place: 0-3,
    then 4 = ``retreat``/done). Recorded demonstrations (:func:`record_demo`)
    are labelled ``reach``, ``grasp``, ``transport``, ``release``,
    ``retreat``.

Infos
    As in every social scene, plus ``infos["robot"]["demo_path"]``:
    ``(n_ticks, 4)`` hand position and finger opening at 60 Hz during a
    demonstration made this step (empty otherwise).

Velocity mode, demonstrations and the tutors
    The base class's demo channel is discrete (``demo = a + 1``). In both
    modes a demonstration is continuous: the scene's demonstrator guides the
    hand through skill a's via-points (minimum-jerk, varied timing, tremor)
    for ``skill_steps`` physics steps, and the robot gets the path it was
    moved along in ``demo_path`` (a velocity learner's targets: row
    differences x 60 Hz). The base class judges discrete robot actions, so
    in velocity mode the tutors see (``last_action``,
    ``last_action_optimal``) the skill the velocity command is recognised as
    (:func:`~hri.scenes.tabletop.velocity.recognise_skill`).

Whole demonstrations
    :func:`record_demo` guides a whole pick-and-place outside the step loop
    and returns a :class:`Demonstration` (hand pose, fingers, joints,
    ground-truth phases at 60 Hz); :func:`demo_arrays` gives
    ``(n_steps, 16)`` + ``(n_steps,)``.

Version history
    v0: initial release.
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils import parallel_to_aec

from hri.scenes.spec import SceneFactory
from hri.scenes.tabletop.demo import (
    Demonstration,
    Demonstrator,
    demo_arrays,
    load_demos,
    record_demo,
    save_demos,
)
from hri.scenes.tabletop.errors import ModelFileError, PhysicsError, TabletopError
from hri.scenes.tabletop.motion import PHASES
from hri.scenes.tabletop.scene import TabletopOptions, TabletopScene

__all__ = [
    "PHASES",
    "Demonstration",
    "Demonstrator",
    "ModelFileError",
    "PhysicsError",
    "TabletopError",
    "TabletopOptions",
    "TabletopScene",
    "demo_arrays",
    "env",
    "load_demos",
    "parallel_env",
    "pick_place_v0",
    "raw_env",
    "record_demo",
    "save_demos",
    "sort_v0",
]


def parallel_env(**options: Any) -> TabletopScene:
    """The tabletop scene, Parallel API."""
    return TabletopScene(**options)


def raw_env(**options: Any):
    """The tabletop scene as an AEC env (PettingZoo's converter)."""
    return parallel_to_aec(parallel_env(**options))


env = raw_env  # parallel_to_aec already applies the order-enforcing wrapper

sort_v0 = SceneFactory(
    TabletopScene,
    {"task": "sort", "max_cycles": 60},
    "Sort every object into the bin of its shape (boxes, cylinders, round ones), with a Panda in pybullet.",
)
pick_place_v0 = SceneFactory(
    TabletopScene, {}, "Pick an object up and put it into a bin, with a Panda in pybullet."
)
