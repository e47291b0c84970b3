"""Reading recordings back: frames as :class:`can.Message`, decoded channels as dicts, metadata, attachments.

A finished file is read through mcap's indexed reader. A file whose writer never finished (killed process, no
footer) is refused unless ``allow_incomplete=True``: then mcap's stream reader reads it from the start up to
the first incomplete record, which recovers every chunk flushed before the writer died. Anything mcap cannot
read raises :class:`~bench.recording.RecordingError` naming the file.
"""
from __future__ import annotations

import io
import json
import os
import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import can
import numpy as np
from mcap.exceptions import McapError
from mcap.writer import MCAP0_MAGIC as MCAP_MAGIC
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from bench.recording.atomic import no_such_file
from bench.recording.chunks import indexed_messages, iter_chunked
from bench.recording.errors import RecordingError
from bench.recording.schemas import RAW_TOPIC, frame_from_payload
from bench.recording.timebase import start_ns_of

#: what mcap, lz4 and json raise on damaged bytes (MemoryError/OverflowError: absurd lengths in a damaged header)
_READ_ERRORS = (McapError, struct.error, ValueError, EOFError, IndexError, KeyError, RuntimeError,
                MemoryError, OverflowError)


class _BoundedFile(io.BufferedReader):
    """A file whose ``read(n)`` never asks for more than what is left of it.

    A damaged record length (say 2**60) would otherwise make ``read`` preallocate that many bytes: a
    MemoryError at best, gigabytes of memory and minutes at worst. Capped, the read comes back short and mcap
    reports a truncated record, which becomes a :class:`RecordingError`.
    """

    def read(self, size: int | None = -1) -> bytes:
        if size is not None and size > 0:
            size = min(size, max(0, os.fstat(self.fileno()).st_size - self.tell()))
        return super().read(size)


def _open(path: str | os.PathLike[str]) -> _BoundedFile:
    return _BoundedFile(io.FileIO(path, "r"))


@dataclass(frozen=True)
class RecordedFrame:
    """One frame of ``/can/raw``: the python-can message, its log time [ns], sender node and DBC name."""

    message: can.Message
    log_time_ns: int
    sender: str | None
    name: str | None


@dataclass(frozen=True)
class RecordedMessage:
    """One JSON message of any channel: topic, log time [ns], decoded payload."""

    topic: str
    log_time_ns: int
    values: dict[str, Any]


@dataclass(frozen=True)
class Scan:
    """Everything a sequential read got out of a file, up to its first unreadable record (in file order).

    ``error`` says why reading stopped early (empty when the file was read to its end).
    """

    header: Header | None
    channels: dict[int, Channel]
    schemas: dict[int, Schema]
    messages: list[Message]
    metadata: list[Metadata]
    attachments: list[Attachment]
    error: str


def _fail(path: Path, err: BaseException) -> RecordingError:
    return RecordingError(f"{path}: unreadable MCAP data ({type(err).__name__}: {err})")


def scan(path: str | os.PathLike[str]) -> Scan:
    """Read ``path`` from the start with mcap's stream reader (chunk CRCs checked) up to the first bad record.

    This is how an unfinished file is recovered: every chunk flushed before the writer died is complete. Raises
    :class:`RecordingError` when nothing at all can be read (not an MCAP file, or empty).
    """
    path = Path(path)
    found = Scan(None, {}, {}, [], [], [], "")
    header = None
    error = ""
    with _open(path) as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Message):
                    found.messages.append(record)
                elif isinstance(record, Schema):
                    found.schemas[record.id] = record
                elif isinstance(record, Channel):
                    found.channels[record.id] = record
                elif isinstance(record, Metadata):
                    found.metadata.append(record)
                elif isinstance(record, Attachment):
                    found.attachments.append(record)
                elif isinstance(record, Header):
                    header = record
        except _READ_ERRORS as err:
            if not (found.schemas or found.messages or found.metadata or found.attachments):
                raise _fail(path, err) from err
            error = f"{type(err).__name__}: {err}"
    return Scan(header, found.channels, found.schemas, found.messages, found.metadata, found.attachments, error)


class Recording:
    """An MCAP recording on disk, opened for reading.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.mcap`` file.
    allow_incomplete : bool
        Accept a file whose writer never finished and read what its flushed chunks hold.

    Attributes
    ----------
    complete : bool
        ``True`` for a finished file (summary and footer present).
    recovery_error : str or None
        For an incomplete file, why reading stopped (the first unreadable record).
    """

    def __init__(self, path: str | os.PathLike[str], *, allow_incomplete: bool = False) -> None:
        self.path = Path(path)
        self._recovered: Scan | None = None
        #: the summary and the metadata records, read once (a finished file does not change)
        self._summary_read: Any = None
        self._metadata_read: dict[str, dict[str, str]] | None = None
        if not self.path.is_file():
            raise RecordingError(no_such_file(self.path))
        with _open(self.path) as f:
            magic = f.read(len(MCAP_MAGIC))
        if not MCAP_MAGIC.startswith(magic):  # (a prefix of it: an MCAP file cut short, read as truncated below)
            raise RecordingError(f"{self.path}: not an MCAP file (it does not start with the MCAP magic bytes); "
                                 "a CAN log of another format is read by its suffix (.asc, .blf, ...)")
        try:
            with _open(self.path) as f:
                summary = make_reader(f).get_summary()
            complete = summary is not None
            problem = "" if complete else "no summary"
            self._summary_read = summary
        except (*_READ_ERRORS, OSError) as err:  # OSError: seeking before the start of a short file
            complete, problem = False, f"{type(err).__name__}: {err}"
        self.complete = complete
        if not complete:
            if not allow_incomplete:
                raise RecordingError(f"{self.path}: not a finished MCAP file ({problem}); it is truncated or "
                                     f"its writer never finished: recover it with `bench log recover "
                                     f"{self.path} FINISHED.mcap`")
            found = scan(self.path)
            # log-time order; the sort is stable, so equal times keep file (bus) order
            self._recovered = Scan(found.header, found.channels, found.schemas,
                                   sorted(found.messages, key=lambda m: m.log_time), found.metadata,
                                   found.attachments, found.error)
        self.recovery_error = None if self._recovered is None else self._recovered.error

    def _fail(self, err: BaseException) -> RecordingError:
        return _fail(self.path, err)

    # -- raw records -----------------------------------------------------------------------------------------
    def _iter(self, topics: Iterable[str] | None) -> Iterator[tuple[Channel, Message]]:
        wanted = None if topics is None else set(topics)
        if self._recovered is not None:
            for msg in self._recovered.messages:
                channel = self._recovered.channels.get(msg.channel_id)
                if channel is None:
                    raise RecordingError(f"{self.path}: message on unknown channel {msg.channel_id}")
                if wanted is None or channel.topic in wanted:
                    yield channel, msg
            return
        # mcap's log-time order is (log time, then position in the file); its heap of Python comparisons costs
        # more than the parsing. The file's order sorted stably by log time is the same order (and already
        # sorted in a recording the bench wrote, whose messages are written in log-time order).
        # The chunks are parsed by bench.recording.chunks (only the wanted channels' messages, no record objects
        # for the others); a file without chunk indexes goes through mcap's reader.
        try:
            with _open(self.path) as f:
                summary = self._summary_read
                if summary is not None and summary.chunk_indexes:
                    found = list(iter_chunked(f, summary, wanted))
                else:
                    found = [(channel, msg) for _schema, channel, msg in make_reader(f, validate_crcs=True)
                             .iter_messages(topics=None if wanted is None else sorted(wanted), log_time_order=False)]
        except _READ_ERRORS as err:
            raise self._fail(err) from err
        times = [msg.log_time for _channel, msg in found]
        if any(a > b for a, b in zip(times, times[1:])):
            found.sort(key=lambda item: item[1].log_time)
        yield from found

    def messages(self, topic: str | Iterable[str] | None = None) -> Iterator[RecordedMessage]:
        """Messages of ``topic`` (one topic, several, or all), JSON-decoded, in log-time order."""
        topics = [topic] if isinstance(topic, str) else topic
        for channel, msg in self._iter(topics):
            try:
                values = json.loads(msg.data)
            except ValueError as err:
                raise self._fail(err) from err
            yield RecordedMessage(channel.topic, msg.log_time, values)

    def payloads(self, topic: str | Iterable[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """(topic, log time [ns], JSON bytes) of the messages of ``topic`` (one, several, or all) in log-time
        order, not decoded: for a caller that parses many at once (:func:`bench.analysis.summary.load_trace`)."""
        topics = [topic] if isinstance(topic, str) else topic
        for channel, msg in self._iter(topics):
            yield channel.topic, msg.log_time, msg.data

    def channel_payloads(self, topics: Iterable[str]) -> dict[str, tuple[np.ndarray, list[bytes]]]:
        """topic -> (log times [ns] as int64, JSON bytes) of each of ``topics`` that has messages, in log-time
        order, the topics in the order of their first message: :meth:`payloads` grouped by topic, for a caller
        that reads whole channels (:func:`bench.analysis.summary.load_trace`). A finished file is read through
        its message indexes (:func:`bench.recording.chunks.indexed_messages`), others record by record."""
        wanted = set(topics)
        summary = self._summary_read
        found = None
        if self._recovered is None and summary is not None and summary.chunk_indexes:
            ids = {cid for cid, c in summary.channels.items() if c.topic in wanted}
            if len({summary.channels[cid].topic for cid in ids}) == len(ids):  # one channel per topic
                try:
                    with _open(self.path) as f:
                        found = indexed_messages(f, summary, ids)
                except _READ_ERRORS as err:
                    raise self._fail(err) from err
        if found is None:
            grouped: dict[str, tuple[list[int], list[bytes]]] = {}
            for topic, log_time_ns, data in self.payloads(wanted):
                times, datas = grouped.setdefault(topic, ([], []))
                times.append(log_time_ns)
                datas.append(data)
            return {topic: (np.asarray(times, dtype=np.int64), datas) for topic, (times, datas) in grouped.items()}
        ordered: dict[int, tuple[np.ndarray, list[bytes], tuple[int, int]]] = {}
        for cid, m in found.items():
            if np.all(m.log_times[1:] >= m.log_times[:-1]):  # the bench's files: already in log-time order
                times, datas, first = m.log_times, m.data, 0
            else:  # log time, then file order (the order of payloads())
                order = np.lexsort((m.positions, m.log_times))
                times, datas, first = m.log_times[order], [m.data[i] for i in order.tolist()], int(order[0])
            ordered[cid] = (times, datas, (int(times[0]), int(m.positions[first])))
        return {summary.channels[cid].topic: (times, datas)
                for cid, (times, datas, _first) in sorted(ordered.items(), key=lambda item: item[1][2])}

    def frames(self) -> Iterator[RecordedFrame]:
        """The CAN frames of ``/can/raw`` in log-time order (equal times in bus order)."""
        for rec in self.messages(RAW_TOPIC):
            try:
                message = frame_from_payload(rec.values, rec.log_time_ns)
            except (KeyError, TypeError, ValueError) as err:
                raise self._fail(err) from err
            yield RecordedFrame(message, rec.log_time_ns, rec.values.get("sender") or None,
                                rec.values.get("name") or None)

    # -- file-level records ----------------------------------------------------------------------------------
    def topics(self) -> dict[str, int]:
        """Message count per topic (every channel of the file, including empty ones)."""
        if self._recovered is not None:
            counts = {c.topic: 0 for c in self._recovered.channels.values()}
            names = {c.id: c.topic for c in self._recovered.channels.values()}
            for msg in self._recovered.messages:
                counts[names[msg.channel_id]] += 1
            return counts
        summary = self._summary()
        stats = summary.statistics
        per_channel = {} if stats is None else stats.channel_message_counts
        return {c.topic: per_channel.get(c.id, 0) for c in summary.channels.values()}

    def schema(self, topic: str) -> dict[str, Any]:
        """The JSON schema of ``topic``."""
        if self._recovered is not None:
            channels, schemas = self._recovered.channels, self._recovered.schemas
        else:
            summary = self._summary()
            channels, schemas = summary.channels, summary.schemas
        for channel in channels.values():
            if channel.topic == topic and channel.schema_id in schemas:
                return json.loads(schemas[channel.schema_id].data)
        raise RecordingError(f"{self.path}: no channel {topic!r} with a schema")

    def metadata(self) -> dict[str, dict[str, str]]:
        """Metadata records: name -> {key: value} (values as strings; see ``parse_metadata_value``)."""
        if self._metadata_read is None:
            if self._recovered is not None:
                self._metadata_read = {m.name: dict(m.metadata) for m in self._recovered.metadata}
            else:
                try:
                    with _open(self.path) as f:
                        self._metadata_read = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
                except _READ_ERRORS as err:
                    raise self._fail(err) from err
        return {name: dict(values) for name, values in self._metadata_read.items()}  # the caller's own copy

    @property
    def start_ns(self) -> int:
        """The recording's start [ns since the Unix epoch]: log time of frame time 0 (metadata record
        ``time_base``; 0 for a recording without one). Subtract it for seconds since the start."""
        return start_ns_of(self.metadata())

    def attachments(self) -> dict[str, bytes]:
        """Attachments: name -> data (e.g. the DBC file)."""
        if self._recovered is not None:
            return {a.name: a.data for a in self._recovered.attachments}
        try:
            with _open(self.path) as f:
                return {a.name: a.data for a in make_reader(f).iter_attachments()}
        except _READ_ERRORS as err:
            raise self._fail(err) from err

    def _summary(self) -> Any:
        if self._summary_read is None:
            raise RecordingError(f"{self.path}: no summary")
        return self._summary_read


def read_frames(path: str | os.PathLike[str], *, allow_incomplete: bool = False) -> Iterator[RecordedFrame]:
    """The CAN frames recorded in ``path`` (``/can/raw``) in log-time order; see :class:`Recording`."""
    return Recording(path, allow_incomplete=allow_incomplete).frames()


def read_messages(path: str | os.PathLike[str], topic: str | Iterable[str] | None = None, *,
                  allow_incomplete: bool = False) -> Iterator[RecordedMessage]:
    """JSON messages of ``topic`` in ``path`` (e.g. ``/can/WheelSpeed``, ``/plant/truth``) in log-time order."""
    return Recording(path, allow_incomplete=allow_incomplete).messages(topic)
