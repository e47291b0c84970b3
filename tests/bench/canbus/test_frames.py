"""bench.canbus.frames: CRC-15 and stuff bits against independent references, nominal <= exact <= worst case."""
from __future__ import annotations

import can
import crccheck.crc
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bench.canbus.codec import Codec
from bench.canbus.frames import (
    _standard_header,
    count_stuff_bits,
    crc15,
    duration_s,
    frame_bits,
    frame_bits_of,
    frame_duration_s,
    nominal_bits,
    stuffed_region,
    worst_case_bits,
)
from plant.errors import ParameterError

# data bytes biased toward 0x00/0xFF, where stuffing happens
_BYTES = st.lists(st.one_of(st.sampled_from([0x00, 0xFF, 0x0F, 0xF0, 0x1F, 0xE0]), st.integers(0, 255)),
                  max_size=8).map(bytes)


def _stuff_reference(bits: str) -> str:
    """The transmitted sequence: a complement after every 5 equal bits, stuff bits counting for the next run."""
    out, run, last = [], 0, ""
    for bit in bits:
        out.append(bit)
        run = run + 1 if bit == last else 1
        last = bit
        if run == 5:
            last = "1" if bit == "0" else "0"
            out.append(last)
            run = 1
    return "".join(out)


def _destuff(sent: str) -> str:
    out, run, last, skip = [], 0, "", False
    for bit in sent:
        if skip:
            assert bit != last, "a stuff bit must be the complement of the run"
            skip, last, run = False, bit, 1
            continue
        out.append(bit)
        run = run + 1 if bit == last else 1
        last = bit
        skip = run == 5
    return "".join(out)


def test_crc15_check_value_of_the_catalogue() -> None:
    # CRC-15/CAN in the CRC RevEng catalogue: check("123456789") = 0x059E
    assert crc15(int.from_bytes(b"123456789", "big"), 72) == 0x059E


@given(arbitration_id=st.integers(0, 0x7FF), data=_BYTES)
def test_crc15_agrees_with_crccheck(arbitration_id: int, data: bytes) -> None:
    bits, nbits = stuffed_region(arbitration_id, data)
    covered, n = bits >> 15, nbits - 15
    # init 0: leading zero bits do not change the CRC, so the bit field can be left-padded to bytes
    assert bits & 0x7FFF == crccheck.crc.Crc15Can.calc(covered.to_bytes((n + 7) // 8, "big"))


def test_all_zero_frame_hand_worked() -> None:
    # ID 0, DLC 0: SOF..DLC are 19 dominant bits and the CRC of zeros is 0, so 34 zeros are sent with a stuff
    # bit after the 5th, 10th, ..., 30th: 6 stuff bits; + 10 trailer + 3 interframe = 53
    bits, nbits = stuffed_region(0, b"")
    assert (bits, nbits) == (0, 34)
    assert count_stuff_bits(0, 34) == 6
    assert frame_bits_of(0, b"") == 34 + 6 + 10 + 3


def test_hand_worked_header_fields() -> None:
    # ID 0x555 = 101 0101 0101, data frame, DLC 1, data 0x81: SOF 0, ID, RTR 0, IDE 0, r0 0, DLC 0001, 10000001
    bits, nbits = stuffed_region(0x555, b"\x81")
    assert format(bits >> 15, f"0{nbits - 15}b") == "0" + "10101010101" + "000" + "0001" + "10000001"


def test_worst_case_pattern_reaches_the_bound() -> None:
    # "00000 1111 0000 1111 ..." makes a stuff bit every 4 bits after the first 5: (n_bits - 1) // 4 for n_bits
    for n in (34, 50, 98):
        sequence = "00000" + "".join("1111" if k % 2 == 0 else "0000" for k in range((n - 5) // 4 + 1))
        sequence = sequence[:n]
        assert count_stuff_bits(int(sequence, 2), n) == (n - 1) // 4


@given(st.text(alphabet="01", min_size=1, max_size=160))
def test_stuff_count_matches_an_explicit_stuffer(bits: str) -> None:
    sent = _stuff_reference(bits)
    assert "000000" not in sent and "111111" not in sent
    assert _destuff(sent) == bits
    assert count_stuff_bits(int(bits, 2), len(bits)) == len(sent) - len(bits)


@given(arbitration_id=st.integers(0, 0x7FF), data=_BYTES)
def test_standard_frame_between_nominal_and_worst_case(arbitration_id: int, data: bytes) -> None:
    exact = frame_bits_of(arbitration_id, data)
    assert nominal_bits(len(data)) <= exact <= worst_case_bits(len(data))
    bits, nbits = stuffed_region(arbitration_id, data)
    assert exact == len(_stuff_reference(format(bits, f"0{nbits}b"))) + 13


@given(arbitration_id=st.integers(0, (1 << 29) - 1), data=_BYTES)
def test_extended_frame_between_nominal_and_worst_case(arbitration_id: int, data: bytes) -> None:
    exact = frame_bits_of(arbitration_id, data, extended=True)
    assert nominal_bits(len(data), extended=True) <= exact <= worst_case_bits(len(data), extended=True)


def test_nominal_and_worst_case_lengths_of_the_literature() -> None:
    # Davis et al. (2007): 8-byte frames are 111/135 bits (standard) and 131/160 bits (extended), IFS included
    assert (nominal_bits(8), worst_case_bits(8)) == (111, 135)
    assert (nominal_bits(8, extended=True), worst_case_bits(8, extended=True)) == (131, 160)
    assert [nominal_bits(n) for n in range(9)] == [47 + 8 * n for n in range(9)]
    assert [worst_case_bits(n) - nominal_bits(n) for n in range(9)] == [(33 + 8 * n) // 4 for n in range(9)]


def test_remote_frame_has_no_data_field() -> None:
    assert frame_bits_of(0x123, b"", remote=True, dlc=8) <= worst_case_bits(0)
    msg = can.Message(arbitration_id=0x123, is_extended_id=False, is_remote_frame=True, dlc=8)
    assert frame_bits(msg) == frame_bits_of(0x123, remote=True, dlc=8)


def test_frame_bits_of_codec_messages_and_duration() -> None:
    codec = Codec.from_dbc()
    msg = codec.message("WheelSpeed", {"WheelAngularSpeed": 62.5}, counter=3, timestamp=1.0)
    bits = frame_bits(msg)
    assert bits == frame_bits_of(msg.arbitration_id, msg.data)
    assert nominal_bits(5) <= bits <= worst_case_bits(5)
    assert frame_duration_s(msg, 500_000) == pytest.approx(bits * 2e-6)
    assert duration_s(135, 500_000) == pytest.approx(270e-6)


@pytest.mark.parametrize("call, match", [
    (lambda: frame_bits_of(0x800, b""), "arbitration_id"),
    (lambda: frame_bits_of(0x100, b"\0" * 9), "dlc"),
    (lambda: frame_bits_of(0x100, b"\0", dlc=2), "dlc"),
    (lambda: nominal_bits(9), "dlc"),
    (lambda: duration_s(100, 0), "bitrate"),
    (lambda: frame_bits(can.Message(arbitration_id=1, is_extended_id=False, is_fd=True, data=b"\0" * 12)),
     "classic"),
])
def test_bad_input_is_refused(call, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        call()


@given(arbitration_id=st.integers(0, 0x7FF), data=_BYTES)
def test_fast_path_of_standard_data_frames_equals_the_general_one(arbitration_id: int, data: bytes) -> None:
    """frame_bits takes a precomputed header for standard data frames; frame_bits_of builds the whole
    sequence and stuffs it; the explicit stuffer of this file agrees with both."""
    msg = can.Message(arbitration_id=arbitration_id, is_extended_id=False, data=data)
    bits, nbits = stuffed_region(arbitration_id, data)
    sent = _stuff_reference(format(bits, f"0{nbits}b"))
    assert frame_bits(msg) == frame_bits_of(arbitration_id, data) == len(sent) + 10 + 3


@given(arbitration_id=st.integers(0, 0x7FF), data=_BYTES)
def test_the_crc_from_byte_contributions_is_the_crc15_of_header_and_data(arbitration_id: int, data: bytes) -> None:
    """The fast path's CRC: the header's register carried through the data field's length of zero bytes, XOR
    each data byte's contribution at its position (CRC-15's byte step is linear)."""
    crc, _, _, positions = _standard_header(arbitration_id, len(data))
    for byte, contribution in zip(data, positions):
        crc ^= contribution[byte]
    bits, _ = stuffed_region(arbitration_id, data)
    assert crc == bits & 0x7FFF  # the region ends with the CRC field
