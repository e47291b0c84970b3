"""``bench paper``: regenerate the paper's figures (PNG + CSV) and docs/paper.md from the project's code.

Example::

    $ bench paper --out docs        # docs/paper.md, docs/figures/<name>.png and .csv
"""
from __future__ import annotations

import argparse
from pathlib import Path

from bench.paper import write_paper


def add_subparser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "paper", help="regenerate the paper's figures and docs/paper.md",
        description="Compute every figure of the paper from the creep laws (mean-temperature and "
                    "local-temperature), write OUT/figures/<name>.png with a CSV of the plotted numbers, "
                    "and OUT/paper.md, whose text is generated from the same numbers.")
    parser.add_argument("--out", type=Path, default=Path("docs"), metavar="DIR",
                        help="output directory (default: docs)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    print(write_paper(args.out, progress=not args.no_progress))
    return 0
