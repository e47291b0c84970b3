"""AUTOSAR E2E profile 2 on the bench's frames: the CRC, the alive counter, and the receiver's verdict.

Every message carries ``CRC`` in byte 0 and the alive ``Counter`` in the low nibble of byte 1
(:data:`bench.canbus.dbc.E2E_LAYOUT`). The CRC is AUTOSAR's CRC-8H2F over bytes 1..n-1 followed by the
message's data ID (:func:`bench.canbus.dbc.e2e_data_id`), as cantools computes it
(:func:`cantools.autosar.end_to_end.compute_profile2_crc`).

Pure pieces: :func:`protect`, :func:`crc_matches`, :func:`next_counter`, :func:`classify_counter`. Thin
stateful shells: :class:`AliveCounters` (one counter per sent message) and :class:`ReceiveChecker` (last
counter per received message, and the tallies of the verdicts).
"""
from __future__ import annotations

import collections
import enum
from dataclasses import dataclass, field
from typing import Protocol

from plant.errors import ParameterError

#: the alive counter runs 0..15 and wraps (4 bits, E2E profile 2)
COUNTER_MODULO = 16


class CheckedFrame(Protocol):
    """What :meth:`ReceiveChecker.check` reads of a decoded frame (:class:`bench.canbus.codec.DecodedFrame`)."""

    @property
    def name(self) -> str: ...
    @property
    def counter(self) -> int: ...
    @property
    def crc_ok(self) -> bool: ...


#: generator polynomial of CRC-8H2F, MSB first (AUTOSAR SWS CRC Library, CRC8H2F)
CRC8H2F_POLY = 0x2F


def _crc8h2f_table() -> tuple[int, ...]:
    """The byte-wise algorithm's table: the CRC register after shifting each byte value through 8 bits."""
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ CRC8H2F_POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_TABLE = _crc8h2f_table()


def profile2_crc(payload: bytes | bytearray, data_id: int) -> int:
    """The E2E profile 2 CRC of ``payload`` (bytes 1..n-1, byte 0 ignored) and ``data_id`` (0..255): CRC-8H2F
    (start 0xFF, final XOR 0xFF), byte-wise through a 256-entry table. Equal to cantools'
    :func:`~cantools.autosar.end_to_end.compute_profile2_crc` (bitwise) for every payload of at least 2 bytes."""
    table = _TABLE
    crc = 0xFF
    for byte in payload[1:]:
        crc = table[crc ^ byte]
    return table[crc ^ data_id] ^ 0xFF


def protect(payload: bytes | bytearray, data_id: int) -> bytes:
    """Return ``payload`` with byte 0 replaced by its E2E profile 2 CRC for ``data_id`` (0..255)."""
    out = bytearray(payload)
    out[0] = profile2_crc(out, data_id)
    return bytes(out)


def crc_matches(payload: bytes | bytearray, data_id: int) -> bool:
    """Whether byte 0 of ``payload`` is the E2E profile 2 CRC of bytes 1..n-1 and ``data_id``."""
    return len(payload) >= 2 and payload[0] == profile2_crc(payload, data_id)


def next_counter(counter: int) -> int:
    """The alive counter that follows ``counter``: +1, wrapping 15 -> 0."""
    return (counter + 1) % COUNTER_MODULO


#: next_counter of every counter value (a table: every frame sent takes the next)
_SUCCESSOR = tuple(next_counter(c) for c in range(COUNTER_MODULO))


class AliveCounters:
    """Sender side: one alive counter per message name, starting at ``start`` and wrapping 15 -> 0."""

    def __init__(self, *, start: int = 0) -> None:
        if not 0 <= start < COUNTER_MODULO:
            raise ParameterError(f"start: expected an integer in [0, 15], got {start!r}")
        self._start = start
        self._next: dict[str, int] = {}

    def next(self, name: str) -> int:
        """The counter to send with the next frame of ``name`` (then advance it)."""
        value = self._next.get(name, self._start)
        self._next[name] = _SUCCESSOR[value]
        return value


class E2EStatus(enum.Enum):
    """Verdict on one received frame (AUTOSAR E2E profile 2 receiver semantics)."""

    INITIAL = "initial"                  #: first valid frame of this message: accepted
    OK = "ok"                            #: counter advanced by 1: accepted
    OK_SOME_LOST = "ok_some_lost"        #: counter jumped by 2..max_delta (frames lost): accepted
    WRONG_SEQUENCE = "wrong_sequence"    #: counter jumped by more than max_delta: discarded, resynchronised
    REPEATED = "repeated"                #: same counter as the previous frame (frozen sender): discarded
    CRC_ERROR = "crc_error"              #: CRC mismatch: discarded, counter state untouched

    @property
    def accepted(self) -> bool:
        """Whether the receiver should use the frame's data."""
        return self._value_ in _ACCEPTED  # the values' str hash (an Enum member hashes in Python)


_ACCEPTED = frozenset(s.value for s in (E2EStatus.INITIAL, E2EStatus.OK, E2EStatus.OK_SOME_LOST))


@dataclass(frozen=True, slots=True)
class CheckResult:
    """Verdict on one frame: ``status`` and ``lost``, the number of frames missing before it (0 unless a jump);
    ``accepted``: whether the receiver should use the frame's data (``status.accepted``, kept at construction:
    every received frame asks)."""

    status: E2EStatus
    lost: int = 0
    accepted: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "accepted", self.status.accepted)


#: the verdicts without a count of lost frames (frozen: one object each, shared by every check)
_INITIAL, _OK, _REPEATED, _CRC_ERROR = (CheckResult(s) for s in (E2EStatus.INITIAL, E2EStatus.OK,
                                                                   E2EStatus.REPEATED, E2EStatus.CRC_ERROR))


def classify_counter(previous: int | None, counter: int, *, max_delta: int = 2) -> CheckResult:
    """Classify a CRC-valid frame's counter against the previous accepted one (pure E2E profile 2 logic).

    Parameters
    ----------
    previous
        Counter of the last frame of this message that updated the state, ``None`` before the first.
    counter
        Counter of this frame, 0..15.
    max_delta
        Largest counter step still accepted (1: no lost frame tolerated), 1..15.
    """
    if previous is None:
        return _INITIAL
    delta = (counter - previous) % COUNTER_MODULO
    if delta == 0:
        return _REPEATED
    if delta == 1:
        return _OK
    status = E2EStatus.OK_SOME_LOST if delta <= max_delta else E2EStatus.WRONG_SEQUENCE
    return CheckResult(status, lost=delta - 1)


class ReceiveChecker:
    """Receiver side: checks CRC and alive counter of each decoded frame and tallies the verdicts per message.

    Parameters
    ----------
    max_delta
        Largest counter step still accepted (see :func:`classify_counter`).
    """

    def __init__(self, *, max_delta: int = 2) -> None:
        if not isinstance(max_delta, int) or not 1 <= max_delta < COUNTER_MODULO:
            raise ParameterError(f"max_delta: expected an integer in [1, 15], got {max_delta!r}")
        self._max_delta = max_delta
        self._last: dict[str, int] = {}
        #: per message: verdicts counted by their status's value
        self._tally: dict[str, collections.Counter[str]] = {}
        self._lost: collections.Counter[str] = collections.Counter()

    def check(self, frame: CheckedFrame) -> CheckResult:
        """Verdict on ``frame``; updates the last counter of its message unless the CRC is wrong."""
        name = frame.name
        if not frame.crc_ok:
            result = _CRC_ERROR
        else:
            counter = frame.counter
            result = classify_counter(self._last.get(name), counter, max_delta=self._max_delta)
            self._last[name] = counter
        tally = self._tally.get(name)
        if tally is None:  # (not setdefault: it would build a Counter for every frame)
            tally = self._tally[name] = collections.Counter()
        tally[result.status._value_] += 1  # by value: a str hashes in C, an Enum member in Python
        if result.lost:  # (a Counter reads 0 for a name never counted)
            self._lost[name] += result.lost
        return result

    def count(self, name: str, status: E2EStatus | None = None) -> int:
        """Frames of ``name`` received with verdict ``status`` (all frames if ``None``)."""
        tally = self._tally.get(name, collections.Counter())
        return tally.total() if status is None else tally[status.value]

    def discarded(self, name: str) -> int:
        """Frames of ``name`` the receiver should have thrown away (CRC error, repeat, wrong sequence)."""
        tally = self._tally.get(name, collections.Counter())
        return sum(n for value, n in tally.items() if value not in _ACCEPTED)

    def lost(self, name: str) -> int:
        """Frames of ``name`` inferred missing from counter jumps."""
        return self._lost[name]

    def summary(self) -> dict[str, dict[str, int]]:
        """Per message: count of every verdict, plus ``lost`` and ``discarded`` (JSON-serialisable)."""
        return {name: {**{s.value: tally[s.value] for s in E2EStatus}, "lost": self._lost[name],
                       "discarded": self.discarded(name)} for name, tally in self._tally.items()}
