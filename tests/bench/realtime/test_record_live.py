"""Real time, through a python-can-remote server: ``bench record --foxglove`` (a real recorder process) serves
the frames it records to a real Foxglove WebSocket client, byte for byte as they land in its file."""
from __future__ import annotations

import json
import signal
import socket
import sys
import time
from pathlib import Path

import can
import pytest
from mcap.reader import make_reader

from bench.canbus.codec import Codec
from bench.realtime.processes import NodeProcess, bench_command, stop_all
from bench.realtime.remote_server import RemoteServer
from bench.recording import Recording

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "recording"))
from foxglove_client import FoxgloveClient  # noqa: E402  (the live-view tests' protocol client)

FRAMES = 100
CYCLE = 0.005


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.realtime
def test_bench_record_serves_what_it_records(remote_server: RemoteServer, tmp_path: Path) -> None:
    codec = Codec.from_dbc()
    port = _free_port()
    recorder = NodeProcess("recorder", bench_command("record", "--interface", "remote", "--channel",
                                                     remote_server.url, "--out", str(tmp_path), "--name", "live.mcap",
                                                     "--foxglove", f"127.0.0.1:{port}", "--foxglove-wait", "60"),
                           tmp_path)
    bus = can.Bus(interface="remote", channel=remote_server.url)
    client = None
    try:
        recorder.start().wait_ready(300)
        client = FoxgloveClient(f"ws://127.0.0.1:{port}")  # the server is up before the node says ready
        for k in range(FRAMES):  # --foxglove-wait holds the first message until the client has subscribed
            bus.send(codec.message("WheelSpeed", {"WheelAngularSpeed": 0.01 * k}, counter=k % 16))
            time.sleep(CYCLE)
        served = client.wait_for("/can/raw", FRAMES, timeout_s=60)  # the last ones may still be on the socket
        code = recorder.stop(sig=signal.SIGINT, timeout=60)
    finally:
        bus.shutdown()
        stop_all([recorder])
        capture = client.close() if client is not None else None
    assert served and code == 0, recorder.log_tail()
    got = [data for _t, data in capture.messages["/can/raw"]]
    with open(tmp_path / "live.mcap", "rb") as f:
        recorded = [bytes(m.data) for _s, c, m in make_reader(f).iter_messages() if c.topic == "/can/raw"]
    assert len(recorded) == FRAMES and got == recorded
    assert [bytes(f.message.data) for f in Recording(tmp_path / "live.mcap").frames()] == \
        [bytes(codec.message("WheelSpeed", {"WheelAngularSpeed": 0.01 * k}, counter=k % 16).data)
         for k in range(FRAMES)]


@pytest.mark.realtime
def test_bench_plant_foxglove_serves_its_frames_and_events(tmp_path: Path) -> None:
    """A real ``bench plant --foxglove`` process alone on a virtual bus, with a fault window on what it sends: a
    WebSocket client sees the recording's channels advertised, the plant's frames and the fault window's start
    on /events (``--foxglove-wait`` holds the first message until the client has subscribed), and SIGINT stops
    it cleanly. About 3 s of CPU, nearly all the interpreter's imports."""
    port = _free_port()
    plant = NodeProcess("plant", bench_command("plant", "--interface", "virtual", "--channel", "fox-plant",
                                               "--foxglove", f"127.0.0.1:{port}", "--foxglove-wait", "60",
                                               "--fault", "stop,start=0.1,end=0.2"), tmp_path)
    client = None
    try:
        plant.start().wait_ready(300)
        client = FoxgloveClient(f"ws://127.0.0.1:{port}")  # the server is up before the node says ready
        seen = client.wait_for("/can/raw", 5, timeout_s=60) and client.wait_for("/events", 1, timeout_s=60)
        code = plant.stop(sig=signal.SIGINT, timeout=60)
    finally:
        stop_all([plant])
        capture = client.close() if client is not None else None
    assert seen and code == 0, plant.log_tail()
    topics = {channel["topic"] for channel in capture.channels.values()}
    assert {"/can/raw", "/can/WheelSpeed", "/events"} <= topics
    sender = {json.loads(data)["arbitration_id"] for _t, data in capture.messages["/can/raw"]}
    assert Codec.from_dbc().database.get_message_by_name("WheelSpeed").frame_id in sender
    events = [json.loads(data) for _t, data in capture.messages["/events"]]
    assert any(e["name"] == "Plant" and e["message"] == "injected fault stop on every message: active"
               for e in events), events
