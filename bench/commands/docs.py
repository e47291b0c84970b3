"""``bench docs``: regenerate the command examples of README.md and docs/*.md from the commands themselves.

Example::

    $ bench docs                 # every marked block of README.md and docs/*.md, long runs included
    $ bench docs --quick         # only the blocks not marked (long)
    $ bench docs --check         # exit 1 and name every stale block (the drift test does this with --quick)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bench.doc_examples import DocExampleError, default_files, render, stale_examples


def add_subparser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "docs", help="regenerate the command examples in README.md and docs/*.md",
        description="Run the command of every block marked <!-- output: bench ... --> (or "
                    "<!-- output (long): bench ... -->) and replace the block's content with the real output.")
    parser.add_argument("files", nargs="*", type=Path, metavar="FILE",
                        help="Markdown files (default: README.md and docs/*.md of the working directory, "
                             "without docs/paper.md)")
    parser.add_argument("--quick", action="store_true", help="leave the blocks marked (long) as they are")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 naming each block whose content is not the output")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    files = args.files or default_files(Path("."))
    if not files:
        raise DocExampleError(f"no README.md or docs/*.md in {Path.cwd()}: name the files")
    for path in files:
        if not path.is_file():
            raise DocExampleError(f"{path}: no such file")
    if args.check:
        stale = stale_examples(files, quick=args.quick)
        for line in stale:
            print(f"stale: {line}")
        print(f"{len(stale)} stale block(s) in {len(files)} file(s)")
        return 1 if stale else 0
    for path in files:
        text = path.read_text(encoding="utf-8")
        fresh = render(text, str(path), quick=args.quick, figure_dir=path.parent,
                       progress=lambda what: print(f"running {what}", file=sys.stderr, flush=True))
        if fresh != text:
            path.write_text(fresh, encoding="utf-8")
            print(f"updated {path}")
    return 0
