"""MCAP as a python-can log format: can.Logger / can.LogReader, python -m can.logger and can.player."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import can
import pytest
from log_traffic import CODEC, cyclic_traffic, mixed_traffic

from bench.recording import RAW_TOPIC, McapReader, McapWriter, Recording, RecordingError, decoded_topic
from can_dbc import DEFAULT_DBC
from plant.errors import BenchError

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]


def keys(frames):
    return [(round(f.timestamp * 1e9), f.arbitration_id, f.is_extended_id, f.is_remote_frame, f.is_error_frame,
             f.dlc, bytes(f.data)) for f in frames]


def test_logger_and_logreader_dispatch_mcap_to_the_bench_classes(tmp_path):
    path = tmp_path / "x.mcap"
    frames = mixed_traffic(0.05, seed=1)
    writer = can.Logger(path)
    assert isinstance(writer, McapWriter)
    for frame in frames:
        writer(frame)  # python-can Listeners are callable
    writer.stop()
    writer.stop()  # idempotent, as python-can's own writers
    reader = can.LogReader(path)
    assert isinstance(reader, McapReader)
    with reader:
        assert keys(reader) == keys(frames)
    # a normal bench recording: raw, decoded channels of the package DBC, the DBC file attached
    rec = Recording(path)
    topics = rec.topics()
    assert topics[RAW_TOPIC] == len(frames)
    assert topics[decoded_topic("WheelSpeed")] == sum(f.arbitration_id == CODEC.frame_id("WheelSpeed")
                                                      for f in frames)
    assert rec.attachments() == {DEFAULT_DBC.name: Path(DEFAULT_DBC).read_bytes()}  # the file, byte for byte
    assert "versions" in rec.metadata()


def test_writer_with_a_dbc_path_attaches_it_and_refuses_append(tmp_path):
    with McapWriter(tmp_path / "d.mcap", dbc=DEFAULT_DBC) as writer:
        writer.on_message_received(cyclic_traffic(0.005, seed=2)[0])
    assert Recording(tmp_path / "d.mcap").attachments() == {DEFAULT_DBC.name: DEFAULT_DBC.read_bytes()}
    with pytest.raises(RecordingError, match="appended"):
        can.Logger(tmp_path / "e.mcap", append=True)


def test_unfinished_file_is_refused_by_the_reader_unless_allowed(tmp_path):
    path = tmp_path / "open.mcap"
    frames = cyclic_traffic(0.2, seed=3)
    writer = McapWriter(path, flush_period=0.05)
    for frame in frames:
        writer.on_message_received(frame)
    copy = tmp_path / "copy.mcap"
    copy.write_bytes(path.read_bytes())  # what a killed writer leaves
    writer.stop()
    with pytest.raises(BenchError, match="copy.mcap") as info:
        can.LogReader(copy)
    assert isinstance(info.value, ValueError)
    got = keys(McapReader(copy, allow_incomplete=True))
    assert 0 < len(got) < len(frames) and got == keys(frames)[:len(got)]


#: runs python-can's logger main with a sender thread on the same virtual channel; Ctrl-C after the frames
#: (SIGINT's default handler installed first: a process started in the background of a shell without job
#: control inherits SIGINT ignored, and interrupt_main() would then do nothing)
LOGGER_CHILD = """
import _thread, signal, sys, threading
signal.signal(signal.SIGINT, signal.default_int_handler)
import can, can.logger
from log_traffic import cyclic_traffic
frames = cyclic_traffic(0.05, seed=4)
def send():
    bus = can.Bus(interface="virtual", channel="logtest", receive_own_messages=False)
    import time
    while not started.is_set():
        started.wait(0.01)
    for f in frames:
        bus.send(f)
    bus.shutdown()
    done.set()
started, done = threading.Event(), threading.Event()
orig_recv = can.BusABC.recv
def recv(self, timeout=None):
    started.set()
    msg = orig_recv(self, timeout=0.2)
    if msg is None and done.is_set():
        _thread.interrupt_main()
    return msg
can.BusABC.recv = recv
threading.Thread(target=send, daemon=True).start()
sys.argv = ["can.logger", "-i", "virtual", "-c", "logtest", "-f", sys.argv[1]]
can.logger.main()
"""


def test_python_can_logger_records_an_mcap_file(tmp_path):
    path = tmp_path / "logged.mcap"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(HERE)])}
    proc = subprocess.run([sys.executable, "-c", LOGGER_CHILD, str(path)], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    got = list(can.LogReader(path))
    sent = cyclic_traffic(0.05, seed=4)
    # the virtual bus stamps frames with its receive time: compare everything else
    assert [k[1:] for k in keys(got)] == [k[1:] for k in keys(sent)]
    assert Recording(path).topics()[decoded_topic("TractionCommand")] == 10


def test_python_can_player_replays_an_mcap_file(tmp_path):
    path = tmp_path / "play.mcap"
    frames = cyclic_traffic(0.01, seed=5, names=("WheelSpeed",))
    with can.Logger(path) as writer:
        for frame in frames:
            writer(frame)
    proc = subprocess.run([sys.executable, "-m", "can.player", "-i", "virtual", "-c", "play", "-vv",
                           "--ignore-timestamps", str(path)], capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr
    played = [line for line in proc.stdout.splitlines() if "ID: 0110" in line or "ID:      110" in line]
    assert len(played) == len(frames) == 2, proc.stdout
