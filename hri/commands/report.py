"""``hri report``: the HTML/Markdown report of a study directory."""

from __future__ import annotations

import argparse


def main(args: argparse.Namespace) -> int:
    from hri import eval as hri_eval

    return hri_eval.cli_report(args.dir)
