"""The recorder in its own process writes the same bytes as the in-process McapRecorder, and reports failures."""
from __future__ import annotations

from pathlib import Path

import can
import numpy as np
import pytest
from recording_traffic import SMALL_DBC, load_small_dbc, mixed_traffic

from bench.canbus.codec import Codec
from bench.faults.injection import Fault
from bench.recording import FlushPolicy, McapRecorder, Recording, RecordingError
from bench.recording.process import RecorderProcess, frame_fields, message_from_fields
from bench.recording.schemas import EVENTS_TOPIC
from bench.run.assembly import (RECORDER_PROCESS_ENV, RECORDER_PROCESS_MIN_S, _recorder_process_pays,
                                 run_lockstep)
from bench.run.spec import RunSpec

METADATA = {"run": {"scenario": "mixed", "seed": 3}, "creep_law": {"name": "x", "params": {"mu": 0.3}}}


@pytest.fixture(scope="module")
def traffic():
    return mixed_traffic(load_small_dbc(), np.random.default_rng(20240602), 1200)


def _feed(rec, traffic) -> None:
    half = len(traffic) // 2
    for frame, sender in traffic[:half]:
        rec.record(frame, sender=sender)
    rec.add_metadata("middle", {"k": 1})  # between frames: must land at the same place in the file
    for frame, sender in traffic[half:]:
        rec.record(frame, sender=sender)
    rec.finish()


def test_mixed_traffic_gives_the_in_process_bytes(tmp_path: Path, traffic) -> None:
    """Every kind of frame (unknown/extended IDs, remote, error, FD, short frames, named senders, int/None
    channels), small batches so that many cross the pipe, a metadata record in the middle."""
    local = McapRecorder(tmp_path / "local.mcap", load_small_dbc(), dbc_file=SMALL_DBC, metadata=METADATA,
                         flush=FlushPolicy(log_period=0.01))
    _feed(local, traffic)
    child = RecorderProcess(tmp_path / "child.mcap", SMALL_DBC, metadata=METADATA,
                            flush=FlushPolicy(log_period=0.01), batch=37)
    _feed(child, traffic)
    assert child.finished
    data = (tmp_path / "child.mcap").read_bytes()
    assert data == (tmp_path / "local.mcap").read_bytes()
    assert len(list(Recording(tmp_path / "child.mcap").frames())) == len(traffic)


def test_frame_fields_round_trip(traffic) -> None:
    for frame, _ in traffic:
        back = message_from_fields(frame_fields(frame))
        assert frame_fields(back) == frame_fields(frame)
        assert back.equals(frame, timestamp_delta=0.0) and back.channel == frame.channel


def test_run_lockstep_with_the_recorder_process_is_byte_identical(tmp_path: Path) -> None:
    codec = Codec.from_dbc()
    spec = RunSpec(scenario="default-v2", seed=11, duration_s=0.3,
                   faults=(("Plant", Fault("stop", start=0.1, end=0.2)),))  # node events cross the pipe too
    runs = [run_lockstep(spec, out_path=tmp_path / f"{flag}.mcap", codec=codec, recorder_process=flag)
            for flag in (False, True)]
    assert runs[0].result.total_frames == runs[1].result.total_frames > 200
    assert Path(runs[1].path).read_bytes() == Path(runs[0].path).read_bytes()
    assert len(list(Recording(runs[1].path).messages(EVENTS_TOPIC))) >= 4


def test_a_failing_child_is_reported_at_finish(tmp_path: Path, traffic) -> None:
    rec = RecorderProcess(tmp_path / "bad.mcap", SMALL_DBC)
    for frame, sender in traffic[:50]:
        rec.record(frame, sender=sender)
    rec.record(can.Message(timestamp=-1.0, arbitration_id=0x200, data=bytes(8)))  # the child refuses it
    with pytest.raises(RecordingError, match=r"bad.mcap: .*timestamp: expected a finite time >= 0 s"):
        rec.finish()
    rec.finish()  # idempotent
    with pytest.raises(RecordingError, match="finished"):
        rec.record(traffic[0][0])


def test_a_missing_dbc_is_reported(tmp_path: Path) -> None:
    rec = RecorderProcess(tmp_path / "x.mcap", tmp_path / "none.dbc")
    with pytest.raises(RecordingError, match="none.dbc"):
        rec.finish()


def test_refused_options(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="clock"):
        RecorderProcess(tmp_path / "x.mcap", SMALL_DBC, flush=FlushPolicy(clock_period=1.0, clock=lambda: 0.0))
    with pytest.raises(RecordingError, match="compression"):
        RecorderProcess(tmp_path / "x.mcap", SMALL_DBC, compression="gzip")
    with pytest.raises(RecordingError, match="batch"):
        RecorderProcess(tmp_path / "x.mcap", SMALL_DBC, batch=0)


def test_default_choice_of_the_recorder_process(monkeypatch) -> None:
    codec = Codec.from_dbc()
    monkeypatch.delenv(RECORDER_PROCESS_ENV, raising=False)
    assert _recorder_process_pays(RECORDER_PROCESS_MIN_S, codec) is True  # pytest runs in a main process
    assert _recorder_process_pays(RECORDER_PROCESS_MIN_S / 2, codec) is False  # short: waiting for the child
    assert _recorder_process_pays(RECORDER_PROCESS_MIN_S, Codec(codec.database)) is False  # no file to load
    monkeypatch.setenv(RECORDER_PROCESS_ENV, "0")
    assert _recorder_process_pays(RECORDER_PROCESS_MIN_S, codec) is False  # asked to record in-process


def test_the_file_is_finished_when_the_bench_process_vanishes(tmp_path: Path, traffic) -> None:
    """The pipe closing without a finish (the bench's process killed) still leaves a complete file."""
    rec = RecorderProcess(tmp_path / "cut.mcap", SMALL_DBC, batch=10)
    for frame, sender in traffic[:100]:
        rec.record(frame, sender=sender)
    rec._push_batch()
    rec._outbox.put(None)  # what the death of the bench's process looks like to the child: end of its stdin
    rec._sender.join()
    assert rec._process.wait(timeout=60) == 0
    rec._process.stdout.close()
    assert len(list(Recording(tmp_path / "cut.mcap").frames())) == 100  # readable without allow_incomplete
