"""The live view: a real foxglove-sdk server on 127.0.0.1 and a real WebSocket client speaking Foxglove's
protocol receive the recording's very channels, schemas and payloads; the pacer on a simulated clock."""
from __future__ import annotations

import io
import json
import socket
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from foxglove_client import _HEADER, MESSAGE_DATA, FoxgloveClient
from mcap.reader import make_reader
from recording_traffic import load_small_dbc, mixed_traffic
from websockets.sync.server import serve

from bench.canbus.codec import Codec
from bench.cli import main
from bench.commands.live_option import LiveTap
from bench.faults.injection import Fault
from bench.realtime.bench_nodes import process_group
from bench.recording import McapRecorder, Recording, RecordingError
from bench.recording.live import LiveServer, WallPacer, import_foxglove, live_recorder, parse_address
from bench.recording.schemas import EVENTS_TOPIC
from bench.run.assembly import run_lockstep
from bench.run.spec import RunSpec


def recorded(path: Path) -> tuple[dict[str, tuple[str, str, bytes]], dict[str, list[tuple[int, bytes]]]]:
    """The file's channels (topic -> schema name, encoding, schema bytes) and messages per topic, as written."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding,
                              bytes(summary.schemas[c.schema_id].data)) for c in summary.channels.values()}
        messages: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        for _schema, channel, message in reader.iter_messages(log_time_order=False):
            messages[channel.topic].append((message.log_time, bytes(message.data)))
    return channels, messages


def test_a_websocket_client_receives_the_recordings_channels_and_payloads(tmp_path: Path) -> None:
    with LiveServer("127.0.0.1", 0, pace=True, wait_s=120.0) as server:
        client = FoxgloveClient(server.url)
        try:
            spec = RunSpec(scenario="default-v2", controller="peak-seeking", seed=3, duration_s=0.6,
                           faults=(("Plant", Fault("stop", start=0.3, end=0.4)),))  # events on /events too
            run = run_lockstep(spec, out_path=tmp_path / "live.mcap", live=server)
            last = sum(1 for _ in Recording(run.path).messages(["/can/raw"]))
            client.wait_for("/can/raw", last)  # the last messages may still be in flight on the socket
        finally:
            capture = client.close()
    assert capture.subprotocol in ("foxglove.sdk.v1", "foxglove.websocket.v1")
    channels, messages = recorded(Path(run.path))
    advertised = {c["topic"]: (c["schemaName"], c["schemaEncoding"], c["schema"].encode(), c["encoding"])
                  for c in capture.channels.values()}
    assert advertised == {topic: (*schema, "json") for topic, schema in channels.items()}
    # what preceded a subscription is missed, and how much that is depends on when the client's thread got to
    # subscribe (under load: 660 of 1204 once, beside two CPU hogs); from its first message on, every topic's
    # capture is the recorded tail without a gap
    for topic, got in capture.messages.items():
        assert got == messages[topic][len(messages[topic]) - len(got):], topic  # the recorded tail, byte for byte
    assert set(capture.messages) == {topic for topic, m in messages.items() if m}
    assert len(capture.messages[EVENTS_TOPIC]) >= 3  # the fault's start and end, the controller's timeouts


def test_the_file_is_the_same_with_and_without_the_live_view() -> None:
    db = load_small_dbc()
    traffic = mixed_traffic(db, np.random.default_rng(5), 200)
    files = []
    with LiveServer("127.0.0.1", 0) as server:
        for live in (None, server):
            out = io.BytesIO()
            with McapRecorder(out, db, live=live) as recorder:
                for frame, sender in traffic:
                    recorder.record(frame, sender=sender)
                recorder.record_truth(0.5, {"TrueMu": 0.3})
            files.append(out.getvalue())
    assert files[0] == files[1]


def test_the_pacer_holds_log_time_to_the_wall_clock_while_active() -> None:
    now = [100.0]
    slept = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    pacer = WallPacer(clock=lambda: now[0], sleep=sleep)
    assert pacer.wait(0, active=True) == 0.0                     # anchors: log time 0 is wall 100
    assert pacer.wait(500_000_000, active=True) == pytest.approx(0.5)
    assert now[0] == pytest.approx(100.5)
    now[0] += 0.2                                                # the run fell behind: no sleep
    assert pacer.wait(600_000_000, active=True) == 0.0
    assert pacer.wait(5_000_000_000, active=False) == 0.0        # nobody subscribed: full speed
    assert pacer.wait(6_000_000_000, active=True) == 0.0         # re-anchored at 6 s, no catching up
    assert pacer.wait(6_100_000_000, active=True) == pytest.approx(0.1)
    assert len(slept) == 2


def test_addresses_and_the_missing_extra_are_one_line_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    assert parse_address("127.0.0.1:8765") == ("127.0.0.1", 8765)
    assert parse_address(":0") == ("127.0.0.1", 0)
    assert parse_address("[::1]:9000") == ("::1", 9000)
    for bad in ("8765", "host:port", "127.0.0.1:70000"):
        with pytest.raises(RecordingError, match="--foxglove: expected"):
            parse_address(bad)
    monkeypatch.setitem(sys.modules, "foxglove", None)  # as if foxglove-sdk were not installed
    with pytest.raises(RecordingError, match=r"pip install 'adhesion-bench\[live\]'"):
        import_foxglove()


def test_a_taken_port_is_refused_in_one_line() -> None:
    with LiveServer("127.0.0.1", 0) as server:
        with pytest.raises(RecordingError, match=f"cannot serve on 127.0.0.1:{server.port}"):
            LiveServer("127.0.0.1", server.port)


def test_a_node_command_serves_the_frames_its_node_sends() -> None:
    spec = RunSpec(scenario="default-v2", controller="peak-seeking", seed=3)
    codec = Codec.from_dbc(spec.dbc_path())
    with LiveServer("127.0.0.1", 0, wait_s=120.0) as server:
        client = FoxgloveClient(server.url)
        try:
            tap = LiveTap(process_group(spec, "plant", codec=codec), live_recorder(codec.database, server))
            sent = [frame for k in range(200) for frame in tap.tick(k * 1e-3)]  # 0.2 s of the plant process
            tap.close()
            client.wait_for("/can/raw", len(sent))
        finally:
            capture = client.close()
    raw = [json.loads(data) for _t, data in capture.messages["/can/raw"]]
    assert 0.9 * len(sent) <= len(raw) <= len(sent)
    assert [(r["arbitration_id"], bytes(r["data"])) for r in raw] == \
        [(f.arbitration_id, bytes(f.data)) for f in sent[len(sent) - len(raw):]]
    speeds = [json.loads(data) for _t, data in capture.messages["/can/WheelSpeed"]]
    assert speeds and set(speeds[0]) == {s.name for s in codec.database.get_message_by_name("WheelSpeed").signals}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _connect(url: str, timeout_s: float = 60.0) -> FoxgloveClient:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            return FoxgloveClient(url)
        except OSError:  # the command's server is not up yet
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def test_bench_replay_foxglove_serves_the_replayed_recording(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    run = run_lockstep(RunSpec(scenario="high-speed-v2", controller="constant-creepage", seed=3, duration_s=0.2),
                       out_path=tmp_path / "rec.mcap")
    port = _free_port()
    done: dict[str, int] = {}
    command = threading.Thread(target=lambda: done.setdefault("rc", main(
        ["replay", run.path, "--afap", "--foxglove", f"127.0.0.1:{port}", "--foxglove-wait", "60"])))
    command.start()
    client = _connect(f"ws://127.0.0.1:{port}")
    command.join(timeout=120)
    _channels, messages = recorded(Path(run.path))
    # the command has sent everything; the last messages may still be on the socket
    client.wait_for("/can/raw", len(messages["/can/raw"]), timeout_s=30.0)
    capture = client.close()
    assert done == {"rc": 0}
    # --foxglove-wait held the first message until the client had subscribed, so what it got starts at the
    # recording's first message and runs without a gap; how much of the tail it got before the command's server
    # stopped (after its linger) depends on the machine (beside two CPU hogs, without the linger: 128-203 of 209)
    got = capture.messages.get("/can/raw", [])
    assert got and got == messages["/can/raw"][:len(got)]  # the recorded payloads and times
    assert main(["replay", run.path, "--resimulate", "--foxglove"]) == 1  # no bus, nothing to serve
    assert "--foxglove: serves the frames replayed on a bus" in capsys.readouterr().err


def test_the_client_subscribes_again_until_a_lagging_server_knows_the_channel() -> None:
    # foxglove-sdk may advertise a channel before it accepts subscriptions to it; beside two CPU hogs it refused
    # six immediate retries. A real WebSocket server on 127.0.0.1 here refuses the first 8 subscriptions (the
    # client must keep trying, a little later each time), then sends one message on the subscription.
    refusals = []

    def handler(connection) -> None:
        connection.send(json.dumps({"op": "advertise", "channels": [
            {"id": 7, "topic": "/t", "encoding": "json", "schemaName": "s", "schema": "{}", "schemaEncoding": "jsonschema"}]}))
        for text in connection:
            sub = json.loads(text)["subscriptions"][0]
            if len(refusals) < 8:
                refusals.append(time.monotonic())
                connection.send(json.dumps({"op": "status", "level": 2, "message": "unknown channel: 7"}))
                continue
            connection.send(_HEADER.pack(MESSAGE_DATA, sub["id"], 5) + b'{"x":1}')

    with serve(handler, "127.0.0.1", 0) as server:
        threading.Thread(target=server.serve_forever, daemon=True).start()
        client = FoxgloveClient(f"ws://127.0.0.1:{server.socket.getsockname()[1]}")
        try:
            assert client.wait_for("/t", 1, timeout_s=30.0)
        finally:
            capture = client.close()
            server.shutdown()
    assert capture.messages["/t"] == [(5, b'{"x":1}')]
    assert len(refusals) == 8 and refusals[-1] - refusals[0] >= 0.5  # not all at once: the delays doubled
