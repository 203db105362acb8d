"""``hri fit-tutor``: a tutor model's parameters fitted to step logs."""

from __future__ import annotations

import argparse
from pathlib import Path


def main(args: argparse.Namespace) -> int:
    from hri.fit_tutor import fit_tutor, report_lines

    result = fit_tutor(
        args.logs,
        args.out,
        model=args.model,
        tutor=args.tutor,
        max_delay=args.max_delay,
        ppc=args.ppc,
    )
    print("\n".join(report_lines(result, Path(args.out))))
    if args.ppc:
        print(f"wrote {result['ppc_path']}")
    return 0
