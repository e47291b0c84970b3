"""Messages of a finished MCAP file read chunk by chunk, parsed with ``struct`` instead of mcap's record objects.

mcap's :class:`mcap.reader.SeekingReader` parses every record of a chunk through a stream object and a
dataclass per field group (about 20 µs per record), then filters on the topic; a bench recording holds three
records per frame (raw, decoded, truth), so reading one channel pays for all three. This reader takes the
same chunk indexes from the summary, skips the chunks that hold none of the wanted channels, decompresses and
CRC-checks a chunk as mcap does (``lz4.frame``, ``zstandard``, ``zlib.crc32``), and unpacks only the Message
records (opcode 0x05) of the wanted channels at their offsets. Record layout from the MCAP specification
(https://mcap.dev/spec, "Message" and "Chunk"): opcode uint8, record length uint64, then channel_id uint16,
sequence uint32, log_time uint64, publish_time uint64 and the data to the end of the record.

:func:`indexed_messages` reads whole channels at once (what :func:`bench.analysis.summary.load_trace` needs): each
chunk's Message Index records ("Message Index": opcode 0x07, record length uint64, channel_id uint16, then an
array of (log_time uint64, offset uint64) prefixed by its byte length uint32) locate the wanted channels'
messages, and their heads are read with numpy at those offsets: no Python step per record of the other channels,
no record object per message.
"""
from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from typing import IO, NamedTuple

import numpy as np

from mcap.exceptions import UnsupportedCompressionError
from mcap.stream_reader import CRCValidationError
from mcap.records import Channel, Chunk, Message
from mcap.data_stream import ReadDataStream

try:  # the same optional codecs mcap uses
    import lz4.frame as _lz4
except ImportError:  # pragma: no cover - lz4 is a dependency of mcap's writer extra the bench installs
    _lz4 = None
try:
    import zstandard as _zstd
except ImportError:  # pragma: no cover
    _zstd = None

_MESSAGE = 0x05
_RECORD = struct.Struct("<BQ")  # opcode, length
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel_id, sequence, log_time, publish_time
_HEAD = _RECORD.size + _MESSAGE_HEAD.size
_INDEX = 0x07
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel_id, byte length of the (log_time, offset) array
_INDEX_ENTRY = np.dtype([("log_time", "<u8"), ("offset", "<u8")])
#: byte positions in a Message record's head (opcode, length, channel_id, sequence, log_time, publish_time)
_LENGTH_BYTES, _CHANNEL_BYTES, _LOG_TIME_BYTES = np.arange(1, 9), np.arange(9, 11), np.arange(15, 23)


def chunk_records(chunk: Chunk) -> bytes:
    """The records of ``chunk`` decompressed, its CRC checked (when it has one).

    Raises
    ------
    mcap.exceptions.UnsupportedCompressionError
        The chunk's compression is neither ``""``, ``lz4`` nor ``zstd`` (or its module is missing).
    mcap.exceptions.CRCValidationError
        The decompressed records do not match the chunk's CRC.
    """
    if chunk.compression == "lz4":
        if _lz4 is None:
            raise UnsupportedCompressionError("lz4")
        data = _lz4.decompress(chunk.data)
    elif chunk.compression == "zstd":
        if _zstd is None:
            raise UnsupportedCompressionError("zstandard")
        data = _zstd.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise UnsupportedCompressionError(chunk.compression)
    if chunk.uncompressed_crc != 0 and zlib.crc32(data) != chunk.uncompressed_crc:
        raise CRCValidationError(expected=chunk.uncompressed_crc, actual=zlib.crc32(data), record=chunk)
    return data


def chunk_messages(data: bytes, wanted: set[int] | None) -> Iterator[Message]:
    """The Message records of the decompressed chunk ``data`` on the channel IDs ``wanted`` (None: all), in
    file order.

    Raises
    ------
    struct.error
        A record runs past the end of the chunk (a damaged length).
    """
    unpack_record, unpack_head = _RECORD.unpack_from, _MESSAGE_HEAD.unpack_from
    end = len(data)
    pos = 0
    while pos < end:
        opcode, length = unpack_record(data, pos)
        body = pos + _RECORD.size
        pos = body + length
        if pos > end:
            raise struct.error(f"record of {length} bytes at offset {body - _RECORD.size} runs past the chunk "
                               f"({end} bytes)")
        if opcode != _MESSAGE:
            continue
        channel_id, sequence, log_time, publish_time = unpack_head(data, body)
        if wanted is None or channel_id in wanted:
            yield Message(channel_id=channel_id, log_time=log_time, data=data[body + _MESSAGE_HEAD.size:pos],
                          publish_time=publish_time, sequence=sequence)


def iter_chunked(stream: IO[bytes], summary, topics: set[str] | None) -> Iterator[tuple[Channel, Message]]:
    """(channel, message) of ``topics`` (None: all) from the chunks listed in ``summary`` (an mcap
    :class:`~mcap.summary.Summary` with chunk indexes), in file order.

    A chunk whose message indexes name none of the wanted channels is not read (as mcap's seeking reader does).
    """
    channels = summary.channels
    wanted = None if topics is None else {cid for cid, c in channels.items() if c.topic in topics}
    for index in sorted(summary.chunk_indexes, key=lambda i: i.chunk_start_offset):
        if wanted is not None and index.message_index_offsets and wanted.isdisjoint(index.message_index_offsets):
            continue
        stream.seek(index.chunk_start_offset + 1 + 8)
        for msg in chunk_messages(chunk_records(Chunk.read(ReadDataStream(stream))), wanted):
            yield channels[msg.channel_id], msg


class ChannelMessages(NamedTuple):
    """One channel's messages in file order: log times [ns], positions in the file (ordinal of the chunk
    times 2**40 plus the offset in its records: they order the messages of all channels as the file does), data."""

    log_times: np.ndarray
    positions: np.ndarray
    data: list[bytes]


def _field(heads: np.ndarray, columns: np.ndarray, dtype: str) -> np.ndarray:
    """The little-endian field at byte ``columns`` of each row of ``heads`` (uint8, one record head per row)."""
    return np.ascontiguousarray(heads[:, columns]).view(dtype)[:, 0]


def _index_offsets(stream: IO[bytes], index, channel_id: int) -> np.ndarray:
    """Offsets in the chunk's records of the messages of ``channel_id``, from its Message Index record, in file
    order."""
    stream.seek(index.message_index_offsets[channel_id])
    opcode, _length, found, size = _INDEX_HEAD.unpack(stream.read(_INDEX_HEAD.size))
    if opcode != _INDEX or found != channel_id or size % _INDEX_ENTRY.itemsize:
        raise struct.error(f"no message index of channel {channel_id} at offset "
                           f"{index.message_index_offsets[channel_id]}")
    entries = np.frombuffer(stream.read(size), dtype=_INDEX_ENTRY)
    if len(entries) * _INDEX_ENTRY.itemsize != size:
        raise struct.error(f"the message index of channel {channel_id} runs past the end of the file")
    return np.sort(entries["offset"].astype(np.int64))


def _messages_at(data: bytes, offsets: np.ndarray, channel_id: int) -> tuple[np.ndarray, list[bytes]]:
    """(log times, data) of the Message records of ``channel_id`` at ``offsets`` of the chunk's ``data``."""
    if offsets.size and (offsets[0] < 0 or offsets[-1] + _HEAD > len(data)):
        raise struct.error(f"a message index of channel {channel_id} points outside its chunk")
    heads = np.frombuffer(data, dtype=np.uint8)[offsets[:, None] + np.arange(_HEAD)]
    lengths = _field(heads, _LENGTH_BYTES, "<u8").astype(np.int64)
    ends = offsets + _RECORD.size + lengths
    if ((heads[:, 0] != _MESSAGE) | (_field(heads, _CHANNEL_BYTES, "<u2") != channel_id)
            | (lengths < _MESSAGE_HEAD.size) | (ends > len(data))).any():
        raise struct.error(f"a message index of channel {channel_id} points to no message of that channel")
    starts = (offsets + _HEAD).tolist()
    return (_field(heads, _LOG_TIME_BYTES, "<u8").astype(np.int64),
            [data[a:b] for a, b in zip(starts, ends.tolist())])


def indexed_messages(stream: IO[bytes], summary, channel_ids: set[int]) -> dict[int, ChannelMessages] | None:
    """The messages of the channels ``channel_ids`` (those that have any), located by the chunks' message
    indexes; None when the file cannot be read this way (a chunk without message indexes, no statistics to
    check the counts against): the caller then parses the records.

    Every message index entry must point at a Message record of its channel, and the messages found per
    channel must number what the file's statistics count (a message the indexes left out is not lost silently).

    Raises
    ------
    struct.error
        A message index that points to no message of its channel, or counts that disagree.
    mcap.exceptions.CRCValidationError, mcap.exceptions.UnsupportedCompressionError
        As :func:`chunk_records`.
    """
    stats = summary.statistics
    if stats is None:
        return None
    parts: dict[int, tuple[list[np.ndarray], list[np.ndarray], list[bytes]]] = {c: ([], [], []) for c in channel_ids}
    for rank, index in enumerate(sorted(summary.chunk_indexes, key=lambda i: i.chunk_start_offset)):
        if not index.message_index_offsets:
            return None
        held = sorted(channel_ids.intersection(index.message_index_offsets))
        if not held:
            continue
        offsets = {cid: _index_offsets(stream, index, cid) for cid in held}
        stream.seek(index.chunk_start_offset + 1 + 8)
        data = chunk_records(Chunk.read(ReadDataStream(stream)))
        for cid, at in offsets.items():
            times, datas = _messages_at(data, at, cid)
            parts[cid][0].append(times)
            parts[cid][1].append((rank << 40) + at)
            parts[cid][2].extend(datas)
    found: dict[int, ChannelMessages] = {}
    for cid, (times, positions, datas) in parts.items():
        counted = stats.channel_message_counts.get(cid, 0)
        if len(datas) != counted:
            raise struct.error(f"the message indexes locate {len(datas)} messages of channel {cid}, the "
                               f"statistics count {counted}")
        if datas:
            found[cid] = ChannelMessages(np.concatenate(times), np.concatenate(positions), datas)
    return found
