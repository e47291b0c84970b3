"""bench.canbus.e2e: the CRC against AUTOSAR's CRC8H2F vectors, alive counters, the receiver's verdicts."""
from __future__ import annotations

import numpy as np
import pytest
from cantools.autosar.end_to_end import compute_profile2_crc
from hypothesis import given
from hypothesis import strategies as st

from bench.canbus.codec import Codec
from bench.canbus.e2e import (
    AliveCounters,
    CheckResult,
    E2EStatus,
    ReceiveChecker,
    classify_counter,
    crc_matches,
    next_counter,
    profile2_crc,
    protect,
)
from plant.errors import ParameterError

CODEC = Codec.from_dbc()


def test_e2e_crc_matches_the_autosar_crc8h2f_vectors() -> None:
    # AUTOSAR SWS CRC Library, CRC8H2F examples: the CRC covers bytes 1.. and the data ID (last byte here)
    vectors = {"00000000": 0x12, "F20183": 0xC2, "0FAA0055": 0xC6, "00FF5511": 0x77,
               "332255AABBCCDDEEFF": 0x11, "926B55": 0x33, "FFFFFFFF": 0x6C}
    for text, expected in vectors.items():
        covered = bytes.fromhex(text)
        payload = protect(b"\x00" + covered[:-1], covered[-1])
        assert payload[0] == expected and payload[1:] == covered[:-1]
        assert crc_matches(payload, covered[-1])



def test_next_counter_and_alive_counters_wrap_15_to_0() -> None:
    assert [next_counter(c) for c in (0, 14, 15)] == [1, 15, 0]
    counters = AliveCounters()
    assert [counters.next("A") for _ in range(18)] == list(range(16)) + [0, 1]
    assert counters.next("B") == 0  # one counter per message
    assert AliveCounters(start=15).next("A") == 15



def _frames(counters: list[int], *, name: str = "WheelSpeed", bad_crc: frozenset[int] = frozenset()):
    for i, counter in enumerate(counters):
        data = CODEC.encode(name, {"WheelAngularSpeed": 10.0}, counter=counter)
        if i in bad_crc:
            data = bytes([data[0] ^ 0x01]) + data[1:]
        yield CODEC.decode_data(CODEC.frame_id(name), data, timestamp=0.005 * i)


def test_receive_checker_accepts_a_wrapping_sequence() -> None:
    checker = ReceiveChecker()
    statuses = [checker.check(f).status for f in _frames([13, 14, 15, 0, 1])]
    assert statuses == [E2EStatus.INITIAL] + [E2EStatus.OK] * 4
    assert checker.discarded("WheelSpeed") == 0 and checker.count("WheelSpeed") == 5


def test_frozen_counter_is_reported_and_discarded() -> None:
    checker = ReceiveChecker()
    results = [checker.check(f) for f in _frames([4, 5, 5, 5, 6])]
    assert [r.status for r in results] == [E2EStatus.INITIAL, E2EStatus.OK, E2EStatus.REPEATED,
                                           E2EStatus.REPEATED, E2EStatus.OK]
    assert [r.accepted for r in results] == [True, True, False, False, True]
    assert checker.count("WheelSpeed", E2EStatus.REPEATED) == 2 and checker.discarded("WheelSpeed") == 2


def test_counter_jumps_are_reported_with_the_lost_frames() -> None:
    checker = ReceiveChecker(max_delta=2)
    results = [checker.check(f) for f in _frames([0, 2, 8, 9, 15, 0])]
    assert [(r.status, r.lost) for r in results] == [
        (E2EStatus.INITIAL, 0), (E2EStatus.OK_SOME_LOST, 1), (E2EStatus.WRONG_SEQUENCE, 5), (E2EStatus.OK, 0),
        (E2EStatus.WRONG_SEQUENCE, 5), (E2EStatus.OK, 0)]
    assert checker.lost("WheelSpeed") == 11 and checker.discarded("WheelSpeed") == 2
    summary = checker.summary()["WheelSpeed"]
    assert summary["wrong_sequence"] == 2 and summary["ok_some_lost"] == 1 and summary["lost"] == 11


def test_crc_error_is_discarded_without_touching_the_counter_state() -> None:
    checker = ReceiveChecker()
    results = [checker.check(f) for f in _frames([1, 2, 3], bad_crc=frozenset({1}))]
    assert [r.status for r in results] == [E2EStatus.INITIAL, E2EStatus.CRC_ERROR, E2EStatus.OK_SOME_LOST]
    assert checker.count("WheelSpeed", E2EStatus.CRC_ERROR) == 1


def test_messages_are_checked_independently() -> None:
    checker = ReceiveChecker()
    a = list(_frames([3, 4], name="WheelSpeed"))
    b = CODEC.decode(CODEC.message("MotorFeedback", {"MotorTorque": 1.0}, counter=9))
    assert [checker.check(f).status for f in (a[0], b, a[1])] == [E2EStatus.INITIAL, E2EStatus.INITIAL,
                                                                  E2EStatus.OK]


@given(previous=st.integers(0, 15), step=st.integers(0, 15), max_delta=st.integers(1, 15))
def test_classify_counter_is_a_function_of_the_step_only(previous: int, step: int, max_delta: int) -> None:
    result = classify_counter(previous, (previous + step) % 16, max_delta=max_delta)
    assert result == classify_counter(0, step, max_delta=max_delta)
    assert result.accepted == (1 <= step <= max_delta)
    assert result.lost == (step - 1 if step > 1 else 0)



@pytest.mark.parametrize("status", list(E2EStatus))
def test_a_verdict_is_accepted_exactly_when_its_status_is(status: E2EStatus) -> None:
    for lost in (0, 3):
        result = CheckResult(status, lost=lost)
        assert result.accepted is status.accepted
        assert result == CheckResult(status, lost=lost) and repr(result) == f"CheckResult(status={status!r}, lost={lost})"


def test_bad_checker_options() -> None:
    with pytest.raises(ParameterError, match="max_delta"):
        ReceiveChecker(max_delta=0)
    with pytest.raises(ParameterError, match="start"):
        AliveCounters(start=16)



def test_table_crc_equals_cantools_bitwise_crc_on_random_payloads() -> None:
    rng = np.random.default_rng(15)
    for _ in range(4000):
        payload = rng.integers(0, 256, size=int(rng.integers(2, 9)), dtype=np.uint8).tobytes()
        data_id = int(rng.integers(0, 256))
        assert profile2_crc(payload, data_id) == compute_profile2_crc(payload, data_id)
