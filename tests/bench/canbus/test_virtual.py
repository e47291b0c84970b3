"""bench.canbus.virtual: the lockstep buses deliver what python-can's stock VirtualBus delivers, copy for copy."""
from __future__ import annotations

import itertools

import can
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.canbus.codec import BusFrame
from bench.canbus.virtual import LockstepVirtualBus, TransmitOnlyVirtualBus

_CHANNELS = itertools.count()
SLOTS = [s for s in can.Message.__slots__ if not s.startswith("__")]


def _fields(msg: can.Message | None, channel: str | None = None) -> tuple | None:
    """Every field of ``msg``, its channel as whether it is ``channel`` (given one)."""
    if msg is None:
        return None
    return (type(msg), *(getattr(msg, s) == channel if s == "channel" and channel else getattr(msg, s)
                         for s in SLOTS))


@st.composite
def _message(draw) -> can.Message:
    extended = draw(st.booleans())
    data = draw(st.binary(max_size=8))
    fields = dict(timestamp=draw(st.floats(0, 1e4)),
                  arbitration_id=draw(st.integers(0, 0x1FFFFFFF if extended else 0x7FF)),
                  is_extended_id=extended, data=data, channel=draw(st.sampled_from([None, "x", 3])),
                  is_rx=draw(st.booleans()))
    if draw(st.booleans()) and not extended:
        return BusFrame.standard(fields["arbitration_id"], data, timestamp=fields["timestamp"],
                                 channel=fields["channel"])
    return can.Message(**fields, is_remote_frame=draw(st.booleans()) and not data, check=True)


_FILTERS = st.one_of(st.none(), st.lists(st.fixed_dictionaries(
    {"can_id": st.integers(0, 0x7FF), "can_mask": st.sampled_from([0x7FF, 0x700, 0x0F0, 0]),
     "extended": st.booleans()}), min_size=1, max_size=4))


def _stock(channel: str, **kwargs) -> can.BusABC:
    return can.Bus(interface="virtual", channel=channel, **kwargs)


def _lockstep(channel: str, **kwargs) -> can.BusABC:
    return LockstepVirtualBus(channel=channel, **kwargs)


@settings(max_examples=150, deadline=None)
@given(messages=st.lists(_message(), min_size=1, max_size=12), filters=_FILTERS, preserve=st.booleans(),
       own=st.booleans(), polls=st.lists(st.integers(0, 2), min_size=12, max_size=12))
def test_lockstep_buses_send_and_receive_like_stock_virtual_buses(messages, filters, preserve, own, polls) -> None:
    got = {}
    for kind, make in (("stock", _stock), ("lockstep", _lockstep)):
        channel = f"virtual-test-{next(_CHANNELS)}"
        with pytest.MonkeyPatch.context() as clock, \
                make(channel, preserve_timestamps=preserve, receive_own_messages=own) as tx, \
                make(channel, can_filters=filters) as rx, make(channel) as other:
            clock.setattr("time.time", lambda: 123.25)  # python-can stamps unpreserved frames with the clock
            out = []
            for msg, n in zip(messages, polls):
                tx.send(msg)
                out += [_fields(rx.recv(timeout=0), channel) for _ in range(n)]  # 0-2 polls: queues build up
                out += [_fields(other.recv(timeout=0), channel), _fields(tx.recv(timeout=0), channel)]
            out += [_fields(rx.recv(timeout=0), channel) for _ in messages]
        got[kind] = out
    assert got["lockstep"] == got["stock"]


def test_a_copy_is_the_message_deep_copied_by_python_can() -> None:
    frame = BusFrame.standard(0x123, b"\x01\x02", timestamp=1.5, channel="c")
    plain = can.Message(arbitration_id=0x7FF, data=b"\xff" * 8, timestamp=2.0, channel=("tuple", 1))
    channel = f"virtual-test-{next(_CHANNELS)}"
    with TransmitOnlyVirtualBus(channel=channel, preserve_timestamps=True) as tx, \
            LockstepVirtualBus(channel=channel) as fast, _stock(channel) as stock:
        for msg in (frame, plain):
            tx.send(msg)
            a, b = fast.recv(timeout=0), stock.recv(timeout=0)
            assert _fields(a) == _fields(b) and a is not b and a.data is not msg.data and a.data is not b.data
            assert a.channel == channel and a.is_rx
        assert tx.recv(timeout=0) is None


@pytest.mark.parametrize("timeout", [0, 0.0])
def test_a_poll_of_an_empty_or_filtered_queue_finds_nothing(timeout) -> None:
    channel = f"virtual-test-{next(_CHANNELS)}"
    with _lockstep(channel) as tx, _lockstep(channel, can_filters=[{"can_id": 0x10, "can_mask": 0x7FF}]) as rx:
        assert rx.recv(timeout=timeout) is None
        tx.send(can.Message(arbitration_id=0x11, data=b"\x00"))
        tx.send(can.Message(arbitration_id=0x10, data=b"\x01"))
        assert rx.recv(timeout=timeout) is None  # the filtered frame is dropped, as python-can's recv does
        assert rx.recv(timeout=timeout).arbitration_id == 0x10
        tx.send(can.Message(arbitration_id=0x10))
        assert rx.recv(timeout=0.05).arbitration_id == 0x10  # another timeout: python-can's recv itself
    with pytest.raises(can.CanOperationError):
        rx.recv(timeout=0)
