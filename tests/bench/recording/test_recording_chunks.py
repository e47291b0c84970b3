"""The chunk reader (bench.recording.chunks) against mcap's own reader: the same messages, in the same order, from
files of every compression, any topic selection; a damaged chunk is refused."""
from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader
from recording_traffic import load_small_dbc, mixed_traffic

from bench.analysis.summary import load_trace
from bench.recording import McapRecorder, Recording, RecordingError


def _write(path, compression: str, seed: int, n: int = 600) -> None:
    db = load_small_dbc()
    # a small chunk size: many chunks, so the skipping of chunks without the wanted channels is exercised
    with McapRecorder(path, db, compression=compression, chunk_size=4096) as rec:
        for msg, sender in mixed_traffic(db, np.random.default_rng(seed), n):
            rec.record(msg, sender=sender)


def _mcap(path, topics) -> list[tuple[str, int, bytes]]:
    with open(path, "rb") as f:
        found = [(c.topic, m.log_time, m.data) for _s, c, m in make_reader(f, validate_crcs=True).iter_messages(
            topics=topics, log_time_order=True)]
    return found


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_same_messages_as_mcap_in_log_time_order(tmp_path, compression: str) -> None:
    path = tmp_path / f"r-{compression}.mcap"
    _write(path, compression, seed=3)
    rec = Recording(path)
    every = sorted(rec.topics())
    for topics in (None, ["/can/raw"], every[:2], every[1:]):
        assert list(rec.payloads(topics)) == _mcap(path, topics)
    assert len(_mcap(path, None)) > 600  # raw + decoded (+ truth) per frame


def test_load_trace_equals_one_json_loads_per_message(tmp_path) -> None:
    path = tmp_path / "t.mcap"
    _write(path, "lz4", seed=5)
    expected: dict[str, dict[str, list[float]]] = {}
    for msg in Recording(path).messages([t for t in Recording(path).topics()
                                         if t.startswith("/can/") and t != "/can/raw"]):
        cols = expected.setdefault(msg.topic[len("/can/"):], {"t": []})
        cols["t"].append(msg.log_time_ns / 1e9)
        for key, value in msg.values.items():
            if isinstance(value, (int, float)):
                cols.setdefault(key, []).append(float(value))
    trace = load_trace(path)
    assert list(trace) == list(expected)
    for name, cols in expected.items():
        assert list(trace[name]) == list(cols)
        for key, values in cols.items():
            assert trace[name][key].tolist() == values


def test_a_damaged_chunk_is_refused(tmp_path) -> None:
    path = tmp_path / "d.mcap"
    _write(path, "none", seed=7)
    data = bytearray(path.read_bytes())
    with open(path, "rb") as f:
        first = make_reader(f).get_summary().chunk_indexes[0]
    data[first.chunk_start_offset + first.chunk_length // 2] ^= 0xFF  # inside the records: the CRC disagrees
    path.write_bytes(bytes(data))
    with pytest.raises(RecordingError, match="unreadable MCAP data"):
        list(Recording(path).payloads())


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
@pytest.mark.parametrize("chunk_size", [256, 4096, 1 << 20])
def test_fast_writer_writes_the_stock_writers_bytes(compression: str, chunk_size: int) -> None:
    import io

    from mcap.writer import CompressionType, Writer

    from bench.recording.fastmcap import FastWriter

    kind = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD, "none": CompressionType.NONE}[compression]
    rng = np.random.default_rng(chunk_size)
    # log times out of order too (the statistics and chunk ranges keep min/max), several channels, empty data
    events = [(int(rng.integers(0, 3)), int(rng.integers(0, 10**9)), bytes(rng.integers(0, 256, rng.integers(0, 40),
               dtype=np.uint8)), int(rng.integers(0, 2**32))) for _ in range(500)]
    files = []
    for cls in (Writer, FastWriter):
        out = io.BytesIO()
        writer = cls(out, chunk_size=chunk_size, compression=kind)
        writer.start(profile="", library="test")
        schema = writer.register_schema(name="s", encoding="jsonschema", data=b"{}")
        channels = [writer.register_channel(topic=f"/t{i}", message_encoding="json", schema_id=schema)
                    for i in range(3)]
        for k, (channel, t, data, seq) in enumerate(events):
            writer.add_message(channels[channel], log_time=t, data=data, publish_time=t + 1, sequence=seq)
            if k % 97 == 0:
                writer.flush()  # the recorder's flush policy closes chunks early
        writer.finish()
        files.append(out.getvalue())
    assert FastWriter(io.BytesIO())._fast  # the fast path is the one compared (mcap's private fields known)
    assert files[0] == files[1]


def _grouped(rec: Recording, topics) -> dict[str, tuple[list[int], list[bytes]]]:
    """The reference: payloads() grouped by topic, in the order of each topic's first message."""
    grouped: dict[str, tuple[list[int], list[bytes]]] = {}
    for topic, log_time, data in rec.payloads(topics):
        times, datas = grouped.setdefault(topic, ([], []))
        times.append(log_time)
        datas.append(data)
    return grouped


def _assert_channel_payloads_are_the_grouped_payloads(path, topics) -> None:
    rec = Recording(path)
    found = rec.channel_payloads(topics)
    expected = _grouped(rec, topics)
    assert list(found) == list(expected)
    for topic, (times, datas) in expected.items():
        assert found[topic][0].dtype == np.int64 and found[topic][0].tolist() == times
        assert found[topic][1] == datas


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
def test_channel_payloads_read_through_the_message_indexes_equal_the_grouped_payloads(tmp_path,
                                                                                     compression: str) -> None:
    path = tmp_path / f"c-{compression}.mcap"
    _write(path, compression, seed=11)
    every = sorted(Recording(path).topics())
    for topics in (every, ["/can/raw"], every[:3], every[2:], []):
        _assert_channel_payloads_are_the_grouped_payloads(path, topics)


def test_channel_payloads_of_messages_out_of_log_time_order(tmp_path) -> None:
    """A file of another writer: log times out of order within and across chunks, equal times on several
    channels (file order decides there, as in payloads())."""
    from mcap.writer import Writer

    rng = np.random.default_rng(4)
    path = tmp_path / "shuffled.mcap"
    with open(path, "wb") as f:
        writer = Writer(f, chunk_size=512)
        writer.start(profile="", library="test")
        schema = writer.register_schema(name="s", encoding="jsonschema", data=b"{}")
        channels = [writer.register_channel(topic=f"/t{i}", message_encoding="json", schema_id=schema)
                    for i in range(4)]
        for k in range(400):
            t = int(rng.integers(0, 50))  # many equal log times
            writer.add_message(channels[int(rng.integers(0, 4))], log_time=t, publish_time=t,
                               data=b'{"k": %d}' % k, sequence=k)
        writer.finish()
    topics = sorted(Recording(path).topics())
    assert Recording(path).channel_payloads(topics)  # read through the indexes (chunks and statistics present)
    for subset in (topics, topics[1:], topics[:1]):
        _assert_channel_payloads_are_the_grouped_payloads(path, subset)


def _message_index(path, topic: str) -> tuple[int, int]:
    """(file offset of the first chunk's message index record of ``topic``, its channel id)."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    cid = next(c.id for c in summary.channels.values() if c.topic == topic)
    first = min((i for i in summary.chunk_indexes if cid in i.message_index_offsets),
                key=lambda i: i.chunk_start_offset)
    return first.message_index_offsets[cid], cid


@pytest.mark.parametrize("damage", ["offset", "count"])
def test_a_damaged_message_index_is_refused(tmp_path, damage: str) -> None:
    """An index entry that points into another record, or an index that leaves a message out (its array one
    entry shorter: the statistics count one more), is a RecordingError, not wrong or missing data."""
    path = tmp_path / "i.mcap"
    _write(path, "none", seed=13)
    at, _cid = _message_index(path, "/can/raw")
    data = bytearray(path.read_bytes())
    if damage == "offset":
        first_offset = at + 1 + 8 + 2 + 4 + 8  # opcode, length, channel id, array length, first log time
        data[first_offset] += 3
    else:
        length = int.from_bytes(data[at + 11:at + 15], "little")
        data[at + 11:at + 15] = (length - 16).to_bytes(4, "little")
    path.write_bytes(bytes(data))
    with pytest.raises(RecordingError, match="unreadable MCAP data.*message index"):
        Recording(path).channel_payloads(["/can/raw"])


@pytest.mark.parametrize("rows", [
    [{"a": 1, "b": 2.5, "s": "x"}, {"a": 3, "b": -1.0, "s": "y"}],  # one template: the one-array path
    [{"a": 1, "b": 2.5}, {"a": "label", "b": 1.0}],  # a string under a number of the first row
    [{"a": 1, "b": 2.5}, {"a": None, "b": 1.0}],  # a null
    [{"a": 1}, {"a": 2, "b": True}, {"b": 0.5}],  # keys that come and go
    [{"a": 2**70, "b": 1}, {"a": 1, "b": 2}],  # an int beyond int64
    [{"s": "only strings"}],
])
def test_numeric_columns_equal_the_key_by_key_reading(rows) -> None:
    from bench.analysis.summary import _numeric_columns

    expected: dict[str, list[float]] = {}
    for row in rows:
        for key, value in row.items():
            if isinstance(value, (int, float)):
                expected.setdefault(key, []).append(float(value))
    found = _numeric_columns(rows)
    assert list(found) == list(expected)
    for key, values in expected.items():
        assert found[key].dtype == float and found[key].tolist() == values
