"""``hri segment``: a registered segmenter on a demonstrations file."""

from __future__ import annotations

import argparse
from pathlib import Path

from hri.errors import HRIError


def main(args: argparse.Namespace) -> int:
    from hri.scenario import MAX_SEED
    from hri.segment import MAX_STATES, segment_file

    if args.n_states is not None and not 1 <= args.n_states <= MAX_STATES:
        raise HRIError(f"--n-states {args.n_states}: expected 1..{MAX_STATES}")
    if not 0 <= args.seed <= MAX_SEED:
        raise HRIError(f"--seed {args.seed}: expected 0..{MAX_SEED}")

    columns = None
    if args.position_columns is not None:
        columns = [c.strip() for c in args.position_columns.split(",")]
        if not all(columns):
            raise HRIError(
                f"--position-columns {args.position_columns!r}: expected comma-separated column "
                "indices or names, e.g. 0,1,2 or x,y,z"
            )
    if args.tolerance is not None and not 0 <= args.tolerance <= 100_000:
        raise HRIError(f"--tolerance {args.tolerance}: expected 0..100000 samples")
    path = segment_file(
        Path(args.demos),
        Path(args.out),
        method=args.method,
        n_states=args.n_states,
        seed=args.seed,
        position_columns=columns,
        tolerance=args.tolerance,
        time_base=args.time_base,
    )
    print(f"wrote {path}")
    return 0
