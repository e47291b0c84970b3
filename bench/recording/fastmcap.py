"""mcap's :class:`mcap.writer.Writer` with a cheaper ``add_message``: the same bytes, about a third of the calls.

The stock ``add_message`` builds a :class:`mcap.records.Message`, then writes it through ``RecordBuilder`` one
field at a time (``start_record``, ``write2``, ``write4``, two ``write8``, the data, ``finish_record`` seeking
back to patch the length): about 15 Python calls per message, three messages per recorded frame. Here the
record header (opcode 0x05, length = 22 + data length, channel_id uint16, sequence uint32, log_time uint64,
publish_time uint64: the MCAP specification's Message record, https://mcap.dev/spec) is packed by one
``struct`` call into the chunk buffer, and the statistics, the chunk's time range and its message index are
updated exactly as mcap 1.6's ``Writer.add_message`` and ``ChunkBuilder.add_message`` do. A chunk's message
indexes are written by one ``struct`` call each (:class:`PackedMessageIndex`) instead of two ``write8`` calls
per message. Tested byte for byte against the stock writer. Another mcap version (whose private fields this class does not know) or an unchunked
writer falls back to the stock method.
"""
from __future__ import annotations

import struct
from itertools import chain

from mcap.records import MessageIndex
from mcap.writer import Writer

_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  # opcode, record length, channel_id, sequence, log_time, publish_time
_MESSAGE_OPCODE = 0x05
_MESSAGE_FIXED = 22  # channel_id + sequence + log_time + publish_time [bytes]
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, record length, channel_id, byte length of the entries
_INDEX_OPCODE = 0x07
_INDEX_FIXED = 6  # channel_id + entries length [bytes]
_INDEX_ENTRY = 16  # log_time, offset: two uint64 [bytes]


class PackedMessageIndex(MessageIndex):
    """mcap's MessageIndex record (opcode 0x07: channel_id uint16, entries length uint32, then log_time and
    offset uint64 per message) written with one ``struct.pack`` of all its entries: the same bytes as
    :meth:`mcap.records.MessageIndex.write`."""

    def write(self, stream) -> None:
        records = self.records
        size = _INDEX_ENTRY * len(records)
        stream.write(_INDEX_HEAD.pack(_INDEX_OPCODE, _INDEX_FIXED + size, self.channel_id, size))
        stream.write(struct.pack(f"<{2 * len(records)}Q", *chain.from_iterable(records)))


class FastWriter(Writer):
    """:class:`mcap.writer.Writer` whose :meth:`add_message` writes the same record with fewer calls."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        builder = getattr(self, "_Writer__chunk_builder", None)
        stats = getattr(self, "_Writer__statistics", None)
        buffer = getattr(getattr(builder, "record_writer", None), "_buffer", None)
        known = (builder is not None and stats is not None and buffer is not None
                 and hasattr(builder, "message_indices") and hasattr(self, "_Writer__finalize_chunk")
                 and isinstance(getattr(self, "_Writer__chunk_size", None), int))
        self._fast = known
        if known:
            self._stats, self._builder, self._records = stats, builder, builder.record_writer
            self._chunk_size = self._Writer__chunk_size  # type: ignore[attr-defined]
            self._finalize_chunk = self._Writer__finalize_chunk  # type: ignore[attr-defined]

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """Add a message to the chunk in progress (see :meth:`mcap.writer.Writer.add_message`)."""
        if not self._fast:
            super().add_message(channel_id, log_time, data, publish_time, sequence)
            return
        stats = self._stats
        if stats.message_count == 0 or log_time < stats.message_start_time:
            stats.message_start_time = log_time
        if log_time > stats.message_end_time:
            stats.message_end_time = log_time
        stats.channel_message_counts[channel_id] += 1
        stats.message_count += 1
        builder = self._builder
        if builder.num_messages == 0 or log_time < builder.message_start_time:
            builder.message_start_time = log_time
        if log_time > builder.message_end_time:
            builder.message_end_time = log_time
        index = builder.message_indices.get(channel_id)
        if index is None:
            index = builder.message_indices[channel_id] = PackedMessageIndex(channel_id=channel_id, records=[])
        buffer = self._records._buffer  # a new BytesIO after each chunk: read it every time
        index.records.append((log_time, buffer.tell()))
        builder.num_messages += 1
        buffer.write(_MESSAGE_RECORD.pack(_MESSAGE_OPCODE, _MESSAGE_FIXED + len(data), channel_id, sequence,
                                          log_time, publish_time))
        buffer.write(data)
        if buffer.tell() > self._chunk_size:  # mcap's __maybe_finalize_chunk: the chunk builder's count
            self._finalize_chunk()

