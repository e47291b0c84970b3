"""The recorder's fast paths: template JSON of decoded and truth channels, and a shared (memoised) decode,
give exactly the reference bytes."""
from __future__ import annotations

import io

import can
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from recording_traffic import load_small_dbc, mixed_traffic, random_signals

from bench.canbus.codec import Codec
from bench.recording import McapRecorder
from bench.recording.encoding import DecodedEncoder
from bench.recording.schemas import decoded_payload, dumps, truth_signals

CODEC = Codec.from_dbc()
DATABASES = (load_small_dbc(), CODEC.database)


def _reference_truth(message, signals) -> bytes:
    payload = decoded_payload(message, signals)
    values = {s.name for s in truth_signals(message)}
    return dumps({k: v for k, v in payload.items() if k in values})


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_template_json_equals_the_reference_encoder(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for db in DATABASES:
        for message in db.messages:
            encoder = DecodedEncoder(message)
            signals = message.decode(message.encode(random_signals(message, rng), strict=True), decode_choices=False)
            assert encoder(signals) == dumps(decoded_payload(message, signals))
            assert encoder.truth(signals) == _reference_truth(message, signals)


def test_unexpected_shapes_take_the_reference_path() -> None:
    message = CODEC.database.get_message_by_name("TractionCommand")
    encoder = DecodedEncoder(message)
    e2e = CODEC.e2e("TractionCommand")
    reordered = {"TorqueRequest": 12.5, "Mode": 1, e2e.counter: 2, e2e.crc: 7}
    odd_type = {e2e.crc: 7, e2e.counter: 2, "Mode": True, "TorqueRequest": 12.5}  # bool: JSON true, not 1
    for signals in (reordered, odd_type):
        assert encoder(signals) == dumps(decoded_payload(message, signals))
        assert encoder.truth(signals) == _reference_truth(message, signals)
    assert encoder(reordered).startswith(b'{"TorqueRequest":12.5,')
    assert b"\"Mode\":true" in encoder(odd_type)


def _record(frames, **options) -> bytes:
    out = io.BytesIO()
    recorder = McapRecorder(out, CODEC.database, **options)
    for msg, sender in frames:
        recorder.record(msg, sender=sender)
    recorder.finish()
    return out.getvalue()


@pytest.mark.parametrize("seed", [0, 1])
def test_shared_codec_decode_gives_the_same_file(seed: int) -> None:
    frames = mixed_traffic(CODEC.database, np.random.default_rng(seed), 300)
    codec = Codec(CODEC.database)
    shared = _record(frames, decode=lambda m, data: codec.raw_signals(m.frame_id, data))
    assert shared == _record(frames)
    assert len(codec._decode_memo) > 0  # the shared decode really was used


def test_messages_come_in_mcaps_log_time_order_even_when_the_file_is_not(tmp_path) -> None:
    """Recording.messages reads in file order and sorts stably by log time: the order of mcap's own
    log_time_order reader (ties in file order), here on chunks written out of time order and with ties."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    from bench.recording import Recording

    rng = np.random.default_rng(11)
    times = [int(t) for t in rng.integers(0, 40, size=300)]  # out of order, many equal times
    path = tmp_path / "shuffled.mcap"
    with path.open("wb") as f:
        writer = Writer(f, chunk_size=512)
        writer.start()
        schema = writer.register_schema(name="x", encoding="jsonschema", data=b"{}")
        channels = [writer.register_channel(topic=f"/t{k}", message_encoding="json", schema_id=schema)
                    for k in range(2)]
        for i, t in enumerate(times):
            writer.add_message(channels[i % 2], log_time=t, publish_time=t, data=f'{{"i": {i}}}'.encode())
        writer.finish()
    with path.open("rb") as f:
        expected = [(c.topic, m.log_time, m.data) for _s, c, m in make_reader(f).iter_messages(log_time_order=True)]
    got = [(m.topic, m.log_time_ns, f'{{"i": {m.values["i"]}}}'.encode()) for m in Recording(path).messages()]
    assert got == expected and len(got) == 300
    only = [(m.topic, m.log_time_ns) for m in Recording(path).messages("/t1")]
    assert only == [(topic, t) for topic, t, _ in expected if topic == "/t1"]


def test_repeated_payloads_and_odd_headers_give_the_reference_json(tmp_path) -> None:
    """The recorder's per-header plan and its memo of rendered payloads: every frame sent twice (the second
    time from the memo), on channels and senders with '%' in them; each message's bytes are the reference
    encoders' of cantools' decode."""
    from mcap.reader import make_reader

    from bench.recording.encoding import RawFrameEncoder
    from bench.recording.schemas import RAW_TOPIC, decoded_topic, raw_frame_payload, truth_topic

    db = CODEC.database

    def copy(msg, **changes):
        fields = {k: getattr(msg, k) for k in ("timestamp", "arbitration_id", "is_extended_id", "is_remote_frame",
                                               "is_error_frame", "channel", "dlc", "data", "is_fd", "bitrate_switch")}
        return can.Message(**{**fields, **changes})

    frames = [(copy(msg, channel="50%s") if k % 4 == 0 else msg, "%d" if k % 5 == 0 else sender)
              for k, (msg, sender) in enumerate(mixed_traffic(db, np.random.default_rng(3), 200))]
    later = [(copy(msg, timestamp=msg.timestamp + 1.0), sender) for msg, sender in frames]
    path = tmp_path / "rec.mcap"
    with McapRecorder(path, db) as recorder:
        for msg, sender in frames + later:
            recorder.record(msg, sender=sender)
    assert any(recorder._rendered.values())  # the second pass had a memo to read
    by_id = {m.frame_id: m for m in db.messages}
    expected: dict[str, list[bytes]] = {}
    for msg, sender in frames + later:
        message = None if msg.is_extended_id else by_id.get(msg.arbitration_id)
        if sender is None and message is not None and len(message.senders) == 1:
            sender = message.senders[0]
        expected.setdefault(RAW_TOPIC, []).append(
            dumps(raw_frame_payload(msg, sender=sender, name=None if message is None else message.name)))
        if message is None or msg.is_remote_frame or msg.is_error_frame or len(msg.data) != message.length:
            continue
        signals = message.decode(bytes(msg.data), decode_choices=False)
        expected.setdefault(decoded_topic(message.name), []).append(dumps(decoded_payload(message, signals)))
        if message.name in ("PlantTruth", "PlantTruthPeak"):
            expected.setdefault(truth_topic(message.name), []).append(_reference_truth(message, signals))
    got: dict[str, list[bytes]] = {}
    with open(path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic != "/events":
                got.setdefault(channel.topic, []).append(message.data)
    assert got == expected
    assert any(b'"channel":"50%s"' in raw for raw in got[RAW_TOPIC]) and any(b'"sender":"%d"' in raw for raw in
                                                                          got[RAW_TOPIC])
    assert RawFrameEncoder()(frames[0][0], sender="%d", name=None) == dumps(
        raw_frame_payload(frames[0][0], sender="%d", name=None))


@pytest.mark.parametrize("mode", [1, 1.0, 1.2, 0.6, 99, -0.0])
def test_enum_labels_of_values_off_the_scaled_table_are_the_reference_ones(mode) -> None:
    message = CODEC.database.get_message_by_name("TractionCommand")
    e2e = CODEC.e2e("TractionCommand")
    signals = {s.name: 0 for s in message.signals}
    signals.update({"Mode": mode, "TorqueRequest": 12.5, e2e.counter: 2, e2e.crc: 7})
    assert DecodedEncoder(message)(signals) == dumps(decoded_payload(message, signals))
