"""Held-out recordings, set B: demonstration generators the segmenter was not built on.

Provenance: written on 2026-12-16 by an engineer who was asked not to read
``agents/imitation/`` (the segmenter and our own generators) and to label the
phases as a human annotator would; only numpy. ``benchmarks/segmentation_heldout.py``
scores the segmenter on them. Set B was not looked at while the segmenter was changed: it is the held-out figure.

Held-out demonstration generators, set 2 (numpy only).

Each generator ``g(n_demos=10, seed=0) -> (features, phases, meta)`` returns
per-demo float arrays (n_steps, n_features), per-sample int phase ids 0..K-1 in
order of occurrence, and meta with position_dims, rate_hz, phase_names, tol
(~100 ms in samples, >= 1), feature_names and units.  Each demonstrator has a
speed factor drawn from U(0.7, 1.4), so durations span about 2x.

Shared labelling rule (a human annotator's): a boundary is placed at the onset
of the next phase's action; a still pause between two movements belongs to the
phase that precedes it, unless the generator's docstring names a discrete event
(gripper closing, pen contact, ...) as the boundary.
"""

import numpy as np


def _s(kind, n, rng):
    """Progress 0 -> 1 over n samples (first sample excluded, last is 1)."""
    t = np.arange(1, n + 1) / n

    def mj(u):
        return (lambda c: 10 * c**3 - 15 * c**4 + 6 * c**5)(np.clip(u, 0, 1))

    if kind == "bell":
        return mj(t)
    if kind == "trap":  # trapezoidal velocity, 25 % ramps
        a, v = 0.25, 1 / 0.75
        return np.where(
            t < a,
            0.5 * v * t**2 / a,
            np.where(t < 1 - a, v * (t - a / 2), 1 - 0.5 * v * (1 - t) ** 2 / a),
        )
    if kind == "asym":  # early velocity peak, long homing-in
        u = np.linspace(0, 1, 1001)
        c = np.cumsum(u * (1 - u) ** 3)
        return np.interp(t, u, c / c[-1])
    if kind == "accel":  # still accelerating at the end (a strike)
        return t**2
    if kind == "hes":  # hesitant: stops part-way, then goes on
        m, f = rng.uniform(0.35, 0.65), rng.uniform(0.2, 0.35)
        t1 = (1 - f) / 2
        return np.where(t < t1, m * mj(t / t1), m + (1 - m) * mj((t - t1 - f) / t1))
    if kind == "over":  # overshoot by 5-15 %, then settle back
        o, t1 = rng.uniform(0.05, 0.15), 0.75
        return np.where(t < t1, (1 + o) * mj(t / t1), 1 + o - o * mj((t - t1) / (1 - t1)))
    raise ValueError(kind)


class _B:
    """Builds one demo from segments: positions, state columns, labels."""

    def __init__(self, p0, st0, hz, sp, rng):
        self.p = [np.asarray(p0, float)[None]]
        self.st = [np.asarray(st0, float)[None]]
        self.lab = [np.zeros(1, int)]
        self.hz, self.sp, self.rng = hz, sp, rng

    def n(self, sec):  # samples for a nominal duration at this demonstrator's speed
        return max(2, int(round(sec * self.sp * self.hz)))

    last = property(lambda self: self.p[-1][-1])
    size = property(lambda self: sum(len(a) for a in self.p))

    def path(self, seg, lab, st=None):
        k = len(seg)
        st = self.st[-1][-1] if st is None else np.asarray(st, float)
        st = np.broadcast_to(st, (k, self.st[0].shape[1])) if st.ndim < 2 else st
        self.p.append(np.asarray(seg, float))
        self.st.append(np.array(st, float))
        self.lab.append(np.full(k, lab))

    def move(self, target, sec, lab, kind="bell", st=None):
        k = self.n(sec)
        a = self.last
        self.path(a + _s(kind, k, self.rng)[:, None] * (np.asarray(target, float) - a), lab, st)

    def hold(self, sec, lab, st=None):
        self.path(np.repeat(self.last[None], self.n(sec), 0), lab, st)

    def out(self):
        return np.hstack([np.vstack(self.p), np.vstack(self.st)]), np.concatenate(self.lab)


def _meta(hz, names, pos_dims, feat, units, **kw):
    return dict(
        position_dims=list(pos_dims),
        rate_hz=float(hz),
        phase_names=list(names),
        tol=max(1, int(round(0.1 * hz))),
        feature_names=feat,
        units=units,
        **kw,
    )


def _dropouts(X, cols, rng, per_s, max_len, hz):
    """Tracking lost: the listed columns hold their last value for a few samples."""
    for _ in range(rng.poisson(per_s * len(X) / hz)):
        s = int(rng.integers(1, len(X) - 1))
        X[s : s + int(rng.integers(1, max_len + 1)), cols] = X[s - 1, cols]


def stack_two_blocks(n_demos: int = 10, seed: int = 0):
    """Stack block A on a target spot, then block B on A. 100 Hz, metres, 3-D
    hand position + binary gripper (1 = closed). Min-jerk (bell) sub-movements,
    white noise 1 mm, still dwells before every grasp and release.

    Phases: reach_A, carry_A, reach_B, carry_B, retreat. Boundaries are the
    gripper events: a carry starts at the sample where the gripper closes for
    the final time on its block (so the dwell after closing and the lift are in
    the carry) and ends when it opens (the next reach / retreat starts there, so
    the lift-off from the placed block belongs to the following phase). In about
    20 % of demos (at least one when n_demos >= 3) the grasp of B fails: the
    gripper closes, lifts 1.5 cm, the block slips, the gripper opens, the hand
    re-adjusts by a few mm and re-grasps. The annotator labels the whole fumble
    as part of reach_B; carry_B starts at the second closure."""
    rng, hz, feats, labs = np.random.default_rng(seed), 100, [], []
    names = ["reach_A", "carry_A", "reach_B", "carry_B", "retreat"]
    n_re = max(1, int(round(0.2 * n_demos))) if n_demos >= 3 else 0
    regrasp = set(rng.choice(n_demos, n_re, replace=False).tolist()) if n_re else set()
    for i in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        home = np.array([0.30, 0.0, 0.30]) + rng.normal(0, 0.01, 3)
        A = np.array([rng.uniform(0.35, 0.55), rng.uniform(-0.25, -0.10), 0.025])
        B = np.array([rng.uniform(0.35, 0.55), rng.uniform(0.10, 0.25), 0.025])
        T = np.array([rng.uniform(0.55, 0.65), rng.uniform(-0.05, 0.05), 0.025])
        up = np.array([0, 0, rng.uniform(0.08, 0.12)])
        b = _B(home, [0], hz, sp, rng)
        for k, (blk, z_place) in enumerate([(A, 0.025), (B, 0.075)]):
            r, c = 2 * k, 2 * k + 1
            if k == 1:  # lift off block A (gripper just opened)
                b.move(b.last + up, 0.5, r, st=[0])
            b.move(blk + up, 1.1, r, st=[0])
            b.move(blk, 0.6, r)
            b.hold(rng.uniform(0.1, 0.4), r)
            if k == 1 and i in regrasp:  # failed grasp, labelled as reach_B
                b.hold(0.25, r, st=[1])
                b.move(blk + [0, 0, 0.015], 0.35, r)
                b.hold(0.2, r, st=[0])
                blk = blk + np.r_[rng.uniform(-0.01, 0.01, 2), 0]
                b.move(blk, 0.45, r)
                b.hold(rng.uniform(0.2, 0.4), r)
            tgt = np.r_[T[:2], z_place]
            b.hold(rng.uniform(0.15, 0.35), c, st=[1])
            b.move(blk + up, 0.6, c)
            b.move(tgt + up, 1.3, c)
            b.move(tgt, 0.6, c)
            b.hold(rng.uniform(0.1, 0.3), c)
        b.hold(rng.uniform(0.1, 0.3), 4, st=[0])
        b.move(b.last + up, 0.5, 4)
        b.move(home, 1.2, 4)
        X, y = b.out()
        X[:, :3] += rng.normal(0, 0.001, (len(X), 3))
        feats.append(X), labs.append(y)
    return (
        feats,
        labs,
        _meta(
            hz,
            names,
            range(3),
            ["x", "y", "z", "gripper_closed"],
            ["m", "m", "m", "binary"],
            regrasp_demos=sorted(regrasp),
        ),
    )


def handover_to_person(n_demos: int = 10, seed: int = 0):
    """Pick an object up and hand it to a person; kinesthetic teaching of a
    7-joint arm. 250 Hz, 7 joint angles in rad (encoder-quantised to 2*pi/4096)
    + grip force [N] + wrist force magnitude [N] (continuous, quantised 0.1 N).
    Trapezoidal joint-space velocity profiles, no pauses between phases.

    Phases: reach, transport, offer, retract. reach ends at the onset of the
    grip-force rise (the still grasp-closing interval belongs to transport);
    transport ends when the arm comes to rest at the offer pose; offer covers
    the wait for the person, their pull (wrist force rises, the arm yields a
    little) and the release, and ends when the grip force reaches zero; retract
    is the return home, starting immediately."""
    rng, hz, feats, labs = np.random.default_rng(seed), 250, [], []
    names = ["reach", "transport", "offer", "retract"]
    q = 2 * np.pi / 4096
    for _ in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        home = np.array([0, -0.6, 0, -2.0, 0, 1.5, 0.8]) + rng.normal(0, 0.03, 7)
        pre = home + np.array([0.5, 0.4, 0.1, 0.6, 0.0, -0.3, 0.2]) + rng.normal(0, 0.05, 7)
        grasp = pre + np.array([0, 0.15, 0, 0.1, 0, 0.05, 0]) + rng.normal(0, 0.01, 7)
        offer = home + np.array([-0.6, 0.5, -0.2, 0.9, 0.3, -0.5, -0.4]) + rng.normal(0, 0.08, 7)
        F, W = rng.uniform(8, 15), rng.uniform(2, 4)  # grip force, object weight
        pull = rng.uniform(4, 8)
        b = _B(home, [0, 0], hz, sp, rng)
        b.move(pre, 1.3, 0, "trap")
        b.move(grasp, 0.5, 0, "trap")
        k = b.n(0.25)
        b.path(np.repeat(grasp[None], k, 0), 1, np.c_[np.linspace(0, F, k + 1)[1:], np.zeros(k)])
        k = b.n(1.6)
        seg = grasp + _s("trap", k, rng)[:, None] * (offer - grasp)
        b.path(seg, 1, np.c_[np.full(k, F), W * np.clip(np.arange(1, k + 1) / (0.2 * k), 0, 1)])
        b.hold(rng.uniform(0.3, 1.5), 2)  # waiting for the person
        k = b.n(rng.uniform(0.3, 0.9))  # person pulls, arm yields
        u = _s("bell", k, rng)[:, None]
        yld = np.zeros(7)
        yld[[1, 3]] = rng.uniform(0.01, 0.03, 2)
        b.path(offer + u * yld, 2, np.c_[np.full(k, F), W + (pull - W) * u[:, 0]])
        k = b.n(0.2)  # release
        u = np.linspace(0, 1, k + 1)[1:]
        b.path(np.repeat(b.last[None], k, 0), 2, np.c_[F * (1 - u), pull * (1 - u)])
        b.move(home, 1.5, 3, "trap", st=[0, 0])
        X, y = b.out()
        X[:, :7] = np.round((X[:, :7] + rng.normal(0, 1e-4, (len(X), 7))) / q) * q
        X[:, 7:] = np.round(np.maximum(X[:, 7:] + rng.normal(0, 0.2, (len(X), 2)), 0), 1)
        feats.append(X), labs.append(y)
    return (
        feats,
        labs,
        _meta(
            hz,
            names,
            range(7),
            [f"q{j}" for j in range(1, 8)] + ["grip_force", "wrist_force"],
            ["rad"] * 7 + ["N", "N"],
        ),
    )


def press_button_sequence(n_demos: int = 10, seed: int = 0):
    """Press three of six panel buttons in a demo-specific order with a
    fingertip. 1 kHz, mm, 3-D fingertip position (panel surface at z = 0) +
    contact force [N] (continuous). Transits have an asymmetric velocity
    profile (fast start, long homing-in) or, in ~30 % of transits, a hesitant
    one with a mid-movement pause. White noise 0.3 mm plus occasional marker
    outliers (10-30 mm jumps of single samples, ~1 per second).

    Phases: to_button_1, press_1, to_button_2, press_2, to_button_3, press_3,
    retreat. A transit includes the hover dwell above its button; a press starts
    at the onset of the descent from hover height and ends when the fingertip
    is back at hover height; retreat returns to the start point."""
    rng, hz, feats, labs = np.random.default_rng(seed), 1000, [], []
    names = [
        "to_button_1",
        "press_1",
        "to_button_2",
        "press_2",
        "to_button_3",
        "press_3",
        "retreat",
    ]
    for _ in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        off = rng.uniform(-20, 20, 2)
        grid = np.array([(x, y) for x in (0, 60, 120) for y in (0, 60)], float) + off
        start = np.array([60, -150, 120]) + rng.normal(0, 5, 3)
        hov = rng.uniform(30, 50)
        b = _B(start, [0], hz, sp, rng)
        for k, j in enumerate(rng.choice(6, 3, replace=False)):
            tgt = np.r_[grid[j] + rng.normal(0, 1.5, 2), hov]
            dist = np.linalg.norm(tgt - b.last)
            b.move(tgt, 0.45 + 0.004 * dist, 2 * k, "hes" if rng.random() < 0.3 else "asym")
            b.hold(rng.uniform(0.1, 0.4), 2 * k)
            p = 2 * k + 1
            b.move(np.r_[tgt[:2], 1.0], 0.25, p)
            b.move(np.r_[tgt[:2], -rng.uniform(2.5, 3.5)], 0.08, p)
            b.hold(rng.uniform(0.08, 0.2), p)
            b.move(np.r_[tgt[:2], 1.0], 0.06, p)
            b.move(tgt, 0.25, p)
        b.move(start, 1.0, 6, "asym")
        X, y = b.out()
        X[:, 3] = 2.0 * np.clip(-X[:, 2], 0, None) + rng.normal(0, 0.05, len(X))
        X[:, :3] += rng.normal(0, 0.3, (len(X), 3))
        out = np.flatnonzero(rng.random(len(X)) < 0.001)
        X[out, rng.integers(0, 3, len(out))] += rng.choice([-1, 1], len(out)) * rng.uniform(
            10, 30, len(out)
        )
        feats.append(X), labs.append(y)
    return feats, labs, _meta(hz, names, range(3), ["x", "y", "z", "force"], ["mm"] * 3 + ["N"])


def _hermite(pts, cusp, ks):
    """Piecewise cubic Hermite through pts; zero tangent at ends and cusps."""
    pts = np.asarray(pts, float)
    m = np.zeros_like(pts)
    m[1:-1] = (pts[2:] - pts[:-2]) / 2
    m[list(cusp)] = 0
    segs = []
    for j, k in enumerate(ks):
        u = (np.arange(1, k + 1) / k)[:, None]
        segs.append(
            (2 * u**3 - 3 * u**2 + 1) * pts[j]
            + (u**3 - 2 * u**2 + u) * m[j]
            + (-2 * u**3 + 3 * u**2) * pts[j + 1]
            + (u**3 - u**2) * m[j + 1]
        )
    return segs


def write_cursive_it(n_demos: int = 10, seed: int = 0):
    """Write the word "it" in cursive on a tablet. 200 Hz, cm, 2-D pen tip
    (reported in hover too) + pen pressure (continuous 0..1, 1/1024 steps; 0
    when the pen is up). Slant, size and speed vary per writer; positions are
    quantised to the tablet resolution (0.005 cm) after 0.004 cm white noise.

    Phases: approach, letter_i, letter_t, dot_i, cross_t, withdraw. approach is
    the pen-up transit to the start point and ends at pen contact. The i / t
    boundary is the baseline point (lowest point) of the ligature after the i's
    down-stroke. letter_t ends at the pen lift. Each pen-up transit belongs to
    the mark it leads to: dot_i starts at the lift after the t and covers the
    transit and the dot; cross_t starts at the lift after the dot; withdraw
    starts at the lift after the cross."""
    rng, hz, feats, labs = np.random.default_rng(seed), 200, [], []
    names = ["approach", "letter_i", "letter_t", "dot_i", "cross_t", "withdraw"]
    for _ in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        h, sl, v = rng.uniform(0.8, 1.3), rng.uniform(0.1, 0.4), rng.uniform(4, 7) / sp
        o = rng.uniform(2, 8, 2)

        def T(p, o=o, h=h, sl=sl):  # bound now: one writer's slant, size and offset
            return o + h * np.c_[
                np.asarray(p)[..., 0] + sl * np.asarray(p)[..., 1], np.asarray(p)[..., 1]
            ].reshape(np.shape(p))

        base = rng.uniform(0.45, 0.7)
        b = _B(T([-1.5, -1.0]), [0], hz, 1.0, rng)
        b.move(T([0, 0]), 0.6 * sp, 0)
        pts = T(
            [
                [0, 0],
                [0.35, 0.55],
                [0.55, 1.0],
                [0.6, 0.4],
                [0.75, 0.0],
                [1.1, 0.9],
                [1.35, 2.0],
                [1.35, 1.0],
                [1.45, 0.1],
                [1.8, 0.35],
                [2.1, 0.6],
            ]
        )
        ks = [
            max(3, int(round(hz * np.linalg.norm(pts[j + 1] - pts[j]) / v)))
            for j in range(len(pts) - 1)
        ]
        segs = _hermite(pts, [2, 6], ks)
        n_i = sum(ks[:4])
        stroke = np.vstack(segs)
        N, r = len(stroke), max(2, int(0.02 * hz))
        env = np.minimum(1, np.minimum(np.arange(1, N + 1) / r, (N - np.arange(N)) / r))
        pr = env * (base + 0.1 * np.sin(2 * np.pi * 1.3 * np.arange(N) / hz + rng.uniform(0, 6)))
        b.path(stroke[:n_i], 1, pr[:n_i, None])
        b.path(stroke[n_i:], 2, pr[n_i:, None])
        for lab, a, z in [(3, [0.6, 1.6], [0.62, 1.58]), (4, [1.0, 1.35], [1.8, 1.45])]:
            b.move(T(a), 0.35 * sp, lab, st=[0])
            k = b.n(0.08 if lab == 3 else np.linalg.norm(np.subtract(z, a)) * h / v + 0.02)
            u = np.linspace(0, 1, k + 2)[1:-1]
            b.path(
                T(a) + _s("bell", k, rng)[:, None] * (T(z) - T(a)),
                lab,
                (base * np.sin(np.pi * u) ** 0.5)[:, None],
            )
        b.move(T([3.0, -0.5]), 0.5 * sp, 5, st=[0])
        X, y = b.out()
        X[:, :2] = np.round((X[:, :2] + rng.normal(0, 0.004, (len(X), 2))) / 0.005) * 0.005
        X[:, 2] = np.round(np.clip(X[:, 2], 0, 1) * 1024) / 1024
        feats.append(X), labs.append(y)
    return feats, labs, _meta(hz, names, range(2), ["x", "y", "pressure"], ["cm", "cm", "1"])


def sweep_crumbs(n_demos: int = 10, seed: int = 0):
    """Sweep crumbs across a table into a dustpan whose lip is at x = 0, then
    tap the brush off over the pan. 15 Hz camera tracking, cm, 3-D brush
    position + binary bristle contact. White noise 0.3 cm; the tracker drops
    out (~0.3 per second, 1-6 samples) and then repeats the last position.
    The approach overshoots; the retreat is hesitant (mid-movement pause).

    Phases: approach, sweep, tap_off, retreat. approach ends at the first
    bristle contact. sweep is ONE phase however many strokes (3-6): contact
    strokes towards the pan plus the lift-and-return between them; it ends when
    the last stroke reaches the pan (brush in the pan, at rest). tap_off starts
    with the lift off the pan floor and covers the dwell over the pan and the
    2-3 taps; it ends at the top of the last tap, where the retreat begins."""
    rng, hz, feats, labs = np.random.default_rng(seed), 15, [], []
    names = ["approach", "sweep", "tap_off", "retreat"]
    for _ in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        rest = np.array([30, -30, 25]) + rng.normal(0, 2, 3)
        yy, far = rng.uniform(-5, 5), rng.uniform(30, 40)
        b = _B(rest, [0], hz, sp, rng)
        b.move([far, yy, 4], 1.3, 0, "over")
        b.move([far, yy, 0.5], 0.4, 0)
        ns = int(rng.integers(3, 7))
        xs = np.linspace(far, 12, ns)
        for j in range(ns):
            if j:
                b.move([b.last[0] + 6, yy, 4], 0.35, 1, st=[0])
                b.move([xs[j], yy + rng.normal(0, 1), 0.5], 0.3, 1)
            xe = -3 if j == ns - 1 else xs[j] - rng.uniform(10, 15)
            b.move([xe, b.last[1], 0.5], 0.55, 1, "asym", st=[1])
        b.hold(rng.uniform(0.1, 0.3), 1)
        b.move([-6, yy, 10], 0.45, 2, st=[0])
        b.hold(rng.uniform(0.2, 0.6), 2)
        for _t in range(int(rng.integers(2, 4))):
            b.move([-6, yy, 6.5], 0.15, 2, st=[0])
            b.path(b.last[None], 2, [1])
            b.move([-6, yy, 10], 0.15, 2, st=[0])
        b.move(rest, 1.8, 3, "hes")
        X, y = b.out()
        X[:, :3] += rng.normal(0, 0.3, (len(X), 3))
        _dropouts(X, slice(0, 3), rng, 0.3, 6, hz)
        feats.append(X), labs.append(y)
    return (
        feats,
        labs,
        _meta(hz, names, range(3), ["x", "y", "z", "contact"], ["cm"] * 3 + ["binary"]),
    )


def hammer_nail(n_demos: int = 10, seed: int = 0):
    """Pick up a hammer, aim at a nail, drive it in with 3-7 strikes, put the
    hammer back. 500 Hz, 6-D hand pose: x, y, z in mm and roll, pitch, yaw in
    degrees, + binary grip + accelerometer magnitude [g] (continuous, ~1 g with
    impact spikes). Bell reach, overshooting move to the nail with 1-3 small
    aiming corrections, slow wind-ups and accelerating down-swings ending at
    impact, trapezoidal return. White noise 0.2 mm / 0.2 deg / 0.02 g.

    Phases: reach_hammer, aim, strike, put_down. aim starts when the grip
    closes on the hammer (the dwell before closing is reach_hammer). strike
    starts at the onset of the first wind-up and is ONE phase for all strikes,
    including the rebounds, the short settles between strikes and the pause
    after the last one. put_down starts when the hand moves away from the nail
    and includes lowering the hammer, opening the grip and the move home."""
    rng, hz, feats, labs = np.random.default_rng(seed), 500, [], []
    names = ["reach_hammer", "aim", "strike", "put_down"]
    for _ in range(n_demos):
        sp = rng.uniform(0.7, 1.4)
        home = np.r_[rng.normal([0, -300, 250], 10), rng.normal(0, 3, 3)]
        ham = np.r_[rng.normal([250, -200, 40], 10), 0, 0, 90 + rng.normal(0, 5)]
        nail = np.r_[rng.normal([300, 100, 80], 10), rng.normal(0, 3), -5, 90 + rng.normal(0, 5)]
        b = _B(home, [0, 1], hz, sp, rng)
        b.move(ham, 1.2, 0)
        b.hold(rng.uniform(0.1, 0.3), 0)
        b.hold(0.1, 1, st=[1, 1])
        b.move(ham + [0, 0, 150, 0, 0, 0], 0.6, 1, "trap")
        b.move(nail + [0, 0, 60, 0, 0, 0], 1.2, 1, "over")
        for _c in range(int(rng.integers(1, 4))):
            b.move(b.last + np.r_[rng.normal(0, 4, 3), rng.normal(0, 1.5, 3)], 0.25, 1)
            b.hold(rng.uniform(0.05, 0.2), 1)
        impacts, z = [], nail[2]
        for _strike in range(int(rng.integers(3, 8))):
            up = np.r_[0, 0, rng.uniform(60, 100), 0, rng.uniform(25, 45), 0]
            b.move(np.r_[nail[:2], z, nail[3:]] + up, 0.3, 2)
            b.move(np.r_[nail[:2], z, nail[3:]], 0.1, 2, "accel")
            impacts.append(b.size - 1)
            z -= rng.uniform(2, 5)
            b.move(np.r_[nail[:2], z + 10, nail[3:]], 0.08, 2)
            b.hold(rng.uniform(0.05, 0.2), 2)
        b.hold(rng.uniform(0.1, 0.3), 2)
        b.move(ham + [0, 0, 100, 0, 0, 0], 1.0, 3, "trap")
        b.move(ham, 0.5, 3, "trap")
        b.hold(0.15, 3, st=[0, 1])
        b.move(home, 1.0, 3)
        X, y = b.out()
        t = np.arange(len(X))
        for s in impacts:
            d = (t - s) / hz
            X[:, 7] += np.where(
                d >= 0,
                rng.uniform(20, 40)
                * np.exp(-np.clip(d, 0, None) / 0.005)
                * np.abs(np.cos(2 * np.pi * 150 * d)),
                0,
            )
        X[:, [0, 1, 2, 3, 4, 5, 7]] += rng.normal(0, 1, (len(X), 7)) * [
            0.2,
            0.2,
            0.2,
            0.2,
            0.2,
            0.2,
            0.02,
        ]
        feats.append(X), labs.append(y)
    return (
        feats,
        labs,
        _meta(
            hz,
            names,
            range(6),
            ["x", "y", "z", "roll", "pitch", "yaw", "grip", "accel"],
            ["mm"] * 3 + ["deg"] * 3 + ["binary", "g"],
        ),
    )


GENERATORS = {
    f.__name__: f
    for f in (
        stack_two_blocks,
        handover_to_person,
        press_button_sequence,
        write_cursive_it,
        sweep_crumbs,
        hammer_nail,
    )
}


if __name__ == "__main__":
    for name, fn in GENERATORS.items():
        (F, L, m), F2 = fn(10, 0), fn(10, 0)[0]
        K = len(m["phase_names"])
        assert len(F) == len(L) == 10 and all(
            np.array_equal(a, c) for a, c in zip(F, F2, strict=False)
        ), name
        nf = F[0].shape[1]
        assert set(m["position_dims"]) < set(range(nf)) and m["tol"] >= 1, name
        assert len(m["feature_names"]) == nf == len(m["units"]), name
        for X, y in zip(F, L, strict=False):
            assert X.ndim == 2 and X.shape == (len(y), nf) and X.dtype == float, name
            assert np.isfinite(X).all() and y.dtype.kind == "i", name
            assert y[0] == 0 and y[-1] == K - 1 and set(np.diff(y)) <= {0, 1}, name
        n, seg = (
            [len(X) for X in F],
            np.array([np.bincount(y, minlength=K) for y in L]) / m["rate_hz"],
        )
        print(
            f"{name:22s} {m['rate_hz']:6.0f} Hz  nf={nf}  K={K}  tol={m['tol']:3d}  "
            f"steps {min(n)}-{max(n)}  dur {min(n) / m['rate_hz']:.1f}-{max(n) / m['rate_hz']:.1f} s  "
            f"min phase {seg.min():.2f} s"
            + (f"  regrasp {m['regrasp_demos']}" if "regrasp_demos" in m else "")
        )
    print("ok")
