"""``hri export-minari``: step logs as a Minari dataset."""

from __future__ import annotations

import argparse


def main(args: argparse.Namespace) -> int:
    from hri.steplog import KINDS, read_step_logs
    from hri.steplog_minari import check_dataset_id, export_minari

    check_dataset_id(args.id)  # before the logs are read
    kinds = KINDS if args.kind == "all" else (args.kind,)
    ds = export_minari(read_step_logs(args.logs), args.id, kinds=kinds)
    print(f"wrote Minari dataset {args.id!r}: {ds.total_episodes} episodes, {ds.total_steps} steps")
    return 0
