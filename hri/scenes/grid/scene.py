"""The social grid world: rooms, objects, bins, named places, a robot and its tutors."""

from __future__ import annotations

from typing import Literal

import numpy as np
from gymnasium import spaces
from pydantic import Field

from hri.errors import OptionError
from hri.scenes.base import Oracle, SceneOptions, SocialScene
from hri.scenes.grid.floors import generate_floor
from hri.scenes.grid.layout import COLOURS, LAYOUTS, SHAPES
from hri.scenes.grid.moves import ACTIONS, EAST, MOVES, NORTH, PICK, PLACE, SOUTH, WAIT, WEST
from hri.scenes.grid.oracle import GridOracle
from hri.scenes.grid.tasks import Task

__all__ = [
    "ACTIONS",
    "EAST",
    "NORTH",
    "PICK",
    "PLACE",
    "SOUTH",
    "WAIT",
    "WEST",
    "GridOptions",
    "GridScene",
]

STEP_COST = 0.01
MAX_OBJECTS = 6


class GridOptions(SceneOptions):
    layout: Literal["open", "two_rooms", "four_rooms", "generated"] = Field(
        "two_rooms",
        description="the map: 'open' (7x7), 'two_rooms' (11x5), 'four_rooms' (11x11), or "
        "'generated': a floor plan drawn from floor_seed (hri.scenes.grid.floors)",
    )
    floor_seed: int = Field(
        0, ge=0, description="layout='generated': the seed of the floor plan (one per scene)"
    )
    task: Literal["fetch", "put", "sort", "sequence"] = Field(
        "fetch", description="what the robot must do"
    )
    n_objects: int = Field(3, ge=1, le=MAX_OBJECTS, description="objects in the scene")
    target: str | None = Field(
        None, description="fetch/put: the object, e.g. 'red ball' (default: the first)"
    )
    destination: str | None = Field(None, description="put: the container, e.g. 'blue bin'")
    sequence_length: int = Field(
        2, ge=1, le=MAX_OBJECTS, description="sequence: placements in the sequence"
    )
    reward: Literal["sparse", "dense"] = Field(
        "dense", description="'sparse': 1 on success; 'dense': +1 per subgoal, -0.01 per step"
    )
    object_layout: Literal["fixed", "random"] = Field(
        "fixed",
        description="'fixed': objects placed by layout_seed; 'random': by each reset's seed",
    )
    layout_seed: int = Field(0, ge=0, description="seed of the fixed object placement")
    random_start: bool = Field(False, description="start the robot on a random free cell")
    view_radius: float | None = Field(
        None, gt=0, description="robot sees objects within this many cells (None: all)"
    )
    max_cycles: int = Field(
        100, ge=1, le=1_000_000, description="steps before the episode is truncated"
    )


class GridScene(GridOracle, SocialScene):
    """A grid world with rooms; see :mod:`hri.scenes.grid` for the full spec."""

    metadata = {**SocialScene.metadata, "name": "grid"}
    Options = GridOptions
    options: GridOptions
    has_robot_signals = True  # look / ask beside the moves (hri.scenes.robot_signals)

    def __init__(self, options: GridOptions | None = None, **kwargs) -> None:
        super().__init__(options, **kwargs)
        o = self.options
        self.layout = generate_floor(o.floor_seed) if o.layout == "generated" else LAYOUTS[o.layout]
        if o.n_tutors > len(self.layout.tutors):
            raise OptionError(
                f"layout {o.layout!r} has room for at most {len(self.layout.tutors)} tutors, got n_tutors={o.n_tutors}"
            )
        self.width, self.height = self.layout.width, self.layout.height
        self.extent = float(max(self.width, self.height))
        self.object_names = [
            f"{COLOURS[i % 3]} {SHAPES[(i + i // 3) % 3]}" for i in range(o.n_objects)
        ]
        self.object_colour = np.array([i % 3 for i in range(o.n_objects)])
        self.object_shape = np.array([(i + i // 3) % 3 for i in range(o.n_objects)])
        self.place_names = [f"{c} bin" for c in COLOURS] + [
            name for name, _ in self.layout.locations
        ]
        self.place_cells = list(self.layout.bins) + [cell for _, cell in self.layout.locations]
        self.n_bins = len(self.layout.bins)
        self.n_referents = o.n_objects + len(self.place_names)
        self.n_robot_actions = len(ACTIONS)
        self.task = self._compile_task()
        self.max_subgoals = MAX_OBJECTS
        self.max_phases = 2 * MAX_OBJECTS + 1
        # static map: robot walks on floor cells not occupied by a tutor's body
        walls = self.layout.walls()
        self.walkable = ~walls
        for x, y in self.layout.tutors[: o.n_tutors]:
            self.walkable[y, x] = False
        special = set(self.place_cells) | {self.layout.robot}
        self.free_cells = [
            (x, y)
            for y in range(self.height)
            for x in range(self.width)
            if self.walkable[y, x] and (x, y) not in special
        ]
        # objects go where no tutor of the layout can stand, so that the number of tutors
        # (or any option but the layout, n_objects and the seed) never moves them
        spots = set(self.layout.tutors)
        self._object_cells = [c for c in self.free_cells if c not in spots]
        self._dist_cache: dict[tuple[int, int], np.ndarray] = {}
        self._dist_rows: dict[tuple[int, int], list[list[int]]] = {}  # the same, as lists
        self._walk_rows: list[list[bool]] = self.walkable.tolist()
        self._fixed_objects = self._place_objects(np.random.default_rng(o.layout_seed))
        # caches of what depends only on the state they are keyed by (see _oracle, _referent_positions,
        # _robot_world_obs): a step rebuilds only what changed
        self._goal = self._goal_array()
        self._oracle_cache: dict[tuple, Oracle] = {}
        self._place_xy = np.array(self.place_cells, dtype=float) + 0.5
        self._places_obs = np.array(
            [(x, y, k) for k, (x, y) in enumerate(self.place_cells)], dtype=np.float32
        )
        self._refs_key: bytes | None = None
        self._robot_xy_key: bytes | None = None
        self._objects_key: bytes | None = None

    # -- the task -----------------------------------------------------------------
    def _object_index(self, name: str, key: str) -> int:
        if name not in self.object_names:
            raise OptionError(
                f"{key}={name!r} is not an object of this scene; objects: {self.object_names}"
            )
        return self.object_names.index(name)

    def _compile_task(self) -> Task:
        o = self.options
        place_of = {name: i for i, name in enumerate(self.place_names)}
        home = place_of["home"]
        what = self._object_index(o.target, "target") if o.target else 0
        if o.task == "fetch":
            return Task("fetch", ((what, home),), ordered=True)
        if o.task == "put":
            if o.destination is None:
                where = (int(self.object_colour[what]) + 1) % self.n_bins
            elif o.destination in place_of:
                where = place_of[o.destination]
            else:
                raise OptionError(
                    f"destination={o.destination!r} is not a place of this scene; places: {self.place_names}"
                )
            return Task("put", ((what, where),), ordered=True)
        if o.task == "sort":
            return Task(
                "sort",
                tuple((i, int(self.object_colour[i])) for i in range(o.n_objects)),
                ordered=False,
            )
        if o.sequence_length > o.n_objects:
            raise OptionError(
                f"sequence_length={o.sequence_length} needs at least as many objects, got n_objects={o.n_objects}"
            )
        n_places = len(self.place_names)
        return Task(
            "sequence",
            tuple((i, (i + 3) % n_places) for i in range(o.sequence_length)),
            ordered=True,
        )

    def _place_objects(self, rng: np.random.Generator) -> np.ndarray:
        cells = rng.choice(len(self._object_cells), size=self.options.n_objects, replace=False)
        return np.array([self._object_cells[c] for c in cells], dtype=np.int64)

    # -- world state ----------------------------------------------------------------
    def _make_world(self, rng: np.random.Generator) -> None:
        o = self.options
        self.obj_pos = (
            self._fixed_objects.copy() if o.object_layout == "fixed" else self._place_objects(rng)
        )
        taken = {tuple(p) for p in self.obj_pos}
        if o.random_start:
            choices = [c for c in self.free_cells if c not in taken]
            self.robot = np.array(choices[int(rng.integers(len(choices)))], dtype=np.int64)
        else:
            self.robot = np.array(self.layout.robot, dtype=np.int64)
        self.held = -1
        # put-down order, for what lies on top where objects share a cell (-1: never put down)
        self._put_down = [-1] * o.n_objects
        self._put_downs = 0
        self._stack_key: tuple = ()
        self.done_mask = np.zeros(len(self.task.subgoals), dtype=bool)
        self._progress_stale = True  # the first step recomputes progress whatever the action
        self._all_done = False

    def _place_at(self, cell: tuple[int, int]) -> int:
        try:
            return self.place_cells.index(cell)
        except ValueError:
            return -1

    def _subgoal_satisfied(self, j: int) -> bool:
        what, where = self.task.subgoals[j]
        return self.held != what and tuple(self.obj_pos[what]) == self.place_cells[where]

    def _refresh_progress(self) -> int:
        """Recompute which subgoals hold; return how many became newly done."""
        before = sum(self.done_mask.tolist())  # counts on lists: numpy's reductions cost more
        ordered, ok, done = self.task.ordered, True, []
        for j in range(len(self.task.subgoals)):
            ok = (ok or not ordered) and self._subgoal_satisfied(j)  # ordered: all before too
            done.append(ok)
        self.done_mask[:] = done
        self._all_done = all(done)
        return sum(done) - before

    def _robot_act(self, action: int) -> float:
        x, y = self.robot.tolist()
        # progress depends only on the objects' cells and what is held: recompute it only when they change
        changed, self._progress_stale = self._progress_stale, False
        if action in MOVES:
            dx, dy = MOVES[action]
            if self.walkable[y + dy, x + dx]:
                self.robot[:] = (x + dx, y + dy)
                if self.held >= 0:
                    self.obj_pos[self.held] = self.robot
                    changed = True
        elif action == PICK and self.held < 0:
            top = self._top_object((x, y))
            if top >= 0:
                self.held = top
                self._stack_key = self._stacks()
                changed = True
        elif action == PLACE and self.held >= 0 and self._can_drop((x, y)):
            self._put_downs += 1
            self._put_down[self.held] = self._put_downs
            self.held = -1
            self._stack_key = self._stacks()
            changed = True
        newly = self._refresh_progress() if changed else 0
        if self.options.reward == "sparse":
            return 1.0 if self._task_done() and newly > 0 else 0.0
        return float(newly) - STEP_COST

    def _top_object(self, cell: tuple[int, int]) -> int:
        """The object a pick in ``cell`` takes: the one put down there last (objects never
        put down, by index), -1 if none lies there."""
        here = [
            i for i, c in enumerate(self.obj_pos.tolist()) if tuple(c) == cell and i != self.held
        ]
        return max(here, key=lambda i: (self._put_down[i], -i)) if here else -1

    def _stacks(self) -> tuple:
        """What lies on top in each cell that holds several objects (part of the state)."""
        cells: dict[tuple, int] = {}
        for i, c in enumerate(self.obj_pos.tolist()):
            if i != self.held:
                cells[tuple(c)] = cells.get(tuple(c), 0) + 1
        return tuple((cell, self._top_object(cell)) for cell, n in sorted(cells.items()) if n > 1)

    def _can_drop(self, cell: tuple[int, int]) -> bool:
        """Objects go anywhere in a bin or a named place; on bare floor one per cell."""
        if self._place_at(cell) >= 0:
            return True
        others = [
            i for i in range(len(self.obj_pos)) if i != self.held and tuple(self.obj_pos[i]) == cell
        ]
        return not others

    def _task_done(self) -> bool:
        return self._all_done  # done_mask.all(), kept by _refresh_progress

    # -- geometry -----------------------------------------------------------------
    def _referent_positions(self) -> np.ndarray:
        """``(n_referents, 2)`` cell centres, objects then places; read-only, shared until
        an object moves (places never do)."""
        key = self.obj_pos.tobytes()
        if key != self._refs_key:
            self._refs = np.concatenate([self.obj_pos + 0.5, self._place_xy], axis=0)
            self._refs.flags.writeable = False
            self._refs_key = key
        return self._refs

    def referent_names(self) -> list[str]:
        return self.object_names + self.place_names

    def _tutor_body(self, i: int):
        cx, cy = self.layout.tutors[i]
        head = np.array([cx + 0.5, cy + 0.5])
        centre = np.array([self.width / 2, self.height / 2])
        heading = centre - head
        heading /= np.linalg.norm(heading)
        right = np.array([-heading[1], heading[0]])
        hand = head + 0.3 * heading + 0.25 * right
        return hand, head, heading

    def _robot_position(self) -> np.ndarray:
        """``(2,)`` the centre of the robot's cell; read-only, shared until the robot moves."""
        key = self.robot.tobytes()
        if key != self._robot_xy_key:
            self._robot_xy = self.robot + 0.5
            self._robot_xy.flags.writeable = False
            self._robot_xy_key = key
        return self._robot_xy

    # -- the robot's perception ---------------------------------------------------
    def _robot_world_space(self) -> dict[str, spaces.Space]:
        n = self.options.n_objects
        size = float(max(self.width, self.height))
        return {
            "position": spaces.Box(0, size, (2,), np.int64),
            "holding": spaces.Discrete(n + 1),
            "objects": spaces.Box(-1.0, size, (n, 5), np.float32),
            "places": spaces.Box(0.0, size, (len(self.place_cells), 3), np.float32),
        }

    def _visible(self) -> np.ndarray:
        r = self.options.view_radius
        if r is None:
            return np.ones(len(self.obj_pos), dtype=bool)
        return np.linalg.norm(self.obj_pos - self.robot, axis=1) <= r

    def _objects_obs(self) -> np.ndarray:
        """``(n_objects, 5)`` ``[x, y, visible, colour, shape]``, -1 where not visible."""
        # built from lists (small ints, exact in float32): fancy indexing costs more
        rows = zip(
            self._visible().tolist(),
            self.obj_pos.tolist(),
            self.object_colour.tolist(),
            self.object_shape.tolist(),
            strict=True,
        )
        hidden = [-1.0, -1.0, 0.0, -1.0, -1.0]
        return np.array(
            [[x, y, 1.0, c, s] if v else hidden for v, (x, y), c, s in rows],
            dtype=np.float32,
        ).reshape(len(self.obj_pos), 5)

    def _robot_world_obs(self) -> dict:
        # the objects array changes only when an object moves (or, with a view radius, the robot)
        key = self.obj_pos.tobytes()
        if self.options.view_radius is not None:
            key += self.robot.tobytes()
        if key != self._objects_key:
            self._objects = self._objects_obs()
            self._objects_key = key
        return {
            "position": self.robot.copy(),
            "holding": self.held + 1,
            "objects": self._objects.copy(),
            "places": self._places_obs.copy(),
        }

    # -- rendering ----------------------------------------------------------------
    def _render_rgb(self) -> np.ndarray:
        from hri.scenes.grid.render import render_rgb

        return render_rgb(self)

    def _render_ansi(self) -> str:
        from hri.scenes.grid.render import render_ansi

        return render_ansi(self)
