"""Speed of the MCAP recorder and reader on the bench's traffic mix (package DBC, E2E-protected frames).

Run: ``.venv/bin/python benchmarks/perf_recording.py [--seconds 10] [--compression lz4] [--decode codec]
[--process] [--traffic RECORDING.mcap]``.
Prints microseconds of CPU per recorded frame (raw + decoded + truth channels, flush every second of log time;
decoded through the bench's codec as the lockstep recorder does, or through cantools; the recorder's
construction with the package DBC attached and its finish included), the real-time factor the recorder alone
keeps up with (target >= 20x), bytes per frame on disk, and microseconds per frame read back (``read_frames``),
best of three.
``--process`` times the recorder process's loop instead (:mod:`bench.recording.process`: the pickled batches of
frame tuples the bench sends, read from memory, unpickled, recorded; the DBC loaded by the child's codec), not its
~0.8 s of imports.
The traffic is one simulated second of the bench at its DBC cycle times (random values) repeated ``--seconds``
times, or with ``--traffic`` the frames of a recording (e.g. a lockstep run's: its payloads repeat as the bench's
do; ``--seconds`` is then the recording's span).
"""
from __future__ import annotations

import argparse
import io
import os
import pickle
import tempfile
import time
from pathlib import Path

import can
import numpy as np

from bench.canbus.codec import Codec
from bench.canbus.dbc import DEFAULT_DBC, cycle_time_s, load_dbc
from bench.canbus.e2e import AliveCounters
from bench.recording import FlushPolicy, McapRecorder, read_frames
from bench.recording import process
from bench.recording.atomic import claim_output
from bench.recording.fields import frame_fields
from bench.recording.schemas import TRUTH_MESSAGES


def traffic(codec: Codec, seconds: float, rng: np.random.Generator) -> list[can.Message]:
    """Every cyclic message at its cycle time for ``seconds``, random in-range values, in time order."""
    db = codec.database
    counters = AliveCounters()
    events = []
    for name in codec.names:
        message = db.get_message_by_name(name)
        period = cycle_time_s(message)
        if period is None:
            continue
        for k in range(int(seconds / period)):
            events.append((round(k * period * 1e6), message.frame_id, name))
    events.sort()
    frames = []
    for t_us, _id, name in events:
        message = db.get_message_by_name(name)
        signals = {}
        for sig in message.signals:
            if sig.name in codec.e2e(name).names:
                continue
            if sig.choices:
                signals[sig.name] = int(rng.choice(sorted(sig.choices)))
            else:
                signals[sig.name] = float(rng.uniform(sig.minimum, sig.maximum))
        frames.append(codec.message(name, signals, counter=counters.next(name), timestamp=t_us / 1e6,
                                    channel="bench"))
    return frames


def _record_in_process(path: Path, db, frames: list[can.Message], options: dict) -> None:
    with McapRecorder(path, db, dbc_file=DEFAULT_DBC, **options) as rec:
        for frame in frames:
            rec.record(frame)


def _process_stream(path: Path, frames: list[can.Message], compression: str) -> bytes:
    """What RecorderProcess writes to the child's stdin for ``frames`` (its start item, batches, finish)."""
    options = {"dbc_file": str(DEFAULT_DBC), "metadata": {}, "flush": FlushPolicy(), "compression": compression,
               "truth_messages": TRUTH_MESSAGES, "start_time": 0.0, "create_time_ns": 0, "chunk_size": 1 << 20,
               "time_base": None}
    fields = [frame_fields(f) for f in frames]
    items = [("start", claim_output(path), str(DEFAULT_DBC), True, options)]
    items += [("frames", fields[i:i + process.BATCH_FRAMES]) for i in range(0, len(fields), process.BATCH_FRAMES)]
    return b"".join(process._frame(item) for item in items + [("finish",)])


def _record_in_child_loop(path: Path, frames: list[can.Message], compression: str) -> float:
    """CPU [s] of the child's loop on ``frames`` (the stream built outside the timing)."""
    stream = _process_stream(path, frames, compression)
    reply = io.BytesIO()
    t0 = time.process_time()
    process._serve(io.BytesIO(stream), reply)
    cpu = time.process_time() - t0
    error = pickle.loads(reply.getvalue()[4:])
    if error is not None:
        raise SystemExit(f"perf_recording: the recorder process failed: {error}")
    return cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds of traffic")
    parser.add_argument("--compression", default="lz4", choices=["lz4", "zstd", "none"])
    parser.add_argument("--decode", default="codec", choices=["codec", "cantools"],
                        help="decoded channels through the bench's codec (the lockstep recorder's) or cantools")
    parser.add_argument("--process", action="store_true", help="time the recorder process's loop")
    parser.add_argument("--traffic", type=Path, default=None, metavar="RECORDING",
                        help="record the frames of this MCAP recording instead of random traffic")
    args = parser.parse_args()
    db = load_dbc()
    codec = Codec(db)
    if args.traffic is not None:
        frames = [f.message for f in read_frames(args.traffic)]
        args.seconds = frames[-1].timestamp - frames[0].timestamp
    else:
        frames = traffic(codec, args.seconds, np.random.default_rng(0))
    options = {"compression": args.compression}
    if args.decode == "codec":
        options["decode"] = lambda message, data: codec.raw_signals(message.frame_id, data)
    write_best = read_best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "perf.mcap"
        for _ in range(3):
            path.unlink(missing_ok=True)  # a recording is never overwritten
            if args.process:
                write_best = min(write_best, _record_in_child_loop(path, frames, args.compression))
            else:
                t0 = time.process_time()
                _record_in_process(path, db, frames, options)
                write_best = min(write_best, time.process_time() - t0)
            t0 = time.perf_counter()
            count = sum(1 for _ in read_frames(path))
            read_best = min(read_best, time.perf_counter() - t0)
        size = path.stat().st_size
    assert count == len(frames)
    n = len(frames)
    where = "recorder process loop" if args.process else "in-process recorder"
    print(f"{n} frames ({n / args.seconds:.0f} frames/s of simulated bench traffic), {args.compression}, {where}")
    print(f"record: {write_best / n * 1e6:.1f} us CPU/frame ({n / write_best:.0f} frames/s), "
          f"{write_best / args.seconds * 1e3:.1f} ms per simulated second: keeps up with "
          f"{args.seconds / write_best:.1f}x real time (target >= 20x); load average {os.getloadavg()[0]:.2f}")
    print(f"file:   {size / n:.1f} bytes/frame ({size / 1e6:.2f} MB)")
    print(f"read:   {read_best / n * 1e6:.1f} us/frame (read_frames)")


if __name__ == "__main__":
    main()
