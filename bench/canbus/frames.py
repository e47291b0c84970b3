"""Exact length on the wire of classic CAN frames, bit stuffing included.

A data frame of CAN 2.0A (11-bit ID) with ``n`` data bytes is, before stuffing::

    SOF(1) ID(11) RTR(1) IDE(1) r0(1) DLC(4) DATA(8n) CRC(15) | CRCdel(1) ACK(1) ACKdel(1) EOF(7) | IFS(3)
    `---------------- stuffed region: 34 + 8n bits ---------' `----------- 10 bits -----------'  3 bits

(CAN 2.0B, 29-bit ID: ``SOF ID-A(11) SRR IDE ID-B(18) RTR r1 r0 DLC DATA CRC``, a stuffed region of 54 + 8n bits.)
After five consecutive bits of equal value the transmitter inserts one bit of the opposite value; the stuff bit
counts for the next run. The CRC is the CAN protocol's CRC-15 (polynomial 0x4599, initial value 0) over the
unstuffed bits from SOF to the end of the data field.

:func:`frame_bits` builds that bit sequence for one frame and counts its real stuff bits; :func:`nominal_bits`
(no stuffing) and :func:`worst_case_bits` (the classic bound ``(34 + 8n - 1) // 4`` stuff bits, Davis et al.
2007) bracket it. All lengths include the 3-bit interframe space, i.e. they are the bus time a frame occupies
when frames follow each other back to back.
"""
from __future__ import annotations

from functools import lru_cache

import can

from plant.errors import ParameterError

#: CRC-15 of CAN: x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1
CAN_CRC15_POLY = 0x4599
CRC_BITS = 15
#: CRC delimiter, ACK slot, ACK delimiter, end of frame: never stuffed
TRAILER_BITS = 1 + 1 + 1 + 7
#: interframe space (intermission) between two frames
INTERFRAME_BITS = 3
MAX_DLC = 8
#: bits of the stuffed region other than the data field: header (SOF..DLC) + CRC
_OVERHEAD = {False: 19 + CRC_BITS, True: 39 + CRC_BITS}


def _crc15_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 7
        for _ in range(8):
            crc = ((crc << 1) ^ CAN_CRC15_POLY if crc & 0x4000 else crc << 1) & 0x7FFF
        table.append(crc)
    return tuple(table)


_CRC15_TABLE = _crc15_table()


def crc15(bits: int, nbits: int) -> int:
    """CRC-15 of CAN over the ``nbits`` lowest bits of ``bits``, most significant (first sent) bit first.

    The initial value is 0, so leading zero bits leave the CRC unchanged: the sequence is left-padded to whole
    bytes and run through a byte-wise table.
    """
    crc = 0
    for byte in bits.to_bytes((nbits + 7) // 8, "big"):
        crc = ((crc << 8) & 0x7FFF) ^ _CRC15_TABLE[((crc >> 7) ^ byte) & 0xFF]
    return crc


def stuffed_region(arbitration_id: int, data: bytes | bytearray = b"", *, extended: bool = False,
                   remote: bool = False, dlc: int | None = None) -> tuple[int, int]:
    """The unstuffed bits from SOF to the last CRC bit of a frame, as ``(bits, nbits)`` (first sent bit = MSB).

    Parameters
    ----------
    arbitration_id
        11-bit (or, with ``extended``, 29-bit) identifier.
    data
        Data bytes, 0..8 (ignored for a remote frame).
    extended
        CAN 2.0B frame with a 29-bit identifier.
    remote
        Remote frame (RTR recessive, no data field).
    dlc
        DLC field; default ``len(data)``. Must equal ``len(data)`` for a data frame.
    """
    n = len(data)
    dlc = n if dlc is None else dlc
    if not 0 <= dlc <= MAX_DLC or (not remote and dlc != n):
        raise ParameterError(f"dlc: expected {n if not remote else 'an integer in [0, 8]'} for a classic CAN "
                             f"{'remote' if remote else 'data'} frame with {n} data bytes, got {dlc}")
    id_bits = 29 if extended else 11
    if not 0 <= arbitration_id < (1 << id_bits):
        raise ParameterError(f"arbitration_id: expected an integer in [0, 0x{(1 << id_bits) - 1:X}], "
                             f"got {arbitration_id!r}")
    rtr = 1 if remote else 0
    if extended:
        base, ext = arbitration_id >> 18, arbitration_id & 0x3FFFF
        # SOF, ID-A, SRR=1, IDE=1, ID-B, RTR, r1=0, r0=0, DLC
        bits, nbits = (((((base << 2) | 0b11) << 18 | ext) << 3 | rtr << 2) << 4) | dlc, 1 + 11 + 2 + 18 + 3 + 4
    else:
        # SOF, ID, RTR, IDE=0, r0=0, DLC
        bits, nbits = (((arbitration_id << 1 | rtr) << 2) << 4) | dlc, 1 + 11 + 3 + 4
    if not remote and n:
        bits, nbits = (bits << (8 * n)) | int.from_bytes(data, "big"), nbits + 8 * n
    crc = crc15(bits, nbits)
    return (bits << CRC_BITS) | crc, nbits + CRC_BITS


def _stuff_step(state: int, bit: int) -> tuple[int, int]:
    """One bit through the stuffing state ``2 * run_length + last_value``; returns (stuff bits, new state)."""
    value, run = state & 1, state >> 1
    run = run + 1 if bit == value else 1
    if run == 5:  # insert the complement, which starts a run of length 1 of the other value
        return 1, 2 | (1 - bit)
    return 0, (run << 1) | bit


def _stuff_table(width: int = 8) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Per stuffing state and ``width``-bit value (MSB first): (stuff bits added, new state)."""
    table = []
    for state in range(10):  # run 0..4, value 0..1
        row = []
        for value in range(1 << width):
            stuff, s = 0, state
            for i in range(width - 1, -1, -1):
                added, s = _stuff_step(s, (value >> i) & 1)
                stuff += added
            row.append((stuff, s))
        table.append(tuple(row))
    return tuple(table)


_STUFF_TABLE = _stuff_table()
#: before SOF: no run yet (run length 0)
_IDLE_STATE = 1


def count_stuff_bits(bits: int, nbits: int) -> int:
    """Number of stuff bits a transmitter inserts into the ``nbits`` bit sequence ``bits`` (MSB first).

    A stuff bit of the opposite value follows every fifth consecutive equal bit and counts for the next run
    (so ``00000 1111`` is sent ``00000 1 1111 0``). The bits that do not fill a whole byte at the head are
    stepped one by one, then the rest goes byte-wise through a precomputed state table.
    """
    lead = nbits % 8
    stuff, state = 0, _IDLE_STATE
    for i in range(nbits - 1, nbits - 1 - lead, -1):
        added, state = _stuff_step(state, (bits >> i) & 1)
        stuff += added
    rest = nbits - lead
    for byte in (bits & ((1 << rest) - 1)).to_bytes(rest // 8, "big"):
        added, state = _STUFF_TABLE[state][byte]
        stuff += added
    return stuff


def frame_bits_of(arbitration_id: int, data: bytes | bytearray = b"", *, extended: bool = False,
                  remote: bool = False, dlc: int | None = None) -> int:
    """Exact length [bits] of one frame, stuff bits, trailer and interframe space included (see :func:`stuffed_region`)."""
    bits, nbits = stuffed_region(arbitration_id, data, extended=extended, remote=remote, dlc=dlc)
    return nbits + count_stuff_bits(bits, nbits) + TRAILER_BITS + INTERFRAME_BITS


#: the same for 7-bit values (the head of the 15-bit CRC field)
_STUFF_TABLE_7 = _stuff_table(7)
#: SOF, 11-bit ID, RTR, IDE, r0, DLC: the header of a standard frame [bits]
_STANDARD_HEADER_BITS = 19


def _crc15_zero_bytes(crc: int, count: int) -> int:
    """The CRC-15 register ``crc`` after ``count`` more zero bytes."""
    for _ in range(count):
        crc = ((crc << 8) & 0x7FFF) ^ _CRC15_TABLE[(crc >> 7) & 0xFF]
    return crc


@lru_cache(maxsize=MAX_DLC + 1)
def _crc15_positions(n: int) -> tuple[tuple[int, ...], ...]:
    """Per byte position ``i`` of an ``n``-byte data field, per byte value: what that byte adds (XOR) to the
    CRC-15 register at the end of the data field. The register's byte step is linear in (register, byte), so
    the register after the data is the header's register carried through ``n`` zero bytes XOR these."""
    return tuple(tuple(_crc15_zero_bytes(_CRC15_TABLE[byte], n - 1 - i) for byte in range(256)) for i in range(n))


@lru_cache(maxsize=4096)
def _standard_header(arbitration_id: int, dlc: int) -> tuple[int, int, int, tuple[tuple[int, ...], ...]]:
    """After the header of a standard data frame: (the CRC-15 register carried through ``dlc`` zero data bytes,
    stuff bits so far, stuffing state), and the data bytes' contributions :func:`_crc15_positions`."""
    bits = (arbitration_id << 7) | dlc  # SOF=0 leads, RTR=IDE=r0=0
    stuff, state = 0, _IDLE_STATE
    for i in range(_STANDARD_HEADER_BITS - 1, -1, -1):
        added, state = _stuff_step(state, (bits >> i) & 1)
        stuff += added
    return _crc15_zero_bytes(crc15(bits, _STANDARD_HEADER_BITS), dlc), stuff, state, _crc15_positions(dlc)


def _standard_data_frame_bits(arbitration_id: int, data: bytes | bytearray) -> int:
    """:func:`frame_bits_of` of a standard data frame from a precomputed header: the data bytes' CRC-15
    contributions by position, the stuffing continued byte-wise over the data and the CRC field (the same bit
    sequence, so the same count)."""
    crc, stuff, state, positions = _standard_header(arbitration_id, len(data))
    stuff_table = _STUFF_TABLE
    for byte, contribution in zip(data, positions):
        crc ^= contribution[byte]
        added, state = stuff_table[state][byte]
        stuff += added
    added, state = _STUFF_TABLE_7[state][crc >> 8]
    stuff += added
    stuff += stuff_table[state][crc & 0xFF][0]
    return (_STANDARD_HEADER_BITS + CRC_BITS + TRAILER_BITS + INTERFRAME_BITS) + 8 * len(data) + stuff


def frame_bits(message: can.Message) -> int:
    """Exact length [bits] of ``message`` on a classic CAN bus, its real stuff bits and the interframe space included.

    Standard data frames take a fast path (header precomputed per ID and DLC); the result is that of
    :func:`frame_bits_of`.
    """
    if message.is_fd or message.is_error_frame:
        raise ParameterError(f"frame 0x{message.arbitration_id:X}: expected a classic CAN data or remote frame")
    data = message.data
    if (not message.is_extended_id and not message.is_remote_frame and 0 <= message.arbitration_id <= 0x7FF
            and message.dlc == len(data) <= MAX_DLC):
        return _standard_data_frame_bits(message.arbitration_id, data)
    return frame_bits_of(message.arbitration_id, message.data, extended=message.is_extended_id,
                         remote=message.is_remote_frame, dlc=message.dlc)


def _check_dlc(dlc: int) -> int:
    if not isinstance(dlc, int) or not 0 <= dlc <= MAX_DLC:
        raise ParameterError(f"dlc: expected an integer in [0, 8], got {dlc!r}")
    return dlc


def nominal_bits(dlc: int, *, extended: bool = False) -> int:
    """Length [bits] of a data frame of ``dlc`` bytes without any stuff bit (47 + 8 dlc for standard IDs)."""
    return _OVERHEAD[extended] + 8 * _check_dlc(dlc) + TRAILER_BITS + INTERFRAME_BITS


def worst_case_bits(dlc: int, *, extended: bool = False) -> int:
    """Upper bound [bits] on a data frame of ``dlc`` bytes: nominal + ``(34 + 8 dlc - 1) // 4`` stuff bits.

    (``(54 + 8 dlc - 1) // 4`` for extended IDs.) The bound of Davis, Burns, Bril and Lukkien, "Controller Area
    Network (CAN) schedulability analysis: refuted, revisited and revised", Real-Time Systems 35 (2007).
    """
    stuffed = _OVERHEAD[extended] + 8 * _check_dlc(dlc)
    return nominal_bits(dlc, extended=extended) + (stuffed - 1) // 4


def duration_s(bits: int, bitrate: float) -> float:
    """Bus time [s] of ``bits`` bits at ``bitrate`` [bit/s]."""
    if not bitrate > 0:
        raise ParameterError(f"bitrate: expected > 0 bit/s, got {bitrate!r}")
    return bits / bitrate


def frame_duration_s(message: can.Message, bitrate: float) -> float:
    """Bus time [s] that ``message`` occupies at ``bitrate`` [bit/s] (:func:`frame_bits` / bitrate)."""
    return duration_s(frame_bits(message), bitrate)
