"""The tabletop scene: a Panda, objects, bins and tutor avatars in pybullet."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from pydantic import Field

from hri.errors import OptionError
from hri.scenes.actions import check_box
from hri.scenes.base import Oracle, SceneOptions, SocialScene, robot_id
from hri.scenes.tabletop.arm import GRIPPER_OPEN
from hri.scenes.tabletop.avatar import TutorAvatar
from hri.scenes.tabletop.body import AvatarBody
from hri.scenes.tabletop.demo import Demonstrator
from hri.scenes.tabletop.layout import BINS, OBJECTS, TUTOR_SPOTS, sample_layout, shape_category
from hri.scenes.tabletop.motion import PHASES, execute_joint
from hri.scenes.tabletop.skills import CARRY_Z, PREGRASP_DZ, SkillSet
from hri.scenes.tabletop.velocity import VelocityController, recognise_skill
from hri.scenes.tabletop.world import DEFAULT_MODEL_ROOT, TabletopWorld

__all__ = ["TabletopOptions", "TabletopScene"]

MAX_OBJECTS = len(OBJECTS)
STEP_COST = 0.01
SHAPE_IDS = {"box": 0, "cylinder": 1, "sphere": 2, "capsule": 3}
AT_TOL = 0.03  # hand within this of a skill's goal counts as "there" (m)


class TabletopOptions(SceneOptions):
    n_tutors: int = Field(1, ge=0, le=len(TUTOR_SPOTS), description="tutors across the table (0-3)")
    n_objects: int = Field(4, ge=3, le=MAX_OBJECTS, description="objects on the table (3-6)")
    n_bins: int = Field(2, ge=2, le=len(BINS), description="bins on the table (2-3)")
    task: Literal["pick_place", "sort"] = Field(
        "pick_place",
        description="'pick_place': one object into one bin; 'sort': every object into its shape's bin",
    )
    target: str | None = Field(
        None, description="the object to put away, e.g. 'red cube' (default: the first)"
    )
    destination: str | None = Field(
        None, description="the bin it goes into, e.g. 'brown bin' (default: the first)"
    )
    action_mode: Literal["skills", "velocity"] = Field(
        "skills",
        description="'skills': Discrete skills run by IK; 'velocity': Box(4) hand velocity + gripper",
    )
    skill_steps: int = Field(240, ge=40, le=2400, description="physics steps (1/240 s) per skill")
    velocity_steps: int = Field(24, ge=4, le=240, description="physics steps per velocity action")
    max_speed: float = Field(
        0.3, gt=0, le=1.0, description="velocity mode: hand speed per unit action (m/s)"
    )
    reward: Literal["sparse", "dense"] = Field(
        "dense",
        description="'sparse': 1 when the task is done; 'dense': +1 per object put away, -0.01 per step",
    )
    model_root: str = Field(
        DEFAULT_MODEL_ROOT, description="folder holding franka_panda/panda.urdf"
    )
    render_width: int = Field(320, ge=32, le=1920, description="rgb_array image width (px)")
    render_height: int = Field(240, ge=32, le=1080, description="rgb_array image height (px)")
    max_cycles: int = Field(
        40, ge=1, le=1_000_000, description="steps before the episode is truncated"
    )


class TabletopScene(SocialScene):
    """Pick-and-place on a table; see :mod:`hri.scenes.tabletop` for the full spec."""

    metadata = {**SocialScene.metadata, "name": "tabletop"}
    Options = TabletopOptions
    options: TabletopOptions
    dim = 3
    extent = 2.0

    def __init__(self, options: TabletopOptions | None = None, **kwargs: Any) -> None:
        super().__init__(options, **kwargs)
        o = self.options
        self.object_names = [s.name for s in OBJECTS[: o.n_objects]]
        self.bin_names = [s.name for s in BINS[: o.n_bins]]
        if o.task == "sort" and (o.target is not None or o.destination is not None):
            raise OptionError(
                "target and destination apply to task='pick_place'; 'sort' puts every object away"
            )
        self.target_index = self._index(o.target, self.object_names, "target")
        self.destination_index = self._index(o.destination, self.bin_names, "destination")
        if o.task == "pick_place":
            self.subgoals = [(self.target_index, self.destination_index)]
        else:
            self.subgoals = [
                (i, shape_category(spec, o.n_bins)) for i, spec in enumerate(OBJECTS[: o.n_objects])
            ]
        self.skills = SkillSet(self.object_names, self.bin_names)
        self.n_robot_actions = len(self.skills)
        self.n_referents = o.n_objects + o.n_bins
        self.max_subgoals = len(self.subgoals)
        #: phase 4 j + p: step p (reach, grasp, transport, release) of subgoal j; 4 n: done
        self.max_phases = 4 * len(self.subgoals) + 1
        self.world = TabletopWorld(o.model_root)  # owns a DIRECT client from here to close()
        self.avatars: list[TutorAvatar] = []
        self.demonstrator = Demonstrator()
        self._velocity = VelocityController(o.max_speed, o.velocity_steps)
        self._demo_path = np.zeros((0, 4))

    @staticmethod
    def _index(name: str | None, names: list[str], key: str) -> int:
        if name is None:
            return 0
        if name not in names:
            raise OptionError(f"{key}={name!r} is not in this scene; choose one of {names}")
        return names.index(name)

    # -- spaces ---------------------------------------------------------------
    def _robot_action_space(self) -> spaces.Space:
        if self.options.action_mode == "velocity":
            return spaces.Box(-1.0, 1.0, (4,), np.float32)
        return super()._robot_action_space()

    def _robot_world_space(self) -> dict[str, spaces.Space]:
        ext, n, m = self.extent, self.options.n_objects, self.options.n_bins
        return {
            "ee": spaces.Box(-ext, ext, (3,), np.float32),
            "gripper": spaces.Box(0.0, GRIPPER_OPEN, (1,), np.float32),
            "joints": spaces.Box(-4.0, 4.0, (7,), np.float32),
            "holding": spaces.Discrete(n + 1),
            "objects": spaces.Box(-ext, ext, (n, 3), np.float32),
            "object_features": spaces.Box(0.0, 3.0, (n, 4), np.float32),
            "bins": spaces.Box(-ext, ext, (m, 3), np.float32),
            "state": spaces.MultiDiscrete([1 + n + m, n + 1] + [m + 1] * n),
        }

    # -- world ----------------------------------------------------------------
    def _make_world(self, rng: np.random.Generator) -> None:
        o = self.options
        obj_xy, bin_xy = sample_layout(rng, o.n_objects, o.n_bins)
        yaw = rng.uniform(-np.pi, np.pi, o.n_objects)
        self.world.build(obj_xy, yaw, bin_xy)
        self.avatars = [TutorAvatar(self.world.p, TUTOR_SPOTS[i]) for i in range(o.n_tutors)]
        self.world.step(60)  # let the objects settle on the table
        self.demonstrator = Demonstrator()
        self._demo_path = np.zeros((0, 4))
        self._n_done = int(self._done_mask().sum())
        self._velocity.reset(self.world)

    def _tutor_body(self, i: int) -> AvatarBody:
        return AvatarBody(self.avatars[i])

    def _after_step(self) -> None:
        """The avatars show the rays the robot perceives this step."""
        seen = self.perceived_cues()
        for i, avatar in enumerate(self.avatars):
            avatar.show_rays(seen["point"][i], seen["gaze"][i])

    # -- the robot's actions ----------------------------------------------------
    def _decode_robot_action(self, action: Any) -> tuple[int, Any]:
        """Skills mode: the skill index. Velocity mode: the ``Box(4)`` command, with the
        skill it is recognised as for the tutors' judgement of the robot's last action
        (None: hold still, seen as skill 0)."""
        if self.options.action_mode != "velocity":
            return super()._decode_robot_action(action)
        if action is None:
            return 0, None
        cmd = check_box(robot_id(), action, self.action_space(robot_id()))
        return recognise_skill(self.world, self.skills, cmd), cmd

    def _robot_act(self, command: Any) -> float:
        world, o = self.world, self.options
        self._demo_path = np.zeros((0, 4))
        if o.action_mode == "skills":
            execute_joint(world, self.skills.plan(world, command), o.skill_steps)
        elif command is None:  # no command: hold still for one velocity period
            world.step(o.velocity_steps)
        else:
            self._velocity.apply(world, command)
        return self._progress_reward()

    def _demonstrate(self, action: int) -> float:
        """The tutor guides the arm through the skill's via-points (either action mode)."""
        world = self.world
        self._demo_path = self.demonstrator.perform(
            world, self.skills.plan(world, action), self.options.skill_steps, self.np_random
        )
        self._velocity.reset(world)
        return self._progress_reward()

    def _progress_reward(self) -> float:
        n_done = int(self._done_mask().sum())
        newly, self._n_done = n_done - self._n_done, n_done
        if self.options.reward == "sparse":
            return 1.0 if newly > 0 and n_done == len(self.subgoals) else 0.0
        return float(newly) - STEP_COST

    def _info(self, agent: str) -> dict[str, Any]:
        """The base infos; the robot's also carries ``demo_path``.

        ``demo_path``: ``(n_ticks, 4)`` hand position (m) and finger opening
        (m) at every control tick (1/60 s) of a demonstration made this step
        (empty otherwise) -- the continuous demonstration a velocity-mode
        learner can imitate (velocity = difference of rows x 60 Hz).
        """
        info = super()._info(agent)
        if agent == robot_id():
            info["demo_path"] = self._demo_path.copy()
        return info

    def _done_mask(self) -> np.ndarray:
        """``(n_subgoals,)`` bool: which (object, bin) subgoals hold now."""
        return np.array([self.world.in_bin(what, where) for what, where in self.subgoals])

    def _task_done(self) -> bool:
        return bool(self._done_mask().all())

    def current_subgoal(self) -> tuple[int, int]:
        """``(object, bin)`` to work on now (``(-1, -1)`` when every one is done).

        The held object's subgoal if it is still to do, else the pending
        object nearest the hand.
        """
        mask = self._done_mask()
        todo = [j for j in range(len(self.subgoals)) if not mask[j]]
        if not todo:
            return -1, -1
        held = self.held_object()
        for j in todo:
            if self.subgoals[j][0] == held:
                return self.subgoals[j]
        ee = self.world.arm.ee_pose()[0]
        objs = self.world.object_positions()
        j = min(todo, key=lambda j: float(np.linalg.norm(objs[self.subgoals[j][0]][:2] - ee[:2])))
        return self.subgoals[j]

    def task_text(self) -> str:
        """The task in words."""
        if self.options.task == "pick_place":
            what, where = self.subgoals[0]
            return f"put {self.object_names[what]} into {self.bin_names[where]}"
        groups = {
            self.bin_names[j]: [self.object_names[i] for i, w in self.subgoals if w == j]
            for j in range(len(self.bin_names))
        }
        return "sort: " + "; ".join(f"{', '.join(v)} -> {k}" for k, v in groups.items() if v)

    # -- ground truth -----------------------------------------------------------
    def _referent_positions(self) -> np.ndarray:
        return np.concatenate([self.world.object_positions(), self.world.bin_positions()], axis=0)

    def referent_names(self) -> list[str]:
        return self.object_names + self.bin_names

    def _robot_position(self) -> np.ndarray:
        return self.world.arm.ee_pose()[0]

    def held_object(self) -> int:
        """Index of the held object (-1: none)."""
        held = self.world.arm.held
        return -1 if held is None else self.world.objects.index(held)

    def _oracle(self) -> Oracle:
        world, sk = self.world, self.skills
        n = self.options.n_objects
        goal = np.array([[w, n + b] for w, b in self.subgoals], dtype=np.int64)
        optimal = np.zeros(self.n_robot_actions, dtype=bool)
        what, where = self.current_subgoal()
        if what < 0:
            optimal[sk.WAIT] = True
            return Oracle(optimal, -1, 4 * len(self.subgoals), "done", goal)
        base = 4 * self.subgoals.index((what, where))
        ee = world.arm.ee_pose()[0]
        held = self.held_object()
        obj = world.object_positions()[what]
        if held == what:
            bin_xy = world.bin_xy[where]
            if np.linalg.norm(ee[:2] - bin_xy) < AT_TOL and abs(ee[2] - CARRY_Z) < AT_TOL:
                optimal[sk.RELEASE] = True
                phase = "release"
            else:
                optimal[sk.over(where)] = True
                phase = "transport"
            return Oracle(
                optimal, self.options.n_objects + where, base + PHASES.index(phase), phase, goal
            )
        if held >= 0:  # holding the wrong object: let it go
            optimal[sk.RELEASE] = True
            return Oracle(optimal, what, base + PHASES.index("reach"), "reach", goal)
        if obj[2] < -0.1:  # fell off the table: nothing left to do
            optimal[sk.WAIT] = True
            return Oracle(optimal, -1, base + PHASES.index("reach"), "lost", goal)
        above = (
            np.linalg.norm(ee[:2] - obj[:2]) < 0.02 and abs(ee[2] - obj[2] - PREGRASP_DZ) < AT_TOL
        )
        if above:
            optimal[sk.GRASP] = True
            return Oracle(optimal, what, base + PHASES.index("grasp"), "grasp", goal)
        optimal[sk.reach(what)] = True
        return Oracle(optimal, what, base + PHASES.index("reach"), "reach", goal)

    # -- the robot's perception -----------------------------------------------
    def _robot_world_obs(self) -> dict[str, Any]:
        world, ext = self.world, self.extent
        feats = np.array(
            [[*s.rgba[:3], SHAPE_IDS[s.shape]] for s in world.object_specs], dtype=np.float32
        ).reshape(-1, 4)
        return {
            "ee": np.clip(world.arm.ee_pose()[0], -ext, ext).astype(np.float32),
            "gripper": np.clip([world.arm.gripper_width()], 0.0, GRIPPER_OPEN).astype(np.float32),
            "joints": np.clip(world.arm.joint_positions(), -4.0, 4.0).astype(np.float32),
            "holding": self.held_object() + 1,
            "objects": np.clip(world.object_positions(), -ext, ext).astype(np.float32),
            "object_features": feats,
            "bins": world.bin_positions().astype(np.float32),
            "state": self.symbolic_state(),
        }

    def symbolic_state(self) -> np.ndarray:
        """A discrete summary of the robot's world for tabular learners, ``(2 + n_objects,)`` int.

        ``[hand, holding, where_0 .. where_{n-1}]``: ``hand`` is 0 (elsewhere),
        ``1 + k`` (ready to grasp object k: within 2 cm above its grasp point)
        or ``1 + n + j`` (over bin j at carrying height); ``holding`` 0 or
        ``1 + i``; ``where_i`` 0 (not in a bin) or ``1 + j`` (in bin j). It is
        computed from what the robot observes (hand, objects, bins), with the
        same tolerances the oracle uses.
        """
        world = self.world
        n = self.options.n_objects
        ee = world.arm.ee_pose()[0]
        objs = world.object_positions()
        hand = 0
        for k, obj in enumerate(objs):
            if (
                np.linalg.norm(ee[:2] - obj[:2]) < 0.02
                and abs(ee[2] - obj[2] - PREGRASP_DZ) < AT_TOL
            ):
                hand = 1 + k
        for j, xy in enumerate(world.bin_xy):
            if np.linalg.norm(ee[:2] - xy) < AT_TOL and abs(ee[2] - CARRY_Z) < AT_TOL:
                hand = 1 + n + j
        where = [
            next((1 + j for j in range(len(world.bin_xy)) if world.in_bin(i, j)), 0)
            for i in range(n)
        ]
        return np.array([hand, self.held_object() + 1, *where], dtype=np.int64)

    # -- rendering and lifetime -----------------------------------------------
    def _render_rgb(self) -> np.ndarray:
        from hri.scenes.tabletop.render import render_rgb

        return render_rgb(self)

    def _render_ansi(self) -> str:
        from hri.scenes.tabletop.render import render_ansi

        return render_ansi(self)

    def close(self) -> None:
        """Disconnect this scene's pybullet client."""
        self.world.close()
        self._world_ready = False

    def __del__(self) -> None:  # a forgotten close() must not leak a physics server
        world = getattr(self, "world", None)
        if world is not None:
            try:
                world.close()
            except Exception:  # noqa: BLE001 - interpreter shutdown may have torn pybullet down
                pass
