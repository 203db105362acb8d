"""Held-out recordings, set A: demonstration generators the segmenter was not built on.

Provenance: written on 2026-12-16 by an engineer who was asked not to read
``agents/imitation/`` (the segmenter and our own generators) and to label the
phases as a human annotator would; only numpy. ``benchmarks/segmentation_heldout.py``
scores the segmenter on them. Set A was then used while fixing the segmenter (so it is a development set now); set B was scored only after.

Held-out demonstration generators for scoring a segmenter (written blind to it).

Each generator ``fn(n_demos=10, seed=0) -> (features, phases, meta)``:
  features  list of (n_steps, n_features) float64 arrays, one per demonstration
  phases    list of (n_steps,) int64 arrays, true phase 0..K-1 in temporal order
  meta      {"position_dims", "rate_hz", "phase_names", "tol", "feature_names", "units"}
``tol`` is the boundary tolerance in samples (about 90 ms).  Columns not in
``position_dims`` are state columns (gripper, force, pressure, torque).
Phase labels follow the construction of each trajectory, i.e. what an annotator
watching a video would mark; each docstring states the convention.
"""

import numpy as np


# ----------------------------------------------------------------- helpers
def _n(dur, rate):
    return max(2, int(round(dur * rate)))


def _prof(n, kind="minjerk", ramp=0.25):
    """Normalised 0->1 path profile over n samples (excludes the start sample)."""
    t = np.arange(1, n + 1) / n
    if kind == "minjerk":  # bell-shaped speed
        return 10 * t**3 - 15 * t**4 + 6 * t**5
    if kind == "trap":  # trapezoidal speed
        v = 1.0 / (1.0 - ramp)
        return np.where(
            t < ramp,
            0.5 * v * t**2 / ramp,
            np.where(t <= 1 - ramp, v * (t - ramp / 2), 1 - 0.5 * v * (1 - t) ** 2 / ramp),
        )
    return t  # constant speed


def _move(p0, p1, n, kind="minjerk", bump=None, ramp=0.25):
    s = _prof(n, kind, ramp)
    p = np.asarray(p0, float) + np.outer(s, np.asarray(p1, float) - p0)
    if bump is not None:  # curved path (e.g. lift over table)
        p = p + np.outer(np.sin(np.pi * s), bump)
    return p


def _hold(p, n):
    return np.tile(np.asarray(p, float), (n, 1))


def _step(n, a, b, frac):
    """State a for the first frac*n samples then b (binary gripper switch)."""
    k = int(round(frac * n))
    return np.r_[np.full(k, a, float), np.full(n - k, b, float)]


def _first_order(n, a, b, start, tau):
    """Continuous state relaxing from a to b from sample `start`, time constant tau samples."""
    i = np.arange(n) - start
    return np.where(i < 0, a, b + (a - b) * np.exp(-np.maximum(i, 0) / max(tau, 1e-9)))


def _person(rng):
    """Duration multiplier: a fast, a medium and a slow demonstrator, plus day-to-day spread."""
    return rng.choice([0.8, 1.0, 1.45]) * rng.uniform(0.92, 1.08)


def _spikes(x, cols, rng, p, lo, hi, max_len=1):
    """Occasional outliers (marker swaps, tracking jumps, EMI) on the given columns."""
    x = x.copy()
    for i in np.flatnonzero(rng.random(len(x)) < p):
        c = rng.choice(cols)
        x[i : i + rng.integers(1, max_len + 1), c] += rng.choice([-1, 1]) * rng.uniform(lo, hi)
    return x


def _drift(n, rate, amp, rng, dims):
    """Slow drift: linear trend plus a slow sinusoid per column."""
    t = np.arange(n) / rate
    T = max(t[-1], 1e-9)
    a = rng.uniform(-amp, amp, dims)
    b = rng.uniform(-amp, amp, dims) * 0.4
    per = rng.uniform(4, 15, dims)
    ph = rng.uniform(0, 2 * np.pi, dims)
    return np.outer(t / T, a) + b * np.sin(2 * np.pi * t[:, None] / per + ph)


def _smooth(x, sigma):
    k = np.exp(-0.5 * (np.arange(-int(4 * sigma), int(4 * sigma) + 1) / sigma) ** 2)
    k /= k.sum()
    h = len(k) // 2
    xp = np.pad(x, ((h, h), (0, 0)), mode="edge")
    return np.stack([np.convolve(xp[:, j], k, mode="valid") for j in range(x.shape[1])], 1)


def _cat(pieces):
    """pieces: list of (phase, positions (n,d), state (n,) or (n,s))."""
    pos = np.vstack([p for _, p, _ in pieces])
    st = np.concatenate([np.asarray(s, float).reshape(len(p), -1) for _, p, s in pieces])
    lab = np.concatenate([np.full(len(p), k, np.int64) for k, p, _ in pieces])
    return pos, st, lab


def _meta(pos_dims, rate, names, feature_names, units):
    return {
        "position_dims": list(pos_dims),
        "rate_hz": rate,
        "phase_names": list(names),
        "tol": max(1, int(round(0.09 * rate))),
        "feature_names": feature_names,
        "units": units,
    }


# -------------------------------------------------------------- generators
def pick_place_mocap(n_demos: int = 10, seed: int = 0):
    """Pick-and-place, optical motion capture of the hand: 120 Hz, mm, x/y/z + binary gripper.

    Bell-shaped (minimum-jerk) reaches with a lift over the table, still pauses at
    the object and at the target, marker noise (0.3 mm) and occasional marker swaps
    (1-3 sample jumps of 20-60 mm).  Phases: reach, grasp, transport, release, retreat.
    Labelling: reach = from the first sample to the hand coming to rest on the object;
    grasp = the whole still pause (gripper closes somewhere inside it) until the hand
    starts moving again; transport = the movement to the target until rest; release =
    the still pause in which the gripper opens; retreat = the movement away.
    """
    rng, rate = np.random.default_rng(seed), 120
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        home = np.array([0, 0, 150]) + rng.normal(0, 10, 3)
        obj = np.array([rng.uniform(300, 400), rng.uniform(-80, 80), rng.uniform(15, 25)])
        tgt = np.array([rng.uniform(60, 140), rng.uniform(260, 340), rng.uniform(15, 25)])
        nr, ng = _n(rng.uniform(0.9, 1.2) * sp, rate), _n(rng.uniform(0.5, 0.9) * sp, rate)
        nt, nl = _n(rng.uniform(1.1, 1.4) * sp, rate), _n(rng.uniform(0.3, 0.6) * sp, rate)
        nb = _n(rng.uniform(0.8, 1.1) * sp, rate)
        pos, st, lab = _cat(
            [
                (0, _move(home, obj, nr, bump=[0, 0, rng.uniform(30, 60)]), np.zeros(nr)),
                (1, _hold(obj, ng), _step(ng, 0, 1, rng.uniform(0.4, 0.7))),
                (2, _move(obj, tgt, nt, bump=[0, 0, rng.uniform(60, 100)]), np.ones(nt)),
                (3, _hold(tgt, nl), _step(nl, 1, 0, rng.uniform(0.3, 0.6))),
                (4, _move(tgt, home + rng.normal(0, 20, 3), nb, bump=[0, 0, 40]), np.zeros(nb)),
            ]
        )
        pos = _spikes(pos + rng.normal(0, 0.3, pos.shape), [0, 1, 2], rng, 0.003, 20, 60, 3)
        F.append(np.c_[pos, st])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            [0, 1, 2],
            rate,
            ["reach", "grasp", "transport", "release", "retreat"],
            ["x", "y", "z", "gripper"],
            ["mm", "mm", "mm", "0/1"],
        ),
    )


def pouring_arm(n_demos: int = 10, seed: int = 0):
    """Pouring with a 7-DoF arm (kinesthetic teaching): 500 Hz, 7 joint angles in rad + grip force N.

    Trapezoidal joint-space profiles; 14-bit encoder quantisation; force sensor with
    0.15 N noise and 50 Hz mains pickup.  No pause between transport and pour.
    Phases: reach, grasp, transport, pour, return, release, retreat.
    Labelling: grasp = still pause at the bottle (force rises inside it) until the
    lift starts; pour = ONE phase from the start of the wrist (joint 7) tilt, through
    the held tilt (force relaxes as the bottle empties), to the end of tilting back;
    return = carrying the bottle back to its place; release = still pause while the
    force decays; retreat = moving away.
    """
    rng, rate = np.random.default_rng(seed), 500
    scale = np.array([1, 0.6, 0.5, 0.7, 0.4, 0.5, 0.3])
    q0 = np.array([0, -0.6, 0, -2.0, 0, 1.5, 0.8])
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        home = q0 + rng.normal(0, 0.04, 7)
        bot = home + rng.uniform(-0.5, 0.5, 7) * scale
        cup = bot + rng.uniform(-0.4, 0.4, 7) * scale
        cup[6] = bot[6]
        th = rng.uniform(1.6, 2.2)
        tilt = cup + np.r_[np.zeros(5), 0.12, -th]
        f = rng.uniform(12, 18)
        df = rng.uniform(2, 4)
        N = {
            k: _n(d, rate)
            for k, d in dict(
                r=rng.uniform(1.2, 1.8) * sp,
                g=rng.uniform(0.4, 0.8) * sp,
                t=rng.uniform(1.5, 2.0) * sp,
                a=rng.uniform(0.7, 1.0),
                h=rng.uniform(0.8, 2.0),
                b=rng.uniform(0.6, 0.9),
                m=rng.uniform(1.3, 1.8) * sp,
                l=rng.uniform(0.3, 0.6) * sp,
                x=rng.uniform(1.0, 1.5) * sp,
            ).items()
        }
        pour = np.vstack(
            [
                _move(cup, tilt, N["a"], "trap", ramp=0.3),
                _hold(tilt, N["h"]),
                _move(tilt, cup, N["b"], "trap", ramp=0.3),
            ]
        )
        fp = np.r_[
            np.full(N["a"], f), f - df * np.arange(1, N["h"] + 1) / N["h"], np.full(N["b"], f - df)
        ]
        place = bot + rng.normal(0, 0.02, 7)
        pos, st, lab = _cat(
            [
                (0, _move(home, bot, N["r"], "trap"), np.zeros(N["r"])),
                (
                    1,
                    _hold(bot, N["g"]),
                    _first_order(N["g"], 0, f, int(rng.uniform(0.3, 0.5) * N["g"]), 30),
                ),
                (2, _move(bot, cup, N["t"], "trap"), np.full(N["t"], f)),
                (3, pour, fp),
                (4, _move(cup, place, N["m"], "trap"), np.full(N["m"], f - df)),
                (
                    5,
                    _hold(place, N["l"]),
                    _first_order(N["l"], f - df, 0, int(rng.uniform(0.2, 0.4) * N["l"]), 20),
                ),
                (6, _move(place, home + rng.normal(0, 0.05, 7), N["x"], "trap"), np.zeros(N["x"])),
            ]
        )
        q = 2 * np.pi / 2**14
        pos = np.round((pos + rng.normal(0, 1e-4, pos.shape)) / q) * q
        t = np.arange(len(st)) / rate
        st = (
            st
            + rng.normal(0, 0.15, st.shape)
            + 0.2 * np.sin(2 * np.pi * 50 * t + rng.uniform(0, 6))[:, None]
        )
        F.append(np.c_[pos, st])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            range(7),
            rate,
            ["reach", "grasp", "transport", "pour", "return", "release", "retreat"],
            [f"q{i + 1}" for i in range(7)] + ["grip_force"],
            ["rad"] * 7 + ["N"],
        ),
    )


def tablet_square(n_demos: int = 10, seed: int = 0):
    """Drawing a square on a pen tablet: 200 Hz, x/y in integer pixels + raw pen pressure (0..4095).

    The pen hovers in (position reported, pressure 0), draws the four sides in one
    fluent stroke at nearly constant speed (+-12 % wobble, rounded corners of 8-20 px,
    NO stop at the corners), then lifts and hovers away.
    Phases: approach, side1, side2, side3, side4, lift.
    Labelling: side1 starts at pen contact (pressure onset); a side ends at the apex of
    the rounded corner (the point of the path nearest the square's vertex); lift starts
    when the pressure has returned to zero.
    """
    rng, rate = np.random.default_rng(seed), 200
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        L = rng.uniform(220, 380)
        a0 = rng.uniform(-0.17, 0.17)
        c = rng.uniform([600, 400], [1000, 600])
        dirs = [
            np.array([np.cos(a), np.sin(a)])
            for a in a0 + np.array([0, np.pi / 2, np.pi, 1.5 * np.pi]) + rng.normal(0, 0.04, 4)
        ]
        V = [c - L / 2 * (dirs[0] + dirs[1])]
        dense, side = [], []
        for k in range(4):
            lk = L * rng.uniform(0.92, 1.08)
            s = np.arange(0, lk, 0.5)
            dense.append(V[-1] + np.outer(s, dirs[k]))
            side.append(np.full(len(s), k + 1))
            V.append(V[-1] + lk * dirs[k])
        dense, side = np.vstack(dense + [V[-1][None]]), np.r_[np.concatenate(side), 4]
        dense = _smooth(dense, rng.uniform(8, 20) / 0.5 / 2)  # round the corners
        arc = np.r_[0, np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))]
        n = _n(arc[-1] / rng.uniform(350, 650) * sp, rate)
        t = np.arange(n) / rate
        v = (
            1 + 0.12 * np.sin(2 * np.pi * t / rng.uniform(0.4, 0.9) + rng.uniform(0, 6))
        ) * np.clip(np.minimum(t + 1 / rate, t[-1] - t + 1 / rate) / 0.06, 0.05, 1)
        cum = np.cumsum(v)
        cum = (cum - cum[0]) / (cum[-1] - cum[0]) * arc[-1]
        draw = np.stack([np.interp(cum, arc, dense[:, j]) for j in range(2)], 1)
        lab_d = side[np.clip(np.searchsorted(arc, cum), 0, len(side) - 1)]
        ramp = np.clip(np.minimum(np.arange(n) + 1, n - np.arange(n)) / 10, 0, 1)
        pres = (rng.uniform(1500, 2600) + 250 * np.sin(2 * np.pi * t / rng.uniform(1, 3))) * ramp
        start = draw[0] + rng.uniform([-140, -100], [-60, -40])
        na, nl = _n(rng.uniform(0.5, 0.9) * sp, rate), _n(rng.uniform(0.4, 0.7) * sp, rate)
        app = _move(start, draw[0], na)
        lift = _move(draw[-1], draw[-1] + rng.uniform([40, -120], [120, -40]), nl)
        pos = np.vstack([app, draw, lift])
        lab = np.r_[np.zeros(na, np.int64), lab_d, np.full(nl, 5)]
        pr = np.r_[np.zeros(na), pres, np.zeros(nl)]
        pr = np.where(pr > 0, np.clip(np.round(pr + rng.normal(0, 20, len(pr))), 1, 4095), 0)
        pos = np.round(pos + rng.normal(0, 0.4, pos.shape))
        F.append(np.c_[pos, pr])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            [0, 1],
            rate,
            ["approach", "side1", "side2", "side3", "side4", "lift"],
            ["x", "y", "pressure"],
            ["px", "px", "raw"],
        ),
    )


def screwing_suit(n_demos: int = 10, seed: int = 0):
    """Screwing in a screw, arm tracked by an IMU suit: 50 Hz, 6 joint angles rad + wrist torque Nm.

    Minimum-jerk reach that overshoots and corrects in about half the demos; slow
    alignment; 3-6 ratchet turns of the wrist (joint 6: turn forward with torque,
    turn back unloaded, short regrasp); IMU drift (up to 0.04 rad), 0.002 rad
    noise, torque sensor bias drift and EMI spikes.
    Phases: reach, align, screw, retreat.
    Labelling: reach includes any overshoot and correction; align = slow descent onto
    the screw plus any pause after it, until the first wrist turn begins; screw = ALL
    the wrist turns (forward and back) as ONE phase, until the last back-turn ends;
    retreat = moving away.
    """
    rng, rate = np.random.default_rng(seed), 50
    q0 = np.array([0.1, -0.4, 0.9, 0.0, 0.6, 0.0])
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        home = q0 + rng.normal(0, 0.05, 6)
        scr = home + rng.uniform(-0.6, 0.6, 6) * np.array([1, 0.7, 0.7, 0.4, 0.5, 0.2])
        nr = _n(rng.uniform(1.0, 1.4) * sp, rate)
        if rng.random() < 0.5:
            ov = scr + rng.uniform(0.06, 0.12) * (scr - home)
            nc = _n(rng.uniform(0.25, 0.4), rate)
            reach = np.vstack([_move(home, ov, nr), _move(ov, scr, nc)])
        else:
            reach = _move(home, scr, nr)
        al = scr + np.array([0, 0.05, -0.06, 0, 0.04, 0]) * rng.uniform(0.7, 1.3)
        na = _n(rng.uniform(0.8, 1.4) * sp, rate)
        align = _move(scr, al, na)
        if rng.random() < 0.5:
            align = np.vstack([align, _hold(al, _n(rng.uniform(0.3, 0.6), rate))])
        turns, tq, q = [], [], al.copy()
        for i in range(rng.integers(3, 7)):
            th = rng.uniform(1.2, 1.6)
            nf, nb, nh = (
                _n(rng.uniform(0.45, 0.6) * sp, rate),
                _n(rng.uniform(0.3, 0.4) * sp, rate),
                _n(rng.uniform(0.06, 0.14), rate),
            )
            fwd = q + np.r_[0, 0.004, -0.004, 0, 0, th]
            back = fwd - np.r_[0, 0, 0, 0, 0, th]
            turns += [_move(q, fwd, nf), _move(fwd, back, nb), _hold(back, nh)]
            tq += [
                (0.3 + 0.15 * i) * np.sin(np.pi * _prof(nf, "linear")) ** 0.5,
                np.full(nb + nh, 0.05),
            ]
            q = back
        screw = np.vstack(turns)
        nx = _n(rng.uniform(1.0, 1.4) * sp, rate)
        pos, st, lab = _cat(
            [
                (0, reach, np.zeros(len(reach))),
                (1, align, np.zeros(len(align))),
                (2, screw, np.concatenate(tq)),
                (3, _move(q, home + rng.normal(0, 0.05, 6), nx), np.zeros(nx)),
            ]
        )
        n = len(pos)
        pos = pos + _drift(n, rate, 0.04, rng, 6) + rng.normal(0, 0.002, pos.shape)
        st = st + _drift(n, rate, 0.12, rng, 1) + rng.normal(0, 0.03, st.shape)
        st = _spikes(st, [0], rng, 0.003, 0.6, 1.2)
        F.append(np.c_[pos, st])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            range(6),
            rate,
            ["reach", "align", "screw", "retreat"],
            [f"q{i + 1}" for i in range(6)] + ["torque"],
            ["rad"] * 6 + ["Nm"],
        ),
    )


def drawer_vision(n_demos: int = 10, seed: int = 0):
    """Opening a drawer, hand tracked by a depth camera: 30 Hz, x/y/z in m + binary hand-closed flag.

    Bell-shaped reach that overshoots the handle by 2-5 cm and corrects; trapezoidal
    pull; 4 mm tracking noise, single-frame tracking jumps (5-15 cm, 1 % of frames),
    1-2.5 cm slow depth drift, and rare one-frame flicker of the hand-closed classifier.
    Phases: reach, grasp, pull, release, retreat.
    Labelling: reach = until the hand is at rest on the handle after the correction;
    grasp = the still pause (hand closes inside it) until the pull starts; pull = the
    drawer-opening movement until rest; release = still pause in which the hand opens;
    retreat = moving away.
    """
    rng, rate = np.random.default_rng(seed), 30
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        home = np.array([0.15, 0.2, 0.35]) + rng.normal(0, 0.03, 3)
        hdl = np.array([rng.uniform(0.5, 0.6), rng.uniform(-0.1, 0.1), rng.uniform(0.35, 0.55)])
        u = (hdl - home) / np.linalg.norm(hdl - home)
        ov = hdl + rng.uniform(0.02, 0.05) * u
        nr, nc = _n(rng.uniform(0.9, 1.3) * sp, rate), _n(rng.uniform(0.25, 0.4), rate)
        ng, nl = _n(rng.uniform(0.4, 0.9) * sp, rate), _n(rng.uniform(0.3, 0.6) * sp, rate)
        npl, nx = _n(rng.uniform(1.0, 1.6) * sp, rate), _n(rng.uniform(0.8, 1.2) * sp, rate)
        out = hdl - np.array([rng.uniform(0.25, 0.4), 0, 0])
        pos, st, lab = _cat(
            [
                (0, np.vstack([_move(home, ov, nr), _move(ov, hdl, nc)]), np.zeros(nr + nc)),
                (1, _hold(hdl, ng), _step(ng, 0, 1, rng.uniform(0.4, 0.7))),
                (2, _move(hdl, out, npl, "trap", ramp=0.3), np.ones(npl)),
                (3, _hold(out, nl), _step(nl, 1, 0, rng.uniform(0.3, 0.6))),
                (
                    4,
                    _move(out, out + np.array([-0.1, 0.15, 0.15]) + rng.normal(0, 0.03, 3), nx),
                    np.zeros(nx),
                ),
            ]
        )
        n = len(pos)
        pos[:, 0] += np.linspace(0, rng.uniform(0.01, 0.025) * rng.choice([-1, 1]), n)
        pos = _spikes(pos + rng.normal(0, 0.004, pos.shape), [0, 1, 2], rng, 0.01, 0.05, 0.15)
        flick = rng.random(n) < 0.004
        st[flick, 0] = 1 - st[flick, 0]
        F.append(np.c_[pos, st])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            [0, 1, 2],
            rate,
            ["reach", "grasp", "pull", "release", "retreat"],
            ["x", "y", "z", "hand_closed"],
            ["m", "m", "m", "0/1"],
        ),
    )


def wiping_lowrate(n_demos: int = 10, seed: int = 0):
    """Wiping a table, low-rate robot log: 10 Hz, x/y/z in m + contact force N.

    Generated at 100 Hz, smoothed (sigma 0.1 s, so consecutive movements blend with NO
    pauses) and logged every 10th sample with a random phase offset.  2 mm noise,
    0.4 N force noise, force-sensor bias drift.
    Phases: reach, descend, wipe, lift, retreat.
    Labelling: reach = to the planned point above the table; descend = down into
    contact (force builds at the end); wipe = ALL back-and-forth strokes (3-6, drifting
    sideways) as ONE phase; lift = up out of contact (force drops at once); retreat =
    back towards home.  Boundaries are at the planned via points (before smoothing).
    """
    rng, rate, up = np.random.default_rng(seed), 10, 10
    hi = rate * up
    F, P = [], []
    for _ in range(n_demos):
        sp = _person(rng)
        home = np.array([0.3, -0.3, 0.4]) + rng.normal(0, 0.02, 3)
        above = np.array([rng.uniform(0.5, 0.6), rng.uniform(-0.05, 0.05), rng.uniform(0.12, 0.18)])
        cont = above - np.array([0, 0, rng.uniform(0.06, 0.1)])
        f0 = rng.uniform(8, 12)
        nr, nd = _n(rng.uniform(1.5, 2.2) * sp, hi), _n(rng.uniform(0.6, 0.9) * sp, hi)
        ts, k = rng.uniform(0.7, 1.1) * sp, rng.integers(3, 7)
        nw = _n(ts * k, hi)
        tw = np.arange(1, nw + 1) / hi
        amp = rng.uniform(0.1, 0.18)
        wipe = cont + np.c_[0.03 * tw / ts, amp * np.sin(2 * np.pi * tw / ts), np.zeros(nw)]
        fw = f0 + 1.5 * np.sin(4 * np.pi * tw / ts) + rng.normal(0, 0.3)
        nl, nx = _n(rng.uniform(0.6, 0.8) * sp, hi), _n(rng.uniform(1.2, 1.8) * sp, hi)
        lifted = wipe[-1] + np.array([0, 0, 0.1])
        pos, st, lab = _cat(
            [
                (0, _move(home, above, nr), np.zeros(nr)),
                (1, _move(above, cont, nd), f0 * np.clip((_prof(nd, "linear") - 0.8) / 0.2, 0, 1)),
                (2, wipe, fw),
                (3, _move(wipe[-1], lifted, nl), _first_order(nl, fw[-1], 0, 0, 5)),
                (4, _move(lifted, home + rng.normal(0, 0.03, 3), nx), np.zeros(nx)),
            ]
        )
        pos = _smooth(pos, 0.1 * hi)
        o = rng.integers(up)
        pos, st, lab = pos[o::up], st[o::up], lab[o::up]
        n = len(pos)
        pos = pos + rng.normal(0, 0.002, pos.shape)
        st = st + np.linspace(0, rng.uniform(-0.8, 0.8), n)[:, None] + rng.normal(0, 0.4, st.shape)
        F.append(np.c_[pos, st])
        P.append(lab)
    return (
        F,
        P,
        _meta(
            [0, 1, 2],
            rate,
            ["reach", "descend", "wipe", "lift", "retreat"],
            ["x", "y", "z", "force"],
            ["m", "m", "m", "N"],
        ),
    )


GENERATORS = {
    fn.__name__: fn
    for fn in (
        pick_place_mocap,
        pouring_arm,
        tablet_square,
        screwing_suit,
        drawer_vision,
        wiping_lowrate,
    )
}


if __name__ == "__main__":
    for name, fn in GENERATORS.items():
        F, P, m = fn()
        K = len(m["phase_names"])
        for f, p in zip(F, P, strict=False):
            assert f.ndim == 2 and len(f) == len(p) and np.isfinite(f).all()
            assert p[0] == 0 and set(np.diff(p)) <= {0, 1} and p[-1] == K - 1, name
        X = np.vstack(F)
        lens = [len(f) for f in F]
        durs = [len(p) / m["rate_hz"] for p in P]
        print(f"{name}: {m['rate_hz']} Hz, tol={m['tol']}, {K} phases {m['phase_names']}")
        print(f"  lengths {lens}  ({min(durs):.1f}-{max(durs):.1f} s)")
        print(f"  phase lengths demo0 {np.bincount(P[0]).tolist()}")
        for j, (fn_, u) in enumerate(zip(m["feature_names"], m["units"], strict=False)):
            kind = "pos" if j in m["position_dims"] else "state"
            print(f"  {fn_:>11} [{u:>4}] {kind:>5}: {X[:, j].min():10.3f} .. {X[:, j].max():10.3f}")
