"""The live view: a recorder's channels, schemas and messages served over Foxglove's WebSocket protocol.

:class:`LiveServer` wraps a `foxglove-sdk <https://docs.foxglove.dev/docs/sdk/>`_ WebSocket server (the optional
extra ``live``; ``foxglove`` is imported only when a server is started). It is fed from the one place the
recording gets its records: :class:`~bench.recording.writer.McapRecorder` given ``live=server`` writes through
:meth:`LiveServer.tee`, a wrapper of its mcap writer that hands every schema, channel and message it writes to
the server as well -- the same topics, schema names, JSON schemas, payload bytes and log times as the file,
with no table of its own.

Pacing: a lockstep run is faster than the wall clock. With ``pace=True`` (:class:`WallPacer`) each message
waits until the wall clock has caught up with its log time while at least one client is subscribed to a
channel; with nobody subscribed the run goes at full speed, and on the next subscription the pacer re-anchors
(the run goes on from where it is, it does not catch up). A real-time recorder needs no pacing.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

from bench.recording.errors import RecordingError
from bench.recording.writer import McapRecorder

#: where ``--foxglove`` serves without an address (loopback only)
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
DEFAULT_ADDRESS = f"{DEFAULT_HOST}:{DEFAULT_PORT}"
#: the optional extra that installs foxglove-sdk
EXTRA = "live"
#: outgoing messages buffered per client before the oldest is dropped (foxglove-sdk's default is 1024: a
#: lockstep run's burst before the first subscription settles would overflow it)
BACKLOG = 65536
#: how long :meth:`LiveServer.close` lets a subscribed client's queue drain before it stops the server [s]:
#: foxglove-sdk sends from its own threads and has no flush, and stopping cuts what is still queued (beside two
#: CPU hogs `bench replay --afap --foxglove` of 209 frames, done in 13 ms, lost the last 6-81 of them, once all)
CLOSE_LINGER_S = 1.0
#: the pacer sleeps only when the run is at least this far ahead of the wall clock [s]
PACE_SLACK_S = 0.002


def parse_address(text: str, *, option: str = "--foxglove") -> tuple[str, int]:
    """``HOST:PORT`` (or ``:PORT``, host 127.0.0.1) as ``(host, port)``; port 0 asks for a free one.

    Raises
    ------
    RecordingError
        Not ``HOST:PORT`` with a port in 0..65535 (the message names ``option``).
    """
    host, sep, port = str(text).rpartition(":")
    if not sep:
        raise RecordingError(f"{option}: expected HOST:PORT (e.g. {DEFAULT_ADDRESS}), got {text!r}")
    host = host.strip("[]") or DEFAULT_HOST
    try:
        number = int(port)
    except ValueError:
        number = -1
    if not 0 <= number <= 65535:
        raise RecordingError(f"{option}: expected a port in 0..65535 after the colon, got {text!r}")
    return host, number


def import_foxglove(option: str = "--foxglove"):
    """The ``foxglove`` module, or :class:`RecordingError` naming the extra that installs it."""
    try:
        import foxglove
    except ImportError as err:
        raise RecordingError(f"{option}: the live view needs foxglove-sdk: pip install 'adhesion-bench[{EXTRA}]' "
                             f"(or pip install foxglove-sdk)") from err
    return foxglove


class WallPacer:
    """Holds log times back to the wall clock while ``active`` (module docstring).

    ``clock()`` [s] (monotonic) and ``sleep(s)`` are injected so that tests run on a simulated clock.
    """

    def __init__(self, *, clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep, slack_s: float = PACE_SLACK_S) -> None:
        self._clock, self._sleep, self._slack = clock, sleep, float(slack_s)
        self._anchor: float | None = None  # wall time [s] at log time 0

    def wait(self, log_time_ns: int, *, active: bool) -> float:
        """Sleep until the wall clock reaches ``log_time_ns`` [ns] of the run when ``active``; return the
        time slept [s]. Inactive, the anchor is dropped: the next active call starts pacing from its time."""
        if not active:
            self._anchor = None
            return 0.0
        t = log_time_ns / 1e9
        now = self._clock()
        if self._anchor is None or now - self._anchor > t + 1.0:  # (re)start, or fell behind by > 1 s: re-anchor
            self._anchor = now - t
            return 0.0
        ahead = self._anchor + t - now
        if ahead <= self._slack:
            return 0.0
        self._sleep(ahead)
        return ahead


class _Subscriptions:
    """foxglove-sdk ServerListener: counts the (client, channel) subscriptions."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._live: set[tuple[int, int]] = set()
        self.changed = threading.Condition(self._lock)

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._live.add((client.id, channel.id))
            self.changed.notify_all()

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._live.discard((client.id, channel.id))
            self.changed.notify_all()

    @property
    def count(self) -> int:
        return len(self._live)


class LiveServer:
    """A Foxglove WebSocket server for one recording's channels (module docstring).

    Parameters
    ----------
    host, port : str, int
        Where to listen (127.0.0.1:8765 by default; port 0: a free port, see :attr:`port`).
    pace : bool
        Pace messages to the wall clock while a client is subscribed (lockstep runs, replays).
    pacer : WallPacer, optional
        The pacer (a default one on the monotonic clock).
    wait_s : float
        Hold the first message up to this long [s] until the clients have subscribed to every channel
        advertised by then (0: do not wait); a client that shows only some channels (Foxglove's panels) is
        waited for the whole ``wait_s``.
    name : str
        Server name shown by the client.

    Raises
    ------
    RecordingError
        foxglove-sdk is not installed, or the server cannot listen there.
    """

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *, pace: bool = False,
                 pacer: WallPacer | None = None, wait_s: float = 0.0, name: str = "adhesion-bench") -> None:
        foxglove = import_foxglove()
        self._foxglove = foxglove
        self._context = foxglove.Context()
        self._subscriptions = _Subscriptions()
        try:
            self._server = foxglove.start_server(name=name, host=host, port=int(port), context=self._context,
                                                 server_listener=self._subscriptions,
                                                 message_backlog_size=BACKLOG)
        except Exception as err:  # foxglove-sdk raises its own error types (bind failures among them)
            raise RecordingError(f"--foxglove: cannot serve on {host}:{port}: {err}") from err
        self.host = host
        self._pacer = (pacer or WallPacer()) if pace else None
        self._channels: list[Any] = []
        self._wait_s = float(wait_s)
        self._closed = False

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._server.port)

    @property
    def url(self) -> str:
        """``ws://HOST:PORT`` to open in Foxglove."""
        return f"ws://{self.host}:{self.port}"

    @property
    def subscribed(self) -> bool:
        """Whether a client is subscribed to at least one channel."""
        return self._subscriptions.count > 0

    def wait_subscribed(self, count: int = 1, timeout_s: float = 10.0) -> bool:
        """Wait up to ``timeout_s`` [s] until at least ``count`` (client, channel) subscriptions exist; return
        whether they do."""
        subs = self._subscriptions
        with subs.changed:
            return subs.changed.wait_for(lambda: subs.count >= count, timeout=timeout_s)

    def channel(self, topic: str, message_encoding: str, schema_name: str, schema_encoding: str,
                schema_data: bytes, metadata: Mapping[str, str] | None = None) -> Any:
        """Advertise one channel (as the recording registers it); returns the handle :meth:`publish` takes."""
        fox = self._foxglove
        channel = fox.Channel(topic, message_encoding=message_encoding, context=self._context,
                              schema=fox.Schema(name=schema_name, encoding=schema_encoding, data=bytes(schema_data)),
                              metadata=dict(metadata or {}))
        self._channels.append(channel)
        return channel

    def publish(self, channel: Any, data: bytes, log_time_ns: int) -> None:
        """Send ``data`` (the recorded payload) on ``channel`` at ``log_time_ns`` [ns], paced if asked."""
        if self._wait_s > 0.0:
            self.wait_subscribed(len(self._channels), self._wait_s)
            self._wait_s = 0.0
        if self._pacer is not None:
            self._pacer.wait(log_time_ns, active=self.subscribed)
        if channel.has_sinks():
            channel.log(data, log_time=int(log_time_ns))

    def tee(self, writer: Any) -> LiveTee:
        """``writer`` (an mcap :class:`~mcap.writer.Writer`) that also serves what it writes here."""
        return LiveTee(writer, self)

    def close(self) -> None:
        """Unadvertise the channels and stop the server (idempotent); with a client subscribed, after
        :data:`CLOSE_LINGER_S` for its send queue to drain."""
        if self._closed:
            return
        self._closed = True
        if self.subscribed:
            time.sleep(CLOSE_LINGER_S)
        for channel in self._channels:
            channel.close()
        self._server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LiveTee:
    """An mcap writer's ``register_schema``/``register_channel``/``add_message`` also sent to a
    :class:`LiveServer`; every other attribute is the writer's."""

    def __init__(self, writer: Any, server: LiveServer) -> None:
        self._writer, self._server = writer, server
        self._schemas: dict[int, tuple[str, str, bytes]] = {}
        self._channels: dict[int, Any] = {}

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema_id = self._writer.register_schema(name=name, encoding=encoding, data=data)
        self._schemas[schema_id] = (name, encoding, bytes(data))
        return schema_id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: Mapping[str, str] | None = None) -> int:
        channel_id = self._writer.register_channel(topic=topic, message_encoding=message_encoding,
                                                   schema_id=schema_id, metadata=dict(metadata or {}))
        self._channels[channel_id] = self._server.channel(topic, message_encoding, *self._schemas[schema_id],
                                                          metadata=metadata)
        return channel_id

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        self._writer.add_message(channel_id, log_time=log_time, data=data, publish_time=publish_time,
                                 sequence=sequence)
        self._server.publish(self._channels[channel_id], data, log_time)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._writer, name)





class _Discard:
    """A binary stream that keeps nothing but its length (the file of a recorder that only serves the live
    view)."""

    def __init__(self) -> None:
        self._length = 0

    def write(self, data: bytes) -> int:
        self._length += len(data)
        return len(data)

    def flush(self) -> None:
        pass

    def tell(self) -> int:
        return self._length


def live_recorder(dbc, live: LiveServer, *, dbc_file=None, metadata=None, time_base=None):
    """A :class:`~bench.recording.writer.McapRecorder` that writes no file, only serves ``live``: the recorder's
    channels for a node that records nothing (``bench plant --foxglove``); record frames on it as usual, with
    timestamps relative to ``time_base`` when one is given (:class:`bench.recording.timebase.TimeBase`)."""
    return McapRecorder(_Discard(), dbc, dbc_file=dbc_file, metadata=metadata, compression="none", live=live,
                        time_base=time_base)
__all__ = ["DEFAULT_ADDRESS", "EXTRA", "LiveServer", "LiveTee", "WallPacer", "import_foxglove", "live_recorder",
           "parse_address"]
