"""Lockstep bench speed: real-time factor of the default scenario with recording, frames/s, and a profile.

    .venv/bin/python benchmarks/perf_lockstep.py [--duration S] [--profile-duration S] [--top N]
                                                 [--recorder auto|process|in-process] [--repeat N]

Prints the machine, the real-time factor (simulated s per wall s), the CPU
time of the bench's thread (what a free second core leaves on the critical path: with the recorder in its own
process the MCAP writing is not in it), the frames per wall second through bus model + python-can virtual
buses + codec + MCAP recorder, and a cProfile breakdown (own time per function, grouped by module) of a shorter
run (the bench's process only).
"""
from __future__ import annotations

import argparse
import cProfile
import os
import platform
import pstats
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.canbus.codec import Codec  # noqa: E402
from bench.run.assembly import run_lockstep  # noqa: E402
from bench.run.spec import RunSpec  # noqa: E402


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.platform()}, {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def _warm_up(out: Path, codec: Codec) -> None:
    """A 10 ms run first: the nodes' lazy imports (controller -> filterpy -> scipy, seconds) stay out of the
    timing."""
    run_lockstep(RunSpec(scenario="default-v2", duration_s=0.01), out_path=out, codec=codec)


RECORDER_MODES = {"auto": None, "process": True, "in-process": False}


def _run(duration: float, out: Path, codec: Codec, recorder_process: bool | None = None):
    start, cpu = time.perf_counter(), time.thread_time()
    done = run_lockstep(RunSpec(scenario="default-v2", duration_s=duration), out_path=out, codec=codec,
                        recorder_process=recorder_process)
    return done, time.perf_counter() - start, time.thread_time() - cpu


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="simulated seconds for the timing run")
    ap.add_argument("--profile-duration", type=float, default=5.0, help="simulated seconds for the profile")
    ap.add_argument("--top", type=int, default=25, help="functions listed in the profile")
    ap.add_argument("--recorder", choices=sorted(RECORDER_MODES), default="auto",
                    help="MCAP recorder in its own process, in the bench's, or run_lockstep's choice (auto)")
    ap.add_argument("--repeat", type=int, default=1, help="timing runs (each printed)")
    args = ap.parse_args(argv)
    codec = Codec.from_dbc()
    print(f"machine: {_machine()}; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory() as tmp:
        _warm_up(Path(tmp) / "warm.mcap", codec)
        mode = RECORDER_MODES[args.recorder]
        for k in range(max(1, args.repeat)):
            out = Path(tmp) / f"timing-{k}.mcap"  # a recording is never overwritten
            done, wall, cpu = _run(args.duration, out, codec, mode)
            frames = done.result.total_frames
            size = out.stat().st_size
            print(f"default-v2, {args.duration:g} s simulated in {wall:.2f} s wall (recorder {args.recorder}): "
                  f"real-time factor {args.duration / wall:.2f}x; bench thread CPU {cpu:.2f} s "
                  f"({args.duration / cpu:.2f}x; target >= 12x, issue 15); load average {os.getloadavg()[0]:.2f}")
            print(f"frames: {frames} ({frames / args.duration:.0f} per simulated s, {frames / wall:.0f} per wall s "
                  f"through bus model + virtual buses + codec + recorder); bus load "
                  f"{100 * done.result.bus_load:.1f} %; recording {size / 1e6:.2f} MB")
        prof = cProfile.Profile()
        prof.enable()
        _run(args.profile_duration, Path(tmp) / "profile.mcap", codec, mode)
        prof.disable()
    stats = pstats.Stats(prof)
    by_area: dict[str, float] = defaultdict(float)
    total = 0.0
    for (file, _line, _fn), (_cc, _nc, tt, _ct, _callers) in stats.stats.items():  # type: ignore[attr-defined]
        total += tt
        path = file.replace("\\", "/")
        area = "other"
        for key in ("plant/", "controller/", "bench/recording", "bench/nodes", "bench/canbus/codec",
                    "bench/canbus/busmodel", "bench/run/lockstep", "bench/canbus/virtual", "bench/canbus/frames",
                    "cantools", "crccheck", "filterpy", "can/",
                    "mcap", "json", "numpy", "copy.py", "queue.py", "threading", "dataclasses"):
            if key in path:
                area = key.rstrip("/")
                break
        by_area[area] += tt
    print(f"\nprofile of {args.profile_duration:g} s simulated: own time by area (total {total:.2f} s)")
    for area, tt in sorted(by_area.items(), key=lambda kv: -kv[1]):
        print(f"  {area:18s} {tt:7.3f} s  {100 * tt / total:5.1f} %")
    print()
    stats.sort_stats("tottime").print_stats(args.top)
    return 0


if __name__ == "__main__":
    sys.exit(main())
