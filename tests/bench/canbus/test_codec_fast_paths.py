"""The codec's fast paths agree with cantools' strict encode and decode, and BusFrame copies are faithful."""
from __future__ import annotations

import copy
import math

import can
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.canbus.codec import BusFrame, Codec, FrameError
from bench.canbus.e2e import crc_matches, protect
from plant.errors import ParameterError

CODEC = Codec.from_dbc()
MESSAGES = [m for m in CODEC.database.messages]


def _value(signal) -> st.SearchStrategy:
    lo, hi = float(signal.minimum), float(signal.maximum)
    span = hi - lo
    tol = abs(signal.conversion.scale) * 1e-6
    edges = st.sampled_from([lo, hi, lo - tol / 2, hi + tol / 2, lo - 3 * tol, hi + 3 * tol, lo - span, hi + span])
    values = st.one_of(st.floats(lo, hi), st.floats(lo - span, hi + span), edges, st.integers(int(lo) - 3, int(hi) + 3))
    if signal.choices:
        values = st.one_of(values, st.sampled_from([str(c) for c in signal.choices.values()] + ["NoSuchLabel"]))
    return values


@st.composite
def _encode_case(draw):
    message = draw(st.sampled_from(MESSAGES))
    app = [s for s in message.signals if s.name not in CODEC.e2e(message.name).names]
    signals = {s.name: draw(_value(s)) for s in app}
    if draw(st.integers(0, 9)) == 0:
        signals.pop(draw(st.sampled_from(sorted(signals))))
    if draw(st.integers(0, 19)) == 0:
        signals["Unknown"] = 1.0
    return message, signals, draw(st.integers(0, 15))


def _strict_reference(message, signals, counter) -> bytes | None:
    """cantools' strict encode, then the E2E CRC: None when cantools refuses."""
    try:
        e2e = CODEC.e2e(message.name)
        raw = message.encode({**signals, e2e.crc: 0, e2e.counter: counter}, scaling=True, padding=False, strict=True)
    except Exception:
        return None
    return protect(raw, CODEC.data_id(message.name))


@settings(max_examples=400, deadline=None)
@given(_encode_case())
def test_fast_encode_accepts_and_refuses_exactly_like_the_strict_cantools_encode(case) -> None:
    message, signals, counter = case
    expected = _strict_reference(message, signals, counter)
    try:
        got = CODEC.encode(message.name, signals, counter=counter)
    except ParameterError:
        got = None
    assert got == expected


def test_out_of_range_error_names_signal_value_and_range() -> None:
    with pytest.raises(ParameterError) as info:
        CODEC.encode("WheelSpeed", {"WheelAngularSpeed": 401.5}, counter=0)
    text = str(info.value)
    assert "WheelAngularSpeed" in text and "401.5" in text and "[-400, 400]" in text and "rad/s" in text
    with pytest.raises(ParameterError, match=r"PlantState = 'Flying' is not a label"):
        CODEC.encode("PlantTruthPeak", {"PlantState": "Flying", "PeakMu": 0.3, "PeakCreepage": 0.01,
                                        "WheelBulkTemperature": 20.0}, counter=0)
    with pytest.raises(ParameterError, match="unknown signals Extra"):
        CODEC.encode("WheelSpeed", {"WheelAngularSpeed": 1.0, "Extra": 2.0}, counter=0)
    with pytest.raises(ParameterError, match="WheelAngularSpeed = None is not a number"):
        CODEC.encode("WheelSpeed", {"WheelAngularSpeed": None}, counter=0)


def test_busframe_deep_copy_is_an_equal_plain_message_with_its_own_bytes() -> None:
    frame = CODEC.message("WheelSpeed", {"WheelAngularSpeed": 12.5}, counter=4, timestamp=0.125, channel="x")
    assert isinstance(frame, BusFrame) and isinstance(frame, can.Message)
    twin = copy.deepcopy(frame)
    assert type(twin) is can.Message
    assert twin.equals(frame, timestamp_delta=0.0) and twin.channel == "x" and twin.is_rx == frame.is_rx
    reference = can.Message.__deepcopy__(frame, {})  # python-can's own deep copy
    assert all(getattr(twin, slot) == getattr(reference, slot) for slot in can.Message.__slots__[1:])
    assert twin.data is not frame.data
    twin.data[2] ^= 0xFF
    assert CODEC.decode(frame).crc_ok and not CODEC.decode(twin).crc_ok


@pytest.mark.parametrize("data", [b"", b"\x00", bytes(range(1, 9))])
def test_busframe_standard_sets_what_the_checked_message_constructor_sets(data: bytes) -> None:
    frame = BusFrame.standard(0x123, data, timestamp=2.5, channel="c")
    reference = can.Message(timestamp=2.5, arbitration_id=0x123, is_extended_id=False, dlc=len(data), data=data,
                            channel="c", check=True)
    slots = [s for s in can.Message.__slots__ if not s.startswith("__")]
    assert [getattr(frame, s) for s in slots] == [getattr(reference, s) for s in slots]
    assert type(frame.data) is bytearray
    for bad in (-1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="timestamp"):
            BusFrame.standard(0x123, data, timestamp=bad)


def test_busframe_through_a_virtual_bus_reaches_every_receiver_unchanged() -> None:
    frame = CODEC.message("MotorFeedback", {"MotorTorque": -1234.56}, counter=9, timestamp=1.5)
    with can.Bus(interface="virtual", channel="fast-paths", preserve_timestamps=True) as tx, \
            can.Bus(interface="virtual", channel="fast-paths") as rx1, \
            can.Bus(interface="virtual", channel="fast-paths") as rx2:
        tx.send(frame)
        got = [rx1.recv(timeout=0), rx2.recv(timeout=0)]
    assert got[0] is not got[1]
    for msg in got:
        assert msg.timestamp == 1.5 and bytes(msg.data) == bytes(frame.data) and msg.is_rx
        assert math.isclose(CODEC.decode(msg).signals["MotorTorque"], -1234.56, abs_tol=0.005)


def test_decode_memo_hands_out_independent_signal_dicts() -> None:
    codec = Codec.from_dbc()
    frame = codec.message("VehicleSpeed", {"GroundSpeed": 10.0}, counter=1)
    first = codec.decode(frame)
    first.signals["GroundSpeed"] = -1.0  # a receiver scribbling on its dict must not reach the next one
    second = codec.decode(frame)
    assert second.signals["GroundSpeed"] == pytest.approx(10.0) and second.crc_ok and second.counter == 1
    fresh = CODEC.decode(frame)
    assert fresh.signals == second.signals and fresh.crc == second.crc


@settings(max_examples=60, deadline=None)
@given(message=st.sampled_from(MESSAGES), data=st.binary(min_size=8, max_size=8))
def test_unchecked_signals_are_the_raw_signals_of_any_payload_good_crc_or_not(message, data) -> None:
    payload = data[:message.length]
    codec = Codec(CODEC.database)
    unchecked = codec.unchecked_signals(message.frame_id, payload)
    assert list(unchecked.items()) == list(CODEC.raw_signals(message.frame_id, payload).items())
    assert not codec._decode_memo and not codec._crc_memo  # neither memoised nor CRC-checked
    assert unchecked == message.decode(payload, decode_choices=False)


def _reference_encode(name: str, signals, counter: int) -> bytes:
    """The codec's encode before its one-pass path: every check (Codec's own), then the layout's pack (cantools'
    non-strict encode for what it refuses), then the E2E CRC."""
    spec = CODEC._spec(name)
    if any(s in signals for s in CODEC.e2e(name).names) or not 0 <= counter < 16:
        raise ParameterError("the one-pass path is not for these")
    data = spec.checked(signals, counter)
    payload = spec.layout.pack(data)
    if payload is None:
        payload = CODEC._cantools_encode(spec, data)
    return protect(payload, CODEC.data_id(name))


def _odd_value(signal) -> st.SearchStrategy:
    """Values of every kind a node might hand over: numpy scalars, bools, non-numbers, NaN and infinities."""
    lo, hi = float(signal.minimum), float(signal.maximum)
    return st.one_of(st.floats(lo, hi).map(np.float64), st.integers(int(lo), int(hi)).map(np.int64), st.booleans(),
                     st.sampled_from([None, "1", math.nan, math.inf, -math.inf, [1.0]]))


@st.composite
def _any_encode_case(draw):
    message, signals, counter = draw(_encode_case())
    if signals and draw(st.integers(0, 3)) == 0:
        signals[draw(st.sampled_from(sorted(signals)))] = draw(_odd_value(message.get_signal_by_name(
            draw(st.sampled_from([s.name for s in message.signals if s.name not in CODEC.e2e(message.name).names])))))
    return message, signals, counter


def _outcome(encode, *args):
    try:
        return encode(*args)
    except ParameterError as err:
        return f"ParameterError: {err}"


@settings(max_examples=600, deadline=None)
@given(_any_encode_case())
def test_one_pass_encode_gives_the_bytes_and_errors_of_checks_then_layout_pack(case) -> None:
    message, signals, counter = case
    assert CODEC._spec(message.name).slots is not None  # every message of the package DBC takes the one pass
    expected = _outcome(_reference_encode, message.name, signals, counter)
    assert _outcome(lambda *a: CODEC.encode(*a[:2], counter=a[2]), message.name, signals, counter) == expected
    frame = _outcome(lambda *a: CODEC.message(*a[:2], counter=a[2]), message.name, signals, counter)
    assert (bytes(frame.data) if isinstance(frame, can.Message) else frame) == expected


def _reference_decode(message, data: bytes) -> tuple:
    """(name, signals in order, counter, crc, crc_ok) by cantools' decode and the E2E check."""
    e2e = CODEC.e2e(message.name)
    values = message.decode(data, decode_choices=False, scaling=True)
    return (message.name, [(k, v) for k, v in values.items() if k not in e2e.names], int(values[e2e.counter]),
            int(values[e2e.crc]), crc_matches(data, CODEC.data_id(message.name)))


@settings(max_examples=200, deadline=None)
@given(message=st.sampled_from(MESSAGES), data=st.binary(min_size=8, max_size=8), good_crc=st.booleans(),
       timestamp=st.floats(0, 1e4))
def test_payload_is_the_decoded_frame_without_id_and_timestamp_and_memoised(message, data, good_crc,
                                                                            timestamp) -> None:
    data = data[:message.length]
    if good_crc:
        data = protect(data, CODEC.data_id(message.name))
    codec = Codec(CODEC.database)
    frame = BusFrame.standard(message.frame_id, data, timestamp=timestamp)
    payload = codec.payload(frame)
    expected = _reference_decode(message, data)
    assert (payload.name, list(payload.signals.items()), payload.counter, payload.crc, payload.crc_ok) == expected
    assert list(payload.values.items()) == list(message.decode(data, decode_choices=False).items())
    assert codec.payload(copy.deepcopy(frame)) is payload  # one decode for every receiver of the bytes
    decoded = codec.decode(frame)
    assert (decoded.name, list(decoded.signals.items()), decoded.counter, decoded.crc, decoded.crc_ok) == expected
    assert decoded.timestamp == timestamp and decoded.frame_id == message.frame_id
    assert codec.raw_signals(message.frame_id, data) == payload.values
    with pytest.raises(TypeError):
        payload.signals[next(iter(payload.signals))] = 0.0  # read-only: shared by the receivers


def test_payload_refuses_what_decode_refuses() -> None:
    good = CODEC.message("WheelSpeed", {"WheelAngularSpeed": 1.0}, counter=0)
    bad = [can.Message(arbitration_id=good.arbitration_id, data=good.data, is_extended_id=True),
           can.Message(arbitration_id=good.arbitration_id, is_remote_frame=True, dlc=5),
           can.Message(arbitration_id=0x7FE, data=good.data, is_extended_id=False),
           can.Message(arbitration_id=good.arbitration_id, data=bytes(good.data) + b"\x00", is_extended_id=False)]
    for msg in bad:
        with pytest.raises(FrameError) as from_decode:
            CODEC.decode(msg)
        with pytest.raises(FrameError) as from_payload:
            CODEC.payload(msg)
        assert type(from_payload.value) is type(from_decode.value)
        assert str(from_payload.value) == str(from_decode.value)
