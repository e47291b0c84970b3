"""Fast JSON encoders for the recorder's hot path, byte-identical to the reference payload functions.

:func:`~bench.recording.schemas.raw_frame_payload` + :func:`~bench.recording.schemas.dumps` define the
``/can/raw`` bytes; :class:`RawFrameEncoder` produces the same bytes several times faster by caching the JSON of
everything but the payload bytes per (identifier, flags, DLC, channel, sender, name). :class:`DecodedEncoder`
does the same for the decoded channel of one DBC message (the enum signals looked up once).
"""
from __future__ import annotations

from typing import Any, Mapping

import can
from cantools.database.can import Message as DbcMessage

from .schemas import LABELS_KEY, decoded_payload, dumps, raw_frame_payload

#: beyond this many distinct frame headers (e.g. random extended IDs) the raw encoder stops caching
MAX_CACHED_HEADERS = 4096


class RawFrameEncoder:
    """``/can/raw`` JSON bytes of a frame: ``RawFrameEncoder()(msg, sender=..., name=...)``."""

    def __init__(self, *, max_cached: int = MAX_CACHED_HEADERS) -> None:
        self._heads: dict[tuple[Any, ...], bytes] = {}
        self._max_cached = max_cached

    def __call__(self, msg: can.Message, *, sender: str | None, name: str | None) -> bytes:
        key = (msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, msg.is_error_frame, msg.is_fd,
               msg.bitrate_switch, msg.error_state_indicator, msg.is_rx, msg.dlc, msg.channel,
               type(msg.channel), sender, name)
        head = self._heads.get(key)
        if head is None:
            text = dumps(raw_frame_payload(msg, sender=sender, name=name))
            head = text[:text.rindex(b',"data":[')]
            if len(self._heads) < self._max_cached:
                self._heads[key] = head
        data = bytes(msg.data)
        return b'%s,"data":[%s],"data_hex":"%s"}' % (head, ",".join(map(str, data)).encode(),
                                                       data.hex().encode())


class DecodedEncoder:
    """``/can/<MessageName>`` JSON bytes of cantools' ``decode(..., decode_choices=False)`` output."""

    def __init__(self, message: DbcMessage) -> None:
        self._message = message
        self._enums = tuple(s for s in message.signals if s.choices)
        self._exact = not any(s.is_float for s in message.signals)  # no NaN/inf possible

    def payload(self, signals: Mapping[str, Any]) -> dict[str, Any]:
        """The JSON object (same as :func:`~bench.recording.schemas.decoded_payload`)."""
        if not self._exact:  # float signals may carry NaN/inf: the reference path leaves them out
            return decoded_payload(self._message, signals)
        payload = dict(signals)
        labels = {}
        for sig in self._enums:
            value = signals.get(sig.name)
            if value is not None:
                choice = sig.choices.get(sig.scaled_to_raw(value))
                if choice is not None:
                    labels[sig.name] = str(choice)
        if labels:
            payload[LABELS_KEY] = labels
        return payload

    def __call__(self, signals: Mapping[str, Any]) -> bytes:
        return dumps(self.payload(signals))
