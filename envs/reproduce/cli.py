"""``suspension-gym reproduce``: the source papers' numbers next to ours.

Writes DIR/reproduction.json, DIR/reproduction.md and DIR/figures/*.png.

Each JSON item is {"id", "paper", "quantity", "unit", "paper_value", "ours", "rel_diff",
"note"}; ids are stable (e.g. seed003.f_u.m2_17.6).
"""

from __future__ import annotations

import argparse

# Only argparse at import time: the CLI builds every subcommand's parser on start-up.


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    parser.add_argument("--only", metavar="SEEDS", default=None,
                        help="comma-separated subset of seed000,seed001,seed002,seed003 (default: all)")
    parser.add_argument("--quick", action="store_true",
                        help="coarse grids and short runs (smoke test; numbers not for comparison)")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def run(args: argparse.Namespace) -> int:
    from .report import reproduce

    items = reproduce(args.out, only=args.only, quick=args.quick, figures=not args.no_figures)
    with_paper = [it for it in items if it.rel_diff is not None]
    close = sum(1 for it in with_paper if abs(it.rel_diff) <= 0.1)
    print(f"wrote {args.out}/reproduction.json and reproduction.md: {len(items)} items, "
          f"{len(with_paper)} with a paper value, {close} of them within 10 %")
    return 0
