"""Instructions of a lockstep run, counted by valgrind's callgrind: the speed figure that a loaded machine does
not blur.

    .venv/bin/python benchmarks/perf_instructions.py [--scenario default-v2] [--duration 1.5]
                                                     [--recorder process|in-process] [--sha]

On a shared machine the CPU time of the same code varies by ±25 % from one run to the next (docs/performance.md);
the instructions it executes do not. This script re-runs itself under ``valgrind --tool=callgrind`` with
collection switched on only inside the timed call (``--toggle-collect`` on ``functools.reduce``, which wraps it),
after the imports and a 10 ms warm-up run, with ``PYTHONHASHSEED=0`` and ``OPENBLAS_NUM_THREADS=1`` (OpenBLAS's
idle worker threads would otherwise count their spinning). The recorder runs in its own process by default, as
``bench run`` does: the child is not traced (``--trace-children=no``), so the count is the bench's process, its
sender thread included. Prints the total instructions, the instructions per simulated second and, with ``--sha``,
the recording's sha256 (same seed, same bytes: compare before and after a change; a run under valgrind writes
the same bytes as one without). Where the instructions go is cProfile's to say (``perf_lockstep.py``): callgrind
sees the interpreter's C functions, not the Python ones. Needs valgrind (Debian: ``apt install valgrind``).
"""
from __future__ import annotations

import argparse
import functools
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from perf_lockstep import _machine

_CHILD = "--child"


def _run_child(scenario: str, duration: float, out: Path, recorder: str) -> None:
    """Inside valgrind: the imports and a warm-up (not collected), then the run inside ``functools.reduce``."""
    sys.path.insert(0, str(ROOT))
    from bench.canbus.codec import Codec
    from bench.run.assembly import run_lockstep
    from bench.run.spec import RunSpec

    codec = Codec.from_dbc()
    in_child = recorder == "process"
    run_lockstep(RunSpec(scenario=scenario, duration_s=0.01), out_path=out.with_suffix(".warm.mcap"), codec=codec,
                 recorder_process=in_child)

    def timed(_a: object, _b: object) -> None:
        run_lockstep(RunSpec(scenario=scenario, duration_s=duration), out_path=out, codec=codec,
                     recorder_process=in_child)

    functools.reduce(timed, [0, 1])


def count(scenario: str, duration: float, recorder: str) -> tuple[int, Path, Path]:
    """(instructions, the recording, the temporary directory holding both)."""
    if shutil.which("valgrind") is None:
        raise SystemExit("perf_instructions.py: valgrind not found (Debian: apt install valgrind)")
    tmp = Path(tempfile.mkdtemp(prefix="perf-instructions-"))
    out_file = tmp / "callgrind.out"
    recording = tmp / "run.mcap"
    env = {**os.environ, "PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1", "BENCH_RECORDER_PROCESS": "1",
           "PYTHONPATH": str(ROOT)}
    subprocess.run(["valgrind", "--tool=callgrind", "--trace-children=no", f"--callgrind-out-file={out_file}",
                    "--toggle-collect=functools_reduce", "--collect-atstart=no",
                    sys.executable, __file__, _CHILD, scenario, f"{duration!r}", str(recording), recorder],
                   check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    report = subprocess.run(["callgrind_annotate", str(out_file)], check=True, capture_output=True,
                            text=True).stdout
    total = re.search(r"([\d,]+)\s+\(100\.0%\)\s+PROGRAM TOTALS", report)
    if total is None:
        raise SystemExit(f"perf_instructions.py: no PROGRAM TOTALS in callgrind_annotate's report of {out_file}")
    return int(total.group(1).replace(",", "")), recording, tmp


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == [_CHILD]:
        _run_child(argv[1], float(argv[2]), Path(argv[3]), argv[4])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="default-v2")
    ap.add_argument("--duration", type=float, default=1.5, help="simulated seconds counted (default 1.5)")
    ap.add_argument("--recorder", choices=["process", "in-process"], default="process",
                    help="the MCAP recorder in its own process (not counted, as in bench run) or in the bench's")
    ap.add_argument("--sha", action="store_true", help="print the recording's sha256")
    args = ap.parse_args(argv)
    total, recording, tmp = count(args.scenario, args.duration, args.recorder)
    try:
        print(f"machine: {_machine()} (instruction counts do not depend on the load)")
        print(f"{args.scenario}, {args.duration:g} s simulated, recorder {args.recorder}: {total:,} instructions "
              f"({total / args.duration:.4g} per simulated s)")
        if args.sha:
            print(f"recording sha256 {hashlib.sha256(recording.read_bytes()).hexdigest()}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
