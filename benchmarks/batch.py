"""Batch-evaluation throughput: runs per second with 1 and 2 local workers, and Ray's overhead.

Runs one study of short runs (the grid fetch task, human-model tutor,
interactive tabular Q-learning) four times in fresh directories:

1. local backend, 1 worker (in this process);
2. local backend, 2 workers (a ``spawn`` process pool, started inside the timing);
3. Ray, 2 workers, on a local instance started *before* the timing (as when
   joining a running cluster), so the figure is Ray's per-run overhead;
4. the time ``ray.init`` itself took, reported separately.

Each configuration runs ``--repeat`` times, interleaved, and the best is
reported (the machine is shared: the minimum is the least disturbed figure).
"Steady" rates leave out worker start-up; CPU seconds per run do not depend
on other load, so 2 x (CPU/run in-process / CPU/run in a worker) is the
speed-up two idle cores would give.

Then, end to end as a user runs a study (``--fresh``, on by default): each study in a
fresh interpreter, ``run_study`` with 1 and with 2 workers, for this benchmark study and
for ``scenarios/studies/small.toml`` (start-up, imports, the pool's warm server and the
runs all inside the timing), with the CPU seconds on each one's critical path (the parent,
plus for 2 workers the server's preload and the busier worker's runs: what 2 idle cores
would take, whatever the machine's other load), and the parent process's peak memory (ru_maxrss) during a
1,000-run study of short textbook runs on 2 workers.

Targets (issue 12): 2 workers >= 1.8x one worker end to end; Ray at most 15% slower
than the local pool; a 1,000-run study's parent under 300 MB. The machine's other load
moves these figures; the runs are identical in every configuration (checked at the end).

    python benchmarks/batch.py                # 40 runs of 20 episodes, best of 2
    python benchmarks/batch.py --runs 60 --skip-ray
    python benchmarks/batch.py --skip-ray --no-fresh   # the in-process part only
    python benchmarks/batch.py --fresh-only --repeat 3 # whole studies in fresh interpreters only
"""

from __future__ import annotations

import argparse
import os
import resource
import sqlite3
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from hri.eval import run_study
from hri.eval.store import DB_NAME

SCENARIO = """
name = "batch_bench"
[scene]
id = "grid/fetch-v0"
options = { layout = "open", target = "blue cup" }
[[tutors]]
id = "human"
params = { consistency = 0.8, likelihood = 0.5 }
[learner]
id = "tabular"
params = { feedback = "policy_shaping", use_cues = true }
[budget]
practice_episodes = EPISODES
max_steps = 40
"""

SPEC = """
name = "batch_bench"
scenarios = ["scenario.toml"]
seeds = {{ n = {n_seeds} }}
[grid]
"tutors.0.params.consistency" = [0.7, 0.9]
"""


@dataclass
class Args:
    """Command-line arguments."""

    runs: int = 40
    """runs in the study (rounded to an even number: 2 grid points x runs/2 seeds)"""
    episodes: int = 20
    """practice episodes per run"""
    skip_ray: bool = False
    """measure the local backend only"""
    repeat: int = 2
    """measure every configuration this many times, interleaved; report the best"""
    fresh: bool = True
    """also time whole studies in fresh interpreters, and the memory of a 1,000-run study"""
    fresh_only: bool = False
    """only the fresh-interpreter part"""


def parse() -> Args:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--runs", type=int, default=Args.runs, help="runs in the study (default 40)")
    p.add_argument(
        "--episodes", type=int, default=Args.episodes, help="practice episodes per run (default 20)"
    )
    p.add_argument("--skip-ray", action="store_true", help="measure the local backend only")
    p.add_argument(
        "--repeat",
        type=int,
        default=Args.repeat,
        help="interleaved repeats; best is reported (default 2)",
    )
    p.add_argument(
        "--no-fresh",
        action="store_true",
        help="skip the fresh-interpreter studies and the 1,000-run memory figure",
    )
    p.add_argument(
        "--fresh-only",
        action="store_true",
        help="only the fresh-interpreter studies and the memory figure",
    )
    a = p.parse_args()
    return Args(
        runs=a.runs,
        episodes=a.episodes,
        skip_ray=a.skip_ray,
        repeat=a.repeat,
        fresh=not a.no_fresh,
        fresh_only=a.fresh_only,
    )


ROOT = Path(__file__).resolve().parents[1]
FRESH = """
import resource, sys, time
if __name__ == "__main__":
    from hri.eval import warm
    if int(sys.argv[3]) > 1:  # as hri eval does: the server preloads while we import
        warm.start(warm.plugins_of_study(sys.argv[1]))
    from hri.eval import run_study
    t0 = time.perf_counter()
    before = time.process_time()  # the imports above overlap the server's preload
    r = run_study(sys.argv[1], sys.argv[2], workers=int(sys.argv[3]), progress=False, yes=True)
    assert r.done == r.planned, (r.done, r.planned)
    print(before, time.process_time(), time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""
#: the pool's server preload (hri.eval.warm) in a fresh interpreter, as the server runs it
PRELOAD = "import hri.eval.warm"
MEMORY_SCENARIO = """
name = "random_walk_td0"
[scene]
id = "classic/random-walk-v0"
[learner]
id = "td_prediction"
params = { algorithm = "td0", alpha = 0.1, gamma = 1.0, v_init = 0.5 }
[budget]
practice_episodes = 20
"""
MEMORY_SPEC = """
name = "memory_1000"
scenarios = ["scenario.toml"]
seeds = { n = 1000 }
"""


def fresh_study(spec: Path, out: Path, workers: int) -> tuple[float, float, float, float]:
    """Wall seconds of ``run_study`` in a new interpreter (its start-up included), the
    parent's peak resident memory in MB, its CPU seconds before ``run_study`` (start-up and
    imports) and in all."""
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", FRESH, str(spec), str(out), str(workers)],
        capture_output=True,
        text=True,
        check=True,
    )
    seconds = time.perf_counter() - t0
    before, cpu, _, rss = done.stdout.split()[-4:]
    return seconds, float(rss), float(before), float(cpu)


def preload_cpu(spec: Path) -> float:
    """CPU seconds of the pool server's preload for ``spec`` (a fresh interpreter's)."""
    from hri.eval import warm

    plugins = ";".join(f"{g}={n}" for g, n in warm.plugins_of_study(spec))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(
        [sys.executable, "-c", PRELOAD], env={**os.environ, warm.PLUGINS_ENV: plugins}, check=True
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def busiest_worker_cpu(out: Path) -> float:
    """The largest total of run CPU seconds one worker process spent (from the store)."""
    conn = sqlite3.connect(out / DB_NAME)
    rows = conn.execute("SELECT pid, SUM(cpu_seconds) FROM runs GROUP BY pid").fetchall()
    conn.close()
    return max(c for _, c in rows)


def fresh_figures(root: Path, bench_spec: Path, repeat: int) -> None:
    """End-to-end speed-ups in fresh interpreters, and a 1,000-run study's parent memory."""
    studies = {
        "benchmark study": bench_spec,
        "studies/small.toml": ROOT / "scenarios/studies/small.toml",
    }
    print(f"\nend to end, each study in a fresh interpreter (best of {repeat}, interleaved):")
    for name, spec in studies.items():
        best = {1: float("inf"), 2: float("inf")}
        cpu = {1: float("inf"), 2: float("inf")}
        for rep in range(repeat):
            for w in (1, 2):
                out = root / f"fresh-{name.split()[0].replace('/', '_')}-{w}-{rep}"
                seconds, _, imports, parent_cpu = fresh_study(spec, out, w)
                best[w] = min(best[w], seconds)
                # CPU seconds on the critical path, which other load does not stretch: one
                # worker is all in the parent; two: the parent's start-up and imports beside
                # the server's preload, then the rest of the parent's work (all counted as
                # serial: an upper bound) and the busier worker's runs
                serial = parent_cpu
                if w > 1:
                    serial += max(0.0, preload_cpu(spec) - imports) + busiest_worker_cpu(out)
                cpu[w] = min(cpu[w], serial)
        ratio = best[1] / best[2]
        print(f"  {name}: 1 worker {best[1]:.2f} s, 2 workers {best[2]:.2f} s (wall)")
        line(f"speed-up 2 vs 1 worker, fresh, {name}", ratio, ">= 1.80", ratio >= 1.8, "x")
        projected = cpu[1] / cpu[2]
        print(
            f"  {name}: critical-path CPU 1 worker {cpu[1]:.2f} s, 2 workers {cpu[2]:.2f} s "
            "(the interpreter's start-up included)"
        )
        line(f"projected on 2 idle cores, {name}", projected, ">= 1.80", projected >= 1.8, "x")
    mem_dir = root / "memory"
    mem_dir.mkdir()
    (mem_dir / "scenario.toml").write_text(MEMORY_SCENARIO)
    (mem_dir / "study.toml").write_text(MEMORY_SPEC)
    seconds, rss, _, _ = fresh_study(mem_dir / "study.toml", mem_dir / "out", 2)
    print(f"  1,000-run study (random walk TD(0), 20 episodes each), 2 workers: {seconds:.1f} s")
    line("parent peak memory, 1,000-run study", rss, "< 300 MB", rss < 300, "MB")


def episodes(out: Path) -> list[tuple]:
    conn = sqlite3.connect(out / DB_NAME)
    rows = sorted(conn.execute("SELECT * FROM episodes").fetchall())
    conn.close()
    return rows


def timed(spec: Path, out: Path, **kwargs) -> tuple[float, float, float]:
    """Wall seconds of the whole study, its steady-state runs/s and the median CPU s per run.

    Steady state: runs finished after the first one, over the time between the
    first and the last finish (so worker start-up and imports are left out).
    """
    t0 = time.perf_counter()
    result = run_study(spec, out, progress=False, **kwargs)
    seconds = time.perf_counter() - t0
    if result.done != result.planned:
        sys.exit(f"{out}: only {result.done}/{result.planned} runs done")
    conn = sqlite3.connect(out / DB_NAME)
    finished = sorted(f for (f,) in conn.execute("SELECT finished FROM runs"))
    cpu = sorted(c for (c,) in conn.execute("SELECT cpu_seconds FROM runs"))
    conn.close()
    steady = (len(finished) - 1) / (finished[-1] - finished[0])
    return seconds, steady, cpu[len(cpu) // 2]


def line(name: str, measured: float, target: str, ok: bool, unit: str = "") -> None:
    print(f"{name:<40} {measured:>8.3f}{unit:<6} target {target:<10} {'ok' if ok else 'MISSED'}")


def main() -> None:
    args = parse()
    n_seeds = max(1, args.runs // 2)
    n_runs = 2 * n_seeds
    root = Path(tempfile.mkdtemp(prefix="hri-batch-bench-"))
    (root / "scenario.toml").write_text(SCENARIO.replace("EPISODES", str(args.episodes)))
    spec = root / "study.toml"
    spec.write_text(SPEC.format(n_seeds=n_seeds))
    print(
        f"study: {n_runs} runs of {args.episodes} practice episodes (grid fetch, human tutor, tabular)"
    )
    print(f"directory: {root}")
    if args.fresh_only:
        fresh_figures(root, spec, args.repeat)
        return

    load = os.getloadavg()[0]
    cores = os.cpu_count() or 1
    print(
        f"load average {load:.1f} on {cores} cores"
        + ("  (busy machine: figures are noisy)" if load > cores else "")
    )

    configs = {"local, 1 worker ": {"workers": 1}, "local, 2 workers": {"workers": 2}}
    t_init = None
    if not args.skip_ray:
        import ray

        from hri.eval.backends import _init_local_ray

        t0 = time.perf_counter()
        _init_local_ray(ray, 2)  # once: its idle daemons then run during every measurement
        t_init = time.perf_counter() - t0
        configs["ray, 2 workers  "] = {"workers": 2, "backend": "ray"}
    best: dict[str, tuple[float, float, float]] = {}
    try:
        for rep in range(args.repeat):  # interleaved, so that a burst of load hits all alike
            for name, kwargs in configs.items():
                t, steady, cpu = timed(
                    spec, root / f"{name.split(',')[0]}{kwargs['workers']}-{rep}", **kwargs
                )
                print(
                    f"  repeat {rep + 1}: {name}: {t:6.2f} s, {steady:5.2f} runs/s steady, {cpu:.3f} CPU s/run"
                )
                old = best.get(name)
                best[name] = (
                    (t, steady, cpu)
                    if old is None
                    else (min(old[0], t), max(old[1], steady), min(old[2], cpu))
                )
    finally:
        if t_init is not None:
            ray.shutdown()
    dirs = sorted(p for p in root.iterdir() if p.is_dir())
    reference = episodes(dirs[0])
    same = all(episodes(d) == reference for d in dirs[1:])
    print(f"best of {args.repeat}:")
    for name, (t, steady, cpu) in best.items():
        print(
            f"{name}: {t:7.2f} s  {n_runs / t:6.2f} runs/s end to end, {steady:6.2f} runs/s steady, {cpu:.3f} CPU s/run"
        )
    t1, s1, c1 = best["local, 1 worker "]
    t2, s2, c2 = best["local, 2 workers"]
    r1, r2 = n_runs / t1, n_runs / t2
    ray_figures = None
    if t_init is not None:
        t_ray, s_ray, _ = best["ray, 2 workers  "]
        ray_figures = (t_ray / t2 - 1.0, s2 / s_ray - 1.0, t_init)

    print()
    line("speed-up 2 vs 1 worker, end to end", r2 / r1, ">= 1.80", r2 / r1 >= 1.8, "x")
    line("speed-up 2 vs 1 worker, steady state", s2 / s1, ">= 1.80", s2 / s1 >= 1.8, "x")
    # CPU per run does not depend on the machine's other load: 2 x this ratio is the
    # speed-up two idle cores would give in the steady state.
    print(
        f"{'CPU s/run in-process / in a pool worker':<40} {c1 / c2:>8.3f}   (x2 = {2 * c1 / c2:.2f}x on 2 idle cores)"
    )
    if ray_figures is not None:
        over_e2e, over_steady, t_init = ray_figures
        line("ray overhead vs pool, end to end", 100 * over_e2e, "<= 15%", over_e2e <= 0.15, "%")
        line(
            "ray overhead vs pool, steady state",
            100 * over_steady,
            "<= 15%",
            over_steady <= 0.15,
            "%",
        )
        print(f"{'ray.init (once per session)':<40} {t_init:>8.3f}s")
    print(f"identical episodes in every configuration: {same}")
    if not same:
        sys.exit(1)
    if args.fresh:
        fresh_figures(root, spec, args.repeat)


if __name__ == "__main__":
    main()
