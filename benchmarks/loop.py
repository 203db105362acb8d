"""The whole interaction loop against the loop a user would write instead, in one process.

1. Cliff walking, tabular Q-learning (alpha 0.5, epsilon 0.1): a bare Gymnasium loop
   (``gymnasium.make("CliffWalking-v1")`` and a numpy Q table, 20 lines) against
   ``run_scenario`` on ``scenarios/classic/cliff_walking_q_learning.toml``. The two run
   in alternating slices so that a load change on a shared machine hits both, after one
   warm-up call each (imports are start-up, measured in 3.); the ratio is printed per wall
   second and per CPU second (the latter moves less with other load). With no tutor in the
   scene, ``run_scenario`` lets the tabular learner play each episode on the scene's state
   machine (``Learner.run_episode``; the same rows). Target (issue 12): ratio >= 1.0; goal 2.0.
2. The default scenario's full loop (scene, human-model tutor, combined learner):
   steps/s, beside the scene alone stepped with the same tutor and a random robot.
   Target: >= 20,000 steps/s; goal 50,000. Then where a step's microseconds go, against
   the target's budget of 50 us: the scene's step, the tutors' act, the rest (the
   learner's act and observe, its end-of-episode learning, the run loop), and what
   only handing out observations and infos of the same shape costs (the PettingZoo
   protocol's floor: fresh dicts and array copies, no logic).
3. Start-up: ``import hri`` and ``hri list`` (median of 5) beside ``python -c pass``.
   Targets: <= 0.3 s and <= 0.5 s.

    python benchmarks/loop.py [--slices 6] [--episodes 100]
    python benchmarks/loop.py --startup-only
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def bare_cliff(episodes: int, seed: int) -> int:
    """Tabular Q-learning on Gymnasium's CliffWalking: the loop a user would write."""
    import gymnasium as gym

    env = gym.make("CliffWalking-v1")
    rng = np.random.default_rng(seed)
    q = np.zeros((env.observation_space.n, env.action_space.n))
    steps = 0
    for ep in range(episodes):
        s, _ = env.reset(seed=seed + ep)
        done = False
        while not done:
            if rng.random() < 0.1:
                a = int(rng.integers(4))
            else:
                row = q[s]
                a = int(rng.choice(np.flatnonzero(row == row.max())))
            s2, r, term, trunc, _ = env.step(a)
            q[s, a] += 0.5 * (r + (0.0 if term else q[s2].max()) - q[s, a])
            s, done = s2, term or trunc
            steps += 1
    return steps


def hri_cliff(episodes: int, seed: int) -> int:
    from hri.runner import run_scenario
    from hri.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "classic" / "cliff_walking_q_learning.toml")
    data = sc.model_dump(exclude={"source"})
    data["budget"]["practice_episodes"] = episodes
    from hri.scenario import scenario_from_dict

    rows = run_scenario(scenario_from_dict(data, "loop"), seed).rows
    return sum(r["steps"] for r in rows)


def alternate(slices: int, episodes: int) -> dict[str, tuple[float, float]]:
    """Steps per wall second and per CPU second of the bare loop and of run_scenario,
    alternating slices."""
    totals = {"bare": [0, 0.0, 0.0], "hri": [0, 0.0, 0.0]}
    bare_cliff(1, 0), hri_cliff(1, 0)  # imports outside the timing (start-up is measured below)
    for k in range(slices):
        for name, fn in (("bare", bare_cliff), ("hri", hri_cliff)):
            t0, c0 = time.perf_counter(), time.process_time()
            n = fn(episodes, k)
            totals[name][0] += n
            totals[name][1] += time.perf_counter() - t0
            totals[name][2] += time.process_time() - c0
    return {name: (n / wall, n / cpu) for name, (n, wall, cpu) in totals.items()}


def default_loop(seeds: int) -> tuple[float, float]:
    """The default scenario's full loop: steps per wall second and per CPU second (the
    latter does not move with the machine's other load)."""
    from hri.runner import run_scenario
    from hri.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "default.toml")
    run_scenario(sc, seeds)  # imports and first-use caches outside the timing
    steps, took, cpu = 0, 0.0, 0.0
    for seed in range(seeds):
        t0, c0 = time.perf_counter(), time.process_time()
        steps += sum(r["steps"] for r in run_scenario(sc, seed).rows)
        took += time.perf_counter() - t0
        cpu += time.process_time() - c0
    return steps / took, steps / cpu


def default_scene_alone(episodes: int) -> tuple[float, float]:
    """The default scenario's scene and human-model tutor (one TutorSession) with a robot
    drawing uniform random actions: steps per wall and per CPU second."""
    from hri.scenario import load_scenario
    from hri.session import TutorSession

    session = TutorSession.from_scenario(load_scenario(ROOT / "scenarios" / "default.toml"))
    session.seed(0)
    rng = np.random.default_rng(0)
    actions = rng.integers(session.scene.action_space("robot").n, size=200 * episodes).tolist()
    steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(episodes):
        session.start_episode()
        while not session.done:
            session.step(actions[steps])
            steps += 1
        session.end_episode()
    return steps / (time.perf_counter() - t0), steps / (time.process_time() - c0)


def default_step_budget(seeds: int) -> dict[str, float]:
    """Microseconds per step of the default scenario's loop, by part: the scene's step and
    the tutors' act timed inside the loop (a timer around each costs well under 1 us), the
    rest by subtraction; and the protocol floor (see :func:`protocol_floor`)."""
    from hri.runner import run_scenario
    from hri.scenario import load_scenario
    from hri.scenes.base import SocialScene
    from hri.session import TutorSession

    sc = load_scenario(ROOT / "scenarios" / "default.toml")
    run_scenario(sc, seeds)  # imports and first-use caches outside the timing
    spent = {"scene step": 0.0, "tutors' act": 0.0}
    timed = [(SocialScene, "step", "scene step"), (TutorSession, "tutor_actions", "tutors' act")]
    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in timed]

    def timer(fn, part):
        def timed_call(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[part] += time.perf_counter() - t0

        return timed_call

    for (owner, name, part), (_, _, fn) in zip(timed, originals, strict=True):
        setattr(owner, name, timer(fn, part))
    try:
        steps, t0 = 0, time.perf_counter()
        for seed in range(seeds):
            steps += sum(r["steps"] for r in run_scenario(sc, seed).rows)
        total = time.perf_counter() - t0
    finally:
        for owner, name, fn in originals:
            setattr(owner, name, fn)
    out = {part: 1e6 * t / steps for part, t in spent.items()}
    out["learner and run loop"] = 1e6 * total / steps - sum(out.values())
    out["whole step"] = 1e6 * total / steps
    out["protocol floor"] = protocol_floor()
    return out


def protocol_floor(n: int = 20_000) -> float:
    """Microseconds per step of handing out the default scene's observations, rewards,
    terminations, truncations and infos for every agent, with nothing computed: the
    same dicts rebuilt and the same arrays copied, as any PettingZoo scene must per step."""
    from hri.scenario import load_scenario
    from hri.session import TutorSession

    session = TutorSession.from_scenario(load_scenario(ROOT / "scenarios" / "default.toml"))
    session.seed(0)
    session.start_episode()
    obs, infos = session.observations, session.infos
    agents = list(obs)

    def fresh(value):
        if isinstance(value, np.ndarray):
            return value.copy()
        return dict(value) if isinstance(value, dict) else value

    t0 = time.perf_counter()
    for _ in range(n):
        {a: {k: fresh(v) for k, v in obs[a].items()} for a in agents}
        dict.fromkeys(agents, 0.0), dict.fromkeys(agents, False), dict.fromkeys(agents, False)
        {a: {k: fresh(v) for k, v in infos[a].items()} for a in agents}
    return 1e6 * (time.perf_counter() - t0) / n


def startup(command: list[str], n: int = 5) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--slices", type=int, default=6)
    ap.add_argument("--episodes", type=int, default=100, help="cliff-walking episodes per slice")
    ap.add_argument("--startup-only", action="store_true", help="only the start-up figures")
    args = ap.parse_args()
    if args.startup_only:
        return startup_figures()
    rates = alternate(args.slices, args.episodes)
    (bare, bare_cpu), (ours, ours_cpu) = rates["bare"], rates["hri"]
    print(
        f"cliff walking Q-learning: bare Gymnasium loop {bare:,.0f} steps/s ({bare_cpu:,.0f} per "
        f"CPU second), run_scenario {ours:,.0f} steps/s ({ours_cpu:,.0f} per CPU second)"
    )
    print(
        f"  ratio {ours / bare:.2f} wall, {ours_cpu / bare_cpu:.2f} CPU (target >= 1.0, goal 2.0) "
        f"-> {'MET' if ours >= bare else 'NOT MET'}"
    )
    full, full_cpu = default_loop(3)
    scene, scene_cpu = default_scene_alone(60)
    print(
        f"default scenario, full loop: {full:,.0f} steps/s ({full_cpu:,.0f} per CPU second) "
        f"(target >= 20,000, goal 50,000) -> {'MET' if full >= 20_000 else 'NOT MET'}"
    )
    print(
        f"  the scene + human tutor alone (random robot): {scene:,.0f} steps/s "
        f"({scene_cpu:,.0f} per CPU second)"
    )
    budget = default_step_budget(3)
    print(
        f"  where a step goes (us per step; the target's budget is {1e6 / 20_000:.0f} us, "
        "the goal's 20 us):"
    )
    for part, us in budget.items():
        print(f"    {part:<22} {us:7.1f}")
    startup_figures()


def startup_figures() -> None:
    """``import hri`` and ``hri list`` beside ``python -c pass``; ``hri list`` reads its plugin
    cache (hri/plugin_cache.py) after the first of the 5 runs, and is also timed without it."""
    py = [sys.executable]
    hri = str(Path(sys.executable).with_name("hri"))
    base = startup(py + ["-c", "pass"])
    imp = startup(py + ["-c", "import hri"])
    hri_list = startup([hri, "list"])
    verbose = startup([hri, "list", "-v"])
    os.environ["HRI_NO_CACHE"] = "1"
    cold = startup([hri, "list"], n=3)
    del os.environ["HRI_NO_CACHE"]
    print(
        f"start-up (median of 5): python -c pass {base:.2f} s; import hri {imp:.2f} s (target <= 0.3); "
        f"hri list {hri_list:.2f} s (target <= 0.5); hri list -v {verbose:.2f} s; "
        f"hri list describing every plugin afresh (HRI_NO_CACHE=1, median of 3) {cold:.2f} s"
    )


if __name__ == "__main__":
    main()
