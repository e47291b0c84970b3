"""Encoding and decoding of the bench's CAN frames through the DBC, with AUTOSAR E2E profile 2 protection.

:class:`Codec` encodes the application signals of a message with its alive counter and E2E CRC
(:mod:`bench.canbus.e2e`) and decodes received frames, flagging a bad CRC; it keeps no state beyond the
database and its memos. The receiver's counter checks are :class:`bench.canbus.e2e.ReceiveChecker`'s.

Example
-------
>>> codec = Codec.from_dbc()
>>> msg = codec.message("WheelSpeed", {"WheelAngularSpeed": 60.0}, counter=3, timestamp=0.005)
>>> frame = codec.decode(msg)
>>> frame.name, frame.counter, frame.crc_ok, round(frame.signals["WheelAngularSpeed"], 4)
('WheelSpeed', 3, True, 60.0)
"""
from __future__ import annotations

import math
from copy import deepcopy
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping, NamedTuple

import can
from cantools.database.can import Database, Message, Signal

from bench.canbus.dbc import E2ESignals, e2e_data_id, e2e_signals, load_dbc
from bench.canbus.dbcmap import load_dbc_map
from bench.canbus.e2e import COUNTER_MODULO, profile2_crc
from bench.canbus.layout import LINEAR, ROUND, Layout
from can_dbc import DEFAULT_DBC
from plant.errors import BenchError, ParameterError

SignalValue = float | int


class FrameError(BenchError, ValueError):
    """A received frame cannot be decoded: extended ID, wrong length, or bytes that do not decode."""


class UnknownFrameError(FrameError, LookupError):
    """A received frame's arbitration ID is not in the database."""


@dataclass(frozen=True, slots=True)
class DecodedFrame:
    """One received frame, decoded.

    Attributes
    ----------
    name : str
        Message name from the DBC.
    frame_id : int
        11-bit arbitration ID.
    signals : Mapping[str, float | int]
        Application signals in physical units (the E2E CRC and counter excluded; enums as their integer values).
    counter : int
        Alive counter, 0..15.
    crc : int
        The CRC byte as received.
    crc_ok : bool
        Whether ``crc`` matches the E2E profile 2 CRC of the received bytes.
    timestamp : float
        The frame's timestamp [s] (simulated time in the lockstep bench).
    """

    name: str
    frame_id: int
    signals: Mapping[str, SignalValue]
    counter: int
    crc: int
    crc_ok: bool
    timestamp: float


class Payload:
    """One received payload of a message, decoded once: the decode memo's entry, shared by every receiver of the
    same bytes (a receiver reads it, never changes it). Has what :class:`bench.canbus.e2e.ReceiveChecker` checks
    (``name``, ``counter``, ``crc_ok``).

    Attributes
    ----------
    name : str
        Message name from the DBC.
    values : dict
        Every signal as cantools decodes it (``decode_choices=False``), the E2E CRC and counter included, in the
        DBC's signal order (not to be mutated: :meth:`Codec.raw_signals` hands out copies).
    signals : Mapping
        The application signals of :attr:`values` (read-only).
    counter, crc : int
        Alive counter and the CRC byte as received.
    crc_ok : bool
        Whether ``crc`` matches the E2E profile 2 CRC of the bytes.
    """

    __slots__ = ("name", "values", "signals", "counter", "crc", "crc_ok")

    def __init__(self, name: str, values: dict[str, SignalValue], e2e: E2ESignals, crc_ok: bool) -> None:
        self.name = name
        self.values = values
        signals = dict(values)  # then without the E2E signals: the others in the DBC's order
        del signals[e2e.crc], signals[e2e.counter]
        self.signals: Mapping[str, SignalValue] = MappingProxyType(signals)
        self.counter = int(values[e2e.counter])
        self.crc = int(values[e2e.crc])
        self.crc_ok = crc_ok


#: channel types a deep copy leaves as they are (copy.deepcopy returns them unchanged)
_ATOMIC_CHANNELS = (str, int, type(None))


class BusFrame(can.Message):
    """A :class:`can.Message` whose deep copy is cheap: what :meth:`Codec.message` returns.

    python-can's ``virtual`` bus deep-copies every frame once per receiver; the stock
    :meth:`can.Message.__deepcopy__` runs the byte array through :func:`copy.deepcopy` (about 10 us). The copy
    made here is a plain :class:`can.Message` with every field equal and its own copy of the data bytes.
    """

    __slots__ = ()

    @classmethod
    def standard(cls, arbitration_id: int, data: bytes, *, timestamp: float = 0.0,
                 channel: str | int | None = None) -> BusFrame:
        """A classic data frame with an 11-bit ``arbitration_id`` and ``data`` (0..8 bytes): the fields
        ``can.Message(timestamp=..., arbitration_id=..., is_extended_id=False, dlc=len(data), data=data,
        channel=..., check=True)`` sets, without its generic checks (the codec's IDs and lengths come from a
        checked DBC)."""
        frame = object.__new__(cls)
        frame.timestamp = timestamp
        frame.arbitration_id = arbitration_id
        frame.is_extended_id = False
        frame.is_remote_frame = False
        frame.is_error_frame = False
        frame.channel = channel
        frame.is_fd = False
        frame.is_rx = True
        frame.bitrate_switch = False
        frame.error_state_indicator = False
        frame.data = bytearray(data)
        frame.dlc = len(data)
        if not 0.0 <= timestamp < math.inf:
            frame._check()  # raises python-can's ValueError for a negative, infinite or NaN timestamp
        return frame

    def __deepcopy__(self, memo: dict[int, object] | None) -> can.Message:
        copy = object.__new__(can.Message)  # every slot set below, as can.Message.__init__(check=False) would
        copy.timestamp = self.timestamp
        copy.arbitration_id = self.arbitration_id
        copy.is_extended_id = self.is_extended_id
        copy.is_remote_frame = self.is_remote_frame
        copy.is_error_frame = self.is_error_frame
        channel = self.channel
        copy.channel = channel if isinstance(channel, _ATOMIC_CHANNELS) else deepcopy(channel, memo)
        copy.dlc = self.dlc
        copy.data = bytearray(self.data)
        copy.is_fd = self.is_fd
        copy.is_rx = self.is_rx
        copy.bitrate_switch = self.bitrate_switch
        copy.error_state_indicator = self.error_state_indicator
        return copy


@dataclass(frozen=True, slots=True)
class _SignalRange:
    """Strict-encode check of one application signal: the DBC's [minimum, maximum] with cantools' tolerance
    (``abs(scale) * 1e-6``), and for an enum its labels and raw values (a raw value of the value table passes
    even outside the range, as in cantools)."""

    signal: Signal
    low: float
    high: float
    labels: Mapping[str, int]
    raw_choices: frozenset[int]

    @classmethod
    def of(cls, signal: Signal) -> _SignalRange:
        tol = abs(signal.conversion.scale) * 1e-6
        low = -math.inf if signal.minimum is None else signal.minimum - tol
        high = math.inf if signal.maximum is None else signal.maximum + tol
        choices = signal.choices or {}
        return cls(signal, low, high, {str(label): int(raw) for raw, label in choices.items()},
                   frozenset(int(raw) for raw in choices))

    def describe(self) -> str:
        s = self.signal
        unit = f" {s.unit}" if s.unit else ""
        return f"[{s.minimum}, {s.maximum}]{unit}"


class _Slot(NamedTuple):
    """One application signal on its way into a payload: its strict-encode check and its bit field of the
    message's layout, flat (one unpacking per signal and frame)."""

    name: str
    low: float  #: the check's bounds (:class:`_SignalRange`)
    high: float
    check: _SignalRange
    shift: int  #: the field (:class:`bench.canbus.layout.Layout`)
    mask: int
    raw_low: int
    raw_high: int
    kind: int  #: the field's ``to_raw_kind``
    scale: int | float | None
    offset: int | float
    to_raw: Callable[[float], int | float]


@dataclass(frozen=True, slots=True)
class _Spec:
    message: Message
    data_id: int
    e2e: E2ESignals  #: the names of the CRC and counter signals (filled in by the codec)
    ranges: tuple[_SignalRange, ...]
    layout: Layout | None  #: the fast pack/unpack, None: through cantools
    #: the application signals' slots (:meth:`packed`), None when the layout has no CRC field in byte 0 that
    #: packs 0 as 0 (then :meth:`checked` and the layout or cantools)
    slots: tuple[_Slot, ...] | None
    #: per alive counter 0..15: the layout's packed integer of CRC = 0 and that counter (None: does not fit)
    e2e_bits: tuple[int | None, ...]

    @classmethod
    def of(cls, message: Message) -> _Spec:
        e2e = e2e_signals(message)
        ranges = tuple(_SignalRange.of(s) for s in message.signals if s.name not in e2e.names)
        layout = Layout.of(message)
        e2e_bits = _e2e_bits(layout, e2e)
        slots = None
        if layout is not None and all(b is None or b & 0xFF == 0 for b in e2e_bits) and \
                any(f.name == e2e.crc and (f.shift, f.mask) == (0, 0xFF) for f in layout.fields):
            fields = {f.name: f for f in layout.fields}
            slots = tuple(_Slot(r.signal.name, r.low, r.high, r, f.shift, f.mask, f.low, f.high, f.to_raw_kind,
                                f.scale, f.offset, f.to_raw)
                          for r in ranges for f in (fields[r.signal.name],))
        return cls(message, e2e_data_id(message), e2e, ranges, layout, slots, e2e_bits)

    @property
    def length(self) -> int:
        return self.message.length

    def checked(self, signals: Mapping[str, SignalValue | str], counter: int) -> dict[str, SignalValue]:
        """The signals with enum labels as numbers, CRC = 0 and ``counter``: cantools' strict checks (every
        signal given, no unknown one, each within its range or a value of its table), done once here so that
        cantools can encode with ``strict=False``. Raises ParameterError naming the signal, value and range."""
        data: dict[str, SignalValue] = {self.e2e.crc: 0, self.e2e.counter: counter}
        for r in self.ranges:
            sig = r.signal.name
            try:
                value = signals[sig]
            except KeyError:
                raise self._missing(sig) from None
            data[sig] = self._number(r, value)
        if len(signals) != len(self.ranges):
            raise self._unknown(signals)
        return data

    def packed(self, signals: Mapping[str, SignalValue | str], counter: int) -> int | None:
        """:meth:`checked` (the same checks in the same order, the same errors) and the layout's pack of its
        values in one pass over :attr:`slots`: the payload as a little-endian integer with CRC = 0, or None when
        the layout leaves the values to cantools (a raw value that does not fit, a number not int or float).
        Only for a spec with slots."""
        packed = self.e2e_bits[counter]
        fits = packed is not None
        for sig, low, high, check, shift, mask, raw_low, raw_high, kind, scale, offset, to_raw in self.slots:
            try:
                value = signals[sig]
            except KeyError:
                raise self._missing(sig) from None
            number = type(value)
            if not ((number is float or number is int) and low <= value <= high):  # else: passes, as in checked
                value = self._number(check, value)
                fits = fits and isinstance(value, (int, float))
            if fits:
                # the field's to_raw: cantools' numeric_scaled_to_raw written inline (layout.ROUND, LINEAR)
                raw = round((value - offset) / scale) if kind == LINEAR else round(value) if kind == ROUND \
                    else to_raw(value)
                if raw_low <= raw <= raw_high:
                    packed |= (raw & mask) << shift
                else:
                    fits = False
        if len(signals) != len(self.slots):
            raise self._unknown(signals)
        return packed if fits else None

    def _number(self, r: _SignalRange, value: SignalValue | str) -> SignalValue:
        """``value`` of the signal checked by ``r`` as cantools' strict encode takes it: an enum label as its
        number, a number within the range or a raw value of the value table; ParameterError otherwise."""
        name, sig = self.message.name, r.signal.name
        if isinstance(value, str):
            number = r.labels.get(value)
            if number is None:
                raise ParameterError(f"{name}: cannot encode: signal {sig} = {value!r} is not a label of its "
                                     f"value table ({', '.join(r.labels) or 'none'})")
            return number
        try:
            inside = r.low <= value <= r.high
        except TypeError:
            raise ParameterError(f"{name}: cannot encode: signal {sig} = {value!r} is not a number") from None
        if not inside and not (r.raw_choices and _raw_in(r, value)):
            raise ParameterError(f"{name}: cannot encode: signal {sig} = {value!r} outside {r.describe()}")
        return value

    def _missing(self, sig: str) -> ParameterError:
        return ParameterError(f"{self.message.name}: cannot encode: signal {sig} missing "
                              f"(expected {', '.join(x.signal.name for x in self.ranges)})")

    def _unknown(self, signals: Mapping[str, SignalValue | str]) -> ParameterError:
        known = {r.signal.name for r in self.ranges}
        unknown = sorted(str(k) for k in signals if k not in known)
        return ParameterError(f"{self.message.name}: cannot encode: unknown signals {', '.join(unknown)}")


def _e2e_bits(layout: Layout | None, e2e: E2ESignals) -> tuple[int | None, ...]:
    """Per counter 0..15: the layout's pack of CRC = 0 and the counter alone, as a little-endian integer
    (None where it does not fit; all None without a layout)."""
    if layout is None:
        return (None,) * COUNTER_MODULO
    header = Layout(layout.length, tuple(f for f in layout.fields if f.name in e2e.names))
    packs = (header.pack({e2e.crc: 0, e2e.counter: c}) for c in range(COUNTER_MODULO))
    return tuple(None if b is None else int.from_bytes(b, "little") for b in packs)


def _check_kind(msg: can.Message) -> None:
    """FrameError unless ``msg`` is a data frame with a standard ID (the only frames carrying signals here)."""
    if msg.is_extended_id:
        raise FrameError(f"frame 0x{msg.arbitration_id:X}: extended IDs are not used on this bus")
    if msg.is_remote_frame or msg.is_error_frame:
        raise FrameError(f"frame 0x{msg.arbitration_id:X}: remote and error frames carry no signals")


def _raw_in(r: _SignalRange, value: SignalValue) -> bool:
    try:
        return r.signal.conversion.numeric_scaled_to_raw(value) in r.raw_choices
    except (TypeError, ValueError, OverflowError):
        return False


class Codec:
    """Encode and decode the messages of a cantools database, with alive counter and E2E CRC.

    Parameters
    ----------
    database
        A database that passed :func:`bench.canbus.dbc.check_database` (use :meth:`from_dbc` to load and check one).
    """

    #: entries of the CRC memo before it is emptied (bounds memory; a memo only, results never depend on it)
    CRC_MEMO_SIZE = 4096
    #: entries of the decode memo (the frames of the last moments: every receiver of a frame decodes the same
    #: bytes, the memo lets a codec shared by the receivers of a process decode them once)
    DECODE_MEMO_SIZE = 256

    def __init__(self, database: Database, *, source: str | Path | None = None,
                 dbc_map: str | Path | None = None) -> None:
        self._database = database
        #: the DBC file the database was loaded from (set by :meth:`from_dbc`), None if unknown
        self.source = None if source is None else Path(source)
        #: the name map applied to it (set by :meth:`from_dbc`), None if none
        self.dbc_map = None if dbc_map is None else Path(dbc_map)
        # (data_id, bytes 1..n-1) -> CRC: the same bytes are encoded by one node and checked by every receiver,
        # so a codec shared by the nodes of a process computes each CRC once (cantools' CRC is bitwise Python)
        self._crc_memo: dict[tuple[int, bytes], int] = {}
        self._decode_memo: dict[tuple[int, bytes], Payload] = {}
        self._by_name = {m.name: _Spec.of(m) for m in database.messages}
        self._by_id = {s.message.frame_id: s for s in self._by_name.values() if not s.message.is_extended_frame}

    @classmethod
    def from_dbc(cls, path: str | Path | None = None, *, dbc_map: str | Path | None = None) -> Codec:
        """A codec for the DBC at ``path`` (default: the package DBC), loaded and checked by :func:`load_dbc`,
        its names mapped to the bench's by the map file ``dbc_map`` if given (:mod:`bench.canbus.dbcmap`)."""
        names = None if dbc_map is None else load_dbc_map(dbc_map)
        return cls(load_dbc(path, dbc_map=names), source=DEFAULT_DBC if path is None else path, dbc_map=dbc_map)

    @property
    def database(self) -> Database:
        """The cantools database the codec was built from."""
        return self._database

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the messages, in DBC order."""
        return tuple(self._by_name)

    def frame_id(self, name: str) -> int:
        """Arbitration ID of message ``name``."""
        return self._spec(name).message.frame_id

    def data_id(self, name: str) -> int:
        """E2E data ID of message ``name``."""
        return self._spec(name).data_id

    def e2e(self, name: str) -> E2ESignals:
        """The names of the E2E CRC and counter signals of message ``name`` (:func:`~bench.canbus.dbc.e2e_signals`)."""
        return self._spec(name).e2e

    def encode(self, name: str, signals: Mapping[str, SignalValue | str], *, counter: int) -> bytes:
        """Encode message ``name`` into its DLC bytes, with the alive counter and the E2E CRC.

        Parameters
        ----------
        name
            Message name.
        signals
            Every application signal of the message (not its E2E CRC nor counter), physical values in the DBC's
            units, enums as integers or as their labels. Encoding is strict: a missing or unknown signal, or a value
            outside the DBC's [min, max] (cantools' tolerance; an enum's table values always pass), is refused.
            The checks are done once by the codec, then :class:`bench.canbus.layout.Layout` packs the raw
            values (cantools' ``encode(strict=False)`` for a message or value it does not cover).
        counter
            Alive counter, 0..15 (see :class:`bench.canbus.e2e.AliveCounters`).

        Raises
        ------
        ParameterError
            Unknown message, missing or out-of-range signal, the E2E CRC/counter given in ``signals``, bad counter.
        """
        return self._encode(self._spec(name), signals, counter)

    def _encode(self, spec: _Spec, signals: Mapping[str, SignalValue | str], counter: int) -> bytes:
        """:meth:`encode` of the message of ``spec``: in one pass (:meth:`_Spec.packed`) when it has slots,
        else (and for the values the layout leaves to cantools) :meth:`_Spec.checked`, then the layout's pack or
        cantools; the CRC into byte 0 in both cases."""
        e2e = spec.e2e
        if not isinstance(counter, int) or not 0 <= counter < COUNTER_MODULO:
            raise ParameterError(f"{spec.message.name}: counter expected an integer in [0, 15], got {counter!r}")
        if e2e.crc in signals or e2e.counter in signals:
            given = [s for s in (e2e.crc, e2e.counter) if s in signals]
            raise ParameterError(f"{spec.message.name}: {', '.join(given)} are set by the codec, do not pass them "
                                 f"in signals")
        if spec.slots is not None:
            packed = spec.packed(signals, counter)
            if packed is not None:
                length = spec.message.length
                return (packed | self._crc(packed.to_bytes(length, "little"), spec.data_id)).to_bytes(length,
                                                                                                      "little")
        data = spec.checked(signals, counter)
        payload = None if spec.layout is None or spec.slots is not None else spec.layout.pack(data)
        if payload is None:
            payload = self._cantools_encode(spec, data)
        out = bytearray(payload)
        out[0] = self._crc(out, spec.data_id)
        return bytes(out)

    @staticmethod
    def _cantools_encode(spec: _Spec, data: Mapping[str, SignalValue]) -> bytes:
        name = spec.message.name
        try:
            return spec.message.encode(data, scaling=True, padding=False, strict=False)
        except Exception as err:  # cantools' EncodeError, and ValueError/TypeError for NaN or non-numbers
            raise ParameterError(f"{name}: cannot encode: {' '.join(str(err).split())}") from err

    def message(self, name: str, signals: Mapping[str, SignalValue | str], *, counter: int,
                timestamp: float = 0.0, channel: str | int | None = None) -> can.Message:
        """Encode message ``name`` (see :meth:`encode`) as a classic-CAN :class:`can.Message` (a
        :class:`BusFrame`) stamped ``timestamp`` [s]."""
        spec = self._by_name.get(name) or self._spec(name)  # (the latter raises for an unknown name)
        return BusFrame.standard(spec.message.frame_id, self._encode(spec, signals, counter), timestamp=timestamp,
                                 channel=channel)

    def decode(self, msg: can.Message) -> DecodedFrame:
        """Decode a received :class:`can.Message` (see :meth:`decode_data`)."""
        _check_kind(msg)
        return self.decode_data(msg.arbitration_id, msg.data, timestamp=msg.timestamp)

    def payload(self, msg: can.Message) -> Payload:
        """The decoded payload of a received :class:`can.Message`: :meth:`decode`'s content without the
        frame's ID and timestamp, memoised per ID and bytes and shared by every receiver of them (to be read,
        not changed), for a receiver that checks and uses the signals (:meth:`bench.nodes.base.Node.handle`).

        Raises :class:`FrameError` like :meth:`decode`.
        """
        _check_kind(msg)
        return self._payload(msg.arbitration_id, bytes(msg.data))

    def decode_data(self, frame_id: int, data: bytes | bytearray, *, timestamp: float = 0.0) -> DecodedFrame:
        """Decode the bytes of frame ``frame_id``; a bad CRC is flagged (``crc_ok=False``), not raised.

        Raises
        ------
        UnknownFrameError
            ``frame_id`` is not in the database.
        FrameError
            The frame's length differs from the DBC's DLC, or its bytes do not decode.
        """
        p = self._payload(frame_id, bytes(data))
        return DecodedFrame(name=p.name, frame_id=frame_id, signals=dict(p.signals), counter=p.counter, crc=p.crc,
                            crc_ok=p.crc_ok, timestamp=float(timestamp))

    def raw_signals(self, frame_id: int, data: bytes | bytearray) -> dict[str, SignalValue]:
        """Every signal of frame ``frame_id`` as cantools decodes it (``decode_choices=False``, scaling on),
        the E2E CRC and counter included, in the DBC's signal order -- a fresh dict from the decode memo.

        Raises :class:`UnknownFrameError` / :class:`FrameError` like :meth:`decode_data`.
        """
        return dict(self._payload(frame_id, bytes(data)).values)

    def unchecked_signals(self, frame_id: int, data: bytes | bytearray) -> dict[str, SignalValue]:
        """The signals of :meth:`raw_signals` (a fresh dict, the same values), decoded without checking the
        E2E CRC and without the memo: for a reader that decodes each frame once and judges no CRC (the recorder
        process, which memoises what it writes itself).

        Raises :class:`UnknownFrameError` / :class:`FrameError` like :meth:`decode_data`.
        """
        return self._unpacked(self._received_spec(frame_id, data), bytes(data))

    def _received_spec(self, frame_id: int, data: bytes | bytearray) -> _Spec:
        """The spec of received frame ``frame_id``, whose ``data`` must have the DBC's length."""
        spec = self._by_id.get(frame_id)
        if spec is None:
            raise UnknownFrameError(f"frame 0x{frame_id:X}: unknown arbitration ID")
        if len(data) != spec.message.length:
            raise FrameError(f"{spec.message.name} (0x{frame_id:X}): expected {spec.message.length} data bytes, "
                             f"got {len(data)}")
        return spec

    def _payload(self, frame_id: int, data: bytes) -> Payload:
        """The :class:`Payload` of ``data`` received as ``frame_id``, memoised (an entry exists only for a known
        ID and the DBC's length: the checks of :meth:`_received_spec` are made before one is added)."""
        key = (frame_id, data)
        payload = self._decode_memo.get(key)
        if payload is None:
            spec = self._by_id.get(frame_id)
            if spec is None or len(data) != spec.message.length:
                spec = self._received_spec(frame_id, data)  # raises
            values = self._unpacked(spec, data)
            if len(self._decode_memo) >= self.DECODE_MEMO_SIZE:
                self._decode_memo.clear()
            payload = self._decode_memo[key] = Payload(
                spec.message.name, values, spec.e2e, values[spec.e2e.crc] == self._crc(data, spec.data_id))
        return payload

    @staticmethod
    def _unpacked(spec: _Spec, data: bytes) -> dict[str, SignalValue]:
        """cantools' decode of ``data`` (scaled, no choices), by the layout when the message has one."""
        if spec.layout is not None:
            return spec.layout.unpack(data)
        message = spec.message
        try:
            return message.decode(data, decode_choices=False, scaling=True)
        except Exception as err:  # cantools' DecodeError
            raise FrameError(f"{message.name} (0x{message.frame_id:X}): cannot decode: {err}") from err

    def _crc(self, payload: bytes | bytearray, data_id: int) -> int:
        key = (data_id, bytes(payload[1:]))
        crc = self._crc_memo.get(key)
        if crc is None:
            if len(self._crc_memo) >= self.CRC_MEMO_SIZE:
                self._crc_memo.clear()
            crc = self._crc_memo[key] = profile2_crc(payload, data_id)
        return crc

    def _spec(self, name: str) -> _Spec:
        try:
            return self._by_name[name]
        except KeyError:
            raise ParameterError(f"unknown message {name!r}; expected one of {', '.join(self._by_name)}") from None
