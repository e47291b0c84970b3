"""Timing model of one classic CAN bus: exact frame lengths, arbitration by identifier, busy time.

python-can's ``virtual`` interface delivers instantly and has no notion of bus time, so the lockstep bench asks
this model *when* each frame reaches the receivers. The rules (ISO 11898-1, as far as timing goes):

- a frame occupies the bus for ``frame_bits(frame)`` bit times (stuffing included, from :mod:`bench.canbus.frames`),
  the last ``intermission_bits`` of which are the interframe space: receivers have the frame at the end of its
  EOF, the bus is free for the next start of frame after the intermission;
- whenever the bus is free, every frame queued by then competes; the lowest identifier wins (frames with the same
  identifier leave in the order they were queued), the others wait for the next free bus;
- a frame in flight is never pre-empted.

The model is driven in two steps per instant so that frames queued at the same instant compete fairly:
:meth:`BusModel.complete` (frames whose end of frame is due) then, after the nodes have queued what they send,
:meth:`BusModel.arbitrate`.
"""
from __future__ import annotations

import heapq
from collections import Counter
from typing import Callable, NamedTuple

import can

from bench.canbus.frames import INTERFRAME_BITS as INTERMISSION_BITS  # counted at the end of frame_bits [bit]
from bench.canbus.frames import frame_bits as _exact_frame_bits
from bench.clock import NS_PER_S
from plant.errors import check_positive


class Transmission(NamedTuple):
    """One frame's trip over the bus (times in integer ns of bus time); a named tuple, made once per frame."""

    frame: can.Message
    sender: str
    queued_ns: int
    start_ns: int
    end_ns: int  #: end of frame: the instant receivers have it (the frame's timestamp)
    bits: int  #: whole frame on the bus, stuff bits and intermission included

    @property
    def latency_ns(self) -> int:
        """Queueing plus transmission delay [ns]."""
        return self.end_ns - self.queued_ns


class BusModel:
    """Arbitration and timing of one CAN bus.

    Parameters
    ----------
    bitrate : float, optional
        Nominal bit rate [bit/s]; 500 kbit/s by default.
    frame_bits : callable, optional
        ``frame_bits(message) -> int``: bits the frame occupies on the bus including stuff bits and the
        interframe space; :func:`bench.canbus.frames.frame_bits` by default.
    intermission_bits : int, optional
        Trailing bits of ``frame_bits`` after the end of frame (interframe space).
    """

    def __init__(self, *, bitrate: float = 500_000.0, frame_bits: Callable[[can.Message], int] | None = None,
                 intermission_bits: int = INTERMISSION_BITS) -> None:
        check_positive("bitrate", bitrate, unit="bit/s")
        self.bitrate = float(bitrate)
        self._frame_bits = frame_bits or _exact_frame_bits
        #: bits(frame) without the dispatch: the default frame_bits itself, a custom one through the memo
        self._bits_of = _exact_frame_bits if self._frame_bits is _exact_frame_bits else self._memoised_bits
        self.intermission_bits = int(intermission_bits)
        self._pending: list[tuple[int, int, int, can.Message, str]] = []  # (id, seq, queued_ns, frame, sender)
        self._seq = 0
        self._current: Transmission | None = None
        self._free_ns = 0
        self._bits_cache: dict[tuple[int, bytes], int] = {}
        #: bits -> (bus time of the whole frame, start to end of frame) [ns]: a handful of lengths recur
        self._times: dict[int, tuple[int, int]] = {}
        #: total time the bus carried bits [ns]
        self.busy_ns = 0
        #: frames carried, per arbitration ID
        self.frames = Counter[int]()

    def _bit_time_ns(self, bits: int) -> int:
        return int(round(bits * NS_PER_S / self.bitrate))

    def bits(self, frame: can.Message) -> int:
        """Bits ``frame`` occupies on the bus (a custom ``frame_bits`` is memoised on ID and payload: stuffing
        depends on both; the default one is not: alive counters make most payloads new, and it takes its
        header from a table per ID and DLC)."""
        return self._bits_of(frame)

    def _memoised_bits(self, frame: can.Message) -> int:
        key = (frame.arbitration_id, bytes(frame.data))
        n = self._bits_cache.get(key)
        if n is None:
            if len(self._bits_cache) > 65536:
                self._bits_cache.clear()
            n = self._bits_cache[key] = int(self._frame_bits(frame))
        return n

    def wire_ns(self, frame: can.Message, bits: int | None = None) -> int:
        """Start of frame to end of frame of ``frame`` on this bus [ns] (the interframe space not counted):
        a frame received at ``t`` started at ``t - wire_ns(frame)``; ``bits``: :meth:`bits` if known."""
        return self._bit_time_ns((self.bits(frame) if bits is None else bits) - self.intermission_bits)

    def submit(self, frame: can.Message, *, sender: str, now_ns: int) -> None:
        """Queue ``frame`` for transmission at ``now_ns`` [ns]."""
        heapq.heappush(self._pending, (frame.arbitration_id, self._seq, int(now_ns), frame, sender))
        self._seq += 1

    def next_event_ns(self) -> int | None:
        """When the model next needs attention [ns]: the end of the frame in flight, else the end of the last
        intermission if frames are waiting, else None."""
        if self._current is not None:
            return self._current.end_ns
        return self._free_ns if self._pending else None

    def complete(self, now_ns: int) -> Transmission | None:
        """Finish the frame in flight if its end of frame is at or before ``now_ns``; return it."""
        cur = self._current
        if cur is None or cur.end_ns > now_ns:
            return None
        self._current = None
        return cur

    def arbitrate(self, now_ns: int) -> Transmission | None:
        """If the bus is free at ``now_ns``, start the winning queued frame (lowest ID) and return it."""
        if self._current is not None or not self._pending or self._free_ns > now_ns:
            return None
        ident, _, queued, frame, sender = heapq.heappop(self._pending)
        bits = self._bits_of(frame)
        times = self._times.get(bits)
        if times is None:
            times = self._times[bits] = (self._bit_time_ns(bits), self.wire_ns(frame, bits))
        total_ns, wire_ns = times
        self._free_ns = now_ns + total_ns
        self.busy_ns += total_ns
        self.frames[ident] += 1
        self._current = Transmission(frame, sender, queued, now_ns, now_ns + wire_ns, bits)
        return self._current

    def load(self, duration_ns: int) -> float:
        """Fraction of ``duration_ns`` the bus was busy."""
        return self.busy_ns / duration_ns if duration_ns > 0 else 0.0
