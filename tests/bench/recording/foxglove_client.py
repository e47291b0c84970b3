"""A minimal client of Foxglove's WebSocket protocol for the live-view tests: a real ``websockets`` connection,
JSON control messages, binary message data.

Subprotocol: the protocol's original name is ``foxglove.websocket.v1``; foxglove-sdk's server (0.30) accepts only
its new name ``foxglove.sdk.v1`` (the same protocol renamed, foxglove/ros-foxglove-bridge issue 382), so the
client offers both, the new name first.

Protocol (https://github.com/foxglove/ws-protocol, docs/spec.md): the server sends ``serverInfo`` and
``advertise`` (``channels``: id, topic, encoding, schemaName, schema, schemaEncoding) as JSON text; the client
sends ``{"op": "subscribe", "subscriptions": [{"id": SUB, "channelId": CH}]}``; each message arrives as a binary
frame: opcode 0x01, subscription id (uint32 LE), log time (uint64 LE, ns), payload.
"""
from __future__ import annotations

import json
import re
import struct
import threading
import time
from dataclasses import dataclass, field

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
MESSAGE_DATA = 0x01
#: a subscription refused as "unknown channel" is sent again after this delay [s], doubled at each refusal up to
#: RETRY_MAX_DELAY_S, for at most RETRY_FOR_S per channel: the server's registration of a channel it advertised
#: can lag by more than five immediate retries on a busy machine (seen beside two CPU hogs: six refusals within
#: milliseconds, then no subscription and no message)
RETRY_DELAY_S = 0.01
RETRY_MAX_DELAY_S = 0.5
RETRY_FOR_S = 60.0
_HEADER = struct.Struct("<BIQ")


@dataclass
class LiveCapture:
    """What a client saw: advertised channels by id, and per topic the (log time [ns], payload) received."""

    channels: dict[int, dict] = field(default_factory=dict)
    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict)
    subprotocol: str | None = None


class FoxgloveClient:
    """Connects to ``url``, subscribes to every channel as it is advertised, records what arrives (in a thread)
    until :meth:`close`."""

    def __init__(self, url: str) -> None:
        self.capture = LiveCapture()
        self._socket = connect(url, subprotocols=list(SUBPROTOCOLS), max_size=None, open_timeout=10).__enter__()
        self.capture.subprotocol = self._socket.subprotocol
        self._subscriptions: dict[int, str] = {}
        self._gone: set[int] = set()
        self._first_refusal: dict[int, float] = {}
        self._delays: dict[int, float] = {}
        self._timers: list[threading.Timer] = []
        self._closing = False
        self._subscribing = threading.Lock()  # the receiving thread and the retry timers both subscribe
        self._arrived = threading.Condition()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        try:
            for frame in self._socket:
                if isinstance(frame, str):
                    self._control(json.loads(frame))
                elif frame[0] == MESSAGE_DATA:
                    _, sub, log_time = _HEADER.unpack_from(frame)
                    topic = self._subscriptions[sub]
                    with self._arrived:
                        self.capture.messages.setdefault(topic, []).append((log_time, bytes(frame[_HEADER.size:])))
                        self._arrived.notify_all()
        except ConnectionClosed:
            pass

    def _control(self, message: dict) -> None:
        if message.get("op") == "advertise":
            for channel in message["channels"]:
                self.capture.channels[channel["id"]] = channel
            self._subscribe([channel["id"] for channel in message["channels"]])
        elif message.get("op") == "status":
            # foxglove-sdk may send an advertise before it accepts subscriptions to that channel ("attempted to
            # subscribe to unknown channel: N"): subscribe again a little later
            found = re.search(r"unknown channel(?: ID)?: (\d+)", message.get("message", ""), re.IGNORECASE)
            channel_id = int(found.group(1)) if found else None
            if channel_id in self.capture.channels and channel_id not in self._gone:
                self._retry_later(channel_id)
        elif message.get("op") == "unadvertise":
            self._gone.update(message["channelIds"])

    def _retry_later(self, channel_id: int) -> None:
        now = time.monotonic()
        if now - self._first_refusal.setdefault(channel_id, now) > RETRY_FOR_S:
            return
        delay = self._delays.get(channel_id, RETRY_DELAY_S)
        self._delays[channel_id] = min(2 * delay, RETRY_MAX_DELAY_S)
        timer = threading.Timer(delay, self._resubscribe, args=(channel_id,))
        timer.daemon = True
        self._timers.append(timer)
        timer.start()

    def _resubscribe(self, channel_id: int) -> None:
        if self._closing or channel_id in self._gone:
            return
        try:
            self._subscribe([channel_id])
        except ConnectionClosed:
            pass

    def _subscribe(self, channel_ids: list[int]) -> None:
        with self._subscribing:
            subscriptions = []
            for channel_id in channel_ids:
                sub = len(self._subscriptions) + 1
                self._subscriptions[sub] = self.capture.channels[channel_id]["topic"]
                subscriptions.append({"id": sub, "channelId": channel_id})
            self._socket.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))

    def wait_for(self, topic: str, count: int, timeout_s: float = 120.0) -> bool:
        """Wait until ``count`` messages of ``topic`` arrived (the last ones may still be on the socket when the
        sender is done), at most ``timeout_s`` [s]; return whether they did."""
        with self._arrived:
            return self._arrived.wait_for(lambda: len(self.capture.messages.get(topic, ())) >= count,
                                          timeout=timeout_s)

    def close(self) -> LiveCapture:
        self._closing = True
        for timer in self._timers:
            timer.cancel()
        self._socket.close()
        self._thread.join(timeout=10)
        return self.capture
