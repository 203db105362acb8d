"""Tabletop scene speed: the scene against raw pybullet, and the imitation pipeline's costs.

1. **Scene vs raw stepping.** Episodes of the pick-and-place task (the robot
   follows the oracle's skills; one tutor points and gazes every step) are run
   through ``TabletopScene.step`` while every joint and finger command the arm
   receives is logged. The same physical episodes are then replayed in the
   same process with bare pybullet: the same world rebuilt from the same
   layout, the logged motor commands (and grasp constraints) sent at the same
   ticks and ``stepSimulation`` called directly. Both report physics steps per second
   and the real-time factor (simulated seconds per wall-clock second); the
   difference is the scene's cost (IK, skills, tutor cues, avatar posing,
   observations). Target: the scene costs at most 20% over raw stepping.
2. **Imitation.** Time per kinesthetic demonstration (``record_demo``), per
   segmentation (fitting the HMM segmenter of ``agents.tabletop`` on the
   demonstrations, and labelling one), and per GMR reproduction (planning the
   trajectory, and executing it in pybullet), with the reproduction success
   rate at new object and bin positions.

The machine is shared, so every figure is this process's CPU time
(``time.process_time``: pybullet DIRECT runs in this thread); the
scene-vs-raw comparison is repeated, interleaved, and the medians are
compared. Other load still moves the figures (cache and memory contention).

    python benchmarks/tabletop.py                 # 6 episodes x 3 repetitions
    python benchmarks/tabletop.py --episodes 10 --repeats 5 --demos 8 --trials 20
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pybullet as pb

from hri.scenes.tabletop import TabletopScene, record_demo
from hri.scenes.tabletop.arm import ARM_JOINTS, FINGER_FORCE, FINGER_JOINTS
from hri.scenes.tabletop.world import SIM_HZ

TARGET_OVERHEAD = 0.20
CUE = {"point": 0, "gaze": 0, "feedback": 1, "demo": 0}


def run_scene(seeds: list[int]) -> tuple[float, int, list[list[tuple]]]:
    """CPU time, physics steps and per-episode command logs of scene episodes."""
    scene = TabletopScene(n_tutors=1)
    logs: list[list[tuple]] = []
    wall = 0.0
    steps = 0
    for seed in seeds:
        obs, _ = scene.reset(seed=seed)
        world = scene.world
        log: list[tuple] = []
        arm = world.arm
        command, grasp, release = arm.command, arm.try_grasp, arm.release

        def logged(q, gripper=None, _f=command, _log=log, _w=world):
            _log.append((_w.n_steps, "command", (np.array(q, float), gripper)))
            _f(q, gripper)

        def logged_grasp(bodies, _f=grasp, _log=log, _w=world, _arm=arm):
            held = _arm.held
            out = _f(bodies)
            if held is None and out is not None:
                _log.append((_w.n_steps, "grasp", None))
            return out

        def logged_release(_f=release, _log=log, _w=world, _arm=arm):
            if _arm.held is not None:
                _log.append((_w.n_steps, "release", None))
            _f()

        arm.command, arm.try_grasp, arm.release = logged, logged_grasp, logged_release
        start_steps = world.n_steps
        t0 = time.process_time()
        for _ in range(8):
            action = int(np.flatnonzero(obs["tutor_0"]["optimal_actions"])[0])
            target = int(obs["tutor_0"]["target"])
            cue = {**CUE, "point": target, "gaze": target}
            obs, _, terms, truncs, _ = scene.step({"robot": action, "tutor_0": cue})
            if terms["robot"] or truncs["robot"]:
                break
        wall += time.process_time() - t0
        steps += world.n_steps - start_steps
        log.append((world.n_steps, "end", None))
        logs.append(log)
    scene.close()
    return wall, steps, logs


def run_raw(seeds: list[int], logs: list[list[tuple]]) -> tuple[float, int]:
    """Replay the logged commands with bare pybullet calls in a world built the same way."""
    scene = TabletopScene(n_tutors=1)
    wall = 0.0
    steps = 0
    for seed, log in zip(seeds, logs, strict=True):
        scene.reset(seed=seed)  # builds the same world (not timed)
        world = scene.world
        cid, robot = world.p._client, world.arm.id
        now = world.n_steps
        t0 = time.process_time()
        for due, kind, value in log:
            for _ in range(due - now):
                pb.stepSimulation(physicsClientId=cid)
            steps += due - now
            now = due
            if kind == "end":
                break
            if kind == "grasp":  # the same fixed constraint the scene makes
                world.arm.try_grasp(world.objects)
                continue
            if kind == "release":
                world.arm.release()
                continue
            q, gripper = value
            pb.setJointMotorControlArray(
                robot,
                ARM_JOINTS,
                pb.POSITION_CONTROL,
                targetPositions=list(q),
                forces=[200.0] * 7,
                physicsClientId=cid,
            )
            if gripper is not None:
                pb.setJointMotorControlArray(
                    robot,
                    FINGER_JOINTS,
                    pb.POSITION_CONTROL,
                    targetPositions=[gripper / 2] * 2,
                    forces=[FINGER_FORCE] * 2,
                    physicsClientId=cid,
                )
        wall += time.process_time() - t0
    scene.close()
    return wall, steps


def bench_scene(episodes: int, repeats: int) -> dict[str, float]:
    seeds = list(range(episodes))
    run_scene(seeds[:1])  # warm caches (mesh loading)
    s_times, r_times = [], []
    for _ in range(repeats):
        s_cpu, s_steps, logs = run_scene(seeds)
        r_cpu, r_steps = run_raw(seeds, logs)
        assert r_steps == s_steps, (r_steps, s_steps)
        s_times.append(s_cpu)
        r_times.append(r_cpu)
    s_med, r_med = statistics.median(s_times), statistics.median(r_times)
    return {
        "scene_steps_per_s": s_steps / s_med,
        "raw_steps_per_s": r_steps / r_med,
        "overhead": s_med / r_med - 1.0,
        "steps": s_steps,
    }


def bench_imitation(n_demos: int, trials: int) -> dict[str, float]:
    from threadpoolctl import threadpool_limits

    from agents.imitation.metrics import boundary_f1
    from agents.tabletop import (
        PickPlaceImitation,
        _default_segmenter,
        _default_tpgmr,
        segmentation_features,
    )

    scene = TabletopScene(n_tutors=0)
    demos, t_demo = [], []
    for seed in range(n_demos):
        scene.reset(seed=seed)
        t0 = time.process_time()
        demos.append(record_demo(scene))
        t_demo.append(time.process_time() - t0)
    feats = [segmentation_features(d) for d in demos]
    t0 = time.process_time()
    learner = PickPlaceImitation(random_state=0).fit(demos)
    t_fit = time.process_time() - t0
    with threadpool_limits(1):  # as PickPlaceImitation.fit does
        t0 = time.process_time()
        _default_segmenter(5, 0).fit(feats)
        t_hmm = time.process_time() - t0
        t0 = time.process_time()
        for k in range(learner.n_phases):  # the same per-phase TP-GMR fits, timed alone
            trajs, frames = [], []
            for d, labels in zip(demos, learner.labels_, strict=True):
                idx = np.flatnonzero(labels == k)
                if len(idx) < 2:
                    continue
                s = np.linspace(0.0, 1.0, len(idx))
                trajs.append(np.column_stack([s, d.ee_pos[idx]]))
                frames.append(PickPlaceImitation._frames(d.object_pos, d.bin_pos, d.ee_pos[0]))
            _default_tpgmr(learner.n_components, k).fit(trajs, frames)
        t_gmr = time.process_time() - t0
    t0 = time.process_time()
    pred = [learner.segmenter_.boundaries(f) for f in feats]
    t_label = (time.process_time() - t0) / len(feats)
    f1 = boundary_f1(pred, [d.boundaries() for d in demos], tol=6).f1
    t_plan, t_exec, ok = [], [], 0
    for seed in range(1000, 1000 + trials):
        scene.reset(seed=seed)
        world = scene.world
        what, where = scene.current_subgoal()
        obj = world.object_positions()[what]
        bin_pos = world.bin_positions()[where]
        t0 = time.process_time()
        learner.reproduce(obj, bin_pos, world.arm.ee_pose()[0])
        t_plan.append(time.process_time() - t0)
        scene.reset(seed=seed)
        t0 = time.process_time()
        success, _ = learner.perform(scene)
        t_exec.append(time.process_time() - t0)
        ok += success
    scene.close()
    demo_sim = float(np.mean([d.t[-1] for d in demos]))
    return {
        "demo_s": float(np.mean(t_demo)),
        "demo_sim_s": demo_sim,
        "fit_s": t_fit,
        "hmm_s": t_hmm,
        "gmr_s": t_gmr,
        "label_s": t_label,
        "f1": f1,
        "plan_s": float(np.mean(t_plan)),
        "exec_s": float(np.mean(t_exec)),
        "success": ok / trials,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--episodes", type=int, default=6, help="pick-and-place episodes per repetition"
    )
    ap.add_argument("--repeats", type=int, default=3, help="interleaved scene/raw repetitions")
    ap.add_argument("--demos", type=int, default=8, help="demonstrations to record and learn from")
    ap.add_argument("--trials", type=int, default=10, help="reproductions at new positions")
    args = ap.parse_args(argv)

    s = bench_scene(args.episodes, args.repeats)
    print(
        f"scene vs raw pybullet ({args.episodes} episodes, {s['steps']} physics steps,"
        f" CPU time, median of {args.repeats})"
    )
    print(
        f"  raw stepping      {s['raw_steps_per_s']:8.0f} steps/s   real-time factor {s['raw_steps_per_s'] / SIM_HZ:6.1f}"
    )
    print(
        f"  scene             {s['scene_steps_per_s']:8.0f} steps/s   real-time factor {s['scene_steps_per_s'] / SIM_HZ:6.1f}"
    )
    verdict = "ok" if s["overhead"] <= TARGET_OVERHEAD else "MISSED"
    print(
        f"  scene overhead    {100 * s['overhead']:7.1f} %   target <= {100 * TARGET_OVERHEAD:.0f} %   {verdict}"
    )

    m = bench_imitation(args.demos, args.trials)
    print(f"imitation ({args.demos} demonstrations, {args.trials} reproductions at new positions)")
    print(f"  demonstration     {m['demo_s']:7.3f} s each ({m['demo_sim_s']:.1f} s simulated)")
    print(
        f"  segmentation      {m['hmm_s']:7.3f} s to fit the HMM on {args.demos} demos, {1000 * m['label_s']:.1f} ms to label one;"
        f" boundary F1 {m['f1']:.3f} (tol 0.1 s)\n"
        f"  GMR learning      {m['gmr_s']:7.3f} s for the 5 phase TP-GMRs (whole fit {m['fit_s']:.3f} s)"
    )
    print(
        f"  reproduction      {1000 * m['plan_s']:7.1f} ms to plan, {m['exec_s']:.3f} s to execute in pybullet; success {100 * m['success']:.0f} %  (target >= 90 %)"
    )
    return 0 if s["overhead"] <= TARGET_OVERHEAD and m["success"] >= 0.9 else 1


if __name__ == "__main__":
    raise SystemExit(main())
