"""Outside-style demonstration generators, written independently of the scenes' recorders.

Each generator makes a :class:`DemoSet`: demonstrations of one task as a
person would give them to some other lab's recorder -- its own units, its own
sampling rate, its own noise and its own number of phases -- with the true
phase of every sample, for scoring a segmenter. None of them imports a scene
or shares code with ``hri.scenes``; they exist so that the segmenter is
measured on data it was not built around.

| generator | task | rate | columns (units) | phases |
| --- | --- | --- | --- | --- |
| :func:`pick_place` | pick an object, put it in a bin | 20 Hz | hand x, y, z (m), gripper opening (0..1) | 5: reach, grasp, transport, release, retreat |
| :func:`via_points` | planar reach through 3 via-points, overlapping submovements | 100 Hz | x, y (mm) | 4 strokes |
| :func:`letters` | write the letter "H" with a pen | 50 Hz | x, y (cm), pen pressure (0..1) | 5: stroke, air, stroke, air, stroke |
| :func:`assembly` | pick a peg, carry, pause to align, insert slowly, let go | 30 Hz | x, y, z (m), gripper width (mm) | 7 |
| :func:`stirring` | approach a pot, stir 3-5 turns, withdraw | 25 Hz | x, y, z (m) | 3 |

Every movement follows a minimum-jerk time course along its path; phase
durations vary log-normally between demonstrations; the hand trembles (AR(1)
noise) and the sensors add white noise. Object, bin, via-point, letter and
pot positions vary between demonstrations. Boundaries are where the
generator switched from one phase to the next (the middle of the overlap of two
submovements for :func:`via_points`). ``make_set(name, n, seed)`` calls one by name;
``GENERATORS`` lists them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "GENERATORS",
    "DemoSet",
    "assembly",
    "baseline_features",
    "letters",
    "make_set",
    "pick_place",
    "stirring",
    "via_points",
]


@dataclass
class DemoSet:
    """Demonstrations of one task with their true phases.

    ``demos[i]`` is ``(n_steps_i, n_features)``, ``phases[i]`` is ``(n_steps_i,)``
    int (0 .. ``n_phases - 1``, non-decreasing); ``position_dims`` are the
    columns that are positions (the others are state such as a gripper);
    ``context[i]`` holds the task parameters of demonstration ``i`` (e.g. the
    object's and the bin's positions), in the same units as the columns.
    """

    name: str
    demos: list[np.ndarray]
    phases: list[np.ndarray]
    rate_hz: float
    feature_names: tuple[str, ...]
    position_dims: tuple[int, ...]
    phase_names: tuple[str, ...]
    context: list[dict[str, np.ndarray]] = field(default_factory=list)

    @property
    def n_phases(self) -> int:
        return len(self.phase_names)

    def boundaries(self) -> list[list[int]]:
        """Per demonstration, the indices where a new phase starts (0 excluded)."""
        return [(np.flatnonzero(np.diff(p)) + 1).tolist() for p in self.phases]

    def tolerance(self, seconds: float = 0.15) -> int:
        """``seconds`` in samples at this set's rate (at least 1)."""
        return max(1, int(round(seconds * self.rate_hz)))


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s**3 - 15 * s**4 + 6 * s**5


class _Recorder:
    """Accumulates samples of one demonstration at ``rate`` Hz."""

    def __init__(self, rng: np.random.Generator, rate: float, tremor: float, corr: float) -> None:
        self.rng, self.rate, self.tremor, self.corr = rng, rate, tremor, corr
        self.rows: list[np.ndarray] = []
        self.labels: list[int] = []
        self._ar: np.ndarray | None = None

    def _n(self, seconds: float) -> int:
        return max(2, int(round(seconds * self.rate)))

    def _shake(self, pos: np.ndarray) -> np.ndarray:
        d = pos.shape[1]
        if self._ar is None:
            self._ar = np.zeros(d)
        out = np.empty_like(pos)
        scale = self.tremor * np.sqrt(1 - self.corr**2)
        for t in range(len(pos)):
            self._ar = self.corr * self._ar + self.rng.normal(0.0, scale, d)
            out[t] = pos[t] + self._ar
        return out

    def move(self, path: Callable[[np.ndarray], np.ndarray], seconds: float, state, phase: int):
        """``path(u)`` maps progress u in [0, 1] to positions ``(n, d)``; ``state`` is a
        constant or a function of progress giving the state columns ``(n, k)``."""
        n = self._n(seconds)
        s = np.arange(1, n + 1) / n
        u = _min_jerk(s)
        pos = self._shake(path(u))
        st = (
            state(s)
            if callable(state)
            else np.broadcast_to(np.atleast_1d(state), (n, len(np.atleast_1d(state))))
        )
        self.rows.append(np.column_stack([pos, st]) if st.shape[1] else pos)
        self.labels.extend([phase] * n)

    def arrays(self, sensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = np.concatenate(self.rows)
        X = X + self.rng.normal(0.0, 1.0, X.shape) * sensor
        return X, np.array(self.labels, dtype=np.int64)


def _line(a: np.ndarray, b: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    return lambda u: a + u[:, None] * (b - a)


def _bezier(a: np.ndarray, c: np.ndarray, b: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """Quadratic Bezier from ``a`` to ``b`` pulled toward ``c`` (one smooth sweep)."""
    return lambda u: (
        ((1 - u) ** 2)[:, None] * a + (2 * u * (1 - u))[:, None] * c + (u**2)[:, None] * b
    )


def _stay(p: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    return lambda u: np.broadcast_to(p, (len(u), len(p))).copy()


def _ramp(a: float, b: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda s: (a + (b - a) * _min_jerk(s))[:, None]


def _dur(rng: np.random.Generator, nominal: float, spread: float = 0.2) -> float:
    return float(nominal * np.exp(rng.normal(0.0, spread)))


def _spawn(n: int, seed: int) -> list[np.random.Generator]:
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


def pick_place(n: int = 20, seed: int = 0) -> DemoSet:
    """Pick-and-place at 20 Hz: hand x, y, z (m) and gripper opening (1 open, ~0.3 on the object)."""
    demos, phases, context = [], [], []
    for rng in _spawn(n, seed):
        home = np.array([0.40, 0.0, 0.40]) + rng.normal(0, 0.02, 3)
        obj = np.array([rng.uniform(0.35, 0.65), rng.uniform(-0.30, 0.0), 0.03])
        bin_ = np.array([rng.uniform(0.35, 0.65), rng.uniform(0.10, 0.30), 0.08])
        width = rng.uniform(0.25, 0.4)
        rec = _Recorder(rng, 20.0, tremor=0.002, corr=0.8)
        over = obj + np.array([0, 0, 0.15])
        rec.move(_bezier(home, over, obj), _dur(rng, 1.4), 1.0, 0)
        rec.move(_stay(obj), _dur(rng, 0.6), _ramp(1.0, width), 1)
        mid = (obj + bin_) / 2 + np.array([0, 0, 0.25])
        rec.move(_bezier(obj, mid, bin_), _dur(rng, 1.6), width, 2)
        rec.move(_stay(bin_), _dur(rng, 0.5), _ramp(width, 1.0), 3)
        rec.move(_bezier(bin_, bin_ + np.array([0, 0, 0.2]), home), _dur(rng, 1.3), 1.0, 4)
        X, p = rec.arrays(np.array([0.0005, 0.0005, 0.0005, 0.01]))
        demos.append(X)
        phases.append(p)
        context.append({"object": obj, "bin": bin_, "home": home})
    return DemoSet(
        "pick_place",
        demos,
        phases,
        20.0,
        ("x", "y", "z", "gripper"),
        (0, 1, 2),
        ("reach", "grasp", "transport", "release", "retreat"),
        context,
    )


def via_points(n: int = 20, seed: int = 0) -> DemoSet:
    """Planar reaching through three via-points at 100 Hz, in millimetres, no state column.

    Four submovements (minimum-jerk, 0.5-0.9 s each) that overlap, as in
    Flash & Hogan's superposition model: the next starts when the current one
    is 70-85 % done, so the hand slows at a via-point without stopping. The
    boundary is the middle of the overlap.
    """
    template = np.array([[0.0, 0.0], [120.0, 80.0], [200.0, -20.0], [300.0, 60.0], [380.0, 0.0]])
    demos, phases, context = [], [], []
    for rng in _spawn(n, seed):
        pts = template + rng.normal(0, 10.0, template.shape) + rng.normal(0, 30.0, 2)
        rate = 100.0
        durs = [_dur(rng, 0.7) for _ in range(4)]
        starts = [0.0]
        for k in range(3):
            starts.append(starts[-1] + durs[k] * rng.uniform(0.70, 0.85))
        total = starts[-1] + durs[-1]
        t = np.arange(int(round(total * rate))) / rate
        pos = np.broadcast_to(pts[0], (len(t), 2)).copy()
        for k in range(4):
            s = np.clip((t - starts[k]) / durs[k], 0.0, 1.0)
            pos += _min_jerk(s)[:, None] * (pts[k + 1] - pts[k])
        cuts = [(starts[k + 1] + starts[k] + durs[k]) / 2 for k in range(3)]
        labels = np.searchsorted(np.array(cuts), t, side="right").astype(np.int64)
        rec = _Recorder(rng, rate, tremor=0.4, corr=0.9)
        X = rec._shake(pos) + rng.normal(0.0, 0.2, pos.shape)
        demos.append(X)
        phases.append(labels)
        context.append({"via_points": pts})
    return DemoSet(
        "via_points",
        demos,
        phases,
        100.0,
        ("x", "y"),
        (0, 1),
        ("stroke_0", "stroke_1", "stroke_2", "stroke_3"),
        context,
    )


def letters(n: int = 20, seed: int = 0) -> DemoSet:
    """The letter "H" at 50 Hz: pen x, y (cm) and pressure (0 in the air, about 0.6 on paper).

    Phases: left stem, pen-up move, right stem, pen-up move, crossbar. The
    pressure ramps over the first and last 0.1 s of each stroke.
    """
    demos, phases, context = [], [], []
    for rng in _spawn(n, seed):
        h = rng.uniform(3.0, 6.0)
        w = h * rng.uniform(0.5, 0.8)
        origin = rng.uniform(0, 10, 2)
        slant = rng.normal(0, 0.1)

        def at(x, y, origin=origin, slant=slant, w=w, h=h):
            return origin + np.array([x * w + slant * y * h, y * h])

        press = rng.uniform(0.5, 0.7)
        rec = _Recorder(rng, 50.0, tremor=0.02, corr=0.8)

        def stroke(s, press=press):
            edge = np.minimum(1.0, np.minimum(s, 1 - s + 1e-9) / 0.12)
            return (press * edge)[:, None]

        rec.move(_line(at(0, 1), at(0, 0)), _dur(rng, 0.7), stroke, 0)
        rec.move(_bezier(at(0, 0), at(0.5, 1.3), at(1, 1)), _dur(rng, 0.6), 0.0, 1)
        rec.move(_line(at(1, 1), at(1, 0)), _dur(rng, 0.7), stroke, 2)
        rec.move(_bezier(at(1, 0), at(0.5, 0.3), at(0, 0.5)), _dur(rng, 0.6), 0.0, 3)
        rec.move(_line(at(0, 0.5), at(1, 0.5)), _dur(rng, 0.6), stroke, 4)
        X, p = rec.arrays(np.array([0.005, 0.005, 0.01]))
        X[:, 2] = np.maximum(X[:, 2], 0.0)  # a pressure sensor reads no negative force
        demos.append(X)
        phases.append(p)
        context.append({"origin": origin, "height": np.array(h)})
    return DemoSet(
        "letters",
        demos,
        phases,
        50.0,
        ("x", "y", "pressure"),
        (0, 1),
        ("left_stem", "air_0", "right_stem", "air_1", "crossbar"),
        context,
    )


def assembly(n: int = 20, seed: int = 0) -> DemoSet:
    """Peg-in-hole at 30 Hz: hand x, y, z (m) and gripper width (mm, 80 open).

    Phases: reach the peg, grasp, carry over the hole, pause to align (the hand
    still, 0.4-1.2 s), insert (a slow 4 cm descent), release, retreat.
    """
    demos, phases, context = [], [], []
    for rng in _spawn(n, seed):
        home = np.array([0.3, 0.0, 0.35]) + rng.normal(0, 0.02, 3)
        peg = np.array([rng.uniform(0.4, 0.6), rng.uniform(-0.25, -0.05), 0.05])
        hole = np.array([rng.uniform(0.4, 0.6), rng.uniform(0.05, 0.25), 0.04])
        above = hole + np.array([0, 0, 0.04])
        grip = rng.uniform(18.0, 24.0)
        rec = _Recorder(rng, 30.0, tremor=0.0015, corr=0.85)
        rec.move(_bezier(home, peg + np.array([0, 0, 0.12]), peg), _dur(rng, 1.2), 80.0, 0)
        rec.move(_stay(peg), _dur(rng, 0.5), _ramp(80.0, grip), 1)
        rec.move(
            _bezier(peg, (peg + above) / 2 + np.array([0, 0, 0.2]), above), _dur(rng, 1.5), grip, 2
        )
        rec.move(_stay(above), rng.uniform(0.4, 1.2), grip, 3)
        rec.move(_line(above, hole), _dur(rng, 1.0), grip, 4)
        rec.move(_stay(hole), _dur(rng, 0.4), _ramp(grip, 80.0), 5)
        rec.move(_bezier(hole, hole + np.array([0, 0, 0.25]), home), _dur(rng, 1.2), 80.0, 6)
        X, p = rec.arrays(np.array([0.0003, 0.0003, 0.0003, 0.2]))
        demos.append(X)
        phases.append(p)
        context.append({"peg": peg, "hole": hole, "home": home})
    return DemoSet(
        "assembly",
        demos,
        phases,
        30.0,
        ("x", "y", "z", "gripper_mm"),
        (0, 1, 2),
        ("reach", "grasp", "carry", "align", "insert", "release", "retreat"),
        context,
    )


def stirring(n: int = 20, seed: int = 0) -> DemoSet:
    """Stirring at 25 Hz: spoon x, y, z (m), no state column.

    Phases: approach (down into the pot), stir (3-5 turns of a 4 cm circle at
    a steady pace), withdraw (up and away).
    """
    demos, phases, context = [], [], []
    for rng in _spawn(n, seed):
        start = np.array([0.3, -0.2, 0.35]) + rng.normal(0, 0.03, 3)
        pot = np.array([rng.uniform(0.4, 0.6), rng.uniform(-0.1, 0.1), 0.08])
        r = rng.uniform(0.03, 0.05)
        turns = int(rng.integers(3, 6))
        period = _dur(rng, 0.9, 0.1)
        phase0 = rng.uniform(0, 2 * np.pi)
        entry = pot + r * np.array([np.cos(phase0), np.sin(phase0), 0.0])
        rec = _Recorder(rng, 25.0, tremor=0.002, corr=0.8)
        rec.move(
            _bezier(start, entry + np.array([0, 0, 0.2]), entry), _dur(rng, 1.2), np.zeros(0), 0
        )
        # stirring: a steady angular speed, not min-jerk; the spoon's height bobs a little
        n_stir = max(2, int(round(turns * period * 25.0)))
        ang = phase0 + 2 * np.pi * turns * np.arange(1, n_stir + 1) / n_stir
        circle = pot + np.column_stack([r * np.cos(ang), r * np.sin(ang), 0.005 * np.sin(3 * ang)])
        rec.rows.append(rec._shake(circle))
        rec.labels.extend([1] * n_stir)
        end = circle[-1]
        away = np.array([0.3, 0.2, 0.35]) + rng.normal(0, 0.03, 3)
        rec.move(_bezier(end, end + np.array([0, 0, 0.2]), away), _dur(rng, 1.1), np.zeros(0), 2)
        X, p = rec.arrays(np.array([0.0005, 0.0005, 0.0005]))
        demos.append(X)
        phases.append(p)
        context.append({"pot": pot})
    return DemoSet(
        "stirring",
        demos,
        phases,
        25.0,
        ("x", "y", "z"),
        (0, 1, 2),
        ("approach", "stir", "withdraw"),
        context,
    )


GENERATORS: dict[str, Callable[[int, int], DemoSet]] = {
    "pick_place": pick_place,
    "via_points": via_points,
    "letters": letters,
    "assembly": assembly,
    "stirring": stirring,
}


def make_set(name: str, n: int = 20, seed: int = 0) -> DemoSet:
    """The demonstration set of generator ``name`` (a key of ``GENERATORS``)."""
    if name not in GENERATORS:
        raise ValueError(f"unknown generator {name!r}; expected one of {sorted(GENERATORS)}")
    return GENERATORS[name](n, seed)


def baseline_features(demo: np.ndarray, position_dims: tuple[int, ...]) -> np.ndarray:
    """``(n_steps, 1 + 2k)`` hand-made features for a change-point baseline, standardised.

    Log speed of the position columns, then every other column and its rate
    (central differences): the three simple features the issue's ruptures
    baseline used.
    """
    pos = list(position_dims)
    rest = [c for c in range(demo.shape[1]) if c not in pos]
    speed = np.linalg.norm(np.gradient(demo[:, pos], axis=0), axis=1)
    cols = [np.log(speed + 1e-3 * (speed.max() + 1e-12))]
    cols += [demo[:, c] for c in rest] + [np.gradient(demo[:, c]) for c in rest]
    F = np.column_stack(cols)
    sd = F.std(axis=0)
    return (F - F.mean(axis=0)) / np.where(sd > 1e-12, sd, 1.0)
