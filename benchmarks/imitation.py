"""Imitation benchmark (issue 10): segmentation of outside-style demonstrations, each figure beside its target.

For every generator of :mod:`agents.imitation.synthetic`, every number of
demonstrations and every seed, one :class:`~agents.imitation.HMMSegmenter`
is fitted told the number of phases and one choosing it; ruptures'
``KernelCPD`` (linear kernel: exact dynamic programming with the L2 cost, as
``Dynp`` with ``model="l2"``) told the true count on three hand-made features
(log speed, the other columns and their rates) is the baseline. Boundary F1
within 0.15 s.

Targets (issue 10): F1 >= 0.95 told the count, >= 0.90 choosing it, and >=
ruptures told the count, on every set; the right number of phases on >= 90 %
of the sets; segmentation fit <= 2 s on 20 demonstrations.

``--tabletop``: the pick-and-place learner of ``agents.tabletop`` on the
scene's own demonstrations (seeds 0..n-1): fit time of segmentation + TP-GMR
beside the old pipeline's (segmentation + one GMR per phase in frames it was
told), the frames found, and success at new object and bin positions with the
target read from a tutor's pointing and gaze (3 steps at the object, 3 at the
bin) as a curve over the pointing noise. Target: >= 95 % over 100 placements
at 0.05 rad.

    python benchmarks/imitation.py                      # seeds 0 1 2, 5/10/20 demos
    python benchmarks/imitation.py --seeds 0 --demos 20
    python benchmarks/imitation.py --sets --tabletop --placements 20 --noise 0.02 0.05 0.1 0.2 0.3
    python benchmarks/imitation.py --plot docs/demonstrations-pick-place.png --sets   # the docs' figure
"""

from __future__ import annotations

import argparse
import logging
import statistics
import time

import numpy as np

from agents.imitation.metrics import boundary_f1
from agents.imitation.segmentation import HMMSegmenter
from agents.imitation.synthetic import GENERATORS, baseline_features, make_set

TARGET_TOLD, TARGET_CHOOSE, TARGET_COUNT, TARGET_FIT_S = 0.95, 0.90, 0.90, 2.0


def _ruptures_f1(ds) -> float | None:
    try:
        import ruptures as rpt
    except ImportError:
        return None
    pred = [
        rpt.KernelCPD(kernel="linear", min_size=2)
        .fit(baseline_features(x, ds.position_dims))
        .predict(n_bkps=ds.n_phases - 1)[:-1]
        for x in ds.demos
    ]
    return boundary_f1(pred, ds.boundaries(), ds.tolerance()).f1


def run(name: str, n_demos: int, seed: int) -> dict:
    ds = make_set(name, n_demos, seed)
    row = {"set": name, "demos": n_demos, "seed": seed, "phases": ds.n_phases}
    for key, told in (("told", ds.n_phases), ("choose", None)):
        t0 = time.process_time()
        seg = HMMSegmenter(n_states=told, random_state=seed, position_dims=ds.position_dims)
        seg.fit(ds.demos)
        row[f"{key}_s"] = time.process_time() - t0
        pred = [seg.boundaries(x) for x in ds.demos]
        row[f"{key}_f1"] = boundary_f1(pred, ds.boundaries(), ds.tolerance()).f1
        row[f"{key}_n"] = seg.n_states_
    row["ruptures_f1"] = _ruptures_f1(ds)
    return row


def plot(path: str, name: str = "pick_place", seed: int = 1, n_demos: int = 10) -> None:
    """Signals of two demonstrations with the true (dashed) and found (solid) boundaries."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = make_set(name, n_demos, seed)
    seg = HMMSegmenter(random_state=seed, position_dims=ds.position_dims).fit(ds.demos)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=False)
    for ax, i in zip(axes, (0, 1), strict=True):
        x = ds.demos[i]
        t = np.arange(len(x)) / ds.rate_hz
        for j, label in enumerate(ds.feature_names):
            col = x[:, j]
            ax.plot(t, (col - col.min()) / (np.ptp(col) or 1.0), label=label, lw=1)
        for b in ds.boundaries()[i]:
            ax.axvline(b / ds.rate_hz, color="k", ls="--", lw=1)
        for b in seg.boundaries(x):
            ax.axvline(b / ds.rate_hz, color="r", lw=1.5, alpha=0.7)
        ax.set_ylabel("scaled to [0, 1]")
        ax.set_title(
            f"{name} demonstration {i}: true boundaries dashed, found (chose {seg.n_states_} phases) red",
            fontsize=9,
        )
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def tabletop(n_demos: int, placements: int, noises: list[float], controller: str = "lqr") -> None:
    """Print the tabletop figures (see the module docstring)."""
    from threadpoolctl import threadpool_limits

    from agents.imitation.gmr import GMR
    from agents.tabletop import PickPlaceImitation, _default_segmenter, segmentation_features
    from hri.scenes.tabletop import TabletopScene, record_demo

    scene = TabletopScene(n_tutors=0)
    demos = []
    for seed in range(n_demos):
        scene.reset(seed=seed)
        demos.append(record_demo(scene))
    names, bins = scene.object_names, scene.bin_names
    scene.close()
    t0 = time.process_time()
    learner = PickPlaceImitation(random_state=0, controller=controller).fit(demos)
    fit = time.process_time() - t0
    with threadpool_limits(1):  # the old pipeline: segmenter + one GMR per phase in told frames
        t0 = time.process_time()
        seg = _default_segmenter(5, 0).fit([segmentation_features(d) for d in demos])
        for k, frame in enumerate(("object", "object", "bin", "bin", "bin")):
            rows = []
            for d in demos:
                idx = np.flatnonzero(seg.predict(segmentation_features(d)) == k)
                origin = d.object_pos if frame == "object" else d.bin_pos
                rows.append(
                    np.column_stack(
                        [np.linspace(0, 1, len(idx)), d.ee_pos[idx] - origin, d.gripper[idx]]
                    )
                )
            GMR(n_components=3, random_state=k).fit(rows)
        old = time.process_time() - t0
    print(
        f"\ntabletop: {n_demos} demonstrations of the scene's own recorder, controller {controller}"
    )
    print(
        f"  fit, segmentation + TP-GMR (CPU)   {fit:8.2f} s   <= {TARGET_FIT_S} s; told frames + GMR: {old:.2f} s"
    )
    print(f"  frames found per phase             {learner.phase_frames_}")
    rng = np.random.default_rng(12345)
    for noise in noises:
        ok = read_ok = 0
        planned, executed = [], []
        for trial in range(placements):
            what, where = int(rng.integers(len(names))), int(rng.integers(len(bins)))
            sc = TabletopScene(
                n_tutors=1,
                point_noise=noise,
                target=names[what],
                destination=bins[where],
                skill_steps=40,
            )
            sc.reset(seed=5000 + trial)
            seen = []
            for ref in (what,) * 3 + (len(names) + where,) * 3:
                cue = {"point": ref + 1, "gaze": ref + 1, "feedback": 1, "demo": 0}
                seen.append(sc.step({"robot": 0, "tutor_0": cue})[0]["robot"])
            obj, bin_, _ = learner.read_target(seen, point_noise=max(noise, 0.01))
            read_ok += (obj, bin_) == (what, where)
            success, rep = learner.perform(sc, target=(obj, bin_))
            ok += success
            planned.append(rep.costs.mean())
            executed.append(learner.executed_costs_.mean())
            sc.close()
        print(
            f"  pointing noise {noise:4.2f} rad: target read {read_ok}/{placements}, "
            f"success {ok}/{placements} ({ok / placements:.0%}), imitation cost planned "
            f"{np.median(planned):.2f} executed {np.median(executed):.2f} (medians)"
            + ("   target >= 95 %" if noise == 0.05 else "")
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--demos", type=int, nargs="+", default=[5, 10, 20])
    parser.add_argument("--sets", nargs="*", default=sorted(GENERATORS))
    parser.add_argument("--plot", help="write the docs' figure (pick_place, seed 1) to this PNG")
    parser.add_argument("--tabletop", action="store_true", help="also the tabletop figures")
    parser.add_argument("--tabletop-demos", type=int, default=20)
    parser.add_argument("--placements", type=int, default=20, help="placements per noise level")
    parser.add_argument("--noise", type=float, nargs="+", default=[0.02, 0.05, 0.1, 0.2, 0.3])
    parser.add_argument("--controller", default="lqr", choices=["lqr", "blend"])
    args = parser.parse_args(argv)
    logging.getLogger("hmmlearn").setLevel(logging.ERROR)
    if args.plot:
        plot(args.plot)
        print(f"wrote {args.plot}")
    if args.tabletop:
        tabletop(args.tabletop_demos, args.placements, args.noise, args.controller)
    if not args.sets:
        return 0
    rows = [run(s, n, seed) for s in args.sets for n in args.demos for seed in args.seeds]
    print(
        f"{'set':11s} {'demos':>5s} {'seed':>4s} {'phases':>6s} | {'F1 told':>7s} "
        f"{'F1 choose':>9s} {'chosen':>6s} {'ruptures':>8s} | {'fit told s':>10s} {'fit choose s':>12s}"
    )
    for r in rows:
        rup = "n/a" if r["ruptures_f1"] is None else f"{r['ruptures_f1']:.3f}"
        print(
            f"{r['set']:11s} {r['demos']:5d} {r['seed']:4d} {r['phases']:6d} | {r['told_f1']:7.3f} "
            f"{r['choose_f1']:9.3f} {r['choose_n']:6d} {rup:>8s} | {r['told_s']:10.2f} {r['choose_s']:12.2f}"
        )
    print("\nper set (mean over rows)              measured   target")
    for s in args.sets:
        mine = [r for r in rows if r["set"] == s]
        told = statistics.mean(r["told_f1"] for r in mine)
        choose = statistics.mean(r["choose_f1"] for r in mine)
        rups = [r["ruptures_f1"] for r in mine if r["ruptures_f1"] is not None]
        print(f"  {s:11s} F1 told the count       {told:8.3f}   >= {TARGET_TOLD}")
        print(f"  {s:11s} F1 choosing the count   {choose:8.3f}   >= {TARGET_CHOOSE}")
        right_here = sum(r["choose_n"] == r["phases"] for r in mine)
        print(f"  {s:11s} right count chosen      {right_here:5d}/{len(mine):<3d}")
        if rups:
            rup = statistics.mean(rups)
            print(f"  {s:11s} ruptures told the count {rup:8.3f}   ours told >= it: {told >= rup}")
    right = np.mean([r["choose_n"] == r["phases"] for r in rows])
    print(f"  right number of phases chosen     {right:8.1%}   >= {TARGET_COUNT:.0%}")
    twenty = [r for r in rows if r["demos"] == 20]
    if twenty:
        fit = statistics.median(r["choose_s"] for r in twenty)
        told_fit = statistics.median(r["told_s"] for r in twenty)
        print(f"  median fit, 20 demos, choosing    {fit:8.2f} s <= {TARGET_FIT_S} s (CPU time)")
        print(f"  median fit, 20 demos, told        {told_fit:8.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
