"""``bench log recover``: rewrite the MCAP file of a killed writer as a finished file.

A writer that dies before :meth:`~bench.recording.McapRecorder.finish` leaves a file without summary and
footer, possibly ending inside a record. The file is read as a stream from the start (chunk CRCs checked) up to
the first incomplete or damaged record; every schema, channel, message, metadata record and attachment before
it is copied, record for record, into a new file that mcap's indexed reader accepts. With the bench recorder's
flush policy that is every frame up to the last flush.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Attachment, Channel, DataEnd, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from bench.recording import RAW_TOPIC, Recording
from bench.recording.reader import _READ_ERRORS

from .atomic import atomic_output
from .errors import LogError


@dataclass(frozen=True)
class RecoverResult:
    """What :func:`recover` copied: ``frames`` on ``/can/raw`` (``messages`` on all channels) from
    ``first_ns`` to ``last_ns`` [ns log time]; ``stop_reason`` says why reading stopped (``None``: clean end)."""

    source: Path
    output: Path
    frames: int
    messages: int
    first_ns: int | None
    last_ns: int | None
    source_complete: bool
    stop_reason: str | None

    @property
    def span_s(self) -> float:
        """Time span of the recovered frames [s]."""
        return 0.0 if self.first_ns is None or self.last_ns is None else (self.last_ns - self.first_ns) / 1e9

    def format(self) -> str:
        span = "" if self.first_ns is None else (f", t = {self.first_ns / 1e9:.6f} .. {self.last_ns / 1e9:.6f} s "
                                                 f"({self.span_s:.6f} s)")
        state = "the source was already finished" if self.source_complete else \
            f"reading stopped at: {self.stop_reason or 'end of file'}"
        return (f"{self.source} -> {self.output}: recovered {self.frames} frames ({self.messages} messages on all "
                f"channels){span}; {state}")


class _Copier:
    """Copies stream records into a writer, renumbering schemas and channels (ids as the writer assigns them)."""

    def __init__(self, writer: Writer) -> None:
        self.writer = writer
        self.schemas: dict[int, int] = {0: 0}
        self.channels: dict[int, int] = {}
        self.raw_channels: set[int] = set()
        self.frames = self.messages = 0
        self.first_ns: int | None = None
        self.last_ns: int | None = None

    def copy(self, record: object) -> None:
        w = self.writer
        if isinstance(record, Schema) and record.id not in self.schemas:
            self.schemas[record.id] = w.register_schema(record.name, record.encoding, record.data)
        elif isinstance(record, Channel) and record.id not in self.channels:
            if record.schema_id not in self.schemas:
                raise LogError(f"channel {record.topic!r} refers to the unknown schema {record.schema_id}")
            self.channels[record.id] = w.register_channel(record.topic, record.message_encoding,
                                                          self.schemas[record.schema_id], dict(record.metadata))
            if record.topic == RAW_TOPIC:
                self.raw_channels.add(record.id)
        elif isinstance(record, Message):
            if record.channel_id not in self.channels:
                raise LogError(f"a message refers to the unknown channel {record.channel_id}")
            w.add_message(self.channels[record.channel_id], log_time=record.log_time, data=record.data,
                          publish_time=record.publish_time, sequence=record.sequence)
            self.messages += 1
            if record.channel_id in self.raw_channels:
                self.frames += 1
                t = record.log_time
                self.first_ns = t if self.first_ns is None else min(self.first_ns, t)
                self.last_ns = t if self.last_ns is None else max(self.last_ns, t)
        elif isinstance(record, Metadata):
            w.add_metadata(record.name, dict(record.metadata))
        elif isinstance(record, Attachment):
            w.add_attachment(create_time=record.create_time, log_time=record.log_time, name=record.name,
                             media_type=record.media_type, data=record.data)


def _copy_records(source: Path, tmp: Path) -> tuple[_Copier, str | None]:
    with open(source, "rb") as f_in, open(tmp, "wb") as f_out:
        records = StreamReader(f_in, validate_crcs=True).records
        try:
            header = next(records)
        except (*_READ_ERRORS, StopIteration) as err:
            raise LogError(f"{source}: not an MCAP file ({type(err).__name__}: {err})") from err
        if not isinstance(header, Header):
            raise LogError(f"{source}: not an MCAP file (first record {type(header).__name__}, expected Header)")
        writer = Writer(f_out, compression=CompressionType.LZ4)
        writer.start(profile=header.profile, library=header.library)
        copier = _Copier(writer)
        reason: str | None = None
        try:
            for record in records:
                if isinstance(record, DataEnd):
                    break
                copier.copy(record)
        except _READ_ERRORS as err:
            if isinstance(err, LogError):
                raise LogError(f"{source}: {err}") from err
            reason = f"{type(err).__name__}: {err}"
        writer.finish()
    return copier, reason


def recover(source: str | os.PathLike[str], output: str | os.PathLike[str]) -> RecoverResult:
    """Rewrite the (possibly unfinished) MCAP file ``source`` as the finished file ``output``.

    Raises
    ------
    LogError
        Missing file, not an MCAP file, nothing recoverable (no frame before the first damaged record), or
        ``output`` is ``source``. The output is written to a temporary file and renamed on success only.
    """
    source, output = Path(source), Path(output)
    if not source.is_file():
        raise LogError(f"{source}: no such recording file")
    if output.exists() and output.resolve() == source.resolve():
        raise LogError(f"{output}: the output is the input file; write the recovered file elsewhere")
    complete = Recording(source, allow_incomplete=True).complete
    with atomic_output(output) as tmp:
        copier, reason = _copy_records(source, tmp)
        if copier.frames == 0:
            raise LogError(f"{source}: no CAN frame could be recovered"
                           + ("" if reason is None else f" (reading stopped at: {reason})"))
        Recording(tmp)  # the copy must be a finished file the indexed reader opens
    return RecoverResult(source, output, copier.frames, copier.messages, copier.first_ns, copier.last_ns,
                         complete, reason)
