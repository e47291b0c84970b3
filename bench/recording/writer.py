"""The MCAP recorder: every CAN frame raw and decoded, the plant truth, the DBC and what produced the file.

:class:`McapRecorder` is a python-can :class:`can.Listener` (give it to a :class:`can.Notifier`, or call
:meth:`~McapRecorder.record` yourself to name the sender). The output is deterministic: the same frames and the
same metadata give the same bytes (nothing in the file comes from the wall clock; the caller passes any
creation time it wants recorded).
"""
from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import IO, Any

import can
import cantools
from cantools.database.can import Database
from cantools.database.can import Message as DbcMessage
from mcap.exceptions import McapError
from mcap.writer import CompressionType

from bench.recording.atomic import OutputClaim, claim_output
from bench.recording.encoding import MAX_CACHED_HEADERS, DecodedEncoder, raw_frame_json, raw_frame_template
from bench.recording.errors import RecordingError
from bench.recording.fastmcap import FastWriter
from bench.recording.fields import DATA, SENDER, TIMESTAMP, frame_fields, header_key, message_from_fields
from bench.recording.flush import FlushPolicy, log_time_ns
from bench.recording.timebase import TIME_BASE_RECORD, TimeBase
from bench.recording.metadata import metadata_record
from bench.recording.schemas import (
    EVENTS_TOPIC,
    RAW_TOPIC,
    TRUTH_MESSAGES,
    TRUTH_TOPIC,
    decoded_message_schema,
    decoded_topic,
    dumps,
    log_payload,
    log_schema,
    raw_frame_schema,
    truth_payload,
    truth_schema,
    truth_topic,
    truth_values_schema,
)

COMPRESSIONS = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD, "none": CompressionType.NONE}


def compression_type(name: str) -> CompressionType:
    """mcap's compression for ``name`` (one of :data:`COMPRESSIONS`), or :class:`RecordingError`."""
    if name not in COMPRESSIONS:
        raise RecordingError(f"compression: expected one of {sorted(COMPRESSIONS)}, got {name!r}")
    return COMPRESSIONS[name]


def _cantools_decode(message: DbcMessage, data: bytes) -> Mapping[str, Any]:
    return message.decode(data, decode_choices=False)


DBC_MEDIA_TYPE = "text/x-dbc"
PROFILE = ""


def _library_identifier() -> str:
    try:
        version = importlib_metadata.version("adhesion-bench")
    except importlib_metadata.PackageNotFoundError:
        version = "unknown"
    return f"adhesion-bench/{version}; mcap-python/{importlib_metadata.version('mcap')}"


#: distinct payloads per DBC message whose decoded and truth JSON the recorder keeps (a memo of the last
#: moments: a frame whose bytes repeat -- same values, same alive counter -- is not decoded again)
RENDERED_MEMO_SIZE = 256


class _FramePlan:
    """What the recorder writes for each frame of one header (:func:`~bench.recording.fields.header_key`):
    the ``/can/raw`` template and, for a frame of the DBC, its message, channels, encoder and rendered memo."""

    __slots__ = ("raw", "message", "foreign", "channel", "encoder", "truth_channel", "rendered")

    def __init__(self, raw: bytes, message: DbcMessage | None, foreign: bool, channel: int | None = None,
                 encoder: DecodedEncoder | None = None, truth_channel: int | None = None,
                 rendered: dict[bytes, tuple[bytes, bytes | None]] | None = None) -> None:
        self.raw = raw                      #: raw_frame_template of the header
        self.message = message              #: the DBC message the frames decode as (None: /can/raw only)
        self.foreign = foreign              #: an ID of the DBC with another length: counted undecodable
        self.channel = channel              #: /can/<MessageName>
        self.encoder = encoder
        self.truth_channel = truth_channel  #: /plant/truth/<MessageName>, None if not mirrored
        self.rendered = rendered            #: data -> (decoded JSON, truth JSON or None), shared per message


@dataclass(frozen=True)
class RecorderStats:
    """What a recorder has written so far: frames on ``/can/raw``, decoded and undecodable frames, flushes."""

    frames: int
    decoded: int
    undecodable: int
    truth: int
    flushes: int


class McapRecorder(can.Listener):
    """Record CAN frames to an MCAP file: ``/can/raw``, ``/can/<MessageName>``, ``/plant/truth/<MessageName>``
    (and ``/plant/truth`` when the caller records truth itself); node events on ``/events``.

    Parameters
    ----------
    output : str, os.PathLike, OutputClaim or binary stream
        Path of the ``.mcap`` file (parent directories are created), claimed exclusively: the frames go to
        ``NAME.partial.mcap`` (:func:`~bench.recording.atomic.recording_partial_path`), which :meth:`finish`
        renames to ``NAME.mcap``; an existing file or partial file is refused (:class:`RecordingError`), so two
        writers never share a file. An :class:`~bench.recording.atomic.OutputClaim` made by the caller is used
        as is; an open binary stream is written directly (and left open).
    dbc : cantools Database
        Decodes the frames; one decoded channel per message.
    dbc_file : str or os.PathLike, optional
        The DBC file ``dbc`` was loaded from: attached byte for byte under its base name. Without it the
        attachment is cantools' regeneration of ``dbc`` (``adhesion_bench.dbc``).
    metadata : mapping of str to mapping
        Metadata records written at the start (name -> {key: value}; non-string values stored as JSON), e.g.
        ``{"run": {"scenario": ..., "seed": 1}, "creep_law": {...}, "versions": package_versions()}``.
    flush : FlushPolicy
        When to close the chunk in progress and push it to the file (default: every second of log time).
    compression : {"lz4", "zstd", "none"}
        Chunk compression (zstd needs the ``zstandard`` package).
    truth_messages : iterable of str
        DBC messages whose value signals are mirrored to ``/plant/truth/<MessageName>`` (those not in the DBC
        are ignored; pass ``()`` when the caller records the truth itself with :meth:`record_truth`).
    start_time : float
        Log time of the DBC attachment [s] (e.g. the simulated start time), on the frames' time.
    time_base : TimeBase, optional
        The wall-clock instant of frame time 0 (:mod:`bench.recording.timebase`): added to every log time, and
        written as the metadata record ``time_base``. Without it log times are the frames' timestamps (python-can
        logs: already absolute); :meth:`start_at` sets it later, before the first frame.
    create_time_ns : int
        Creation time written in the attachment [ns since the Unix epoch]; 0 (unknown) keeps files identical.
    chunk_size : int
        Chunks are also closed when they exceed this size [bytes].
    decode : callable, optional
        ``decode(dbc_message, data) -> signals``: cantools' ``decode(data, decode_choices=False)`` output for
        the decoded channels (raising what cantools raises on bad bytes), a function of the bytes (what it gives
        is memoised per payload; the recorder does not mutate it). Default: that call itself; a bench passes
        its codec's memoised decode (:meth:`bench.canbus.codec.Codec.raw_signals`) so that a frame its nodes
        decoded is not decoded again.
    live : bench.recording.live.LiveServer, optional
        Also serve every schema, channel and message written to the file on this Foxglove WebSocket server (the
        live view: :mod:`bench.recording.live`); the file's bytes are the same with or without it.
    """

    def __init__(self, output: str | os.PathLike[str] | IO[bytes], dbc: Database, *,
                 dbc_file: str | os.PathLike[str] | None = None,
                 metadata: Mapping[str, Mapping[str, Any]] | None = None,
                 flush: FlushPolicy = FlushPolicy(), compression: str = "lz4",
                 truth_messages: Iterable[str] = TRUTH_MESSAGES, start_time: float = 0.0,
                 create_time_ns: int = 0, chunk_size: int = 1024 * 1024,
                 decode: Callable[[DbcMessage, bytes], Mapping[str, Any]] | None = None,
                 live: Any = None, time_base: TimeBase | None = None) -> None:
        if not isinstance(dbc, Database):
            raise RecordingError(f"dbc: expected a cantools Database, got {type(dbc).__name__}")
        kind = compression_type(compression)
        attachment = self._dbc_attachment(dbc, dbc_file)
        self._dbc = dbc
        self._by_id: dict[tuple[int, bool], DbcMessage] = {
            (m.frame_id, bool(m.is_extended_frame)): m for m in dbc.messages}
        self._decoders = {m.name: DecodedEncoder(m) for m in dbc.messages}
        self._rendered: dict[str, dict[bytes, tuple[bytes, bytes | None]]] = {m.name: {} for m in dbc.messages}
        self._plans: dict[tuple[Any, ...], _FramePlan] = {}
        self._decode = decode or _cantools_decode
        self._policy = flush
        #: the log-time period of an unclocked policy [ns] (None: the policy is asked every time): no flush is
        #: due before it has elapsed since the last one
        self._quiet_log_ns = flush.log_period_ns if flush.now() is None else None
        self._lock = threading.Lock()
        self._claim = (output if isinstance(output, OutputClaim)
                       else claim_output(output) if isinstance(output, (str, os.PathLike)) else None)
        self._name = repr(output) if self._claim is None else str(self._claim.final)
        self._stream = output if self._claim is None else open(self._claim.partial, "wb")
        try:
            self._writer = FastWriter(self._stream, chunk_size=chunk_size, compression=kind)
        except McapError as err:
            self._close_stream()
            if self._claim is not None:
                self._claim.discard()
            raise RecordingError(f"{self._name}: {err}") from err
        if live is not None:
            self._writer = live.tee(self._writer)
        self._writer.start(profile=PROFILE, library=_library_identifier())
        self._offset_ns = 0 if time_base is None else time_base.start_ns
        self._writer.add_attachment(create_time=int(create_time_ns),
                                    log_time=self._offset_ns + log_time_ns(start_time),
                                    name=attachment[0], media_type=DBC_MEDIA_TYPE, data=attachment[1])
        self._metadata_names: set[str] = set()
        self._schema_names: set[str] = set()
        for name, data in (metadata or {}).items():
            self._add_metadata(name, data)
        if time_base is not None:
            self._add_metadata(TIME_BASE_RECORD, time_base.record())
        self._raw_channel = self._register(RAW_TOPIC, raw_frame_schema(), {})
        self._decoded_channels = {
            m.name: self._register(decoded_topic(m.name), decoded_message_schema(m),
                                   {"frame_id": f"0x{m.frame_id:X}", "is_extended_id": str(m.is_extended_frame)})
            for m in dbc.messages}
        names = set(truth_messages)
        self._truth_channels = {m.name: self._register(truth_topic(m.name), truth_schema(m), {})
                                for m in dbc.messages if m.name in names}
        self._values_channel: int | None = None  # /plant/truth, registered by the first record_truth
        self._events_channel = self._register(EVENTS_TOPIC, log_schema(), {})
        self._frames = self._decoded = self._undecodable = self._truth = self._flushes = self._events = 0
        self._last_flush_log_ns: int | None = None
        self._last_flush_clock = flush.now()
        self._finished = False

    # -- construction helpers ------------------------------------------------------------------------------
    @staticmethod
    def _dbc_attachment(dbc: Database, dbc_file: str | os.PathLike[str] | None) -> tuple[str, bytes]:
        if dbc_file is None:
            return "adhesion_bench.dbc", dbc.as_dbc_string().encode("utf-8")
        path = Path(dbc_file)
        return path.name, path.read_bytes()

    def _close_stream(self) -> None:
        if self._claim is not None:
            self._stream.close()

    def _register(self, topic: str, schema: Mapping[str, Any], metadata: dict[str, str]) -> int:
        name = str(schema["title"])
        if name in self._schema_names:
            raise RecordingError(f"{self._name}: schema name {name!r} used twice (a DBC message named like a "
                                 "channel of the recorder?); expected one schema name per channel")
        self._schema_names.add(name)
        schema_id = self._writer.register_schema(name=name, encoding="jsonschema", data=dumps(schema))
        return self._writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id,
                                             metadata=metadata)

    def _add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        if name in self._metadata_names:
            raise RecordingError(f"{self._name}: metadata record {name!r} written twice")
        self._writer.add_metadata(name, metadata_record(name, data))
        self._metadata_names.add(name)

    # -- public API ------------------------------------------------------------------------------------------
    @property
    def path(self) -> str:
        """The output path (its final name) or the stream's repr."""
        return self._name

    @property
    def stats(self) -> RecorderStats:
        """Counts of what was written so far."""
        return RecorderStats(self._frames, self._decoded, self._undecodable, self._truth, self._flushes)

    @property
    def finished(self) -> bool:
        """Whether :meth:`finish` has run (the file is complete and closed)."""
        return self._finished

    def on_message_received(self, msg: can.Message) -> None:
        """python-can Listener hook: record ``msg`` (sender from the DBC when it names exactly one)."""
        self.record(msg)

    def record(self, msg: can.Message, *, sender: str | None = None) -> None:
        """Record one frame at its timestamp (``msg.timestamp`` [s]) on ``/can/raw`` and its decoded channel.

        ``sender`` names the sending node; when ``None`` the DBC's sender is used if it names exactly one.
        Frames the DBC does not know, cannot decode or whose length differs from the DBC message of their ID go
        to ``/can/raw`` only.
        """
        self.record_fields(frame_fields(msg, sender))

    def record_fields(self, fields: tuple[Any, ...]) -> None:
        """:meth:`record` of the frame given as :func:`~bench.recording.fields.frame_fields` (its message and
        sender), without the message object: what the recorder process receives."""
        key = header_key(fields)
        plan = self._plans.get(key)
        if plan is None:
            plan = self._plan(key, fields)
        data = fields[DATA]
        t = self._offset_ns + log_time_ns(fields[TIMESTAMP])
        raw = raw_frame_json(plan.raw, data)
        with self._lock:
            self._check_open()
            seq = self._frames & 0xFFFFFFFF
            self._writer.add_message(self._raw_channel, t, raw, t, seq)
            self._frames += 1
            if plan.message is not None:
                self._record_decoded(plan, data, t, seq)
            elif plan.foreign:
                self._undecodable += 1
            self._maybe_flush(t)

    def record_truth(self, timestamp: float, values: Mapping[str, float]) -> None:
        """Record the plant's ground truth ``values`` (name -> number, SI) at ``timestamp`` [s] on ``/plant/truth``."""
        t = self._offset_ns + log_time_ns(timestamp)
        data = dumps(truth_payload(values))
        with self._lock:
            self._check_open()
            if self._values_channel is None:
                self._values_channel = self._register(TRUTH_TOPIC, truth_values_schema(), {})
            self._writer.add_message(self._values_channel, log_time=t, data=data, publish_time=t,
                                     sequence=self._truth & 0xFFFFFFFF)
            self._truth += 1
            self._maybe_flush(t)

    def record_event(self, log_time_ns: int, level: int, name: str, message: str) -> None:
        """Record one node event on ``/events`` (a ``foxglove.Log`` message): at ``log_time_ns`` [ns of the
        node's clock, shifted by the time base like the frames], ``level``
        (Foxglove's LogLevel, :class:`bench.nodes.events.Level`), node ``name``, one-line ``message``."""
        t = self._offset_ns + int(log_time_ns)
        data = dumps(log_payload(t, level, name, message))
        with self._lock:
            self._check_open()
            self._writer.add_message(self._events_channel, log_time=t, data=data, publish_time=t,
                                     sequence=self._events & 0xFFFFFFFF)
            self._events += 1
            self._maybe_flush(t)

    def start_at(self, time_base: TimeBase) -> None:
        """Set the time base (constructor's ``time_base``) when it is known only once the recorder exists: a
        real-time recorder learns the wall clock of the common start at the go line.

        Raises :class:`RecordingError` when a frame or truth was already recorded, or a time base already set.
        """
        with self._lock:
            self._check_open()
            if self._frames or self._truth or self._events or TIME_BASE_RECORD in self._metadata_names:
                raise RecordingError(f"{self._name}: the time base is set once, before the first frame")
            self._offset_ns = time_base.start_ns
            self._add_metadata(TIME_BASE_RECORD, time_base.record())

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """Write one more metadata record (name -> {key: value}); each name at most once per file."""
        with self._lock:
            self._check_open()
            self._add_metadata(name, data)

    def flush(self) -> None:
        """Close the chunk in progress and push everything to the file now (no-op without new messages)."""
        with self._lock:
            self._check_open()
            self._flush_now()

    def maybe_flush(self) -> None:
        """Flush if the policy's injected clock says so (call it from a real-time loop when frames are rare)."""
        with self._lock:
            if not self._finished and self._policy.due(clock_elapsed=self._clock_elapsed()):
                self._flush_now()

    def finish(self) -> None:
        """Write the summary and footer, close the file and give it its final name (idempotent).

        Raises :class:`RecordingError` when the final name was taken meanwhile (the partial file is kept).
        """
        with self._lock:
            if self._finished:
                return
            self._finished = True
            try:
                self._writer.finish()
                self._stream.flush()
            finally:
                self._close_stream()
            if self._claim is not None:
                self._claim.commit()

    def stop(self) -> None:
        """python-can Listener hook: same as :meth:`finish`."""
        self.finish()

    def __enter__(self) -> McapRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.finish()

    # -- internals -------------------------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._finished:
            raise RecordingError(f"{self._name}: the recorder is finished, no more records can be written")

    def _plan(self, key: tuple[Any, ...], fields: tuple[Any, ...]) -> _FramePlan:
        """The plan of the frames of ``key`` (kept for up to MAX_CACHED_HEADERS headers): the DBC message of
        the ID, the sender (the DBC's when the frame names none and the DBC exactly one) and the raw template."""
        msg = message_from_fields(fields)
        sender = fields[SENDER]
        dbc_msg = self._by_id.get((msg.arbitration_id, bool(msg.is_extended_id)))
        if sender is None and dbc_msg is not None and len(dbc_msg.senders) == 1:
            sender = dbc_msg.senders[0]
        raw = raw_frame_template(msg, sender=sender, name=None if dbc_msg is None else dbc_msg.name)
        if dbc_msg is None or msg.is_remote_frame or msg.is_error_frame:
            plan = _FramePlan(raw, None, False)
        elif len(msg.data) != dbc_msg.length:  # an ID of the DBC with another length: a foreign frame
            plan = _FramePlan(raw, None, True)
        else:
            name = dbc_msg.name
            plan = _FramePlan(raw, dbc_msg, False, self._decoded_channels[name], self._decoders[name],
                              self._truth_channels.get(name), self._rendered[name])
        if len(self._plans) < MAX_CACHED_HEADERS:
            self._plans[key] = plan
        return plan

    def _record_decoded(self, plan: _FramePlan, data: bytes, t: int, seq: int) -> None:
        rendered = plan.rendered.get(data)
        if rendered is None:
            try:
                signals = self._decode(plan.message, data)
            except (cantools.database.DecodeError, ValueError, KeyError, IndexError):
                self._undecodable += 1
                return
            encoder = plan.encoder
            rendered = (encoder(signals), None if plan.truth_channel is None else encoder.truth(signals))
            if len(plan.rendered) >= RENDERED_MEMO_SIZE:
                plan.rendered.clear()
            plan.rendered[data] = rendered
        self._writer.add_message(plan.channel, t, rendered[0], t, seq)
        self._decoded += 1
        if rendered[1] is not None:
            self._writer.add_message(plan.truth_channel, t, rendered[1], t, self._truth & 0xFFFFFFFF)
            self._truth += 1

    def _maybe_flush(self, t: int) -> None:
        if self._last_flush_log_ns is None:
            self._last_flush_log_ns = t
        quiet = self._quiet_log_ns
        if quiet is not None and t - self._last_flush_log_ns < quiet:
            return
        if self._policy.due(log_elapsed_ns=t - self._last_flush_log_ns, clock_elapsed=self._clock_elapsed()):
            self._flush_now()
            self._last_flush_log_ns = t

    def _clock_elapsed(self) -> float | None:
        now = self._policy.now()
        return None if now is None or self._last_flush_clock is None else now - self._last_flush_clock

    def _flush_now(self) -> None:
        self._writer.flush()
        self._flushes += 1
        self._last_flush_clock = self._policy.now()


__all__ = ["McapRecorder", "RecorderStats"]
