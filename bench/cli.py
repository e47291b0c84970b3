"""``bench``: one command line with subcommands (the cantools pattern), each loaded only when it runs.

Each command is a module ``bench.commands.NAME`` that defines ``add_subparser(subparsers)``; the parser it adds
sets ``func`` (called with the parsed namespace, returns the exit code). :data:`COMMANDS` lists the commands with
their one-line summaries, so that ``bench --help`` lists them all without importing one, and ``bench NAME ...``
(its ``--help`` too) imports only ``bench.commands.NAME`` (the commands pull in scipy, matplotlib, cantools and
python-can: seconds of start-up each, which a real-time node process would pay at every launch). Errors of the
project's hierarchy, bad files and bad options print as one line ``error: ...`` and exit non-zero; ``--debug``
shows the traceback instead.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Iterable, Sequence

from plant.errors import BenchError

#: exit codes: 1 for errors the user can fix (bad input, bad file), 2 for bad command-line usage (argparse)
EXIT_ERROR = 1

#: every command (the module bench.commands.NAME) and its one-line summary in ``bench --help``: the module's
#: own ``help=`` (tests/bench/test_cli_startup.py checks that they agree)
COMMANDS = {
    "busload": "bus load of the DBC's cyclic messages",
    "compare": "run every controller on every scenario and compare them to the oracle",
    "conditions": "list, show and plot the rail conditions (creep-law parameter sets with sources)",
    "controller": "run the slip controller as one real-time node on a CAN bus",
    "creep": "evaluate a creep force law on a grid of creepages",
    "design": "design the creepage PI with python-control and report its margins",
    "diagnose": "fit the creep model to measured creep curves and name hidden effects",
    "docs": "regenerate the command examples in README.md and docs/*.md",
    "faults": "run the fault matrix against the fail-safe nodes",
    "log": "convert, inspect and recover CAN logs (MCAP, .asc, .blf, ...)",
    "paper": "regenerate the paper's figures and docs/paper.md",
    "plant": "run the plant and the scenario's driver as one real-time node on a CAN bus",
    "record": "record every frame of a CAN bus to an MCAP file (real-time node)",
    "replay": "replay a recording onto a CAN bus (time-true or as fast as possible), or re-simulate it",
    "run": "run a scenario: plant, controller, driver and recorder on a CAN bus",
    "synth": "write measured-like creep curves with hidden effects (and the truth beside them)",
    "tune": "search slip-controller parameters over the scenario suite (local processes or Dask)",
}
#: the package holding the command modules
COMMANDS_PACKAGE = "bench.commands"


#: the commands that never read or write ASAM MDF4 (``.mf4``): the real-time node processes, and the commands
#: that run scenarios and write MCAP only (``bench run`` pays ~0.45 s of its start for asammdf otherwise)
NO_MF4_COMMANDS = frozenset({"plant", "controller", "record", "run", "compare", "faults", "tune"})


def skip_mf4_support(argv: Sequence[str]) -> bool:
    """In a fresh interpreter about to run a command of :data:`NO_MF4_COMMANDS`: make python-can's optional
    import of asammdf fail, as if the ``mdf`` extra were not installed, and return True (else do nothing and
    return False).

    ``import can`` imports ``can.io.mf4``, which tries ``import asammdf`` (pandas, canmatrix: about 1 s of CPU,
    measured in docs/can-bench.md) and, on ImportError, leaves MF4 unsupported; a ``None`` in ``sys.modules``
    makes that import raise ImportError (the import system's documented rule). Only ``python -m bench`` calls
    this (bench/__main__.py), before anything imports python-can, so no process that may need MF4 loses it.
    """
    if command_of(argv) not in NO_MF4_COMMANDS or "can" in sys.modules or "asammdf" in sys.modules:
        return False
    sys.modules["asammdf"] = None  # type: ignore[assignment]
    return True


def command_of(argv: Sequence[str]) -> str | None:
    """The command named in ``argv`` (the first argument that is not an option of ``bench`` itself: the
    top-level options take no value), or None."""
    for arg in argv:
        if not arg.startswith("-"):
            return arg
    return None


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The ``bench`` parser: every command of :data:`COMMANDS` listed with its summary; those of ``commands``
    (default: all) with their whole parsers, from their modules (imported here), the others as names only."""
    full = set(COMMANDS) if commands is None else set(commands) & set(COMMANDS)
    parser = argparse.ArgumentParser(
        prog="bench",
        description="Adhesion-controller test bench for railway traction: a thermal creep-force plant and a "
                    "slip controller meeting over CAN, every frame recorded to MCAP.",
    )
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    subparsers = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND")
    for name, summary in COMMANDS.items():
        if name in full:
            importlib.import_module(f"{COMMANDS_PACKAGE}.{name}").add_subparser(subparsers)
        else:
            subparsers.add_parser(name, help=summary, add_help=False)
    return parser


def _stdout_to_devnull() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush does not fail on the closed pipe again
    (the Python documentation's recipe for SIGPIPE, library/signal.html, "Note on SIGPIPE")."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        pass
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real file descriptor (a test's captured stream)
        pass
    finally:
        os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``bench ARGV`` (default: ``sys.argv[1:]``); returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = command_of(argv)
    parser = build_parser([] if command is None else [command])
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout left (`bench log info X | head`): its choice, not an error
        _stdout_to_devnull()
        return 0
    except (BenchError, OSError, ValueError) as err:
        if args.debug:
            raise
        print(f"error: {err}", file=sys.stderr)
        return EXIT_ERROR
