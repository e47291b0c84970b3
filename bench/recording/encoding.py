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

from bench.recording.schemas import LABELS_KEY, decoded_payload, dumps, raw_frame_payload, truth_signals

#: beyond this many distinct frame headers (e.g. random extended IDs) the raw encoder stops caching
MAX_CACHED_HEADERS = 4096


#: the JSON text of each byte value
_BYTE_JSON = tuple(str(b).encode() for b in range(256)).__getitem__


def raw_frame_template(msg: can.Message, *, sender: str | None, name: str | None) -> bytes:
    """The ``/can/raw`` JSON bytes of ``msg`` (as :func:`~bench.recording.schemas.raw_frame_payload` +
    :func:`~bench.recording.schemas.dumps`) with two ``%s`` for the data: :func:`raw_frame_json` fills them in
    for any frame of the same identifier, flags, DLC, data length, channel, sender and name."""
    text = dumps(raw_frame_payload(msg, sender=sender, name=name))
    head = text[:text.rindex(b',"data":[')].replace(b"%", b"%%")
    return head + b',"data":[%s],"data_hex":"%s"}'


def raw_frame_json(template: bytes, data: bytes) -> bytes:
    """The ``/can/raw`` JSON bytes of the frame of ``template`` (:func:`raw_frame_template`) carrying ``data``."""
    return template % (b",".join(map(_BYTE_JSON, data)), data.hex().encode())


class RawFrameEncoder:
    """``/can/raw`` JSON bytes of a frame: ``RawFrameEncoder()(msg, sender=..., name=...)``."""

    def __init__(self, *, max_cached: int = MAX_CACHED_HEADERS) -> None:
        self._heads: dict[tuple[Any, ...], bytes] = {}
        self._max_cached = max_cached

    def __call__(self, msg: can.Message, *, sender: str | None, name: str | None) -> bytes:
        key = (msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, msg.is_error_frame, msg.is_fd,
               msg.bitrate_switch, msg.error_state_indicator, msg.is_rx, msg.dlc, msg.channel,
               type(msg.channel), sender, name)
        template = self._heads.get(key)
        if template is None:
            template = raw_frame_template(msg, sender=sender, name=name)
            if len(self._heads) < self._max_cached:
                self._heads[key] = template
        return raw_frame_json(template, bytes(msg.data))


_NUMBER_TYPES = (int, float)


def _json_key(name: str) -> str:
    return dumps({name: 0})[1:-3].decode("utf-8")  # '"name"', escaped as the reference encoder does


def _template_key(name: str) -> str:
    return _json_key(name).replace("%", "%%")


class DecodedEncoder:
    """``/can/<MessageName>`` JSON bytes of cantools' ``decode(..., decode_choices=False)`` output.

    For a message without IEEE float signals (no NaN/inf possible) the JSON text is a template with one ``%r``
    per signal (``repr`` of an ``int`` or ``float`` is what the JSON encoder writes) plus the precomputed
    ``labels`` fragment of each enum value; anything unexpected (other keys, order or types) takes the
    reference path. :meth:`truth` does the same for the ``/plant/truth/<MessageName>`` mirror (E2E signals and
    labels left out).
    """

    def __init__(self, message: DbcMessage) -> None:
        self._message = message
        self._exact = not any(s.is_float for s in message.signals)  # no NaN/inf possible
        self._keys = tuple(s.name for s in message.signals)
        self._body = ",".join(f"{_template_key(k)}:%r" for k in self._keys)
        truth = [s.name for s in truth_signals(message)]
        self._truth_keys = frozenset(truth)
        self._truth_index = tuple(self._keys.index(k) for k in truth)
        self._truth_template = "{" + ",".join(f"{_template_key(k)}:%r" for k in truth) + "}"
        #: per enum signal: (signal, raw value -> '"Signal":"Label"' fragment of the labels object, the same
        #: fragments by the scaled value of each raw value that the signal's scaled_to_raw maps back to it)
        self._label_json = tuple(_label_fragments(sig) for sig in message.signals if sig.choices)

    def payload(self, signals: Mapping[str, Any]) -> dict[str, Any]:
        """The JSON object: :func:`~bench.recording.schemas.decoded_payload` (the path off the templates)."""
        return decoded_payload(self._message, signals)

    def _values(self, signals: Mapping[str, Any]) -> tuple[Any, ...] | None:
        """The values in template order when the fast path applies, else None."""
        if not self._exact or tuple(signals) != self._keys:
            return None
        values = tuple(signals.values())
        for v in values:
            if type(v) not in _NUMBER_TYPES:
                return None
        return values

    def __call__(self, signals: Mapping[str, Any]) -> bytes:
        values = self._values(signals)
        if values is None:
            return dumps(self.payload(signals))
        labels = []
        for sig, fragments, by_scaled in self._label_json:
            value = signals[sig.name]
            fragment = by_scaled.get(value)
            if fragment is None:
                fragment = fragments.get(sig.scaled_to_raw(value))
                if fragment is None:
                    continue
            labels.append(fragment)
        body = self._body % values
        if labels:
            return ("{%s,%s:{%s}}" % (body, _LABELS_JSON, ",".join(labels))).encode("utf-8")
        return ("{%s}" % body).encode("utf-8")

    def truth(self, signals: Mapping[str, Any]) -> bytes:
        """``/plant/truth/<MessageName>`` JSON bytes of the frame's value signals (the payload without the E2E
        signals and labels)."""
        values = self._values(signals)
        if values is None:
            payload = self.payload(signals)
            return dumps({k: v for k, v in payload.items() if k in self._truth_keys})
        return (self._truth_template % tuple(values[i] for i in self._truth_index)).encode("utf-8")


def _label_fragments(sig) -> tuple[Any, dict[Any, str], dict[Any, str]]:
    """(signal, raw -> labels fragment, scaled value -> fragment) of an enum signal (:class:`DecodedEncoder`):
    a scaled value is listed only when ``scaled_to_raw`` gives its raw value back, so that a value equal to it
    (the only ones looked up: ints and floats) finds the fragment ``scaled_to_raw`` would."""
    fragments = {raw: dumps({sig.name: str(choice)})[1:-1].decode("utf-8") for raw, choice in sig.choices.items()}
    by_scaled = {}
    for raw, fragment in fragments.items():
        scaled = sig.conversion.raw_to_scaled(raw, False)
        if type(scaled) in _NUMBER_TYPES and sig.scaled_to_raw(scaled) == raw:
            by_scaled.setdefault(scaled, fragment)
    return sig, fragments, by_scaled


_LABELS_JSON = _json_key(LABELS_KEY)
