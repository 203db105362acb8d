"""``hri render``: film one episode of a scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

from hri.commands.preflight import preflight
from hri.errors import HRIError


def main(args: argparse.Namespace) -> int:
    from hri.render_episode import render_episode
    from hri.scenario import MAX_SEED

    if args.fps is not None and not 1 <= args.fps <= 100:
        raise HRIError(f"--fps {args.fps}: expected 1..100 frames per second")
    if args.seed is not None and not 0 <= args.seed <= MAX_SEED:
        raise HRIError(f"--seed {args.seed}: expected 0..{MAX_SEED}")
    from hri.scenario import load_scenario

    preflight(load_scenario(args.scenario))  # scene options the scene alone checks

    path = render_episode(
        args.scenario, Path(args.out), seed=args.seed, episode=args.episode, fps=args.fps
    )
    print(f"wrote {path}")
    return 0
