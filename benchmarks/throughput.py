"""Grid-scene throughput against PettingZoo's rps_v2, measured in the same process.

Figure: agent-steps per second (one robot and one tutor per step count as two),
random actions with every cue channel on (the tutor points, gazes, gives
feedback and sometimes demonstrates). Baseline: pettingzoo.classic rps_v2 (AEC)
stepped by the loop of ``pettingzoo.test.performance_benchmark``. Target:
ratio >= 2. The two loops run in alternating slices (8 each, ``--seconds`` in
total per loop) so that a load change on a shared machine hits both. Also: peak memory of one scene above the interpreter's own
(target < 50 MB), measured with tracemalloc.

    python benchmarks/throughput.py [--seconds 3]
"""

from __future__ import annotations

import argparse
import gc
import time
import tracemalloc

import numpy as np

import hri


class RpsLoop:
    """The loop of pettingzoo.test.performance_benchmark on rps_v2, without its prints."""

    def __init__(self) -> None:
        from pettingzoo.classic import rps_v2

        self.env = rps_v2.env()
        self.env.reset(seed=0)

    def run(self, seconds: float) -> tuple[int, float]:
        """Step for about ``seconds``; return (agent turns, elapsed seconds)."""
        env = self.env
        turns = 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            for agent in env.agent_iter(env.num_agents):
                obs, reward, termination, truncation, info = env.last()
                action = None if termination or truncation else env.action_space(agent).sample()
                env.step(action)
                turns += 1
                if all(env.terminations.values()) or all(env.truncations.values()):
                    env.reset()
        return turns, time.perf_counter() - start


class GridLoop:
    """grid/fetch-v0 through its Parallel API, random pre-drawn actions, every cue channel on."""

    def __init__(self, **options) -> None:
        env = self.env = hri.make("grid/fetch-v0", **options)
        rng = np.random.default_rng(0)
        n_ref, n_act = env.n_referents, env.n_robot_actions
        # pre-draw actions so the figure measures the scene, not the sampler
        self.n_pre = n_pre = 4096
        self.robot = rng.integers(n_act, size=n_pre).tolist()
        self.tutors = [
            {"point": int(p), "gaze": int(g), "feedback": int(f), "demo": int(d)}
            for p, g, f, d in zip(
                rng.integers(1, n_ref + 1, n_pre),
                rng.integers(1, n_ref + 1, n_pre),
                rng.integers(3, size=n_pre),
                np.where(rng.random(n_pre) < 0.2, rng.integers(1, n_act + 1, n_pre), 0),
                strict=True,
            )
        ]
        self.tutor_ids = [a for a in env.possible_agents if a != "robot"]
        env.reset(seed=0)
        self.i = 0

    def run(self, seconds: float) -> tuple[int, float]:
        """Step for about ``seconds``; return (agent-steps, elapsed seconds)."""
        env, robot, tutors, n_pre = self.env, self.robot, self.tutors, self.n_pre
        steps = 0
        i = self.i
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            for _ in range(100):
                if not env.agents:
                    env.reset()
                actions = {"robot": robot[i % n_pre]}
                for k, t in enumerate(self.tutor_ids):  # each tutor its own stretch of actions
                    actions[t] = tutors[(i + 997 * k) % n_pre]
                env.step(actions)
                steps += len(actions)
                i += 1
        self.i = i
        return steps, time.perf_counter() - start


def rps_turns_per_second(seconds: float) -> float:
    turns, elapsed = RpsLoop().run(seconds)
    return turns / elapsed


def grid_agent_steps_per_second(seconds: float, **options) -> float:
    steps, elapsed = GridLoop(**options).run(seconds)
    return steps / elapsed


def interleaved(seconds: float, rounds: int = 8) -> tuple[float, float]:
    """(rps turns/s, grid agent-steps/s), each measured for ``seconds`` in total, in
    alternating slices so that both see the same load on a shared machine."""
    loops = (RpsLoop(), GridLoop())
    counts, times = [0, 0], [0.0, 0.0]
    for _ in range(rounds):
        for k, loop in enumerate(loops):
            n, dt = loop.run(seconds / rounds)
            counts[k] += n
            times[k] += dt
    return counts[0] / times[0], counts[1] / times[1]


def scene_peak_memory_mb() -> float:
    gc.collect()
    tracemalloc.start()
    env = hri.make("grid/fetch-v0", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(500):
        if not env.agents:
            env.reset()
        env.step({a: env.action_space(a).sample() for a in env.agents})
    env.render()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    args = ap.parse_args()
    base, ours = interleaved(args.seconds)
    ratio = ours / base
    print(f"rps_v2 (AEC, performance_benchmark loop): {base:10.0f} agent-steps/s")
    print(f"grid/fetch-v0 (parallel, all cues on):     {ours:10.0f} agent-steps/s")
    print(f"ratio: {ratio:.2f}  (target >= 2.00) -> {'MET' if ratio >= 2 else 'NOT MET'}")
    mem = scene_peak_memory_mb()
    print(
        f"peak memory of one grid scene (tracemalloc, incl. a render): {mem:.1f} MB (target < 50 MB)"
    )


if __name__ == "__main__":
    main()
