"""Deep RL baselines on the default task with objects placed anew: PPO (Stable-Baselines3) and DQN.

Both get 10x the combined learner's budget in environment steps: the default
scenario allows ``demo + practice = 63`` episodes of at most 100 steps, so 63,000
steps. PPO trains on ``hri.as_gymnasium("scenarios/default.toml")`` (the same
scene and human-model tutor, whose feedback it never reads: it sees only the
scene's reward), then is tested for 100 episodes (deterministic policy). DQN
(``agents.rl.dqn``, our own) runs through ``run_scenario`` for 630 episodes;
its success rate over the last 20 is reported. Printed beside the combined
learner's figure on the same scenario (median episodes to criterion, 5 seeds).

Stable-Baselines3 is an optional extra (``pip install -c constraints.txt -e ".[sb3]"``);
without it, PPO is skipped with a message.

    python benchmarks/deep_baselines.py [--steps 63000] [--seeds 1] [--dqn]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import hri
from hri.runner import run_scenario
from hri.scenario import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "scenarios" / "default.toml"


def combined_figure(n_seeds: int) -> float:
    sc = load_scenario(DEFAULT)
    etc = []
    for seed in range(n_seeds):
        e = run_scenario(sc, seed).summary["episodes_to_criterion"]
        etc.append(np.inf if e is None else e)
    return float(np.median(etc))


def ppo(steps: int, seed: int) -> float | None:
    try:
        from stable_baselines3 import PPO
    except ImportError:
        print("PPO: skipped (stable-baselines3 is not installed; the 'sb3' extra)")
        return None
    env = hri.as_gymnasium(DEFAULT)
    model = PPO("MultiInputPolicy", env, seed=seed, verbose=0, device="cpu")
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    took = time.perf_counter() - t0
    successes = 0
    obs, info = env.reset(seed=10_000 + seed)
    for _ in range(100):
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes += bool(terminated)  # the grid terminates only when the task is done
        obs, info = env.reset()
    print(f"PPO seed {seed}: {steps} steps in {took:.0f} s; test success {successes}/100")
    return successes / 100


def dqn(episodes: int, seed: int) -> float:
    data = load_scenario(DEFAULT).model_dump(exclude={"source"})
    data["learner"] = {"id": "dqn", "params": {}}
    data["budget"] = {**data["budget"], "demo_episodes": 0, "practice_episodes": episodes}
    t0 = time.perf_counter()
    rows = run_scenario(scenario_from_dict(data, "deep_baselines"), seed).rows
    rate = float(np.mean([r["success"] for r in rows[-20:]]))
    print(
        f"DQN seed {seed}: {episodes} episodes in {time.perf_counter() - t0:.0f} s; final success {rate:.2f}"
    )
    return rate


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--steps", type=int, default=63_000, help="PPO training steps (10x budget)")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--dqn", action="store_true", help="also DQN for 630 episodes (slow)")
    args = ap.parse_args()
    med = combined_figure(5)
    print(f"combined learner on {DEFAULT.name}: median {med:.0f} episodes to criterion (5 seeds)")
    rates = [ppo(args.steps, s) for s in range(args.seeds)]
    if rates and rates[0] is not None:
        print(
            f"PPO, 10x budget: test success {np.mean(rates):.2f} (the combined learner reaches 0.95)"
        )
    if args.dqn:
        d = [dqn(630, s) for s in range(args.seeds)]
        print(f"DQN, 10x budget: final success {np.mean(d):.2f}")


if __name__ == "__main__":
    main()
