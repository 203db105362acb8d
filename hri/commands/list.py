"""``hri list``: the registered plugins, each with its description (and options with -v)."""

from __future__ import annotations

import argparse


def main(args: argparse.Namespace) -> int:
    from hri.listing import KINDS, list_json, list_text

    kinds = list(KINDS) if args.what == "all" else [args.what]
    print(list_json(kinds) if args.json else list_text(kinds, args.verbose))
    return 0
