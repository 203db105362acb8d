"""``hri eval``: run a study (the work is in :mod:`hri.eval.cli`)."""

from __future__ import annotations

import argparse


def main(args: argparse.Namespace) -> int:
    from hri.eval import warm

    plugins = warm.plugins_of_study(args.spec)  # [] for a file that does not parse
    if args.backend == "local" and args.workers > 1 and not args.check and plugins:
        # the pool's server preloads the study's modules while this process imports its own
        warm.start(plugins)
    from hri import eval as hri_eval

    return hri_eval.cli_eval(
        args.spec,
        args.out,
        args.workers,
        args.backend,
        args.address,
        args.force,
        yes=args.yes,
        check=args.check,
        log_steps=args.log_steps,
    )
