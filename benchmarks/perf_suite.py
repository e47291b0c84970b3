"""Thread CPU of lockstep runs of the library suite, as ``bench compare`` and the claim tests run them.

    .venv/bin/python benchmarks/perf_suite.py [--repeat N] [--mode worker|main] [--hash] [CASE ...]

A CASE is ``SCENARIO:CONTROLLER:SECONDS`` (default: mixed-v1, wet-start-v1, sanding-v1 and dry-high-speed-v3,
peak-seeking, 10 s each). Each case runs :func:`bench.commands.compare.run_case` (the lockstep run with its
MCAP recording, then its metrics) serially, ``--repeat`` times, and the least thread CPU is printed per
simulated second with the load average beside it.

``--mode worker`` (default) runs the cases in one spawned worker process, as ``bench compare``'s pool and the
claim tests do: the MCAP recorder is in the worker's process and its cost is in the thread CPU.
``--mode main`` runs them in this process: runs of >= 5 s record in a child process
(:class:`bench.recording.process.RecorderProcess`, on the other core), whose CPU is printed beside.

``--hash`` prints the sha256 of each recording (same seed, same bytes: compare before and after a change).
"""
from __future__ import annotations

import argparse
import hashlib
import multiprocessing
import os
import resource
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.commands.compare import Case, run_case  # noqa: E402

DEFAULT_CASES = ("mixed-v1:peak-seeking:10", "wet-start-v1:peak-seeking:10", "sanding-v1:peak-seeking:10",
                 "dry-high-speed-v3:peak-seeking:10")


def _case(text: str, out: Path) -> Case:
    try:
        scenario, controller, seconds = text.split(":")
        duration = float(seconds)
    except ValueError:
        raise SystemExit(f"perf_suite: case {text!r}: expected SCENARIO:CONTROLLER:SECONDS") from None
    return Case(scenario, controller, duration, 0, str(out / f"{scenario}--{controller}.mcap"))


def _timed(case: Case) -> tuple[float, float, str]:
    """(thread CPU of run_case [s], CPU of the reaped children meanwhile [s], sha256 of the recording)."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = run_case(case).cpu_s
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    child = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
    path = Path(case.path)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    path.unlink()  # a recording is never overwritten: the next repeat writes it again
    return cpu, child, digest


def _warm_up(out: str) -> None:
    """A 50 ms run first: the lazy imports (controller -> filterpy -> scipy) stay out of the timing."""
    run_case(Case("default-v2", "peak-seeking", 0.05, 0, str(Path(out) / "warm.mcap")))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=list(DEFAULT_CASES), metavar="CASE")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case; the least CPU is kept (default 3)")
    ap.add_argument("--mode", choices=("worker", "main"), default="worker")
    ap.add_argument("--hash", action="store_true", help="print the sha256 of each recording")
    args = ap.parse_args(argv)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; mode {args.mode}")
    with tempfile.TemporaryDirectory() as tmp:
        cases = [_case(c, Path(tmp)) for c in args.cases]
        pool = (ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
                if args.mode == "worker" else None)
        call = (lambda f, *a: pool.submit(f, *a).result()) if pool else (lambda f, *a: f(*a))
        try:
            call(_warm_up, tmp)
            total_cpu = total_s = 0.0
            for case, text in zip(cases, args.cases):
                runs = [call(_timed, case) for _ in range(max(1, args.repeat))]
                cpu, child, digest = min(runs)
                if len({r[2] for r in runs}) != 1:
                    print(f"  {text}: the recordings of the repeats differ!")
                total_cpu, total_s = total_cpu + cpu, total_s + case.duration
                line = (f"{text:34s} thread CPU {cpu:6.2f} s = {cpu / case.duration:.3f} s per simulated s "
                        f"(all: {' '.join(f'{r[0]:.2f}' for r in runs)})")
                if args.mode == "main":
                    line += f"; recorder child {child:.2f} s"
                print(line + f"; load {os.getloadavg()[0]:.2f}")
                if args.hash:
                    print(f"  sha256 {digest}")
        finally:
            if pool:
                pool.shutdown()
    print(f"total thread CPU {total_cpu:.2f} s for {total_s:g} simulated s ({total_cpu / total_s:.3f} s per s); "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
